#pragma once
/// @file
/// The plan's forecast of a grade change: its chart run to the end on the plant model, with its
/// DCS, from the state the change began in (the live core's scan, live/stepper.h, on simulated
/// time). For the library's charts this is the optimizer's predicted trajectory — the nominal
/// model under the planned inputs — and, started from the plant as it is, it shows what the
/// plan will do to every level and pump, not only to the two set-point tables the chart holds.
/// The model is the nominal one: no mismatch, disturbance or noise, so that a simulated plant
/// with model error (`serve --mismatch`) drifts visibly from the forecast.
///
/// The run is in automatic mode (nothing waits for an acknowledgement), its remaining elements
/// as they are. RunForecast builds its own plant and tag table and shares nothing: the host
/// runs it on a thread of its own from a copy of the state taken in its scan.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "charts/chart.h"
#include "engine/instance.h"
#include "host/plant_setup.h"
#include "host/views.h"
#include "plants/simulator.h"

namespace gradeflow::host {

struct ForecastInput {
  PlantArgs plant;  ///< as the live server's (mismatch, disturbances and noise are left out)
  std::shared_ptr<const charts::Chart> chart;
  std::string owner;  ///< the run's instance name ("chart:r1"): it holds the chart's tags
  engine::InstanceState state;
  plants::SimulatorState sim;
  double period{0.01};
  std::int64_t scan{0};  ///< the scan the states are at
  double until{0};       ///< plant time to stop at, if the run has not ended before
  std::vector<std::string> tags;  ///< the tags forecast (the plant's states and inputs)
  double every{1.0};              ///< seconds between the points kept
  /// When set (by another thread), the forecast stops at its next scan with an error.
  const std::atomic<bool>* cancel{nullptr};
  /// A what-if of a manual action: the run is restored in its own modes, `command` (a `fire`
  /// or `step`, or none) is applied, and after the scan in which it takes effect the chart
  /// continues in automatic mode (leaving manual with confirmation, so the active elements
  /// write their values): what the plant does if the operator then follows the chart.
  bool what_if{false};
  std::optional<engine::Command> command;
  /// What-if: false keeps the run in its own modes throughout (the plant if nobody acts).
  bool follow{true};
};

struct Forecast {
  /// One table per tag, `step` "forecast", from the start point to the end.
  std::vector<PredictedTable> tables;
  double end{0};           ///< plant time of the last point
  bool completed{false};   ///< the run ended (complete) before `until`
  std::string error;       ///< why there is no forecast (empty: there is one)
  double wall_ms{0};       ///< the time it took
};

/// Never throws: a failure is Forecast::error.
Forecast RunForecast(const ForecastInput& in);

}  // namespace gradeflow::host

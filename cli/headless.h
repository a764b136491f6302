#pragma once
/// @file
/// Headless runs: a chart in simulated time against a tag table, driven by a script of timed
/// commands, writing an event log and a trend. Used by `gradeflow run` and by the tests.

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "engine/command.h"
#include "engine/instance.h"
#include "engine/runtime.h"
#include "live/stepper.h"

namespace gradeflow::cli {

/// Exit codes of `gradeflow run` and `gradeflow validate` (docs/cli.md).
enum ExitCode : int {
  kExitOk = 0,            ///< completed, or reached --until
  kExitInvalidInput = 1,  ///< chart, tag table, script or --set refused
  kExitUsage = 2,         ///< command-line usage error
  kExitRuntimeError = 3,  ///< runtime error (e.g. evolution did not stabilise)
  kExitTimeLimit = 4,     ///< no --until, and the chart did not complete within the limit
  kExitNotCompleted = 5,  ///< no --until, and the chart was stopped or aborted
};

struct HeadlessOptions {
  double period{0.01};                 ///< base scan period (s)
  std::optional<double> until;         ///< run until this time (s)
  double limit{86400};                 ///< without --until: give up after this time (s)
  charts::Mode mode{charts::Mode::kAuto};
  bool start{true};                    ///< send start at t = 0
  std::vector<engine::Command> script; ///< timed commands (Command::at), in time order
  std::optional<double> trend_every;   ///< trend sampling period (s)
  /// 0: simulated time, as fast as possible. > 0: paced by the wall clock, `speedup` simulated
  /// seconds per wall-clock second (1 = real time; 10 for a demonstration ten times faster).
  double speedup{0};
};

struct HeadlessResult {
  int exit_code{kExitOk};
  std::string reason;   ///< why the run ended
  double end_time{0};
  std::int64_t base_scans{0};
  std::int64_t events{0};
};

/// Receives what a run produces.
struct HeadlessSinks {
  std::function<void(const engine::Instance&, const engine::Event&)> event;
  /// Called at t = 0, every trend period and at the end.
  std::function<void(double t, const tags::TagTable&)> trend;
  /// The process behind the tag table (live::SimulatedProcess: a plant and its DCS), if any,
  /// not owned. Each base scan is the live core's (live/stepper.h): the process moves to the
  /// scan's time, the script's commands apply, the chart scans, the DCS executes. A failure of
  /// the process ends the run as a runtime error.
  live::Process* process{nullptr};
  /// Called at the end of every base scan (after the DCS), before the trend sample.
  std::function<void(double now)> scanned;
};

/// Wall-clock pacing with a speed-up: scan k happens at k · period simulated seconds and is
/// due k · period / speedup wall-clock seconds after the start (a late scan runs at once).
class PacedClock final : public engine::Clock {
 public:
  PacedClock(double period, double speedup);
  double TimeOfScan(std::int64_t k) const override { return static_cast<double>(k) * period_; }
  void WaitForScan(std::int64_t k) override;

 private:
  double period_, speedup_;
  std::chrono::steady_clock::time_point start_;
};

/// Runs an instance (created idle) to the end. The instance's mode is set first.
HeadlessResult RunHeadless(engine::Instance* instance, const HeadlessOptions& options,
                           const HeadlessSinks& sinks);

/// Reads a script file: one JSON command per line (blank lines and lines starting with # are
/// skipped); "t" defaults to 0. @returns false with messages naming file and line.
bool LoadScript(const std::string& path, std::vector<engine::Command>* out,
                std::vector<std::string>* errors);
bool ParseScript(const std::string& text, const std::string& file,
                 std::vector<engine::Command>* out, std::vector<std::string>* errors);

/// One line of the human-readable trace.
std::string FormatEvent(const engine::Instance& instance, const engine::Event& e);

}  // namespace gradeflow::cli

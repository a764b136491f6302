#pragma once
/// @file
/// From a solved grade change to the plain sequence value that charts/ turns into a Grafcet
/// chart (charts/sequence.h; thesis section 3.6): each control becomes the feedforward of the
/// DCS loop that drives its input (or the input itself when no loop does), each loop's
/// setpoint gets the predicted trajectory of its measured value as a function table, the start
/// check expects the from-grade and the loops in automatic, the hand-over writes the new
/// grade's stationary feedforwards and setpoints, and an abort holds the present values with
/// the loops back in automatic.

#include <memory>
#include <string>
#include <vector>

#include "charts/sequence.h"
#include "optimizer/optimizer.h"
#include "optimizer/problem.h"
#include "plants/dcs.h"
#include "plants/plant.h"

namespace gradeflow::optimizer {

/// Builds the sequence of a solution. `dcs` maps inputs to loops (LoopConfig::output) and
/// loops to their measured quantity (LoopConfig::pv). The start check covers each loop's
/// measured value and every state no loop measures; `start_tolerance` is its tolerance as a
/// fraction of the value (at least 0.01 units; for a state no loop measures, at least that
/// fraction of the largest loop-measured value of the same unit).
/// @returns false with the reason in *error (a solution without segments or trajectories, a
///   loop measuring something the plant does not have).
bool ToSequence(const Problem& problem, const Solution& solution, const plants::Plant& plant,
                const plants::DcsConfig& dcs, charts::Sequence* out, std::string* error,
                double start_tolerance = 0.01);

/// How SolutionToChart records and checks the chart.
struct SolutionChartOptions {
  double start_tolerance{0.01};  ///< of the start check (ToSequence)
  std::string made;              ///< UTC time of the provenance; empty: now
  std::string file;              ///< named in problems, e.g. "A-B.xml"
};

/// The one way a solution becomes a chart (`gradeflow optimize --output` and `gradeflow
/// library build`): ToSequence(), with the provenance completed (parameterization, when made),
/// built and checked against the tags of the plant and its DCS as the server loads it.
/// @returns nullptr with the reason in *error and the chart's problems, if any, in *problems.
std::shared_ptr<const charts::Chart> SolutionToChart(const Problem& problem, const Solution& solution,
                                                     const plants::Plant& plant,
                                                     const plants::DcsConfig& dcs,
                                                     const SolutionChartOptions& options,
                                                     std::vector<charts::Problem>* problems,
                                                     std::string* error);

/// The present time, UTC, ISO 8601 ("2026-12-13T12:11:51Z").
std::string NowUtc();

}  // namespace gradeflow::optimizer

#pragma once
/// @file
/// The comparative study of thesis section 3.9: one grade change solved with several control
/// parameterizations and with a fine discretization that approximates the continuous optimum,
/// and each parameterization's sub-optimality against it (docs/optimizer.md "Study").

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "optimizer/optimizer.h"
#include "optimizer/problem.h"

namespace gradeflow::optimizer {

/// One solve of a study.
struct StudyRow {
  std::string parameterization;  ///< "pwc-2-free", ... (ParameterizationName)
  bool fine{false};              ///< the fine discretization (the reference of the others)
  Problem problem;               ///< what was solved
  Solution solution;             ///< without trajectories
  double suboptimality{0};       ///< cost − the fine discretization's cost
  double relative{0};            ///< suboptimality / the fine discretization's cost
};

struct StudyOptions {
  /// The parameterizations compared (ParseParameterization); the default is Table 3.3's
  /// columns: steps and ramps with one free switching time per control, four ramps with equal
  /// and with free segments.
  std::vector<std::string> cases{"pwc-2-free", "pwl-2-free", "pwl-4-fixed", "pwl-4-free"};
  /// The fine discretization: this many ramps per control, equal segments (40 reproduces the
  /// thesis's RIOTS column to 2e-4, docs/optimizer.md "Accuracy").
  int fine_segments{40};
  /// Called after each solve (the fine one first), e.g. for progress.
  std::function<void(const StudyRow&)> row_done;
};

struct Study {
  std::vector<StudyRow> rows;  ///< the fine discretization first, then the cases in order
};

/// Solves `base` — its grade change, horizon, cost, terminal constraints, bounds, algorithm,
/// integration — once finely and once per case; the case replaces the parameterization of every
/// control (bounds stay), and each solve starts naive (a start in `base` is dropped).
/// @returns false when it cannot start (a bad case name or segment count, a problem the
///   optimizer refuses: the message names which); true when every solve ran, each row with its
///   own status.
bool RunStudy(const Problem& base, const StudyOptions& options, Study* study, std::string* error);

/// {"from", "to", "horizon", "fine": row, "cases": [row, ...]}, each row with its
/// parameterization, cost, sub-optimality (absolute and relative), the solve's summary and its
/// controls (docs/optimizer.md "Study").
nlohmann::ordered_json StudyToJson(const Problem& base, const Study& study);

}  // namespace gradeflow::optimizer

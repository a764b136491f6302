#pragma once
/// @file
/// `gradeflow optimize` (docs/optimizer.md): a grade-change problem from a problem file and/or
/// options, solved by the optimizer; a summary (or JSON with --json) on standard output,
/// progress on standard error when it is a terminal, the chart with --output.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace gradeflow::cli {

/// Exit codes of `gradeflow optimize` (docs/optimizer.md "Exit codes").
enum OptimizeExit : int {
  kOptimizeConverged = 0,     ///< converged (and the chart, if asked, written)
  kOptimizeInvalid = 1,       ///< the problem was refused before solving
  kOptimizeUsage = 2,         ///< command-line usage error
  kOptimizeOutputError = 3,   ///< the chart could not be built or written
  kOptimizeNotConverged = 4,  ///< the solve did not converge (best point reported)
  kOptimizeInfeasible = 5,    ///< the solver stopped off the terminal constraints
};

/// The options of `gradeflow optimize`, as given (unset: from --problem, else the default).
struct OptimizeArgs {
  std::string problem;  ///< --problem FILE.json
  std::string plant, config, from, to;
  std::optional<double> horizon;
  std::string control;  ///< pwc | pwl
  std::optional<int> segments;
  bool free_times{false}, fixed_times{false};
  bool common_times{false};
  bool u0_fixed{false};
  std::string algorithm;
  std::optional<int> multistart;
  std::optional<std::uint64_t> seed;
  std::optional<int> max_evaluations;
  std::string output;  ///< --output FILE.xml
  std::string dcs;     ///< --dcs NAME: DCS mapping for the chart (default: the plant's built-in)
  bool json{false};
  bool quiet{false};
  bool write_problem{false};  ///< --print-problem: print the canonical problem and exit
  double sample_period{1.0};
  bool study{false};                     ///< --study: compare parameterizations (thesis 3.9)
  std::vector<std::string> study_cases;  ///< --study-cases (empty: the default set)
  std::optional<int> study_segments;     ///< --study-segments: the fine discretization's ramps
};

/// Adds the options of `gradeflow optimize` to a subcommand.
void AddOptimizeOptions(CLI::App* app, OptimizeArgs* args);

/// Runs `gradeflow optimize`. @returns the exit code.
int OptimizeCommand(const OptimizeArgs& args, std::ostream& out, std::ostream& err);

}  // namespace gradeflow::cli

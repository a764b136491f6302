#pragma once
/// @file
/// The grade-change optimizer (docs/optimizer.md): Problem → Solve → Solution.
///
/// Solve() builds the plant, computes both grades, parameterizes every control (steps or
/// ramps, fixed or free switching times), and solves the NLP — minimize the cost subject to the
/// terminal equality constraints x(tf) = the new grade's state — with NLopt (SLSQP by default)
/// and exact gradients from CVODES forward sensitivities (optimizer/sensitivity.h). It checks
/// the terminal residual itself when NLopt returns and reports the true status.
///
/// "Could not start" (bad problem, unknown plant or grade) is separate from "ran, with this
/// outcome": Solve returns false with a message naming the field for the former, and true with
/// Solution::status for the latter.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "optimizer/problem.h"
#include "plants/plant.h"

namespace gradeflow::optimizer {

/// The outcome of a solve that ran.
enum class Status : std::uint8_t {
  kNotSolved,     ///< Solve was not called or could not start
  kConverged,     ///< the solver stopped normally and every terminal residual is within tolerance
  kNotConverged,  ///< evaluation limit, a solver failure or a stop request: the best point is reported
  kInfeasible,    ///< the solver stopped normally at a point that violates the terminal constraints
};
const char* StatusName(Status s);

/// One segment of one control: on [start, start + duration] the control goes linearly from
/// start_value to end_value (equal for a step).
struct Segment {
  double start{0};
  double duration{0};
  double start_value{0};
  double end_value{0};
};

struct ControlSolution {
  std::string input;  ///< u1, ...
  int order{0};       ///< 0 steps, 1 ramps
  std::vector<Segment> segments;
};

/// Sampled trajectories: names (states, then outputs, then inputs) and one row per time.
struct Trajectories {
  std::vector<double> t;
  std::vector<std::string> state_names, output_names, input_names;
  std::vector<std::vector<double>> x, y, u;  ///< [sample][index]
};

/// Wall time per phase [s].
struct Timings {
  double setup{0};        ///< plant, grades, CVODES setup
  double integration{0};  ///< simulations (all), of which:
  double sensitivities{0};  ///< simulations with sensitivities
  double nlp{0};          ///< the NLopt solves (including their simulations)
  double sampling{0};     ///< the trajectories of the result
  double total{0};
};

/// One start of a multistart solve.
struct StartResult {
  int index{0};          ///< 0: the naive (or given) start; 1..: random starts
  Status status{Status::kNotSolved};
  double cost{0};
  double max_residual{0};
  double kkt_residual{0};  ///< first-order optimality ‖∇L‖∞ (scaled variables)
  int evaluations{0};
  std::string nlopt_result;
  /// NLopt was stopped (NLOPT_FORCED_STOP) at a feasible point whose KKT residual is at most
  /// 1e-7: the solve had its answer (docs/optimizer.md "Status").
  bool first_order_stop{false};
};

/// The whole result of Solve.
struct Solution {
  Status status{Status::kNotSolved};
  std::string message{"not solved"};
  double cost{-1};          ///< at the reported point
  double initial_cost{-1};  ///< at the start point
  std::vector<std::string> terminal_states;
  std::vector<double> terminal_residual;  ///< x_i(tf) − xf_i per constrained state
  double max_residual{0};
  /// First-order optimality at the reported point: min over multipliers of the largest
  /// component of the Lagrangian's gradient on the variables off their bounds, in the scaled
  /// variables (values / bound range, lengths / horizon).
  double kkt_residual{0};
  int iterations{0};    ///< NLP evaluations (NLopt does not count SLSQP iterations separately)
  long integrations{0};  ///< CVODES simulations over the horizon
  long integrator_steps{0};
  std::string algorithm;
  std::string nlopt_result;  ///< the NLopt return code of the reported start, e.g. NLOPT_XTOL_REACHED
  Timings timings;
  std::vector<ControlSolution> controls;
  Trajectories trajectories;
  std::vector<StartResult> starts;  ///< multistart: every start, in order
  std::string problem_hash;
  std::vector<double> x0, xf, u0, u_old;  ///< old grade's state, new grade's state and input, old input

  /// One line: status, cost, residual, evaluations, time.
  std::string BriefReport() const;
};

/// Progress of a solve, reported at every NLP evaluation.
struct Progress {
  int start{0};
  int evaluation{0};
  double cost{0};
  double violation{0};  ///< max |terminal residual|
};

struct SolveOptions {
  /// Called at every NLP evaluation; return false to stop the solve (it then reports the best
  /// point so far as not converged). The solver does not take ownership.
  std::function<bool(const Progress&)> progress;
  /// Called after each start of a multistart solve.
  std::function<void(const StartResult&)> start_done;
  bool trajectories{true};
  double sample_period{1.0};  ///< [s]; also every breakpoint is sampled
  /// Simulate at loose tolerances while the terminal constraints are far from met (see
  /// docs/optimizer.md "Adaptive accuracy"); every reported value is at the problem's.
  bool adaptive_accuracy{true};
};

/// Solves a problem. @returns false when it could not start (the problem is refused: *error
/// names the field); true when it ran, with the outcome in solution->status.
bool Solve(const Problem& problem, const SolveOptions& options, Solution* solution, std::string* error);

/// As above with a given plant (e.g. a scaled one); problem.plant must name it.
bool Solve(const plants::Plant& plant, const Problem& problem, const SolveOptions& options,
           Solution* solution, std::string* error);

/// The summary and the solution as JSON (docs/optimizer.md "Output").
nlohmann::ordered_json SolutionToJson(const Problem& problem, const Solution& solution);

/// The version written into generated charts' provenance.
const char* OptimizerVersion();

}  // namespace gradeflow::optimizer

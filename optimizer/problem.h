#pragma once
/// @file
/// The grade-change problem (thesis eq. 3.2, section 3.5): which plant, from which grade to
/// which, over which horizon, with which cost, terminal constraints, control bounds and
/// control parameterization. A plain value with in-class defaults (the defaults reproduce
/// Table 3.3 of the thesis), a JSON form (docs/optimizer.md "Problem files") and checks that
/// name the offending field.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plants/plant.h"

namespace gradeflow::optimizer {

/// How switching times are chosen.
enum class Times : std::uint8_t {
  kFree,   ///< segment lengths are decision variables (at least Problem::min_segment long)
  kFixed,  ///< equal segments over the horizon
};

/// The parameterization of one control (thesis section 3.5: a chain of Lagrange polynomials).
struct ControlSpec {
  std::string input;  ///< the plant input's name (u1, u2, ...)
  /// Polynomial order on each segment: 0 steps (piecewise constant), 1 ramps (piecewise linear).
  int order{1};
  int segments{2};  ///< number of segments over the horizon (>= 1)
  Times times{Times::kFree};
  /// Ramps only: true puts continuity in the parameterization (node values shared by adjacent
  /// segments); false gives each segment its own start and end value (a ramp may jump), and
  /// Problem::continuity_constraints then asks for equality constraints joining them.
  bool continuous{true};
  /// Control bounds; unset: the plant's input range.
  std::optional<double> min, max;
};

/// A start point for one control: its values and breakpoints (docs/optimizer.md "Start").
struct ControlStart {
  std::string input;
  /// Steps: one value per segment; continuous ramps: one per node (segments + 1); ramps with
  /// jumps: start and end value of each segment (2 x segments), in time order.
  std::vector<double> values;
  /// 0 = t0 < t1 < ... < tN = horizon; empty: equal segments.
  std::vector<double> breakpoints;
};

/// How the forward sensitivities are integrated (the same equations and jump conditions).
enum class SensitivityMethod : std::uint8_t {
  kAugmented,  ///< one CVODES ODE holding the state and every sensitivity column (default: fastest)
  kCvodes,     ///< CVODES's sensitivity module (CVodeSensInit, CV_SIMULTANEOUS, error control on)
};

/// Which algorithm solves the NLP (every one takes the terminal equality constraints).
enum class Algorithm : std::uint8_t {
  kSlsqp,   ///< NLopt LD_SLSQP with exact gradients (default)
  kAuglag,  ///< NLopt AUGLAG (equalities penalized) around a local SLSQP
  kAuglagLbfgs,  ///< NLopt AUGLAG around local LBFGS (all constraints penalized)
  kCobyla,  ///< NLopt LN_COBYLA, derivative-free
  kIsres,   ///< NLopt GN_ISRES, global, stochastic, derivative-free (slow)
};
const char* AlgorithmName(Algorithm a);
/// "slsqp", "auglag", "auglag-lbfgs", "cobyla", "isres". @returns false for anything else.
bool ParseAlgorithm(const std::string& s, Algorithm* out);

/// One grade-change problem. Defaults reproduce Table 3.3 (thesis section 3.7).
struct Problem {
  std::string plant{"quadtank"};
  std::string config;  ///< plant configuration; empty: the plant's default
  std::string from;    ///< the old grade (the start x(0) is its stationary state)
  std::string to;      ///< the new grade (u0, and x(tf) for the terminal constraint)
  double horizon{0};   ///< tf [s], > 0

  /// Cost: scale * ∫0^tf (Σj R_j (u_j − u0_j)² + Σi Q_i (x_i − xf_i)²) dt, with u0 and xf the
  /// new grade's stationary input and state. Empty R: 1 per input; empty Q: no state term.
  std::vector<double> r;
  std::vector<double> q;
  double cost_scale{1.0 / 200};

  /// Terminal equality constraints x_i(tf) = xf_i; empty: every state.
  std::vector<std::string> terminal_states;
  /// Largest |x_i(tf) − xf_i| (state units) accepted as converged.
  double terminal_tolerance{1e-6};

  /// One per plant input, in input order (ResolveControls fills them from `default_control`).
  std::vector<ControlSpec> controls;
  ControlSpec default_control;  ///< `input` unused
  double min_segment{1.0};      ///< shortest free segment [s]
  /// Free times shared by all controls (they must then have the same number of segments).
  bool common_times{false};
  /// Ramps with `continuous` false: add equality constraints end(k) = start(k+1).
  bool continuity_constraints{false};
  /// Fix u(0) to the old grade's stationary input (default free, as in Table 3.3).
  bool u0_fixed{false};

  Algorithm algorithm{Algorithm::kSlsqp};
  int max_evaluations{1000};  ///< most simulations per local solve
  int multistart{0};          ///< extra random starts after the naive one
  std::uint64_t seed{1};      ///< seed of the random starts
  std::vector<ControlStart> start;  ///< empty: the naive start
  /// With free times, ramps of 3 or more segments and the naive start: also solve with equal
  /// fixed segments and report that point when it is better than the free-time solver's, so
  /// the result is never worse than the equal-segment optimum (docs/optimizer.md).
  bool staged{true};

  /// Integration tolerances (CVODES) of the states, cost and sensitivities.
  double rtol{1e-10};
  double atol{1e-10};
  /// BDF with Newton iterations instead of the default Adams with fixed-point iterations (for
  /// stiff plants).
  bool integrator_bdf{false};
  SensitivityMethod sensitivity{SensitivityMethod::kAugmented};
};

/// Reads a problem from JSON (docs/optimizer.md). Unknown fields and fields of the wrong type
/// or range are refused. @returns false with a message naming the field in *error.
bool ProblemFromJson(const nlohmann::json& j, Problem* out, std::string* error);
/// Reads a problem file. @returns false with "FILE: message" in *error.
bool LoadProblemFile(const std::string& path, Problem* out, std::string* error);
/// The canonical JSON form: every field, in a fixed order (ProblemFromJson reads it back).
nlohmann::ordered_json ProblemToJson(const Problem& p);

/// "pwl-4-free", "pwc-2-fixed", ...: order (pwc steps, pwl ramps), segments, switching times
/// of the first control (and "-mixed" when the controls differ).
std::string ParameterizationName(const Problem& problem);
/// The parameterization of such a name ("pwc-2-free") into *spec (order, segments, times; the
/// rest untouched). @returns false with the reason for anything else.
bool ParseParameterization(const std::string& name, ControlSpec* spec, std::string* error);
/// A stable content hash of the canonical JSON (FNV-1a 64-bit, 16 hex digits): the key of a
/// grade-change library job. Equal problems hash equally; any change of a field changes it.
std::string ProblemHash(const Problem& p);

/// Fills `controls` with one spec per plant input (from `default_control` for inputs not
/// listed; listed ones keep their own), in input order.
/// @returns false with the reason (naming the field) for an unknown input.
bool ResolveControls(const plants::Plant& plant, Problem* p, std::string* error);

/// Checks the problem against the plant (grades, inputs, states, bounds, sizes, ranges): every
/// check a solve needs, before it starts. @returns false with a message naming the field.
bool CheckProblem(const plants::Plant& plant, const Problem& p, std::string* error);

}  // namespace gradeflow::optimizer

#pragma once
/// @file
/// The numerical core of the optimizer: the control parameterization (thesis section 3.5) and
/// the simulation of the plant, the running cost and their forward sensitivities with respect
/// to every parameter (segment values and switching times) by SUNDIALS CVODES.
///
/// Parameters p (physical units): first the values of every control in input order
/// (steps: one per segment; continuous ramps: one per node; ramps with jumps: start and end of
/// each segment), then the interior switching times of every time group (one group per control
/// with free times, or one common group). Controls with fixed times have equal segments.
///
/// The horizon [0, tf] is cut at the union of every control's breakpoints; on each piece every
/// control is a polynomial of order 0 or 1, and CVODES integrates
///     x' = f(x, u(t)),  c' = scale (Σ R_j (u_j − u0_j)² + Σ Q_i (x_i − xf_i)²)
/// with the sensitivities S = ∂(x, c)/∂p from  S' = F_x S + F_u ∂u/∂p  (exact Jacobians of the
/// plant). At a switching time τ (thesis eq. 3.6) the sensitivity to τ jumps by
///     ΔS_τ = F(x(τ), u(τ⁻)) − F(x(τ), u(τ⁺)),
/// and inside a ramp the switching times enter through ∂u/∂τ = −u'(t)·(hat function); the
/// integration is restarted (CVodeReInit, CVodeSensReInit) at every breakpoint, so the
/// gradients with respect to switching times are exact up to the integration tolerance.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "optimizer/problem.h"
#include "plants/plant.h"

namespace gradeflow::optimizer::internal {

/// Maps the parameter vector p to the controls u(t) (thesis eq. 3.4).
class Parameterization {
 public:
  /// `problem` must be resolved and checked (ResolveControls, CheckProblem).
  Parameterization(const plants::Plant& plant, const Problem& problem);

  struct Control {
    int order{1};
    int segments{1};
    bool continuous{true};
    int value_offset{0};  ///< first value in p
    int num_values{0};
    int group{-1};        ///< time group, -1 for fixed equal segments
    double lo{0}, hi{1};  ///< bounds
  };
  struct Group {
    int segments{1};
    int offset{0};  ///< first interior breakpoint in p (segments − 1 of them)
    std::vector<int> controls;
  };

  int size() const { return size_; }
  int num_controls() const { return static_cast<int>(controls_.size()); }
  const Control& control(int j) const { return controls_[j]; }
  const std::vector<Group>& groups() const { return groups_; }
  double horizon() const { return tf_; }

  /// Breakpoints 0 = t0 < ... < tN = tf of control j.
  void Breakpoints(const double* p, int j, std::vector<double>* bp) const;
  /// Start and end value of segment k of control j.
  void SegmentValues(const double* p, int j, int k, double* start, double* end) const;
  /// Indices in p of the start and end value of segment k (equal for steps).
  void SegmentValueIndex(int j, int k, int* start, int* end) const;
  /// Index in p of breakpoint k (0..N) of control j, or -1 when it is not a parameter.
  int BreakpointIndex(int j, int k) const;

  /// The naive start: every value at `u`, equal segments.
  Eigen::VectorXd NaiveStart(const Eigen::VectorXd& u) const;

 private:
  std::vector<Control> controls_;
  std::vector<Group> groups_;
  double tf_{0};
  int size_{0};
};

/// The result of one simulation.
struct Evaluation {
  bool ok{false};
  std::string message;       ///< why not ok
  double cost{0};
  Eigen::VectorXd x_final;   ///< x(tf)
  Eigen::VectorXd dcost;     ///< ∂cost/∂p (with sensitivities)
  Eigen::MatrixXd dx_final;  ///< ∂x(tf)/∂p, n × size (with sensitivities)
};

/// Samples of a simulation (no sensitivities): times and states, inputs, outputs per time.
struct Samples {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x, u, y;
};

/// Counters of the CVODES work.
struct SimStats {
  long simulations{0};       ///< integrations over the horizon
  long with_sensitivities{0};
  long steps{0};
  long rhs_evals{0};
  double seconds{0};         ///< wall time spent integrating
  double seconds_sens{0};    ///< of which with sensitivities
};

/// Simulates one parameterized problem (set up once, evaluated many times). Not thread-safe;
/// the plant and parameterization must outlive it.
class Simulator {
 public:
  /// @throws std::runtime_error if the SUNDIALS setup fails.
  Simulator(const plants::Plant& plant, const Problem& problem, const Parameterization& par,
            const Eigen::VectorXd& x0, const Eigen::VectorXd& xf, const Eigen::VectorXd& u0);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Integrates over the horizon; with `sensitivities`, also ∂cost/∂p and ∂x(tf)/∂p.
  /// Never throws: a failed integration gives ok = false with the CVODES message.
  Evaluation Evaluate(const Eigen::VectorXd& p, bool sensitivities);
  /// Integrates without sensitivities and samples every `period` seconds and at every
  /// breakpoint (inputs: the value just after each time, at tf the value just before). With
  /// `result`, also the evaluation of the same run (x(tf), the cost).
  bool Sample(const Eigen::VectorXd& p, double period, Samples* out, std::string* error,
              Evaluation* result = nullptr);
  /// The cost at p without integrating, when it weighs the inputs only (Q = 0: exact on every
  /// segment); false when it needs the states.
  bool CostWithoutIntegration(const Eigen::VectorXd& p, double* cost);
  /// The integration tolerances of the later runs (the problem's at construction).
  /// @throws std::runtime_error if CVODES refuses them.
  void SetTolerances(double rtol, double atol);
  /// u(t) (right-continuous; at tf the left limit).
  Eigen::VectorXd Input(const Eigen::VectorXd& p, double t) const;

  const SimStats& stats() const { return stats_; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  SimStats stats_;
};

}  // namespace gradeflow::optimizer::internal

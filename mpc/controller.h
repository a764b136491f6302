#pragma once
/// @file
/// The MPC controller (thesis 4.2–4.4, "MPCController"; chapter 5): once per sample, from the
/// measurement and the set points of the controlled outputs, the input to apply.
///
/// Modes (Appendix B, MPCInit `cmode`):
///  0. state feedback: the measurement is the state x;
///  1. state feedback with explicit integrators x_i(k+1) = x_i(k) + r(k) − z(k) on the
///     controlled outputs (Q weighs [z; x_i]: 2 p_z × 2 p_z);
///  2. observer-based output feedback: a stationary Kalman filter from W (n × n) and V;
///  3. the observer of mode 2 and the integrators of mode 1, which integrate the measured
///     controlled outputs (the first p_z measured outputs must be the controlled ones);
///  4. the observer of a disturbance model for error-free tracking (chapter 5): a constant load
///     disturbance d on every input and, when more outputs are measured than controlled
///     (section 5.3, non-square), a constant output disturbance v_a on each additional measured
///     output — x̂ = [x; v_a; d], W of that size; p_z = m and the first p_z measured outputs
///     are the controlled ones. With `output_disturbances` off, the additional outputs get no
///     v_a: the "standard" observer of section 5.2 used on a non-square plant, which does not
///     track without error under model error (kept for the analysis; not for use).
///
/// The observer is in predictor form (estimator.h): the sample's input is computed from x̂(k),
/// predicted at the sample before, and the measurement y(k) then updates x̂(k+1).
///
/// All variables are deviations from the model's operating point (DiscreteModel::x0, u0, y0).
///
/// When the sample's QP has no solution (an output bound that can no longer be met), the
/// output constraints are softened with an exact ℓ1 penalty (`soft_penalty` per unit of
/// violation per constrained sample; the input constraints stay hard) and the step says so;
/// when even that fails (an input outside its bounds that the move limits cannot bring back),
/// the last input is held, clipped to the input bounds. The input returned is always finite.

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "mpc/formulation.h"
#include "mpc/qp.h"

namespace gradeflow::mpc {

enum class ControlMode : std::uint8_t {
  kStateFeedback = 0,
  kStateIntegrators = 1,
  kObserver = 2,
  kObserverIntegrators = 3,
  kDisturbanceObserver = 4,
};
const char* ControlModeName(ControlMode m);

enum class QpSolver : std::uint8_t { kActiveSet, kInteriorPoint };
const char* QpSolverName(QpSolver s);

struct ControllerSpec {
  DiscreteModel model;  ///< the model the controller is designed on
  ControlMode mode{ControlMode::kStateFeedback};
  Horizons horizons;
  Weights weights;  ///< Q over z (modes 0, 2, 4) or [z; x_i] (modes 1, 3); R over Δu
  Limits limits;    ///< in deviations from the operating point
  Eigen::MatrixXd W, V;  ///< modes 2–4: the Kalman filter's covariances
  bool output_disturbances{true};  ///< mode 4: v_a on the additional measured outputs
  QpSolver solver{QpSolver::kActiveSet};
  QpOptions qp;
  double soft_penalty{1e4};  ///< the ℓ1 penalty of a softened output constraint
};

/// What one sample did.
struct ControlStep {
  enum class Fallback : std::uint8_t {
    kNone,      ///< the QP was solved
    kSoftened,  ///< infeasible: solved with the output constraints softened
    kHeld,      ///< no solution at all, or a measurement that is not finite: the last input held
  };
  Eigen::VectorXd u;       ///< the input to apply (m)
  Eigen::VectorXd theta;   ///< the moves Δu at I_u (H_u · m); its head is u − u(k−1)
  Eigen::VectorXd z_pred;  ///< predicted controlled outputs at I_p, stacked
  Eigen::VectorXd zc_pred; ///< predicted constrained outputs at I_p, stacked
  QpStatus status{QpStatus::kOptimal};
  int iterations{0};
  double residual{0};
  std::vector<int> active;  ///< the active rows (Formulation::rows())
  Fallback fallback{Fallback::kNone};
  double violation{0};  ///< kSoftened: the largest softened violation
  std::string message;  ///< why, when fallback ≠ kNone
  double solve_seconds{0};
};
const char* FallbackName(ControlStep::Fallback f);

/// The controller as a linear system while no constraint is active (section 4.2, "Linear
/// properties"), with its state ξ = [x̂; x_i; u(k−1)] (the parts the mode has):
///   ξ(k+1) = A ξ + B_y y + B_r r,   u(k) = C ξ + D_y y + D_r r.
struct LinearController {
  Eigen::MatrixXd A, By, Br, C, Dy, Dr;
};

class Controller {
 public:
  /// MPCInit: the (augmented) model, the QP's sample-independent matrices, the Kalman filter.
  /// @throws std::invalid_argument naming what does not fit; std::runtime_error when no Kalman
  ///   filter exists for W and V.
  static Controller Make(const ControllerSpec& spec);

  /// One sample: the measurement (the state x in modes 0 and 1, the measured outputs y in 2–4)
  /// and the set points r of the controlled outputs.
  /// @throws std::invalid_argument when a size is wrong (a value that is not finite is a kHeld
  ///   step instead).
  const ControlStep& Update(const Eigen::VectorXd& measurement, const Eigen::VectorXd& r);

  /// Bumpless transfer: the input the plant got in the last sample (in manual, or after a
  /// saturation): u(k−1) of the next sample and the input the observer saw (its estimate is
  /// updated as if the controller had sent it).
  void Track(const Eigen::VectorXd& u_applied);
  /// Estimate, integrators and u(k−1) to zero (the operating point).
  void Reset();
  /// At rest at the operating point's estimate with u(k−1) = u_prev: the start of a controller
  /// that takes over a plant running at the input u_prev (the observer learns the rest).
  void Reset(const Eigen::VectorXd& u_prev);

  /// What the controller carries from one sample to the next, as a plain value: ξ and the
  /// warm start of the next QP (its point and working set; the factor is made again).
  struct State {
    Eigen::VectorXd xi;
    bool warm{false};
    Eigen::VectorXd start_x;
    std::vector<int> start_active;
  };
  State Save() const;
  /// Continues from a saved state. @throws std::invalid_argument naming what does not fit
  /// (sizes, values that are not finite, working-set rows out of range); nothing is changed.
  void Restore(const State& state);
  /// Whether Restore would take `state`; if not, why.
  bool Fits(const State& state, std::string* why) const;

  /// ξ = [x̂; x_i; u(k−1)].
  const Eigen::VectorXd& state() const { return xi_; }
  /// The state estimate x̂ (modes 2–4: of the observer's model; empty in modes 0, 1).
  Eigen::VectorXd estimate() const { return xi_.head(no_); }
  const Eigen::VectorXd& last_input() const { return u_prev_; }
  const ControlStep& last_step() const { return step_; }
  const Formulation& formulation() const { return f_; }
  const ControllerSpec& spec() const { return spec_; }
  const Eigen::MatrixXd& kalman_gain() const { return K_; }
  /// The model the QP predicts with (the plant's, augmented as the mode needs).
  const DiscreteModel& prediction_model() const { return f_.model(); }
  int num_measurements() const { return static_cast<int>(num_meas_); }
  int num_references() const { return static_cast<int>(spec_.model.Cz.rows()); }

  /// The last sample's QP: min ½θᵀHθ + gᵀθ, Ωθ ≤ ω (H and Ω: formulation()).
  const Eigen::VectorXd& qp_g() const { return g_; }
  const Eigen::VectorXd& qp_omega() const { return omega_; }

  /// The unconstrained controller as a linear system, from the same code path as Update.
  LinearController Linear() const;

 private:
  Controller() = default;
  /// After u: integrators and observer advance, u(k−1) = u.
  struct AdvanceWork {
    Eigen::VectorXd z, xh, e;
  };
  void Advance(const Eigen::VectorXd& meas, const Eigen::VectorXd& r, const Eigen::VectorXd& u,
               Eigen::VectorXd* xi, AdvanceWork* work) const;
  void SolveSoftened(const Eigen::VectorXd& g, const Eigen::VectorXd& omega);

  ControllerSpec spec_;
  Formulation f_;
  Eigen::Index no_{0};   ///< observer states (0 in modes 0, 1)
  Eigen::Index ni_{0};   ///< integrator states (p_z in modes 1, 3)
  Eigen::Index num_meas_{0};
  Eigen::MatrixXd Ao_, Bo_, Co_, K_;  ///< the observer's model and gain
  Eigen::VectorXd xi_;     ///< [x̂; x_i; u(k−1)]
  Eigen::VectorXd u_prev_; ///< = xi_.tail(m), kept apart for last_input()
  ActiveSetQp as_;
  InteriorPointQp ip_;
  bool have_start_{false};
  ActiveSetQp::Start start_;
  // The softened problem: [θ; s], one slack per output row of Ω.
  std::vector<int> z_rows_;
  Eigen::MatrixXd soft_A_;
  ActiveSetQp soft_;
  ControlStep step_;
  Eigen::VectorXd g_, omega_, x_qp_, ref_qp_;  ///< per-sample work
  QpResult res_;                               ///< the last QP's result (its storage reused)
  AdvanceWork advance_work_;
};

}  // namespace gradeflow::mpc

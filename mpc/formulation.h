#pragma once
/// @file
/// The MPC's quadratic program (thesis 4.2, Appendix B "MPCInit"): the cost (4.12) over the
/// samples I_p of the prediction horizon and the moves I_u of the control horizon, the
/// constraints (4.2) on Δu, u (at the moves) and z_c (at I_p) rewritten in the moves (4.10).
/// Everything that does not depend on the sample is computed once here; per sample only the
/// linear term and the right-hand side are formed:
///
///   min_θ ½ θᵀ H θ + gᵀ θ   subject to   Ω θ ≤ ω,
///
/// θ = [Δu(k + l_1); …; Δu(k + l_Hu)] for I_u = {l_1 = 0, …}, H = 2 (Θᵀ Q̄ Θ + R̄),
/// g = −2 Θᵀ Q̄ (τ − Ψ x − Γ u(k−1)) (the free response ε of (4.5)), ω = ω₀ − Ω_x x − Ω_u u(k−1).
/// Bounds that are infinite make no row of Ω.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "mpc/model.h"

namespace gradeflow::mpc {

/// The horizons and the samples in them.
struct Horizons {
  int hw{1};  ///< the first sample in the cost (H_w)
  int hp{1};  ///< the number of samples in the cost (H_p)
  std::vector<int> z_blocking{1};  ///< distances between consecutive cost samples; the last repeats
  int hu{1};  ///< the number of moves (H_u)
  std::vector<int> u_blocking{1};  ///< samples each move holds the input; the last repeats
};

/// I_p: the H_p cost samples from H_w, spaced by the z blocking factors (Example B.1:
/// H_w 1, H_p 6, [1 2 2 5] gives 1 2 4 6 11 16). @throws std::invalid_argument.
std::vector<int> CostSamples(const Horizons& h);
/// I_u: the H_u move samples from 0, spaced by the u blocking factors (Example B.2: H_u 3,
/// [1 2] gives 0 1 3). @throws std::invalid_argument.
std::vector<int> MoveSamples(const Horizons& h);

struct Weights {
  Eigen::MatrixXd Q;  ///< p_z × p_z, ≥ 0: the controlled outputs' errors
  Eigen::MatrixXd R;  ///< m × m, > 0: the moves
};

/// Bounds in the model's deviation variables; ±infinity (or an empty vector) is no bound.
struct Limits {
  Eigen::VectorXd du_min, du_max;  ///< m
  Eigen::VectorXd u_min, u_max;    ///< m
  Eigen::VectorXd z_min, z_max;    ///< p_c
};

/// What a row of Ω bounds.
struct ConstraintRow {
  enum class Kind : std::uint8_t { kDuMax, kDuMin, kUMax, kUMin, kZMax, kZMin };
  Kind kind{Kind::kUMax};
  int sample{0};  ///< the predicted sample it applies at (k + sample)
  int index{0};   ///< the input or constrained output
};
const char* ConstraintKindName(ConstraintRow::Kind k);

class Formulation {
 public:
  /// Builds the sample-independent matrices (MPCInit).
  /// @throws std::invalid_argument naming what does not fit (a size, a horizon, a weight that is
  ///   not symmetric positive (semi)definite).
  static Formulation Make(const DiscreteModel& model, const Horizons& horizons,
                          const Weights& weights, const Limits& limits);

  /// The linear term and right-hand side of the sample's QP, for the state (estimate) x, the
  /// last input u(k−1) and a set point r of the controlled outputs held over the horizon.
  void Sample(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev, const Eigen::VectorXd& r,
              Eigen::VectorXd* g, Eigen::VectorXd* omega) const;

  /// Predicted controlled outputs at I_p (stacked) for moves θ: Ψ x + Γ u(k−1) + Θ θ (4.4).
  Eigen::VectorXd PredictZ(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                           const Eigen::VectorXd& theta) const;
  /// Predicted constrained outputs at I_p (stacked).
  Eigen::VectorXd PredictZc(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                            const Eigen::VectorXd& theta) const;
  /// The same two, into *z and *zc (their storage reused: no allocation once they have the size).
  void Predict(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev, const Eigen::VectorXd& theta,
               Eigen::VectorXd* z, Eigen::VectorXd* zc) const;

  /// The unconstrained control law (section 4.2, "Linear properties"): the first move
  /// Δu(k) = K_s [r; u(k−1); x] when no constraint is active. m × (p_z + m + n).
  const Eigen::MatrixXd& Ks() const { return ks_; }

  int num_moves() const { return static_cast<int>(H_.rows()); }  ///< H_u · m
  int num_rows() const { return static_cast<int>(omega_.rows()); }
  const Eigen::MatrixXd& H() const { return H_; }
  const Eigen::LLT<Eigen::MatrixXd>& H_llt() const { return llt_; }
  const Eigen::MatrixXd& Omega() const { return omega_; }
  const std::vector<ConstraintRow>& rows() const { return rows_; }
  const std::vector<int>& cost_samples() const { return ip_; }
  const std::vector<int>& move_samples() const { return iu_; }
  const Eigen::MatrixXd& Psi() const { return psi_; }
  const Eigen::MatrixXd& Gamma() const { return gamma_; }
  const Eigen::MatrixXd& Theta() const { return theta_; }
  const DiscreteModel& model() const { return model_; }

 private:
  DiscreteModel model_;
  std::vector<int> ip_, iu_;
  Eigen::MatrixXd psi_, gamma_, theta_;     ///< z at I_p
  Eigen::MatrixXd psi_c_, gamma_c_, theta_c_;  ///< z_c at I_p
  Eigen::MatrixXd H_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd g_r_, g_x_, g_u_;  ///< g = g_r r + g_x x + g_u u(k−1)
  Eigen::MatrixXd omega_, omega_x_, omega_u_;
  Eigen::VectorXd omega0_;
  std::vector<ConstraintRow> rows_;
  Eigen::MatrixXd ks_;
};

}  // namespace gradeflow::mpc

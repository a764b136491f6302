#pragma once
/// @file
/// The MPC's state estimation (thesis 4.2, "State estimation"): the stationary Kalman filter in
/// predictor form,
///
///   x̂(k+1) = A x̂(k) + B u(k) + K (y(k) − C x̂(k)),
///
/// with K from the algebraic Riccati equation for the covariance W of the state noise and V of
/// the measurement noise.

#include <Eigen/Dense>

namespace gradeflow::mpc {

/// The stabilizing solution X of the discrete algebraic Riccati equation
///
///   X = Aᵀ X A − Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q,
///
/// by the structure-preserving doubling algorithm (Chu, Fan and Lin 2005; quadratic
/// convergence), checked by the equation's residual.
/// @throws std::invalid_argument when the sizes do not agree, Q is not symmetric positive
///   semidefinite or R not symmetric positive definite; std::runtime_error when there is no
///   stabilizing solution ((A, B) not stabilizable, or a mode of A on the unit circle that Q
///   does not see).
Eigen::MatrixXd SolveDare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                          const Eigen::MatrixXd& R);

/// The stationary Kalman filter of x(k+1) = A x + B u + w, y = C x + v, cov w = W, cov v = V.
struct KalmanFilter {
  Eigen::MatrixXd K;  ///< predictor gain A P Cᵀ (C P Cᵀ + V)⁻¹ (n × p)
  Eigen::MatrixXd P;  ///< the prediction error's stationary covariance (n × n)
};
/// @throws as SolveDare (on the dual problem Aᵀ, Cᵀ, W, V), naming W and V.
KalmanFilter DesignKalman(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C, const Eigen::MatrixXd& W,
                          const Eigen::MatrixXd& V);

}  // namespace gradeflow::mpc

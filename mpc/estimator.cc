#include "mpc/estimator.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gradeflow::mpc {

namespace {

std::string Size(const Eigen::MatrixXd& M) { return std::to_string(M.rows()) + "x" + std::to_string(M.cols()); }

bool Symmetric(const Eigen::MatrixXd& M) {
  return M.rows() == M.cols() &&
         (M - M.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, M.cwiseAbs().maxCoeff());
}

}  // namespace

Eigen::MatrixXd SolveDare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                          const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m || R.cols() != m)
    throw std::invalid_argument("Riccati equation: A is " + Size(A) + ", B " + Size(B) + ", Q " + Size(Q) +
                                ", R " + Size(R) + ": they do not agree");
  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite())
    throw std::invalid_argument("Riccati equation: an entry is not finite");
  if (!Symmetric(Q) || (n > 0 && Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Q).eigenvalues().minCoeff() <
                                     -1e-12 * std::max(1.0, Q.cwiseAbs().maxCoeff())))
    throw std::invalid_argument("Riccati equation: the state weight must be symmetric positive semidefinite");
  Eigen::LLT<Eigen::MatrixXd> r_llt(R);
  if (!Symmetric(R) || r_llt.info() != Eigen::Success)
    throw std::invalid_argument("Riccati equation: the input weight must be symmetric positive definite");

  // SDA: A_{j+1} = A_j (I + G_j H_j)⁻¹ A_j, G_{j+1} = G_j + A_j (I + G_j H_j)⁻¹ G_j A_jᵀ,
  // H_{j+1} = H_j + A_jᵀ H_j (I + G_j H_j)⁻¹ A_j, from A, B R⁻¹ Bᵀ, Q; H_j → X.
  Eigen::MatrixXd Ak = A, G = B * r_llt.solve(B.transpose()), H = Q;
  G = 0.5 * (G + G.transpose());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  bool converged = false;
  for (int it = 0; it < 100 && !converged; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> w(I + G * H);
    const Eigen::MatrixXd WA = w.solve(Ak), WG = w.solve(G);
    const Eigen::MatrixXd A_next = Ak * WA;
    Eigen::MatrixXd G_next = G + Ak * WG * Ak.transpose();
    Eigen::MatrixXd H_next = H + Ak.transpose() * H * WA;
    G_next = 0.5 * (G_next + G_next.transpose());
    H_next = 0.5 * (H_next + H_next.transpose());
    if (!H_next.allFinite() || !G_next.allFinite() || !A_next.allFinite()) break;
    converged = (H_next - H).cwiseAbs().maxCoeff() <= 1e-13 * std::max(1.0, H_next.cwiseAbs().maxCoeff());
    Ak = A_next;
    G = G_next;
    H = H_next;
  }
  // The solution must satisfy the equation and stabilize A − B F, F = (R + BᵀXB)⁻¹ BᵀXA.
  const Eigen::MatrixXd S = R + B.transpose() * H * B;
  const Eigen::MatrixXd F = S.ldlt().solve(B.transpose() * H * A);
  const Eigen::MatrixXd res = A.transpose() * H * A - A.transpose() * H * B * F + Q - H;
  const double scale = std::max({1.0, H.cwiseAbs().maxCoeff(), Q.cwiseAbs().maxCoeff()});
  const double radius = n > 0 ? (A - B * F).eigenvalues().cwiseAbs().maxCoeff() : 0.0;
  if (!converged || !H.allFinite() || res.cwiseAbs().maxCoeff() > 1e-8 * scale || !(radius < 1))
    throw std::runtime_error(
        "Riccati equation: no stabilizing solution (the pair is not stabilizable, or a mode on the unit "
        "circle is not seen by the state weight)");
  return H;
}

KalmanFilter DesignKalman(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C, const Eigen::MatrixXd& W,
                          const Eigen::MatrixXd& V) {
  if (C.cols() != A.rows() || W.rows() != A.rows() || W.cols() != A.rows() || V.rows() != C.rows() ||
      V.cols() != C.rows())
    throw std::invalid_argument("Kalman filter: A is " + Size(A) + ", C " + Size(C) + ": W must be " +
                                std::to_string(A.rows()) + "x" + std::to_string(A.rows()) + " (is " + Size(W) +
                                ") and V " + std::to_string(C.rows()) + "x" + std::to_string(C.rows()) +
                                " (is " + Size(V) + ")");
  KalmanFilter kf;
  try {
    kf.P = SolveDare(A.transpose(), C.transpose(), W, V);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("Kalman filter (W, V): ") + e.what());
  } catch (const std::runtime_error&) {
    throw std::runtime_error(
        "Kalman filter: no stationary filter for these W and V (the model is not detectable from the "
        "measured outputs, or W leaves a mode on the unit circle without noise)");
  }
  const Eigen::MatrixXd S = C * kf.P * C.transpose() + V;
  kf.K = S.ldlt().solve(C * kf.P * A.transpose()).transpose();  // A P Cᵀ S⁻¹ (S symmetric)
  return kf;
}

}  // namespace gradeflow::mpc

#pragma once
/// @file
/// The MPC's plant model (thesis 4.1): discrete time, sample h,
///   x(k+1) = A x(k) + B u(k),  y = C_y x,  z = C_z x + D_z u,  z_c = C_c x + D_c u,
/// with x, u, y the deviations from an operating point. Obtained from a gradeflow plant by
/// linearizing at a grade with its exact Jacobians and discretizing with a zero-order hold, or
/// given as matrices.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "plants/plant.h"

namespace gradeflow::mpc {

struct DiscreteModel {
  double h{0};  ///< sample (s)
  Eigen::MatrixXd A, B;
  Eigen::MatrixXd Cy;      ///< measured outputs
  Eigen::MatrixXd Cz, Dz;  ///< controlled outputs
  Eigen::MatrixXd Cc, Dc;  ///< constrained outputs
  /// The operating point the deviations are taken from (empty for a model given as matrices).
  Eigen::VectorXd x0, u0, y0;
  std::vector<std::string> states, inputs, outputs;  ///< names, for messages and tags

  int n() const { return static_cast<int>(A.rows()); }
  int m() const { return static_cast<int>(B.cols()); }
  /// @returns "" when the matrices' sizes agree and every entry is finite, else what is wrong.
  std::string Check() const;
};

/// Zero-order-hold discretization of dx/dt = Ac x + Bc u over h: A = e^{Ac h},
/// B = ∫_0^h e^{Ac s} ds Bc, both from the exponential of the augmented matrix [Ac Bc; 0 0] h.
/// @throws std::invalid_argument when h is not positive and finite or the sizes do not agree.
void DiscretizeZoh(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& Bc, double h,
                   Eigen::MatrixXd* A, Eigen::MatrixXd* B);

/// Which of the plant's outputs are measured, controlled and constrained (indices into
/// Plant::outputs()); the controlled and constrained outputs have no direct term (D = 0).
struct OutputSelection {
  std::vector<int> measured, controlled, constrained;
};

/// The plant linearized at the grade's stationary point (its exact Jacobians: df/dx, df/du,
/// dh/dx) and discretized with a zero-order hold at sample h.
/// @throws std::invalid_argument naming what is wrong (an output index, h, a non-finite
///   Jacobian).
DiscreteModel Linearize(const plants::Plant& plant, const plants::Grade& grade, double h,
                        const OutputSelection& outputs);

}  // namespace gradeflow::mpc

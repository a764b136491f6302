#pragma once
/// @file
/// AutoDiffPlant<Derived>: write the dynamics once, templated on the scalar type, and get f and
/// its exact Jacobians (forward-mode automatic differentiation, Eigen::AutoDiffScalar).
///
/// Derived provides, as public const member templates:
/// @code
///   template <class T>
///   void Dynamics(const Eigen::Matrix<T, -1, 1>& x, const Eigen::Matrix<T, -1, 1>& u,
///                 Eigen::Matrix<T, -1, 1>* dx) const;   // dx: sized num_states()
///   template <class T>
///   void Outputs(const Eigen::Matrix<T, -1, 1>& x, Eigen::Matrix<T, -1, 1>* y) const;  // y: sized num_outputs()
/// @endcode
/// with T = double and T = AutoDiff. Use `using std::sqrt;` (etc.) and unqualified calls so that
/// Eigen's AutoDiff overloads are found; branch on values with plain comparisons (`x < 0.01`
/// compares the value). Parameters are read with parameter_value(index) and enter as double.

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/AutoDiff>

#include "plants/plant.h"

namespace gradeflow::plants {

template <class Derived>
class AutoDiffPlant : public Plant {
 public:
  /// At most this many states plus inputs: the derivative vectors then live on the stack, so a
  /// Jacobian evaluation does not allocate for every operation of the dynamics.
  static constexpr int kMaxVariables = 16;
  using Derivatives = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVariables, 1>;
  /// The scalar of the Jacobian pass: value plus derivatives with respect to z = (x, u).
  using AutoDiff = Eigen::AutoDiffScalar<Derivatives>;
  using AutoDiffVector = Eigen::Matrix<AutoDiff, Eigen::Dynamic, 1>;

 protected:
  using Plant::Plant;

 private:
  const Derived& derived() const { return static_cast<const Derived&>(*this); }

  void DoCalcDerivatives(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                         Eigen::VectorXd* dx) const final {
    derived().template Dynamics<double>(x, u, dx);
  }

  void DoCalcJacobians(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::MatrixXd* dfdx,
                       Eigen::MatrixXd* dfdu) const final {
    const int n = static_cast<int>(x.size()), m = static_cast<int>(u.size()), k = n + m;
    if (k > kMaxVariables)
      throw std::invalid_argument("AutoDiffPlant: more than " + std::to_string(kMaxVariables) +
                                  " states and inputs");
    AutoDiffVector xa(n), ua(m), dxa(n);
    for (int i = 0; i < n; ++i) xa(i) = AutoDiff(x(i), k, i);
    for (int j = 0; j < m; ++j) ua(j) = AutoDiff(u(j), k, n + j);
    derived().template Dynamics<AutoDiff>(xa, ua, &dxa);
    for (int i = 0; i < n; ++i) {
      const Derivatives& d = dxa(i).derivatives();
      if (d.size() == 0) {  // a constant: no dependence on x or u
        dfdx->row(i).setZero();
        dfdu->row(i).setZero();
      } else {
        dfdx->row(i) = d.head(n).transpose();
        dfdu->row(i) = d.tail(m).transpose();
      }
    }
  }

  void DoCalcOutputs(const Eigen::VectorXd& x, Eigen::VectorXd* y) const final {
    derived().template Outputs<double>(x, y);
  }

  void DoCalcOutputJacobian(const Eigen::VectorXd& x, Eigen::MatrixXd* dhdx) const final {
    const int n = static_cast<int>(x.size());
    if (n > kMaxVariables)
      throw std::invalid_argument("AutoDiffPlant: more than " + std::to_string(kMaxVariables) +
                                  " states");
    AutoDiffVector xa(n), ya(dhdx->rows());
    for (int i = 0; i < n; ++i) xa(i) = AutoDiff(x(i), n, i);
    derived().template Outputs<AutoDiff>(xa, &ya);
    for (Eigen::Index i = 0; i < ya.size(); ++i) {
      const Derivatives& d = ya(i).derivatives();
      if (d.size() == 0) {
        dhdx->row(i).setZero();
      } else {
        dhdx->row(i) = d.transpose();
      }
    }
  }
};

}  // namespace gradeflow::plants

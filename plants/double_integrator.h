#pragma once
/// @file
/// The double integrator of thesis section 6.5 (eq. 6.7): x1' = x2, x2' = u, y = x1. The thesis
/// enforces |u| ≤ 0.3 and |x2| ≤ 0.1: the first is declared as the input range (the actuator
/// saturates), the second as an operating constraint on x2 (LimitBehavior::kNone).
///
/// Configuration `thesis-ch6`. Grades (ours; the thesis steps the setpoint of x1): `origin`
/// (y = 0) and `one` (y = 1); every stationary point has x2 = 0 and u = 0.

#include <string>
#include <string_view>
#include <vector>

#include "plants/autodiff_plant.h"

namespace gradeflow::plants {

class DoubleIntegrator final : public AutoDiffPlant<DoubleIntegrator> {
 public:
  static constexpr const char* kName = "double-integrator";
  static const std::vector<std::string>& ConfigNames();

  /// @throws std::invalid_argument for an unknown configuration.
  explicit DoubleIntegrator(std::string_view config = "thesis-ch6");

  template <class T>
  void Dynamics(const Eigen::Matrix<T, -1, 1>& x, const Eigen::Matrix<T, -1, 1>& u,
                Eigen::Matrix<T, -1, 1>* dx) const {
    (*dx)(0) = x(1);
    (*dx)(1) = u(0);
  }

  template <class T>
  void Outputs(const Eigen::Matrix<T, -1, 1>& x, Eigen::Matrix<T, -1, 1>* y) const {
    (*y)(0) = x(0);
  }
};

}  // namespace gradeflow::plants

#pragma once
/// @file
/// The 3-DOF helicopter of thesis section 4.5 (eq. 4.14, Table 4.3): an arm on a base carries
/// the helicopter body (two propellers on a bar) and a counterweight. States: elevation θe,
/// travel θr and pitch θp [rad] and their rates [rad/s]; inputs: front and back motor voltages
/// Vf, Vb [V]:
///
///     θe'' = (Kf la / Je)(Vf + Vb) − Tg / Je,   Tg = la Fg
///     θr'' = −(Fg la / Jt) sin θp
///     θp'' = (Kf lh / Jp)(Vf − Vb)
///
/// Outputs: the three angles (the thesis measures the whole state). Bounds: −0.5 ≤ θe ≤ 0.6 and
/// −1 ≤ θp ≤ 1 rad are the thesis's operating constraints (LimitBehavior::kNone: nothing
/// physical happens there); the thesis gives no voltage range, so the inputs are unbounded.
///
/// Configuration `thesis-ch4` (Table 4.3). Grade `hover`: θe = θr = 0 (outputs), the
/// linearization point of section 4.5, where Vf = Vb = Tg / (2 Kf la).
///
/// Parameters (names for scaling): Je, la, Kf, Fg, Jp, lh, Jt (Tg = la·Fg is derived).

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "plants/autodiff_plant.h"

namespace gradeflow::plants {

class Helicopter final : public AutoDiffPlant<Helicopter> {
 public:
  static constexpr const char* kName = "helicopter";
  static const std::vector<std::string>& ConfigNames();

  /// @throws std::invalid_argument for an unknown configuration.
  explicit Helicopter(std::string_view config = "thesis-ch4");

  template <class T>
  void Dynamics(const Eigen::Matrix<T, -1, 1>& x, const Eigen::Matrix<T, -1, 1>& u,
                Eigen::Matrix<T, -1, 1>* dx) const {
    using std::sin;
    const double je = p(je_), la = p(la_), kf = p(kf_), fg = p(fg_), jp = p(jp_), lh = p(lh_),
                 jt = p(jt_);
    const double tg = la * fg;
    (*dx)(0) = x(1);
    (*dx)(1) = (kf * la / je) * (u(0) + u(1)) - tg / je;
    (*dx)(2) = x(3);
    (*dx)(3) = -(fg * la / jt) * sin(x(4));
    (*dx)(4) = x(5);
    (*dx)(5) = (kf * lh / jp) * (u(0) - u(1));
  }

  template <class T>
  void Outputs(const Eigen::Matrix<T, -1, 1>& x, Eigen::Matrix<T, -1, 1>* y) const {
    (*y)(0) = x(0);
    (*y)(1) = x(2);
    (*y)(2) = x(4);
  }

 private:
  double p(int index) const { return parameter_value(index); }

  int je_{}, la_{}, kf_{}, fg_{}, jp_{}, lh_{}, jt_{};
};

}  // namespace gradeflow::plants

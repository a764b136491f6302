#pragma once
/// @file
/// The quadruple-tank process (Johansson 2000; thesis section 3.7, eq. 3.8, and section 4.5):
/// four tanks, levels x1..x4 [cm] (x1, x2 the lower tanks), two pumps u1, u2 [V]; pump 1 feeds
/// tanks 1 and 4 (valve split γ1 : 1 − γ1), pump 2 tanks 2 and 3 (γ2 : 1 − γ2); tank 3 drains
/// into tank 1 and tank 4 into tank 2. With s(h) = √(2 g h):
///
///     dx1 = (−a1 s(x1) + a3 s(x3) + γ1 k1 u1) / A1     (the thesis prints a1/A2; corrected)
///     dx2 = (−a2 s(x2) + a4 s(x4) + γ2 k2 u2) / A2
///     dx3 = (−a3 s(x3) + (1 − γ2) k2 u2) / A3
///     dx4 = (−a4 s(x4) + (1 − γ1) k1 u1) / A4
///     y   = (kc x1, kc x2)  [V]
///
/// Bounds: 0 ≤ x ≤ 20 cm, 0 ≤ u ≤ 10 V (the pumps saturate), 0 ≤ y ≤ 10 V.
///
/// Behaviour at the limits. Bottom: an empty tank stays empty (LimitBehavior::kHold at 0).
/// So that f and its Jacobian stay finite and smooth at and below 0, the outflow law s(h) is
/// regularized below kRegularizationLevel = 0.01 cm: on [0, δ] it is the quartic
/// s(δ)·(35/24 t − 7/8 t³ + 5/12 t⁴), t = h/δ, which matches √ in value, slope and curvature at
/// δ, and below 0 the line through 0 with its slope (35/24)·s(δ)/δ; the law is C² everywhere and
/// increasing, so below 0 the "outflow" is negative and pushes the level back up. Above δ it
/// is exactly √(2 g h). Top: a tank overflows at 20 cm — the level holds there and the alarm
/// "x<i>_overflow" is raised (LimitBehavior::kHoldAndAlarm; enforced by the simulator, f is not
/// changed).
///
/// Configurations (of the one model):
/// - `thesis-ch3` (default): A = (28, 32, 28, 32) cm², a = (0.071, 0.057, 0.071, 0.057) cm²,
///   k = (3.14, 3.29) cm³/(V s), γ = (0.30, 0.30) — Johansson's numbering and non-minimum-phase
///   k values; reproduces Table 3.2 to all printed digits (see
///   the reference solution in shared/reference/quadtank/, RESULTS.md). Grades A, B, C of Table 3.2, defined by the
///   lower-tank levels (outputs y1, y2).
/// - `thesis-ch4`: the same areas and holes, k = (3.33, 3.35), γ = (0.25, 0.35); grade P0
///   defined by u = (3, 3) V (Table 4.1).
/// - `table-3.1`: the parameters as printed in Table 3.1 (A = (28, 28, 32, 32),
///   a = (0.071, 0.071, 0.057, 0.057), k = (3.33, 3.35)) with γ = (0.30, 0.30) from the text;
///   grades A, B, C by the same levels. For comparison: it does not reproduce Table 3.2.
/// All: kc = 0.50 V/cm, g = 981 cm/s².
///
/// Parameters (names for scaling): A1..A4, a1..a4, k1, k2, gamma1, gamma2, kc, g.

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "plants/autodiff_plant.h"

namespace gradeflow::plants {

class QuadTank final : public AutoDiffPlant<QuadTank> {
 public:
  static constexpr const char* kName = "quadtank";
  /// Below this level [cm] the outflow law √(2 g h) is regularized (see the file comment).
  static constexpr double kRegularizationLevel = 0.01;
  /// The maximum level of every tank [cm].
  static constexpr double kMaxLevel = 20.0;

  /// The configuration names; the first is the default.
  static const std::vector<std::string>& ConfigNames();

  /// @throws std::invalid_argument for an unknown configuration (the message lists the known).
  explicit QuadTank(std::string_view config = "thesis-ch3");

  template <class T>
  void Dynamics(const Eigen::Matrix<T, -1, 1>& x, const Eigen::Matrix<T, -1, 1>& u,
                Eigen::Matrix<T, -1, 1>* dx) const {
    const double two_g = 2 * parameter_value(g_);
    const T s1 = Outflow(x(0), two_g), s2 = Outflow(x(1), two_g);
    const T s3 = Outflow(x(2), two_g), s4 = Outflow(x(3), two_g);
    const double a1 = p(a_[0]), a2 = p(a_[1]), a3 = p(a_[2]), a4 = p(a_[3]);
    const double k1 = p(k_[0]), k2 = p(k_[1]), g1 = p(gamma_[0]), g2 = p(gamma_[1]);
    (*dx)(0) = (-a1 * s1 + a3 * s3 + g1 * k1 * u(0)) / p(A_[0]);
    (*dx)(1) = (-a2 * s2 + a4 * s4 + g2 * k2 * u(1)) / p(A_[1]);
    (*dx)(2) = (-a3 * s3 + (1 - g2) * k2 * u(1)) / p(A_[2]);
    (*dx)(3) = (-a4 * s4 + (1 - g1) * k1 * u(0)) / p(A_[3]);
  }

  template <class T>
  void Outputs(const Eigen::Matrix<T, -1, 1>& x, Eigen::Matrix<T, -1, 1>* y) const {
    const double kc = p(kc_);
    (*y)(0) = kc * x(0);
    (*y)(1) = kc * x(1);
  }

  /// The regularized outflow law s(h) [cm/s]: √(two_g·h) for h ≥ kRegularizationLevel, a C²
  /// quartic blend on [0, δ], linear below 0 (see the file comment).
  template <class T>
  static T Outflow(const T& h, double two_g) {
    using std::sqrt;
    constexpr double d = kRegularizationLevel;
    if (h >= d) return sqrt(two_g * h);
    const double sd = std::sqrt(two_g * d);
    if (h >= 0.0) {
      const T t = h / d;
      return sd * (t * (35.0 / 24.0 + t * t * (-7.0 / 8.0 + t * (5.0 / 12.0))));
    }
    return (35.0 / 24.0 * sd / d) * h;
  }

 private:
  double p(int index) const { return parameter_value(index); }

  int A_[4]{}, a_[4]{}, k_[2]{}, gamma_[2]{}, kc_{}, g_{};
};

}  // namespace gradeflow::plants

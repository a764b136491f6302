#pragma once
// Helpers shared by the plant tests.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <initializer_list>
#include <string>

namespace gradeflow::plants::test {

// Expects `fn` to throw E with a message that contains every one of `parts`.
template <class E>
void ExpectThrowsWith(const std::function<void()>& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "no exception thrown";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const auto& p : parts) {
      EXPECT_NE(what.find(p), std::string::npos) << "message '" << what << "' lacks '" << p << "'";
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

// One classical fixed-step RK4 step of x' = f(x).
inline Eigen::VectorXd Rk4Step(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                               const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd k1 = f(x);
  const Eigen::VectorXd k2 = f(x + 0.5 * h * k1);
  const Eigen::VectorXd k3 = f(x + 0.5 * h * k2);
  const Eigen::VectorXd k4 = f(x + h * k3);
  return x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
}

}  // namespace gradeflow::plants::test

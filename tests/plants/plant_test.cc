// Properties every registered plant has (exact Jacobians, stationary grades, argument checks),
// and the helicopter and double integrator against the thesis.

#include "plants/plant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "plants/helicopter.h"
#include "plants/double_integrator.h"
#include "plants/quadtank.h"
#include "plants/registry.h"
#include "tests/plants/test_util.h"

namespace gradeflow::plants {
namespace {

using test::ExpectThrowsWith;

struct PlantCase {
  std::string name, config;
};

std::vector<PlantCase> AllPlants() {
  std::vector<PlantCase> cases;
  for (const auto& n : PlantNames()) {
    for (const auto& c : Configs(n)) cases.push_back({n, c});
  }
  return cases;
}

// A random value for a quantity: within its bounds widened by 5 % (infinite: within ±2).
double Sample(const Quantity& q, std::mt19937* rng) {
  double lo = std::isfinite(q.min) ? q.min : -2, hi = std::isfinite(q.max) ? q.max : 2;
  const double w = 0.05 * (hi - lo);
  return std::uniform_real_distribution<double>(lo - w, hi + w)(*rng);
}

// Central differences of f with respect to z = (x, u), step 1e-6·max(1, |z_k|).
void CentralDifferences(const Plant& p, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                        Eigen::MatrixXd* dfdx, Eigen::MatrixXd* dfdu, Eigen::MatrixXd* dhdx) {
  const int n = p.num_states(), m = p.num_inputs();
  dfdx->resize(n, n);
  dfdu->resize(n, m);
  dhdx->resize(p.num_outputs(), n);
  Eigen::VectorXd fp, fm, yp, ym;
  for (int k = 0; k < n + m; ++k) {
    Eigen::VectorXd xp = x, xm = x, up = u, um = u;
    double& zp = k < n ? xp(k) : up(k - n);
    double& zm = k < n ? xm(k) : um(k - n);
    const double h = 1e-6 * std::max(1.0, std::abs(zp));
    zp += h;
    zm -= h;
    p.CalcDerivatives(xp, up, &fp);
    p.CalcDerivatives(xm, um, &fm);
    const Eigen::VectorXd col = (fp - fm) / (2 * h);
    if (k < n) {
      dfdx->col(k) = col;
      p.CalcOutputs(xp, &yp);
      p.CalcOutputs(xm, &ym);
      dhdx->col(k) = (yp - ym) / (2 * h);
    } else {
      dfdu->col(k - n) = col;
    }
  }
}

// |exact − fd| ≤ 1e-6·|exact| (+ 1e-9 absolute for entries that are 0).
void ExpectClose(const Eigen::MatrixXd& exact, const Eigen::MatrixXd& fd, const std::string& what) {
  ASSERT_EQ(exact.rows(), fd.rows());
  ASSERT_EQ(exact.cols(), fd.cols());
  for (Eigen::Index i = 0; i < exact.rows(); ++i) {
    for (Eigen::Index j = 0; j < exact.cols(); ++j) {
      EXPECT_NEAR(exact(i, j), fd(i, j), 1e-6 * std::abs(exact(i, j)) + 1e-9)
          << what << "(" << i << "," << j << ")";
    }
  }
}

class EveryPlant : public ::testing::TestWithParam<PlantCase> {};

TEST_P(EveryPlant, JacobiansMatchCentralDifferencesAtRandomPoints) {
  const auto p = MakePlant(GetParam().name, GetParam().config);
  std::mt19937 rng(20240611);
  const bool tank = p->name() == "quadtank";
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd x(p->num_states()), u(p->num_inputs());
    for (int i = 0; i < p->num_states(); ++i) x(i) = Sample(p->states()[static_cast<std::size_t>(i)], &rng);
    for (int j = 0; j < p->num_inputs(); ++j) u(j) = Sample(p->inputs()[static_cast<std::size_t>(j)], &rng);
    // Half of the quadtank points put some levels in the regularized zone around 0.
    if (tank && trial % 2 == 0) {
      for (int i = 0; i < 4; ++i) {
        if (rng() % 2 == 0) x(i) = std::uniform_real_distribution<double>(-0.02, 0.03)(rng);
      }
    }
    SCOPED_TRACE(::testing::Message() << "x = " << x.transpose() << ", u = " << u.transpose());
    Eigen::MatrixXd dfdx, dfdu, dhdx, fx, fu, hx;
    p->CalcJacobians(x, u, &dfdx, &dfdu);
    p->CalcOutputJacobian(x, &dhdx);
    CentralDifferences(*p, x, u, &fx, &fu, &hx);
    ExpectClose(dfdx, fx, "df/dx");
    ExpectClose(dfdu, fu, "df/du");
    ExpectClose(dhdx, hx, "dh/dx");
    if (::testing::Test::HasFailure()) return;
  }
}

TEST_P(EveryPlant, GradesAreStationaryAndWithinBounds) {
  const auto p = MakePlant(GetParam().name, GetParam().config);
  const auto grades = p->SolveGrades();
  ASSERT_EQ(grades.size(), p->grade_specs().size());
  ASSERT_FALSE(grades.empty());
  for (const Grade& g : grades) {
    SCOPED_TRACE(g.name);
    Eigen::VectorXd f, y;
    p->CalcDerivatives(g.x, g.u, &f);
    EXPECT_LE(f.lpNorm<Eigen::Infinity>(), 1e-10);
    EXPECT_EQ(g.residual, f.lpNorm<Eigen::Infinity>());
    p->CalcOutputs(g.x, &y);
    EXPECT_EQ(y, g.y);
    const GradeSpec& spec = p->grade_spec(g.name);
    for (const auto& [name, value] : spec.values) {
      const double v = spec.by == GradeSpec::By::kOutputs ? g.y(p->FindOutput(name))
                                                           : g.u(p->FindInput(name));
      EXPECT_NEAR(v, value, 1e-10) << name;
    }
    for (int i = 0; i < p->num_states(); ++i) {
      EXPECT_GE(g.x(i), p->states()[static_cast<std::size_t>(i)].min);
      EXPECT_LE(g.x(i), p->states()[static_cast<std::size_t>(i)].max);
    }
  }
}

TEST_P(EveryPlant, DeclaresUniqueNamesUnitsAndLimitsPerState) {
  const auto p = MakePlant(GetParam().name, GetParam().config);
  EXPECT_EQ(p->name(), GetParam().name);
  EXPECT_EQ(p->config(), GetParam().config);
  ASSERT_EQ(p->state_limits().size(), p->states().size());
  for (std::size_t i = 0; i < p->states().size(); ++i) {
    const auto& q = p->states()[i];
    EXPECT_FALSE(q.unit.empty()) << q.name;
    EXPECT_EQ(p->FindState(q.name), static_cast<int>(i));
    EXPECT_EQ(p->state_limits()[i].lower.value, q.min);
    EXPECT_EQ(p->state_limits()[i].upper.value, q.max);
  }
  for (const auto& q : p->inputs()) EXPECT_FALSE(q.unit.empty()) << q.name;
  for (const auto& q : p->outputs()) EXPECT_FALSE(q.unit.empty()) << q.name;
}

INSTANTIATE_TEST_SUITE_P(Registered, EveryPlant, ::testing::ValuesIn(AllPlants()),
                         [](const ::testing::TestParamInfo<PlantCase>& param_info) {
                           std::string s = param_info.param.name + "_" + param_info.param.config;
                           for (char& c : s) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return s;
                         });

TEST(Plant, WrongSizesAndNullOutputsAreErrors) {
  const QuadTank p;
  Eigen::VectorXd dx, y;
  Eigen::MatrixXd a, b;
  const Eigen::VectorXd x3 = Eigen::VectorXd::Zero(3), x4 = Eigen::VectorXd::Zero(4);
  const Eigen::VectorXd u1 = Eigen::VectorXd::Zero(1), u2 = Eigen::VectorXd::Zero(2);
  ExpectThrowsWith<std::invalid_argument>([&] { p.CalcDerivatives(x3, u2, &dx); },
                                          {"CalcDerivatives", "x has 3 entries, expected 4", "x1, x2, x3, x4"});
  ExpectThrowsWith<std::invalid_argument>([&] { p.CalcJacobians(x4, u1, &a, &b); },
                                          {"CalcJacobians", "u has 1 entries, expected 2"});
  ExpectThrowsWith<std::invalid_argument>([&] { p.CalcOutputs(x4, nullptr); }, {"null output"});
  ExpectThrowsWith<std::invalid_argument>([&] { p.CalcOutputJacobian(x3, &a); }, {"x has 3"});
}

TEST(Plant, MalformedGradeSpecsAreErrors) {
  const QuadTank p;
  ExpectThrowsWith<std::invalid_argument>(
      [&] { p.SolveGrade({"g", "", GradeSpec::By::kOutputs, {{"y1", 3.5}}}); },
      {"grade 'g'", "gives 1 values", "exactly 2"});
  ExpectThrowsWith<std::invalid_argument>(
      [&] { p.SolveGrade({"g", "", GradeSpec::By::kOutputs, {{"y1", 3.5}, {"y9", 1}}}); },
      {"no output 'y9'", "y1, y2"});
  ExpectThrowsWith<std::invalid_argument>(
      [&] { p.SolveGrade({"g", "", GradeSpec::By::kInputs, {{"u1", 3}, {"u1", 3}}}); },
      {"'u1' given twice"});
  ExpectThrowsWith<std::out_of_range>([&] { (void)p.grade_spec("Z"); }, {"no grade 'Z'", "A, B, C"});
  ExpectThrowsWith<std::out_of_range>([&] { (void)p.parameter("zz"); }, {"no parameter 'zz'"});
}

// ---- The helicopter (thesis eq. 4.14, Table 4.3) -------------------------------------------

TEST(Helicopter, HoverGradeIsTheThesisLinearizationPoint) {
  const Helicopter p;
  const Grade g = p.SolveGrade(p.grade_spec("hover"));
  const double tg = 0.66 * 0.5, v0 = tg / (2 * 0.5 * 0.66);  // Tg/(2 Kf la) = 0.5 V
  EXPECT_LE(g.x.lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_NEAR(g.u(0), v0, 1e-12);
  EXPECT_NEAR(g.u(1), v0, 1e-12);
  EXPECT_LE(g.residual, 1e-10);
}

TEST(Helicopter, JacobiansAtHoverAreTheLinearizedModel) {
  const Helicopter p;
  const Grade g = p.SolveGrade(p.grade_spec("hover"));
  Eigen::MatrixXd A, B;
  p.CalcJacobians(g.x, g.u, &A, &B);
  Eigen::MatrixXd A_ref = Eigen::MatrixXd::Zero(6, 6), B_ref = Eigen::MatrixXd::Zero(6, 2);
  A_ref(0, 1) = A_ref(2, 3) = A_ref(4, 5) = 1;
  A_ref(3, 4) = -(0.5 * 0.66 / 0.91);  // −(Fg la/Jt) cos 0
  B_ref(1, 0) = B_ref(1, 1) = 0.5 * 0.66 / 0.91;  // Kf la/Je
  B_ref(5, 0) = 0.5 * 0.177 / 0.0364;             // Kf lh/Jp
  B_ref(5, 1) = -B_ref(5, 0);
  EXPECT_LE((A - A_ref).lpNorm<Eigen::Infinity>(), 1e-15);
  EXPECT_LE((B - B_ref).lpNorm<Eigen::Infinity>(), 1e-15);
}

TEST(Helicopter, AnyElevationAndTravelIsStationaryWithTheSameVoltages) {
  const Helicopter p;
  const Grade g =
      p.SolveGrade({"up", "", GradeSpec::By::kOutputs, {{"elevation", 0.3}, {"travel", 1.2}}});
  EXPECT_NEAR(g.x(0), 0.3, 1e-12);
  EXPECT_NEAR(g.x(2), 1.2, 1e-12);
  EXPECT_NEAR(g.u(0), 0.5, 1e-12);
  EXPECT_NEAR(g.u(1), 0.5, 1e-12);
  // Elevation and pitch do not determine a stationary point (travel is free, sin θp must be 0).
  ExpectThrowsWith<std::runtime_error>(
      [&] { p.SolveGrade({"bad", "", GradeSpec::By::kOutputs, {{"elevation", 0}, {"pitch", 0.5}}}); },
      {"grade 'bad'", "singular"});
  // Elevation 0.8 rad is beyond the thesis's constraint 0.6.
  ExpectThrowsWith<std::runtime_error>(
      [&] { p.SolveGrade({"high", "", GradeSpec::By::kOutputs, {{"elevation", 0.8}, {"travel", 0}}}); },
      {"theta_e = 0.8", "max 0.6"});
}

TEST(Helicopter, PitchAndElevationConstraintsAreOperatingLimitsOnly) {
  const Helicopter p;
  const auto& l = p.state_limits();
  EXPECT_EQ(l[0].lower.value, -0.5);
  EXPECT_EQ(l[0].upper.value, 0.6);
  EXPECT_EQ(l[4].lower.value, -1);
  EXPECT_EQ(l[4].upper.value, 1);
  for (const auto& s : l) {
    EXPECT_EQ(s.lower.behavior, LimitBehavior::kNone);
    EXPECT_EQ(s.upper.behavior, LimitBehavior::kNone);
  }
}

// ---- The double integrator (thesis eq. 6.7) ------------------------------------------------

TEST(DoubleIntegrator, IsTheThesisModelWithItsConstraints) {
  const DoubleIntegrator p;
  Eigen::MatrixXd A, B, C;
  const Eigen::VectorXd x = Eigen::Vector2d(0.4, -0.05), u = Eigen::VectorXd::Constant(1, 0.2);
  p.CalcJacobians(x, u, &A, &B);
  p.CalcOutputJacobian(x, &C);
  EXPECT_EQ(A, (Eigen::Matrix2d() << 0, 1, 0, 0).finished());
  EXPECT_EQ(B, Eigen::Vector2d(0, 1));
  EXPECT_EQ(C, (Eigen::RowVector2d() << 1, 0).finished());
  EXPECT_EQ(p.inputs()[0].min, -0.3);
  EXPECT_EQ(p.inputs()[0].max, 0.3);
  EXPECT_EQ(p.states()[1].min, -0.1);
  EXPECT_EQ(p.states()[1].max, 0.1);
  const Grade g = p.SolveGrade(p.grade_spec("one"));
  EXPECT_EQ(g.x, Eigen::Vector2d(1, 0));
  EXPECT_EQ(g.u(0), 0);
}

}  // namespace
}  // namespace gradeflow::plants

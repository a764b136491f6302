// The quadruple tank against the thesis: Tables 3.1, 3.2, 4.1, equation 4.13; the regularized
// outflow law; the declared quantities and limits.

#include "plants/quadtank.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "plants/registry.h"
#include "tests/plants/test_util.h"

namespace gradeflow::plants {
namespace {

using test::ExpectThrowsWith;

struct Params {
  double A[4], a[4], k[2], gamma[2], kc, g;
};

Params ParamsOf(const Plant& p) {
  Params r{};
  for (int i = 0; i < 4; ++i) {
    const std::string id = std::to_string(i + 1);
    r.A[i] = p.parameter("A" + id);
    r.a[i] = p.parameter("a" + id);
  }
  for (int i = 0; i < 2; ++i) {
    const std::string id = std::to_string(i + 1);
    r.k[i] = p.parameter("k" + id);
    r.gamma[i] = p.parameter("gamma" + id);
  }
  r.kc = p.parameter("kc");
  r.g = p.parameter("g");
  return r;
}

// Closed-form stationary point for given lower levels (x1, x2): the flow balances of the four
// tanks give a 2x2 linear system for u, then the upper levels. Independent of the Newton solver.
void StationaryFromLevels(const Params& p, double x1, double x2, Eigen::VectorXd* x,
                          Eigen::VectorXd* u) {
  const auto s = [&](double h) { return std::sqrt(2 * p.g * h); };
  Eigen::Matrix2d M;
  M << p.gamma[0] * p.k[0], (1 - p.gamma[1]) * p.k[1],  //
      (1 - p.gamma[0]) * p.k[0], p.gamma[1] * p.k[1];
  const Eigen::Vector2d rhs(p.a[0] * s(x1), p.a[1] * s(x2));
  *u = M.inverse() * rhs;
  const double q3 = (1 - p.gamma[1]) * p.k[1] * (*u)(1) / p.a[2];
  const double q4 = (1 - p.gamma[0]) * p.k[0] * (*u)(0) / p.a[3];
  x->resize(4);
  *x << x1, x2, q3 * q3 / (2 * p.g), q4 * q4 / (2 * p.g);
}

// Closed-form stationary point for given inputs.
Eigen::VectorXd StationaryFromInputs(const Params& p, double u1, double u2) {
  const auto level = [&](double flow, double hole) {
    const double v = flow / hole;
    return v * v / (2 * p.g);
  };
  const double f3 = (1 - p.gamma[1]) * p.k[1] * u2, f4 = (1 - p.gamma[0]) * p.k[0] * u1;
  Eigen::VectorXd x(4);
  x << level(f3 + p.gamma[0] * p.k[0] * u1, p.a[0]), level(f4 + p.gamma[1] * p.k[1] * u2, p.a[1]),
      level(f3, p.a[2]), level(f4, p.a[3]);
  return x;
}

double Round4(double v) { return std::round(v * 1e4); }

TEST(QuadTank, ConfigurationsDeclareTheDocumentedParameters) {
  const Params c3 = ParamsOf(QuadTank("thesis-ch3"));
  const Params c4 = ParamsOf(QuadTank("thesis-ch4"));
  const Params t31 = ParamsOf(QuadTank("table-3.1"));
  const double areas[4] = {28, 32, 28, 32}, holes[4] = {0.071, 0.057, 0.071, 0.057};
  const double areas31[4] = {28, 28, 32, 32}, holes31[4] = {0.071, 0.071, 0.057, 0.057};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(c3.A[i], areas[i]);
    EXPECT_EQ(c3.a[i], holes[i]);
    EXPECT_EQ(c4.A[i], areas[i]);
    EXPECT_EQ(c4.a[i], holes[i]);
    EXPECT_EQ(t31.A[i], areas31[i]);
    EXPECT_EQ(t31.a[i], holes31[i]);
  }
  EXPECT_EQ(c3.k[0], 3.14);
  EXPECT_EQ(c3.k[1], 3.29);
  EXPECT_EQ(c3.gamma[0], 0.30);
  EXPECT_EQ(c3.gamma[1], 0.30);
  EXPECT_EQ(c4.k[0], 3.33);
  EXPECT_EQ(c4.k[1], 3.35);
  EXPECT_EQ(c4.gamma[0], 0.25);
  EXPECT_EQ(c4.gamma[1], 0.35);
  EXPECT_EQ(t31.k[0], 3.33);
  EXPECT_EQ(t31.k[1], 3.35);
  EXPECT_EQ(t31.gamma[0], 0.30);
  EXPECT_EQ(t31.gamma[1], 0.30);
  for (const Params* p : {&c3, &c4, &t31}) {
    EXPECT_EQ(p->kc, 0.50);
    EXPECT_EQ(p->g, 981);
  }
  EXPECT_EQ(QuadTank().config(), "thesis-ch3");
}

TEST(QuadTank, DeclaresNamedQuantitiesBoundsAndLimits) {
  const QuadTank p;
  ASSERT_EQ(p.num_states(), 4);
  ASSERT_EQ(p.num_inputs(), 2);
  ASSERT_EQ(p.num_outputs(), 2);
  for (int i = 0; i < 4; ++i) {
    const auto& q = p.states()[static_cast<std::size_t>(i)];
    EXPECT_EQ(q.name, "x" + std::to_string(i + 1));
    EXPECT_EQ(q.unit, "cm");
    EXPECT_EQ(q.min, 0);
    EXPECT_EQ(q.max, 20);
    const auto& l = p.state_limits()[static_cast<std::size_t>(i)];
    EXPECT_EQ(l.lower.value, 0);
    EXPECT_EQ(l.lower.behavior, LimitBehavior::kHold);
    EXPECT_EQ(l.upper.value, 20);
    EXPECT_EQ(l.upper.behavior, LimitBehavior::kHoldAndAlarm);
    EXPECT_EQ(l.upper.alarm, "x" + std::to_string(i + 1) + "_overflow");
  }
  for (const auto& q : p.inputs()) {
    EXPECT_EQ(q.unit, "V");
    EXPECT_EQ(q.min, 0);
    EXPECT_EQ(q.max, 10);
  }
  EXPECT_EQ(p.FindInput("u2"), 1);
  EXPECT_EQ(p.FindOutput("y1"), 0);
  EXPECT_EQ(p.FindState("x5"), -1);
  Eigen::VectorXd x(4), y;
  x << 7, 12, 3, 4;
  p.CalcOutputs(x, &y);
  EXPECT_DOUBLE_EQ(y(0), 3.5);  // kc = 0.5 V/cm
  EXPECT_DOUBLE_EQ(y(1), 6.0);
}

// Table 3.2 (thesis-ch3): every entry to the 4 printed decimals, the Newton solution equal to
// the closed form, and stationary to 1e-10.
TEST(QuadTank, ThesisCh3GradesAreStationaryAndReproduceTable32) {
  const QuadTank p("thesis-ch3");
  const double table[3][6] = {{7.0000, 12.0000, 3.1720, 6.3169, 2.8870, 2.4321},
                              {9.0000, 12.0000, 4.9060, 5.2061, 2.6209, 3.0247},
                              {7.0000, 14.0000, 2.7689, 8.1416, 3.2776, 2.2723}};
  const auto grades = p.SolveGrades();
  ASSERT_EQ(grades.size(), 3u);
  for (std::size_t g = 0; g < 3; ++g) {
    const Grade& grade = grades[g];
    SCOPED_TRACE(grade.name);
    EXPECT_EQ(grade.name, std::string(1, static_cast<char>('A' + g)));
    EXPECT_LE(grade.residual, 1e-10);
    Eigen::VectorXd f;
    p.CalcDerivatives(grade.x, grade.u, &f);
    EXPECT_LE(f.lpNorm<Eigen::Infinity>(), 1e-10);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(Round4(grade.x(i)), Round4(table[g][i])) << "x" << i + 1;
    for (int j = 0; j < 2; ++j) EXPECT_EQ(Round4(grade.u(j)), Round4(table[g][4 + j])) << "u" << j + 1;
    Eigen::VectorXd x, u;
    StationaryFromLevels(ParamsOf(p), table[g][0], table[g][1], &x, &u);
    EXPECT_LE((grade.x - x).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_LE((grade.u - u).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_NEAR(grade.y(0), 0.5 * table[g][0], 1e-12);
  }
}

// Table 4.1 (thesis-ch4, P0 defined by u = (3, 3) V): x to 1e-4.
TEST(QuadTank, ThesisCh4GradeP0ReproducesTable41) {
  const QuadTank p("thesis-ch4");
  const Grade g = p.SolveGrade(p.grade_spec("P0"));
  EXPECT_LE(g.residual, 1e-10);
  EXPECT_EQ(g.u(0), 3.0);
  EXPECT_EQ(g.u(1), 3.0);
  const double table[4] = {8.2444, 19.0163, 4.3146, 8.8065};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(g.x(i), table[i], 1e-4) << "x" << i + 1;
  EXPECT_LE((g.x - StationaryFromInputs(ParamsOf(p), 3, 3)).lpNorm<Eigen::Infinity>(), 1e-9);
}

// table-3.1 checks that the parameters printed in Table 3.1 (with γ = 0.30 from the text) give
// the stationary points that the independent Python reference computes for them
// (the reference solution in shared/reference/quadtank/, results.json, table_3_2.as_printed, 6 decimals), and that
// these are NOT Table 3.2's (x4 is off by more than 5 cm) — the reason thesis-ch3 exists.
TEST(QuadTank, Table31ConfigurationGivesWhatThePrintedParametersGive) {
  const QuadTank p("table-3.1");
  const double reference[3][6] = {{7.0, 12.0, 3.139103, 12.642373, 3.851203, 1.907587},
                                  {9.0, 12.0, 5.346692, 11.048654, 3.600284, 2.489569},
                                  {7.0, 14.0, 2.528878, 15.833456, 4.309927, 1.712164}};
  const double table32_x4[3] = {6.3169, 5.2061, 8.1416};
  const auto grades = p.SolveGrades();
  ASSERT_EQ(grades.size(), 3u);
  for (std::size_t g = 0; g < 3; ++g) {
    SCOPED_TRACE(grades[g].name);
    EXPECT_LE(grades[g].residual, 1e-10);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(grades[g].x(i), reference[g][i], 6e-7);
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(grades[g].u(j), reference[g][4 + j], 6e-7);
    EXPECT_GT(std::abs(grades[g].x(3) - table32_x4[g]), 5.0);
  }
}

// Equation 4.13 as corrected (entry (1,3) = A3/(A1·T3)), T_i = A_i/a_i·√(2 x_i⁰/g).
struct Linear {
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> B;
  Eigen::Matrix<double, 2, 4> C;
};
Linear Eq413(const Params& p, const Eigen::VectorXd& x0) {
  double T[4];
  for (int i = 0; i < 4; ++i) T[i] = p.A[i] / p.a[i] * std::sqrt(2 * x0(i) / p.g);
  Linear l;
  l.A.setZero();
  l.A(0, 0) = -1 / T[0];
  l.A(0, 2) = p.A[2] / (p.A[0] * T[2]);
  l.A(1, 1) = -1 / T[1];
  l.A(1, 3) = p.A[3] / (p.A[1] * T[3]);
  l.A(2, 2) = -1 / T[2];
  l.A(3, 3) = -1 / T[3];
  l.B.setZero();
  l.B(0, 0) = p.gamma[0] * p.k[0] / p.A[0];
  l.B(1, 1) = p.gamma[1] * p.k[1] / p.A[1];
  l.B(2, 1) = (1 - p.gamma[1]) * p.k[1] / p.A[2];
  l.B(3, 0) = (1 - p.gamma[0]) * p.k[0] / p.A[3];
  l.C.setZero();
  l.C(0, 0) = p.kc;
  l.C(1, 1) = p.kc;
  return l;
}

TEST(QuadTank, ThesisCh4LinearizationAtP0MatchesEquation413) {
  const QuadTank p("thesis-ch4");
  const Grade g = p.SolveGrade(p.grade_spec("P0"));
  Eigen::MatrixXd dfdx, dfdu, dhdx;
  p.CalcJacobians(g.x, g.u, &dfdx, &dfdu);
  p.CalcOutputJacobian(g.x, &dhdx);
  // With Table 4.1's printed x⁰: every entry to 1e-6.
  Eigen::VectorXd x_table(4);
  x_table << 8.2444, 19.0163, 4.3146, 8.8065;
  const Linear t = Eq413(ParamsOf(p), x_table);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(dfdx(i, j), t.A(i, j), 1e-6) << "A(" << i + 1 << "," << j + 1 << ")";
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(dfdu(i, j), t.B(i, j), 1e-6) << "B(" << i + 1 << "," << j + 1 << ")";
  }
  // With the computed x⁰ the formula and the AutoDiff Jacobian agree to round-off.
  const Linear e = Eq413(ParamsOf(p), g.x);
  EXPECT_LE((dfdx - e.A).lpNorm<Eigen::Infinity>(), 1e-14);
  EXPECT_LE((dfdu - e.B).lpNorm<Eigen::Infinity>(), 1e-14);
  EXPECT_LE((dhdx - e.C).lpNorm<Eigen::Infinity>(), 1e-15);
  // The printed entry (1,3), A4/(A1·T3), would be wrong: A4 = 32 ≠ A3 = 28.
  const double T3 = 28 / 0.071 * std::sqrt(2 * g.x(2) / 981);
  EXPECT_GT(std::abs(32 / (28 * T3) - dfdx(0, 2)), 1e-3);
}

// A 0.01 V step on each pump from P0: the nonlinear model and eq. 4.13 integrated with RK4
// (h = 0.05 s; the time constants are 37..110 s, so the integration error is ~1e-12 and
// negligible) agree at t = 50 s. The difference is the second-order term: with δ = Δu/u⁰ =
// 1/300, e.g. tank 4's steady gain is exactly (1+δ)² − 1 against the linear 2δ, a relative
// difference of δ/2 ≈ 0.17 %. We allow 1 % of the largest response, and check that the
// difference is indeed second order (doubling the step multiplies it by ≈ 4).
TEST(QuadTank, SmallStepResponseOfNonlinearModelMatchesLinearization) {
  const QuadTank p("thesis-ch4");
  const Grade g = p.SolveGrade(p.grade_spec("P0"));
  const Linear l = Eq413(ParamsOf(p), g.x);
  const double h = 0.05, tf = 50;
  const int steps = static_cast<int>(std::lround(tf / h));
  auto difference = [&](int input, double step, double* response) {
    Eigen::VectorXd du = Eigen::VectorXd::Zero(2);
    du(input) = step;
    const Eigen::VectorXd u = g.u + du;
    Eigen::VectorXd x = g.x, dx_lin = Eigen::VectorXd::Zero(4);
    auto f_nl = [&](const Eigen::VectorXd& xx) {
      Eigen::VectorXd d;
      p.CalcDerivatives(xx, u, &d);
      return d;
    };
    auto f_lin = [&](const Eigen::VectorXd& dd) -> Eigen::VectorXd { return l.A * dd + l.B * du; };
    for (int k = 0; k < steps; ++k) {
      x = test::Rk4Step(f_nl, x, h);
      dx_lin = test::Rk4Step(f_lin, dx_lin, h);
    }
    *response = dx_lin.lpNorm<Eigen::Infinity>();
    return ((x - g.x) - dx_lin).lpNorm<Eigen::Infinity>();
  };
  for (int input = 0; input < 2; ++input) {
    SCOPED_TRACE("u" + std::to_string(input + 1));
    double r1 = 0, r2 = 0;
    const double e1 = difference(input, 0.01, &r1);
    const double e2 = difference(input, 0.02, &r2);
    EXPECT_GT(r1, 1e-2);  // a visible response (cm)
    EXPECT_LE(e1, 0.01 * r1);
    EXPECT_GT(e2 / e1, 3.5);
    EXPECT_LT(e2 / e1, 4.5);
  }
}

TEST(QuadTank, OutflowIsSqrtAboveRegularizationLevelAndSmoothBelow) {
  const double two_g = 2 * 981, d = QuadTank::kRegularizationLevel;
  for (double h : {d, 0.02, 1.0, 7.0, 20.0, 25.0}) {
    EXPECT_EQ(QuadTank::Outflow(h, two_g), std::sqrt(two_g * h));
  }
  EXPECT_EQ(QuadTank::Outflow(0.0, two_g), 0.0);
  // Value, slope and curvature continuous at δ (one-sided differences; C² blend).
  const double e = 1e-7 * d;
  const double sd = std::sqrt(two_g * d);
  EXPECT_NEAR(QuadTank::Outflow(d - e, two_g), sd, 1e-6 * sd);
  auto slope = [&](double x) {
    return (QuadTank::Outflow(x + 1e-9, two_g) - QuadTank::Outflow(x - 1e-9, two_g)) / 2e-9;
  };
  EXPECT_NEAR(slope(d - 1e-6), slope(d + 1e-6), 1e-3 * slope(d));
  EXPECT_NEAR(slope(-1e-6), slope(1e-6), 1e-3 * slope(0));
  // Increasing everywhere: below 0 the "outflow" is negative and pushes the level back up.
  double prev = QuadTank::Outflow(-0.05, two_g);
  for (double x = -0.05; x <= 0.05; x += 1e-4) {
    const double s = QuadTank::Outflow(x, two_g);
    EXPECT_GE(s, prev);
    prev = s;
  }
  EXPECT_LT(QuadTank::Outflow(-0.001, two_g), 0.0);
}

TEST(QuadTank, DerivativesAndJacobiansAreFiniteAtZeroAndBelow) {
  const QuadTank p;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2), f;
  Eigen::MatrixXd dfdx, dfdu;
  p.CalcDerivatives(Eigen::VectorXd::Zero(4), u, &f);
  EXPECT_EQ(f.lpNorm<Eigen::Infinity>(), 0.0);  // empty tanks, pumps off: nothing moves
  for (double level : {0.0, -1e-9, -1e-3, -0.05, -1.0}) {
    SCOPED_TRACE(level);
    const Eigen::VectorXd x = Eigen::VectorXd::Constant(4, level);
    for (double v : {0.0, 5.0}) {
      u.setConstant(v);
      p.CalcDerivatives(x, u, &f);
      p.CalcJacobians(x, u, &dfdx, &dfdu);
      EXPECT_TRUE(f.allFinite());
      EXPECT_TRUE(dfdx.allFinite());
      EXPECT_TRUE(dfdu.allFinite());
      if (level < 0) {
        EXPECT_GT(f(2), 0.0);  // upper tanks below 0 are pushed back up
        EXPECT_GT(f(3), 0.0);
      }
    }
  }
}

// Model mismatch: a1·1.05 changes a1 only, and the grades follow the scaled model.
TEST(QuadTank, ParameterScalingChangesTheParameterAndTheGrade) {
  const auto nominal = MakePlant("quadtank", "thesis-ch3");
  const auto scaled = MakePlant("quadtank", "thesis-ch3", {{"a1", 1.05}});
  EXPECT_DOUBLE_EQ(scaled->parameter("a1"), 0.071 * 1.05);
  EXPECT_EQ(scaled->parameter("a2"), 0.057);
  ASSERT_EQ(scaled->scalings().size(), 1u);
  EXPECT_EQ(scaled->scalings()[0].parameter, "a1");
  EXPECT_EQ(scaled->scalings()[0].factor, 1.05);
  EXPECT_TRUE(nominal->scalings().empty());

  const Grade a0 = nominal->SolveGrade(nominal->grade_spec("A"));
  const Grade a1 = scaled->SolveGrade(scaled->grade_spec("A"));
  EXPECT_LE(a1.residual, 1e-10);
  EXPECT_NEAR(a1.x(0), 7.0, 1e-12);  // defined by the levels: these stay
  EXPECT_NEAR(a1.x(1), 12.0, 1e-12);
  EXPECT_GT((a1.u - a0.u).lpNorm<Eigen::Infinity>(), 1e-2);  // the pumps must work harder
  Eigen::VectorXd x, u, f;
  StationaryFromLevels(ParamsOf(*scaled), 7, 12, &x, &u);
  EXPECT_LE((a1.x - x).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LE((a1.u - u).lpNorm<Eigen::Infinity>(), 1e-9);
  scaled->CalcDerivatives(a0.x, a0.u, &f);  // the nominal grade is not stationary any more
  EXPECT_GT(f.lpNorm<Eigen::Infinity>(), 1e-3);

  // P0 is defined by u: x1 ∝ 1/a1², the rest unchanged.
  const auto c4 = MakePlant("quadtank", "thesis-ch4");
  const auto c4s = MakePlant("quadtank", "thesis-ch4", {ParseScaling("a1*1.05")});
  const Grade p0 = c4->SolveGrade(c4->grade_spec("P0"));
  const Grade p1 = c4s->SolveGrade(c4s->grade_spec("P0"));
  EXPECT_NEAR(p1.x(0), p0.x(0) / (1.05 * 1.05), 1e-9);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(p1.x(i), p0.x(i), 1e-9);
}

TEST(QuadTank, GradeOutsideTheBoundsIsAnErrorNamingTheQuantity) {
  const QuadTank p;
  // x2 = 22 cm: above the tanks' 20 cm (and y2 above 10 V).
  ExpectThrowsWith<std::runtime_error>(
      [&] {
        p.SolveGrade({"high", "", GradeSpec::By::kOutputs, {{"y1", 3.5}, {"y2", 11.0}}});
      },
      {"grade 'high'", "outside the declared bounds", "x2 = 22", "y2"});
  // x1 = 1 cm, x2 = 19 cm needs a negative pump 2 voltage.
  ExpectThrowsWith<std::runtime_error>(
      [&] {
        p.SolveGrade({"skew", "", GradeSpec::By::kOutputs, {{"y1", 0.5}, {"y2", 9.5}}});
      },
      {"grade 'skew'", "u2 = -"});
}

TEST(QuadTank, UnknownConfigurationIsAnError) {
  ExpectThrowsWith<std::invalid_argument>([] { QuadTank p("thesis-ch5"); },
                                          {"'thesis-ch5'", "quadtank", "thesis-ch3"});
}

}  // namespace
}  // namespace gradeflow::plants

// The MPC's model and QP (mpc/model.h, mpc/formulation.h): the zero-order hold against closed
// forms and a fine integration, the horizons' samples as Appendix B's examples give them, and
// the QP's predictions, cost, constraints and unconstrained law against a direct simulation
// of the model.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "mpc/formulation.h"
#include "mpc/model.h"
#include "plants/registry.h"

namespace gradeflow::mpc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST(Zoh, AScalarSystemHasItsClosedForm) {
  MatrixXd A, B;
  DiscretizeZoh(MatrixXd::Constant(1, 1, -0.5), MatrixXd::Constant(1, 1, 2.0), 0.3, &A, &B);
  EXPECT_NEAR(A(0, 0), std::exp(-0.15), 1e-14);
  EXPECT_NEAR(B(0, 0), (std::exp(-0.15) - 1) / -0.5 * 2.0, 1e-14);
}

TEST(Zoh, TheDoubleIntegratorHasItsClosedForm) {
  MatrixXd Ac(2, 2), Bc(2, 1), A, B;
  Ac << 0, 1, 0, 0;
  Bc << 0, 1;
  const double h = 0.2;
  DiscretizeZoh(Ac, Bc, h, &A, &B);
  EXPECT_NEAR(A(0, 0), 1, 1e-15);
  EXPECT_NEAR(A(0, 1), h, 1e-15);
  EXPECT_NEAR(A(1, 0), 0, 1e-15);
  EXPECT_NEAR(A(1, 1), 1, 1e-15);
  EXPECT_NEAR(B(0, 0), h * h / 2, 1e-15);
  EXPECT_NEAR(B(1, 0), h, 1e-15);
  EXPECT_THROW(DiscretizeZoh(Ac, Bc, 0, &A, &B), std::invalid_argument);
  EXPECT_THROW(DiscretizeZoh(Ac, MatrixXd::Ones(3, 1), h, &A, &B), std::invalid_argument);
}

TEST(Linearize, TheQuadrupleTankAtItsGradeMatchesAFineIntegrationOfItsJacobians) {
  auto plant = plants::MakePlant("quadtank", "thesis-ch4");
  const auto grades = plant->SolveGrades();
  ASSERT_FALSE(grades.empty());
  OutputSelection sel;
  sel.measured = {0, 1};
  sel.controlled = {0, 1};
  sel.constrained = {0, 1};
  const double h = 3;
  const DiscreteModel md = Linearize(*plant, grades[0], h, sel);
  EXPECT_EQ(md.Check(), "");
  ASSERT_EQ(md.n(), 4);
  ASSERT_EQ(md.m(), 2);
  // The sampled system is stable: a stationary point of the tanks is.
  const Eigen::VectorXcd ev = md.A.eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) EXPECT_LT(std::abs(ev(i)), 1.0);
  // x(h) of dx/dt = fx x + fu u from x(0) = e_i, u held, by RK4 with 3000 steps.
  MatrixXd fx, fu;
  plant->CalcJacobians(grades[0].x, grades[0].u, &fx, &fu);
  VectorXd x = VectorXd::Zero(4), u(2);
  x << 1, -0.5, 0.25, 2;
  u << 0.3, -0.7;
  const int steps = 3000;
  const double dt = h / steps;
  auto f = [&](const VectorXd& s) { return VectorXd(fx * s + fu * u); };
  VectorXd s = x;
  for (int k = 0; k < steps; ++k) {
    const VectorXd k1 = f(s), k2 = f(s + dt / 2 * k1), k3 = f(s + dt / 2 * k2), k4 = f(s + dt * k3);
    s += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LT((md.A * x + md.B * u - s).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_THROW(Linearize(*plant, grades[0], h, {{7}, {}, {}}), std::invalid_argument);
}

TEST(Horizons, TheSamplesAreAppendixBsExamples) {
  Horizons h;
  h.hw = 1;
  h.hp = 6;
  h.z_blocking = {1, 2, 2, 5};
  EXPECT_EQ(CostSamples(h), (std::vector<int>{1, 2, 4, 6, 11, 16}));
  h.hu = 3;
  h.u_blocking = {1, 2};
  EXPECT_EQ(MoveSamples(h), (std::vector<int>{0, 1, 3}));
  // Table 4.2 of the quadruple tank: H_p 30 from H_w 1, H_u 10, blocking 2 on both.
  Horizons t{1, 30, {2}, 10, {2}};
  const auto ip = CostSamples(t), iu = MoveSamples(t);
  ASSERT_EQ(ip.size(), 30u);
  EXPECT_EQ(ip.front(), 1);
  EXPECT_EQ(ip.back(), 59);
  ASSERT_EQ(iu.size(), 10u);
  EXPECT_EQ(iu.back(), 18);
  h.u_blocking = {0};
  EXPECT_THROW(MoveSamples(h), std::invalid_argument);
}

/// A random model with a direct term, and its formulation.
struct Random {
  DiscreteModel md;
  Horizons hz{1, 7, {1, 2}, 3, {1, 2}};
  Weights w;
  Limits lim;
  explicit Random(unsigned seed) {
    std::mt19937 gen(seed);
    std::normal_distribution<double> N(0, 1);
    auto M = [&](int r, int c) {
      MatrixXd X(r, c);
      for (int i = 0; i < r; ++i)
        for (int j = 0; j < c; ++j) X(i, j) = N(gen);
      return X;
    };
    md.h = 1;
    md.A = 0.4 * M(3, 3);
    md.B = M(3, 2);
    md.Cy = M(2, 3);
    md.Cz = M(2, 3);
    md.Dz = 0.3 * M(2, 2);
    md.Cc = M(1, 3);
    md.Dc = 0.2 * M(1, 2);
    w.Q = MatrixXd::Identity(2, 2);
    w.Q(1, 1) = 4;
    w.R = 0.1 * MatrixXd::Identity(2, 2);
    lim.u_min = VectorXd::Constant(2, -1.5);
    lim.u_max = VectorXd::Constant(2, 2.0);
    lim.du_min = VectorXd::Constant(2, -0.5);
    lim.du_max = VectorXd::Constant(2, 0.7);
    lim.z_min = VectorXd::Constant(1, -3);
    lim.z_max = VectorXd::Constant(1, std::numeric_limits<double>::infinity());
  }
};

/// The model simulated over the horizon with the moves θ at I_u: z and z_c at every sample up
/// to `last`, and u at every sample.
struct Simulated {
  std::vector<VectorXd> z, zc, u;
};
Simulated Simulate(const Formulation& f, const VectorXd& x0, const VectorXd& u_prev, const VectorXd& theta) {
  const DiscreteModel& md = f.model();
  const int m = md.m();
  Simulated s;
  VectorXd x = x0, u = u_prev;
  const int last = f.cost_samples().back();
  for (int t = 0; t <= last; ++t) {
    for (std::size_t j = 0; j < f.move_samples().size(); ++j)
      if (f.move_samples()[j] == t) u += theta.segment(static_cast<Eigen::Index>(j) * m, m);
    s.u.push_back(u);
    s.z.push_back(md.Cz * x + md.Dz * u);
    s.zc.push_back(md.Cc * x + md.Dc * u);
    x = md.A * x + md.B * u;
  }
  return s;
}

TEST(Formulation, PredictionsAreTheModelSimulatedWithTheMovesAtTheirSamples) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Random rnd(seed);
    const Formulation f = Formulation::Make(rnd.md, rnd.hz, rnd.w, rnd.lim);
    ASSERT_EQ(f.num_moves(), 6);
    std::mt19937 gen(seed + 100);
    std::normal_distribution<double> N(0, 1);
    VectorXd x(3), u(2), th(6);
    for (auto* v : {&x, &u, &th})
      for (Eigen::Index i = 0; i < v->size(); ++i) (*v)(i) = N(gen);
    const Simulated s = Simulate(f, x, u, th);
    const VectorXd z = f.PredictZ(x, u, th), zc = f.PredictZc(x, u, th);
    for (std::size_t a = 0; a < f.cost_samples().size(); ++a) {
      const int i = f.cost_samples()[a];
      EXPECT_LT((z.segment(static_cast<Eigen::Index>(a) * 2, 2) - s.z[static_cast<std::size_t>(i)]).norm(), 1e-12);
      EXPECT_LT(std::abs(zc(static_cast<Eigen::Index>(a)) - s.zc[static_cast<std::size_t>(i)](0)), 1e-12);
    }
  }
}

TEST(Formulation, TheQpIsTheCostAndItsRowsAreTheLimits) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Random rnd(seed);
    const Formulation f = Formulation::Make(rnd.md, rnd.hz, rnd.w, rnd.lim);
    std::mt19937 gen(seed + 200);
    std::normal_distribution<double> N(0, 1);
    VectorXd x(3), u(2), r(2);
    for (auto* v : {&x, &u, &r})
      for (Eigen::Index i = 0; i < v->size(); ++i) (*v)(i) = N(gen);
    VectorXd g, omega;
    f.Sample(x, u, r, &g, &omega);
    auto cost = [&](const VectorXd& th) {  // (4.12), by simulation
      const Simulated s = Simulate(f, x, u, th);
      double J = 0;
      for (int i : f.cost_samples()) {
        const VectorXd e = s.z[static_cast<std::size_t>(i)] - r;
        J += e.dot(rnd.w.Q * e);
      }
      for (Eigen::Index j = 0; j < 3; ++j) J += th.segment(j * 2, 2).dot(rnd.w.R * th.segment(j * 2, 2));
      return J;
    };
    const double J0 = cost(VectorXd::Zero(6));
    for (int trial = 0; trial < 5; ++trial) {
      VectorXd th(6);
      for (Eigen::Index i = 0; i < 6; ++i) th(i) = N(gen);
      EXPECT_NEAR(cost(th) - J0, 0.5 * th.dot(f.H() * th) + g.dot(th), 1e-9 * std::max(1.0, std::abs(J0)));
      // Each row of Ω θ ≤ ω holds exactly when its limit holds in the simulation.
      const Simulated s = Simulate(f, x, u, th);
      const VectorXd lhs = f.Omega() * th;
      for (int k = 0; k < f.num_rows(); ++k) {
        const ConstraintRow& row = f.rows()[static_cast<std::size_t>(k)];
        const auto t = static_cast<std::size_t>(row.sample);
        double value = 0, bound = 0, sign = 1;
        std::size_t j = 0;
        while (j < f.move_samples().size() && f.move_samples()[j] != row.sample) ++j;
        switch (row.kind) {
          case ConstraintRow::Kind::kUMax: value = s.u[t](row.index); bound = rnd.lim.u_max(row.index); break;
          case ConstraintRow::Kind::kUMin: value = s.u[t](row.index); bound = rnd.lim.u_min(row.index); sign = -1; break;
          case ConstraintRow::Kind::kDuMax: value = th(static_cast<Eigen::Index>(j) * 2 + row.index); bound = rnd.lim.du_max(row.index); break;
          case ConstraintRow::Kind::kDuMin: value = th(static_cast<Eigen::Index>(j) * 2 + row.index); bound = rnd.lim.du_min(row.index); sign = -1; break;
          case ConstraintRow::Kind::kZMax: value = s.zc[t](row.index); bound = rnd.lim.z_max(row.index); break;
          case ConstraintRow::Kind::kZMin: value = s.zc[t](row.index); bound = rnd.lim.z_min(row.index); sign = -1; break;
        }
        EXPECT_NEAR(omega(k) - lhs(k), sign * (bound - value), 1e-10) << ConstraintKindName(row.kind) << " at " << row.sample;
      }
    }
    // The rows: u and Δu bounds at the 3 moves for 2 inputs, z_c's lower bound at 7 samples
    // (its upper bound is infinite: no row).
    EXPECT_EQ(f.num_rows(), 3 * 2 * 2 + 3 * 2 * 2 + 7);
  }
}

TEST(Formulation, TheUnconstrainedLawIsTheFirstMoveOfTheMinimizer) {
  Random rnd(9);
  const Formulation f = Formulation::Make(rnd.md, rnd.hz, rnd.w, rnd.lim);
  VectorXd x(3), u(2), r(2), g, omega;
  x << 0.3, -1, 2;
  u << 0.5, 0.25;
  r << 1, -2;
  f.Sample(x, u, r, &g, &omega);
  const VectorXd th = -f.H_llt().solve(g);
  VectorXd stacked(7);
  stacked << r, u, x;
  EXPECT_LT((f.Ks() * stacked - th.head(2)).norm(), 1e-10);
}

TEST(Formulation, WhatDoesNotFitIsNamed) {
  auto refusal = [](auto change) {
    Random r(3);
    change(r);
    try {
      Formulation::Make(r.md, r.hz, r.w, r.lim);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal([](Random& r) { r.w.Q = MatrixXd::Identity(3, 3); }),
            "Q is 3x3, needs 2x2 (the controlled outputs)");
  EXPECT_EQ(refusal([](Random& r) { r.w.R(0, 0) = 0; }), "R must be positive definite");
  EXPECT_EQ(refusal([](Random& r) { r.lim.u_min(1) = 5; }), "u_min[1] is above u_max");
  EXPECT_EQ(refusal([](Random& r) { r.lim.z_max = VectorXd::Zero(3); }), "z_max has 3 entries, needs 1");
  EXPECT_EQ(refusal([](Random& r) { r.md.Dz = MatrixXd::Zero(1, 2); }), "model: Dz is 1x2, needs 2x2");
  EXPECT_EQ(refusal([](Random& r) { r.hz.hp = 0; }), "prediction horizon: the horizon needs at least one sample");
}

}  // namespace
}  // namespace gradeflow::mpc

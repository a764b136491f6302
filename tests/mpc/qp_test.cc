// The MPC's QP solvers (mpc/qp.h) on random convex QPs, degenerate, infeasible and warm-started
// ones, and on the MPC's own QP: both meet the KKT conditions and agree with each other.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "mpc/formulation.h"
#include "mpc/qp.h"

namespace gradeflow::mpc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Qp {
  MatrixXd H, A;
  VectorXd g, b;
};

/// A random strictly convex QP with a feasible point; about a third of its rows pass through
/// that point, so that the active set at the optimum is often degenerate-free but not empty.
Qp RandomQp(std::mt19937& gen, int n, int m) {
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  Qp q;
  MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = N(gen);
  q.H = M * M.transpose() + 0.1 * MatrixXd::Identity(n, n);
  q.g.resize(n);
  for (int i = 0; i < n; ++i) q.g(i) = 3 * N(gen);
  q.A.resize(m, n);
  q.b.resize(m);
  VectorXd xf(n);
  for (int i = 0; i < n; ++i) xf(i) = N(gen);
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < n; ++j) q.A(k, j) = N(gen);
    q.b(k) = q.A.row(k).dot(xf) + (U(gen) < 0.3 ? 0.0 : U(gen));
  }
  return q;
}

double Objective(const Qp& q, const VectorXd& x) { return 0.5 * x.dot(q.H * x) + q.g.dot(x); }

TEST(Qp, BothSolversMeetTheKktConditionsAndAgreeOnThousandsOfRandomQps) {
  std::mt19937 gen(42);
  std::uniform_int_distribution<int> nd(1, 12);
  int solved = 0, with_active = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = nd(gen);
    std::uniform_int_distribution<int> md(0, 3 * n);
    const Qp q = RandomQp(gen, n, md(gen));
    ActiveSetQp as;
    InteriorPointQp ip;
    ASSERT_TRUE(as.Setup(q.H));
    ASSERT_TRUE(ip.Setup(q.H));
    const QpResult ra = as.Solve(q.g, q.A, q.b);
    const QpResult ri = ip.Solve(q.g, q.A, q.b);
    ASSERT_EQ(ra.status, QpStatus::kOptimal) << "trial " << trial << ": " << ra.message;
    ASSERT_EQ(ri.status, QpStatus::kOptimal) << "trial " << trial << ": " << ri.message;
    const double scale = 1 + q.g.lpNorm<Eigen::Infinity>() + (q.b.size() ? q.b.cwiseAbs().maxCoeff() : 0.0);
    EXPECT_LE(ra.residual, 1e-8 * (1 + scale)) << "trial " << trial;
    EXPECT_LE(ri.residual, 1e-8 * (1 + scale)) << "trial " << trial;
    // The interior point's x is as good as the square root of its last μ on a row that is
    // active with a multiplier near zero (weakly active): they agree to 1e-5, the objective to
    // 1e-8.
    EXPECT_LE((ra.x - ri.x).lpNorm<Eigen::Infinity>(), 1e-5 * (1 + ra.x.lpNorm<Eigen::Infinity>())) << "trial " << trial;
    EXPECT_NEAR(Objective(q, ra.x), Objective(q, ri.x), 1e-8 * (1 + std::abs(Objective(q, ra.x))));
    ++solved;
    with_active += !ra.active.empty();
  }
  EXPECT_EQ(solved, 3000);
  EXPECT_GT(with_active, 1000) << "the random QPs exercise the constraints";
}

TEST(Qp, AWarmStartFromTheLastSolutionTakesFewerIterations) {
  std::mt19937 gen(7);
  std::normal_distribution<double> N(0, 1);
  int cold = 0, warm = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Qp q = RandomQp(gen, 8, 24);
    ActiveSetQp as;
    ASSERT_TRUE(as.Setup(q.H));
    const QpResult first = as.Solve(q.g, q.A, q.b);
    ASSERT_EQ(first.status, QpStatus::kOptimal);
    for (int i = 0; i < q.g.size(); ++i) q.g(i) += 0.01 * N(gen);  // the next sample
    const QpResult c = as.Solve(q.g, q.A, q.b);
    ActiveSetQp::Start start{first.x, first.active, nullptr};
    const QpResult w = as.Solve(q.g, q.A, q.b, &start);
    ASSERT_EQ(c.status, QpStatus::kOptimal);
    ASSERT_EQ(w.status, QpStatus::kOptimal);
    EXPECT_LE((c.x - w.x).lpNorm<Eigen::Infinity>(), 1e-8 * (1 + c.x.lpNorm<Eigen::Infinity>()));
    cold += c.iterations;
    warm += w.iterations;
  }
  EXPECT_LT(warm, cold / 2) << "warm " << warm << ", cold " << cold;
}

/// A chain of samples (g drifting, A fixed by SetConstraints) hot-started from each result, as
/// the controller runs it: solved into one reused result and by the returning Solve, in two
/// solvers, the answers are the same; so are a copy's, which does not take the original's
/// factors. The factors handed out are two, in turn, while the working set changes.
TEST(Qp, AHotStartChainIntoOneResultMatchesTheReturningSolveAndACopy) {
  std::mt19937 gen(5);
  std::normal_distribution<double> N(0, 1);
  int with_factor = 0, reused = 0;
  for (int trial = 0; trial < 50; ++trial) {
    Qp q = RandomQp(gen, 10, 40);
    if (trial % 5 == 0) q.b(3) = std::numeric_limits<double>::infinity();  // a row that bounds nothing
    ActiveSetQp a, b;
    ASSERT_TRUE(a.Setup(q.H) && a.SetConstraints(q.A));
    ASSERT_TRUE(b.Setup(q.H) && b.SetConstraints(q.A));
    QpResult into, returned;
    ActiveSetQp::Start sa, sb;
    const WorkingSetFactor* last = nullptr;
    for (int k = 0; k < 30; ++k) {
      for (int i = 0; i < q.g.size(); ++i) q.g(i) += 0.3 * N(gen);
      a.Solve(q.g, q.b, k > 0 ? &sa : nullptr, {}, &into);
      returned = b.Solve(q.g, q.b, k > 0 ? &sb : nullptr);
      ASSERT_EQ(into.status, QpStatus::kOptimal) << into.message;
      ASSERT_EQ(returned.status, QpStatus::kOptimal) << returned.message;
      EXPECT_LE((into.x - returned.x).lpNorm<Eigen::Infinity>(), 1e-9 * (1 + into.x.lpNorm<Eigen::Infinity>()));
      EXPECT_EQ(into.active, returned.active);
      EXPECT_LE(into.residual, 1e-8 * (1 + q.b.cwiseAbs().cwiseMin(1e300).maxCoeff() + q.g.lpNorm<Eigen::Infinity>()));
      if (into.factor) {
        ++with_factor;
        EXPECT_EQ(into.factor->rows.size(), into.active.size());
        if (into.factor.get() == last) ++reused;
        last = into.factor.get();
      }
      // A copy made now solves the next QP alike, from the same start (the original's factor
      // is not its own: it factors the start's rows itself).
      const ActiveSetQp copy = a;
      const QpResult c = copy.Solve(q.g, q.b, k > 0 ? &sa : nullptr);
      ASSERT_EQ(c.status, QpStatus::kOptimal);
      EXPECT_LE((c.x - into.x).lpNorm<Eigen::Infinity>(), 1e-8 * (1 + into.x.lpNorm<Eigen::Infinity>()));
      sa = {into.x, into.active, into.factor};
      sb = {returned.x, returned.active, returned.factor};
    }
  }
  EXPECT_GT(with_factor, 200);
  EXPECT_GT(reused, 0) << "an unchanged working set should hand on its factor";
}

TEST(Qp, AnInfeasibleStartGoesThroughTheFeasibilityPhase) {
  std::mt19937 gen(11);
  std::normal_distribution<double> N(0, 1);
  int phase1 = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Qp q = RandomQp(gen, 6, 18);
    ActiveSetQp as;
    ASSERT_TRUE(as.Setup(q.H));
    VectorXd far(6);
    for (int i = 0; i < 6; ++i) far(i) = 10 * N(gen);
    ActiveSetQp::Start start{far, {0, 1, 2}, nullptr};
    const QpResult r = as.Solve(q.g, q.A, q.b, &start);
    ASSERT_EQ(r.status, QpStatus::kOptimal) << r.message;
    EXPECT_LE(r.residual, 1e-8 * (1 + q.b.cwiseAbs().maxCoeff() + q.g.lpNorm<Eigen::Infinity>()));
    phase1 += r.phase1_iterations;
  }
  EXPECT_GT(phase1, 0);
}

TEST(Qp, AnInfeasibleProblemIsReportedAsSuch) {
  MatrixXd H = MatrixXd::Identity(2, 2), A(3, 2);
  VectorXd g = VectorXd::Zero(2), b(3);
  A << 1, 0, -1, 0, 0, 1;  // x1 <= -1, x1 >= 1, x2 <= 5
  b << -1, -1, 5;
  ActiveSetQp as;
  InteriorPointQp ip;
  ASSERT_TRUE(as.Setup(H));
  ASSERT_TRUE(ip.Setup(H));
  const QpResult ra = as.Solve(g, A, b);
  EXPECT_EQ(ra.status, QpStatus::kInfeasible) << QpStatusName(ra.status);
  EXPECT_FALSE(ra.message.empty());
  EXPECT_TRUE(ra.x.allFinite());
  const QpResult ri = ip.Solve(g, A, b, {400, 1e-10});
  EXPECT_EQ(ri.status, QpStatus::kInfeasible) << QpStatusName(ri.status) << ": " << ri.message;
  EXPECT_TRUE(ri.x.allFinite());
}

TEST(Qp, DegenerateAndRedundantRowsAreSolved) {
  // min (x1-2)² + (x2-2)²  s.t. x1 <= 1 (twice), x2 <= 1, x1 + x2 <= 2 (through the optimum).
  MatrixXd H = 2 * MatrixXd::Identity(2, 2), A(4, 2);
  VectorXd g(2), b(4);
  g << -4, -4;
  A << 1, 0, 1, 0, 0, 1, 1, 1;
  b << 1, 1, 1, 2;
  ActiveSetQp as;
  InteriorPointQp ip;
  ASSERT_TRUE(as.Setup(H));
  ASSERT_TRUE(ip.Setup(H));
  for (const QpResult& r : {as.Solve(g, A, b), ip.Solve(g, A, b)}) {
    ASSERT_EQ(r.status, QpStatus::kOptimal) << r.message;
    EXPECT_NEAR(r.x(0), 1, 1e-8);
    EXPECT_NEAR(r.x(1), 1, 1e-8);
    EXPECT_LE(r.residual, 1e-8);
  }
  // Unbounded rows (b = +inf) bound nothing.
  b(3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(as.Solve(g, A, b).status, QpStatus::kOptimal);
  EXPECT_EQ(ip.Solve(g, A, b).status, QpStatus::kOptimal);
}

TEST(Qp, WhatDoesNotFitIsRefused) {
  ActiveSetQp as;
  EXPECT_FALSE(as.Setup(MatrixXd::Zero(2, 2))) << "not positive definite";
  EXPECT_EQ(as.Solve(VectorXd::Zero(2), MatrixXd::Zero(0, 2), VectorXd()).status, QpStatus::kInvalid);
  ASSERT_TRUE(as.Setup(MatrixXd::Identity(2, 2)));
  const QpResult r = as.Solve(VectorXd::Zero(3), MatrixXd::Zero(0, 3), VectorXd());
  EXPECT_EQ(r.status, QpStatus::kInvalid);
  EXPECT_EQ(r.message, "g has 3 entries, H is 2x2");
  VectorXd b(1);
  b << std::nan("");
  EXPECT_EQ(as.Solve(VectorXd::Zero(2), MatrixXd::Ones(1, 2), b).message, "b[0] is not a number or -inf");
}

TEST(Qp, TheMpcQpOfASampleIsSolvedByBoth) {
  // A stable two-input model, the constraints active: a large set point step.
  DiscreteModel md;
  md.h = 1;
  md.A = MatrixXd(2, 2);
  md.A << 0.9, 0.1, 0, 0.8;
  md.B = MatrixXd(2, 2);
  md.B << 0.5, 0, 0.1, 0.4;
  md.Cy = MatrixXd::Identity(2, 2);
  md.Cz = MatrixXd::Identity(2, 2);
  md.Dz = MatrixXd::Zero(2, 2);
  md.Cc = MatrixXd::Identity(2, 2);
  md.Dc = MatrixXd::Zero(2, 2);
  Weights w{MatrixXd::Identity(2, 2), 0.1 * MatrixXd::Identity(2, 2)};
  Limits lim;
  lim.u_min = VectorXd::Constant(2, -1);
  lim.u_max = VectorXd::Constant(2, 1);
  lim.du_min = VectorXd::Constant(2, -0.3);
  lim.du_max = VectorXd::Constant(2, 0.3);
  lim.z_max = VectorXd::Constant(2, 2.5);
  const Formulation f = Formulation::Make(md, {1, 20, {1}, 5, {2}}, w, lim);
  VectorXd x = VectorXd::Zero(2), u = VectorXd::Zero(2), r(2), g, omega;
  r << 3, -3;
  f.Sample(x, u, r, &g, &omega);
  ActiveSetQp as;
  InteriorPointQp ip;
  ASSERT_TRUE(as.Setup(f.H()));
  ASSERT_TRUE(ip.Setup(f.H()));
  const QpResult ra = as.Solve(g, f.Omega(), omega), ri = ip.Solve(g, f.Omega(), omega);
  ASSERT_EQ(ra.status, QpStatus::kOptimal) << ra.message;
  ASSERT_EQ(ri.status, QpStatus::kOptimal) << ri.message;
  EXPECT_FALSE(ra.active.empty()) << "the limits bind";
  EXPECT_LE((ra.x - ri.x).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE((f.Omega() * ra.x - omega).maxCoeff(), 1e-9);
}

}  // namespace
}  // namespace gradeflow::mpc

// The MPC controller (mpc/controller.h) and its Kalman filter (mpc/estimator.h): the Riccati
// solution; the quadruple tank of thesis 4.5 (Figs. 4.5 and 4.6: modes 2 and 4 on the
// linearized and on the nonlinear plant); the integrator modes; chapter 5's example (S_z(0) = 0
// with the v_a model, not with the standard observer); the infeasible-QP fallback; bumpless
// transfer; the linear controller against Update.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mpc/analysis.h"
#include "mpc/controller.h"
#include "mpc/estimator.h"
#include "plants/integrator.h"
#include "plants/registry.h"

namespace gradeflow::mpc {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---- Riccati and Kalman ----------------------------------------------------------------------

TEST(Riccati, SolvesTheEquationAndMatchesTheIteration) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 1 + trial % 6, m = 1 + trial % 3;
    MatrixXd A = MatrixXd::NullaryExpr(n, n, [&] { return nd(rng); });
    const MatrixXd B = MatrixXd::NullaryExpr(n, m, [&] { return nd(rng); });
    const MatrixXd Qh = MatrixXd::NullaryExpr(n, n, [&] { return nd(rng); });
    const MatrixXd Q = Qh * Qh.transpose() + 0.1 * MatrixXd::Identity(n, n);
    const MatrixXd R = MatrixXd::Identity(m, m) * (0.1 + trial % 4);
    const MatrixXd X = SolveDare(A, B, Q, R);
    const MatrixXd S = R + B.transpose() * X * B;
    const MatrixXd res = A.transpose() * X * A - A.transpose() * X * B * S.ldlt().solve(B.transpose() * X * A) + Q - X;
    EXPECT_LT(res.cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, X.cwiseAbs().maxCoeff())) << "trial " << trial;
    // The Riccati difference equation from X = Q converges to the same X.
    MatrixXd P = Q;
    for (int k = 0; k < 20000; ++k) {
      const MatrixXd Sk = R + B.transpose() * P * B;
      MatrixXd next = A.transpose() * P * A - A.transpose() * P * B * Sk.ldlt().solve(B.transpose() * P * A) + Q;
      next = 0.5 * (next + next.transpose()).eval();
      const bool done = (next - P).cwiseAbs().maxCoeff() < 1e-12 * std::max(1.0, P.cwiseAbs().maxCoeff());
      P = next;
      if (done) break;
    }
    EXPECT_LT((P - X).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, X.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
}

TEST(Riccati, RefusesWhatHasNoStabilizingSolution) {
  // An unstable mode the input cannot reach.
  MatrixXd A(2, 2);
  A << 1.5, 0, 0, 0.5;
  MatrixXd B(2, 1);
  B << 0, 1;
  EXPECT_THROW(SolveDare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)), std::runtime_error);
  EXPECT_THROW(SolveDare(A, B, MatrixXd::Identity(3, 3), MatrixXd::Identity(1, 1)), std::invalid_argument);
  EXPECT_THROW(SolveDare(A, B, -MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)), std::invalid_argument);
  EXPECT_THROW(SolveDare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Zero(1, 1)), std::invalid_argument);
  // A filter of an output that does not see the unstable mode.
  MatrixXd C(1, 2);
  C << 0, 1;
  EXPECT_THROW(DesignKalman(A, C, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)), std::runtime_error);
}

TEST(Kalman, GainStabilizesThePredictionError) {
  MatrixXd A(2, 2);
  A << 1.1, 0.3, 0, 0.9;
  MatrixXd C(1, 2);
  C << 1, 0;
  const KalmanFilter kf = DesignKalman(A, C, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1) * 0.01);
  EXPECT_LT((A - kf.K * C).eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  // P solves the filter's Riccati equation.
  const MatrixXd S = C * kf.P * C.transpose() + MatrixXd::Identity(1, 1) * 0.01;
  const MatrixXd res = A * kf.P * A.transpose() + MatrixXd::Identity(2, 2) -
                       A * kf.P * C.transpose() * S.inverse() * C * kf.P * A.transpose() - kf.P;
  EXPECT_LT(res.cwiseAbs().maxCoeff(), 1e-9);
}

// ---- The quadruple tank of thesis 4.5 -----------------------------------------------------------

/// Table 4.2 on the thesis-ch4 plant at P0 (u = 3, 3 V), h = 3 s: the levels measured and
/// controlled (y = kc x, 0.5 V/cm), bounded by 19.8 cm, the pumps within 0-10 V.
struct QuadTank {
  std::unique_ptr<plants::Plant> plant = plants::MakePlant("quadtank", "thesis-ch4");
  plants::Grade p0 = plant->SolveGrades().at(0);
  DiscreteModel md = Linearize(*plant, p0, 3.0, {{0, 1}, {0, 1}, {0, 1}});

  ControllerSpec Spec(ControlMode mode) const {
    ControllerSpec s;
    s.model = md;
    s.mode = mode;
    s.horizons = {1, 30, {2}, 10, {2}};
    s.weights.Q = MatrixXd::Zero(2, 2);
    s.weights.Q.diagonal() << 4, 1;
    s.weights.R = MatrixXd::Identity(2, 2) * 0.01;
    s.limits.u_min = -p0.u;
    s.limits.u_max = VectorXd::Constant(2, 10.0) - p0.u;
    s.limits.z_max = VectorXd::Constant(2, 19.8 * 0.5) - p0.y.head(2);
    const Eigen::Index no = mode == ControlMode::kDisturbanceObserver ? 6 : 4;
    s.W = MatrixXd::Identity(no, no);
    s.V = MatrixXd::Identity(2, 2) * 0.01;
    return s;
  }
};

struct Trace {
  std::vector<VectorXd> x, y, r;  ///< absolute levels (cm), measured outputs (V), set points (V)
  double max_level{0};            ///< of all four tanks (cm)
  double max_predicted_zc{-1e9};  ///< the QP's predicted constrained outputs (V, absolute)
  int fallbacks{0};
};

/// 1800 s (600 samples): set point of level 1 +6 cm at t = 60 s, a unit step disturbance on
/// input 2 at t = 600 s; on the linearized model (`nonlinear` false) or the nonlinear plant.
/// (The disturbance estimate's slowest pole is 0.925 per sample with Table 4.2's W and V: the
/// error falls by about 1e4 in 600 s, so the runs go on to 1800 s.)
Trace RunQuadTank(const QuadTank& qt, ControlMode mode, bool nonlinear) {
  Controller c = Controller::Make(qt.Spec(mode));
  const DiscreteModel& md = qt.md;
  Trace tr;
  VectorXd x = VectorXd::Zero(4);  // deviation (linear) or absolute (nonlinear) state
  std::unique_ptr<plants::Integrator> integ;
  if (nonlinear) {
    integ = std::make_unique<plants::Integrator>(*qt.plant, plants::IntegratorOptions{});
    integ->Reset(0, qt.p0.x);
  }
  VectorXd r = VectorXd::Zero(2);
  for (int k = 0; k < 600; ++k) {
    const double t = 3.0 * k;
    if (t >= 60) r(0) = 6 * 0.5;
    VectorXd d = VectorXd::Zero(2);
    if (t >= 600) d(1) = 1.0;
    VectorXd xa = nonlinear ? VectorXd(integ->state()) : VectorXd(x + qt.p0.x);
    VectorXd y(2);
    if (nonlinear) {
      qt.plant->CalcOutputs(xa, &y);
      y -= qt.p0.y.head(2);
    } else {
      y = md.Cy * x;
    }
    tr.x.push_back(xa);
    tr.y.push_back(y);
    tr.r.push_back(r);
    tr.max_level = std::max(tr.max_level, xa.maxCoeff());
    const ControlStep& s = c.Update(y, r);
    tr.fallbacks += s.fallback != ControlStep::Fallback::kNone;
    if (s.zc_pred.size()) tr.max_predicted_zc = std::max(tr.max_predicted_zc, (s.zc_pred.reshaped(2, s.zc_pred.size() / 2).colwise() + qt.p0.y.head(2)).maxCoeff());
    const VectorXd u = s.u + d;
    if (nonlinear) {
      const VectorXd ua = (u + qt.p0.u).cwiseMax(0).cwiseMin(10);
      const plants::AdvanceStatus st = integ->AdvanceTo(t + 3.0, ua);
      EXPECT_TRUE(st.ok) << st.message;
    } else {
      x = md.A * x + md.B * u;
    }
  }
  return tr;
}

double Error(const Trace& tr, int k, int output) { return std::abs(tr.y[static_cast<std::size_t>(k)](output) - tr.r[static_cast<std::size_t>(k)](output)); }

TEST(QuadTankMpc, Figure45LinearizedPlant) {
  const QuadTank qt;
  const Trace m2 = RunQuadTank(qt, ControlMode::kObserver, false);
  const Trace m4 = RunQuadTank(qt, ControlMode::kDisturbanceObserver, false);
  for (const Trace* tr : {&m2, &m4}) {
    // The set points are reached before the disturbance (t = 597 s) ...
    EXPECT_LT(Error(*tr, 199, 0), 1e-4);
    EXPECT_LT(Error(*tr, 199, 1), 1e-4);
    // ... no tank overflows, and the predictions respect 19.8 cm (9.9 V) at every sample.
    EXPECT_LT(tr->max_level, 20.0);
    EXPECT_LE(tr->max_predicted_zc, 9.9 + 1e-7);
    EXPECT_EQ(tr->fallbacks, 0);
  }
  // The level-1 step brings level 2 against its bound, and the controller holds it there.
  EXPECT_GT(m2.max_level, 19.5);
  // Mode 2 leaves a stationary error after the disturbance; mode 4 rejects it (1e-6 cm).
  EXPECT_GT(std::max(Error(m2, 599, 0), Error(m2, 599, 1)), 0.05);
  EXPECT_LT(Error(m4, 599, 0) / 0.5, 1e-6);
  EXPECT_LT(Error(m4, 599, 1) / 0.5, 1e-6);
}

TEST(QuadTankMpc, Figure46NonlinearPlant) {
  const QuadTank qt;
  const Trace m2 = RunQuadTank(qt, ControlMode::kObserver, true);
  const Trace m4 = RunQuadTank(qt, ControlMode::kDisturbanceObserver, true);
  // Mode 2: an error before the disturbance (the linear model's mismatch: 0.26 V), and after
  // it. Mode 4: none — a hundredth of it at 597 s, still settling, and under 1e-5 cm at the
  // end (the integration's own error is about 1e-7 cm).
  const double e2 = std::max(Error(m2, 199, 0), Error(m2, 199, 1));
  EXPECT_GT(e2, 0.1);
  EXPECT_GT(std::max(Error(m2, 599, 0), Error(m2, 599, 1)), 0.1);
  EXPECT_LT(std::max(Error(m4, 199, 0), Error(m4, 199, 1)), e2 / 100);
  EXPECT_LT(Error(m4, 599, 0) / 0.5, 1e-5);
  EXPECT_LT(Error(m4, 599, 1) / 0.5, 1e-5);
  for (const Trace* tr : {&m2, &m4}) {
    EXPECT_LT(tr->max_level, 20.0);
    EXPECT_LE(tr->max_predicted_zc, 9.9 + 1e-7);
  }
}

TEST(QuadTankMpc, IntegratorModesRejectTheDisturbance) {
  const QuadTank qt;
  for (ControlMode mode : {ControlMode::kStateIntegrators, ControlMode::kObserverIntegrators}) {
    ControllerSpec s = qt.Spec(mode);
    s.weights.Q = MatrixXd::Zero(4, 4);
    s.weights.Q.diagonal() << 4, 1, 0.01, 0.01;  // [z; x_i]
    s.W = MatrixXd::Identity(4, 4);
    Controller c = Controller::Make(s);
    VectorXd x = VectorXd::Zero(4), r(2), d = VectorXd::Zero(2);
    r << 1.0, -0.5;
    for (int k = 0; k < 600; ++k) {
      if (k == 100) d(1) = 0.5;
      const VectorXd y = qt.md.Cy * x;
      const ControlStep& st = c.Update(mode == ControlMode::kStateIntegrators ? x : y, r);
      ASSERT_EQ(st.fallback, ControlStep::Fallback::kNone) << st.message;
      x = qt.md.A * x + qt.md.B * (st.u + d);
    }
    EXPECT_LT((qt.md.Cy * x - r).cwiseAbs().maxCoeff(), 1e-6) << ControlModeName(mode);
  }
}

TEST(QuadTankMpc, StateFeedbackTracksTheSetPoint) {
  const QuadTank qt;
  Controller c = Controller::Make(qt.Spec(ControlMode::kStateFeedback));
  VectorXd x = VectorXd::Zero(4), r(2);
  r << 1.0, -0.5;
  for (int k = 0; k < 300; ++k) x = qt.md.A * x + qt.md.B * c.Update(x, r).u;
  EXPECT_LT((qt.md.Cz * x - r).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(QuadTankMpc, SizesAndWeightsThatDoNotFitAreNamed) {
  const QuadTank qt;
  ControllerSpec s = qt.Spec(ControlMode::kDisturbanceObserver);
  s.W = MatrixXd::Identity(4, 4);
  try {
    Controller::Make(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("W is 4x4, needs 6x6"), std::string::npos) << e.what();
  }
  s = qt.Spec(ControlMode::kObserver);
  s.V = MatrixXd::Identity(3, 3);
  EXPECT_THROW(Controller::Make(s), std::invalid_argument);
  s = qt.Spec(ControlMode::kDisturbanceObserver);
  s.model.Cz = s.model.Cz.topRows(1).eval();
  s.model.Dz = s.model.Dz.topRows(1).eval();
  s.weights.Q = MatrixXd::Identity(1, 1);
  try {
    Controller::Make(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("as many controlled outputs as inputs"), std::string::npos) << e.what();
  }
  Controller c = Controller::Make(qt.Spec(ControlMode::kObserver));
  EXPECT_THROW(c.Update(VectorXd::Zero(3), VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(c.Update(VectorXd::Zero(2), VectorXd::Zero(1)), std::invalid_argument);
}

// ---- Fallbacks and transfer -------------------------------------------------------------------

TEST(QuadTankMpc, AnInfeasibleOutputBoundIsSoftenedAndTheInputStaysFinite) {
  const QuadTank qt;
  ControllerSpec s = qt.Spec(ControlMode::kStateFeedback);
  Controller c = Controller::Make(s);
  // Level 2 at 20.5 cm (above 19.8) and tank 4 full (20 cm): no input brings the next
  // samples below 19.8 cm.
  VectorXd x = VectorXd::Zero(4);
  x(1) = 20.5 - qt.p0.x(1);
  x(3) = 20.0 - qt.p0.x(3);
  const ControlStep& st = c.Update(x, VectorXd::Zero(2));
  EXPECT_EQ(st.status, QpStatus::kInfeasible);
  EXPECT_EQ(st.fallback, ControlStep::Fallback::kSoftened) << st.message;
  EXPECT_GT(st.violation, 0);
  EXPECT_NE(st.message.find("softened"), std::string::npos);
  ASSERT_TRUE(st.u.allFinite());
  EXPECT_TRUE((st.u.array() >= s.limits.u_min.array() - 1e-9).all() && (st.u.array() <= s.limits.u_max.array() + 1e-9).all());
  // The controller drains tank 2 as fast as the pumps allow: pump 2 off... and back to the QP.
  EXPECT_NEAR(st.u(1), s.limits.u_min(1), 1e-6);
  int softened = 0;
  for (int k = 0; k < 20; ++k) {
    const ControlStep& sk = c.Update(x, VectorXd::Zero(2));
    softened += sk.fallback == ControlStep::Fallback::kSoftened;
    ASSERT_TRUE(sk.u.allFinite());
    x = qt.md.A * x + qt.md.B * sk.u;
  }
  EXPECT_EQ(c.last_step().fallback, ControlStep::Fallback::kNone);
  EXPECT_LT(softened, 20);
}

TEST(QuadTankMpc, NoSolutionAtAllHoldsTheInputClipped) {
  const QuadTank qt;
  ControllerSpec s = qt.Spec(ControlMode::kStateFeedback);
  s.limits.du_min = VectorXd::Constant(2, -0.1);
  s.limits.du_max = VectorXd::Constant(2, 0.1);
  Controller c = Controller::Make(s);
  VectorXd u(2);
  u << 9.0, 0;  // 12 V on pump 1: above its range, and 0.1 V moves cannot bring it back
  c.Track(u);
  const ControlStep& st = c.Update(VectorXd::Zero(4), VectorXd::Zero(2));
  EXPECT_EQ(st.fallback, ControlStep::Fallback::kHeld) << st.message;
  EXPECT_NE(st.message.find("held"), std::string::npos);
  EXPECT_NEAR(st.u(0), s.limits.u_max(0), 1e-12);
  // A measurement that is not a number holds too.
  VectorXd bad = VectorXd::Zero(4);
  bad(2) = std::nan("");
  const ControlStep& sb = c.Update(bad, VectorXd::Zero(2));
  EXPECT_EQ(sb.fallback, ControlStep::Fallback::kHeld);
  EXPECT_TRUE(sb.u.allFinite());
  EXPECT_NE(sb.message.find("not a finite number"), std::string::npos);
}

TEST(QuadTankMpc, TrackIsBumpless) {
  const QuadTank qt;
  Controller c = Controller::Make(qt.Spec(ControlMode::kDisturbanceObserver));
  // Manual: the operator holds the pumps 0.2 V below the operating point while the controller
  // tracks (its set points follow the levels); on the switch to auto the first move starts
  // from there.
  VectorXd x = VectorXd::Zero(4), um(2);
  um << -0.2, -0.2;
  for (int k = 0; k < 200; ++k) {
    const VectorXd y = qt.md.Cy * x;
    c.Update(y, y);  // set point tracks the measurement in manual
    c.Track(um);
    x = qt.md.A * x + qt.md.B * um;
  }
  // The estimate has converged on the true levels (the disturbance estimate is near zero).
  EXPECT_LT((c.estimate().head(4) - x).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(c.estimate().tail(2).cwiseAbs().maxCoeff(), 1e-6);
  const VectorXd y = qt.md.Cy * x;
  const ControlStep& st = c.Update(y, y);
  // (The levels still drift by their slowest mode, 0.967 per sample: the first move answers
  // that, a tenth of the manual offset.)
  EXPECT_LT((st.u - um).cwiseAbs().maxCoeff(), 0.03) << st.u.transpose();
  EXPECT_GT(c.last_input().cwiseAbs().minCoeff(), 0.15);
}

TEST(QuadTankMpc, LinearControllerIsUpdateWithoutConstraints) {
  const QuadTank qt;
  ControllerSpec s = qt.Spec(ControlMode::kDisturbanceObserver);
  s.limits = {};
  Controller c = Controller::Make(s);
  const LinearController lc = c.Linear();
  VectorXd xi = c.state(), y(2), r(2);
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  for (int k = 0; k < 20; ++k) {
    y << nd(rng), nd(rng);
    r << nd(rng), nd(rng);
    const VectorXd u = lc.C * xi + lc.Dy * y + lc.Dr * r;
    xi = lc.A * xi + lc.By * y + lc.Br * r;
    const ControlStep& st = c.Update(y, r);
    EXPECT_LT((st.u - u).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, u.cwiseAbs().maxCoeff()));
    EXPECT_LT((c.state() - xi).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, xi.cwiseAbs().maxCoeff()));
  }
}

// ---- Chapter 5: the disturbance observer on a non-square plant --------------------------------

/// The example of section 5.2: dx/dt = [a −1; 1 0] x + [0; b] u, y_z = x1, y_a = x2, h = 0.1 s.
DiscreteModel Chapter5Model(double a, double b, bool both_measured) {
  MatrixXd Ac(2, 2), Bc(2, 1);
  Ac << a, -1, 1, 0;
  Bc << 0, b;
  DiscreteModel md;
  md.h = 0.1;
  DiscretizeZoh(Ac, Bc, md.h, &md.A, &md.B);
  md.Cy = both_measured ? MatrixXd(MatrixXd::Identity(2, 2)) : MatrixXd(MatrixXd::Identity(1, 2));
  md.Cz = MatrixXd::Identity(1, 2);
  md.Dz = MatrixXd::Zero(1, 1);
  md.Cc = MatrixXd::Zero(0, 2);
  md.Dc = MatrixXd::Zero(0, 1);
  return md;
}

/// S(1): the static gain from an output disturbance v on the measurements to the measured
/// outputs, for the controller on the plant (the closed loop while no constraint is active).
MatrixXd StaticSensitivity(const Controller& c, const DiscreteModel& plant) {
  const LinearController lc = c.Linear();
  const Eigen::Index n = plant.A.rows(), nc = lc.A.rows(), p = plant.Cy.rows();
  MatrixXd Acl(n + nc, n + nc), Bv(n + nc, p), Ccl(p, n + nc);
  Acl << plant.A + plant.B * lc.Dy * plant.Cy, plant.B * lc.C, lc.By * plant.Cy, lc.A;
  Bv << plant.B * lc.Dy, lc.By;
  Ccl << plant.Cy, MatrixXd::Zero(p, nc);
  EXPECT_LT(Acl.eigenvalues().cwiseAbs().maxCoeff(), 1.0) << "the closed loop is stable";
  return Ccl * (MatrixXd::Identity(n + nc, n + nc) - Acl).partialPivLu().solve(Bv) + MatrixXd::Identity(p, p);
}

Controller Chapter5Controller(bool both_measured, bool output_disturbances) {
  ControllerSpec s;
  s.model = Chapter5Model(-0.5, -1, both_measured);
  s.mode = ControlMode::kDisturbanceObserver;
  s.output_disturbances = output_disturbances;
  s.horizons = {1, 40, {1}, 10, {2}};
  s.weights.Q = MatrixXd::Identity(1, 1);
  s.weights.R = MatrixXd::Identity(1, 1) * 0.1;
  const Eigen::Index py = both_measured ? 2 : 1;
  const Eigen::Index no = 2 + (output_disturbances ? py - 1 : 0) + 1;
  s.W = MatrixXd::Identity(no, no);
  s.V = MatrixXd::Identity(py, py) * 0.01;
  return Controller::Make(s);
}

/// The simulation of Fig. 5.1 on the true plant (a = −0.2, b = −1.2): reference step at 1 s,
/// input step disturbance at 10 s; the error y_z − r at 60 s.
double Chapter5FinalError(Controller c, bool both_measured) {
  const DiscreteModel plant = Chapter5Model(-0.2, -1.2, both_measured);
  VectorXd x = VectorXd::Zero(2), r = VectorXd::Zero(1);
  for (int k = 0; k < 600; ++k) {
    if (k == 10) r(0) = 1;
    const double d = k >= 100 ? 0.3 : 0.0;
    const VectorXd u = c.Update(plant.Cy * x, r).u;
    x = plant.A * x + plant.B * (u.array() + d).matrix();
  }
  return std::abs(x(0) - r(0));
}

TEST(Chapter5, TheVaModelGivesZeroStaticSensitivityOfTheControlledOutput) {
  const DiscreteModel plant2 = Chapter5Model(-0.2, -1.2, true), plant1 = Chapter5Model(-0.2, -1.2, false);
  // Square: only y_z measured.
  const MatrixXd s_square = StaticSensitivity(Chapter5Controller(false, true), plant1);
  EXPECT_LT(std::abs(s_square(0, 0)), 1e-9) << s_square;
  // Both measured, the standard observer (load disturbance only): S_z(0) ≠ 0.
  const MatrixXd s_std = StaticSensitivity(Chapter5Controller(true, false), plant2);
  EXPECT_GT(s_std.row(0).cwiseAbs().maxCoeff(), 1e-2) << s_std;
  // Both measured, with v_a on the additional output (5.13): S_z(0) = 0.
  const MatrixXd s_va = StaticSensitivity(Chapter5Controller(true, true), plant2);
  EXPECT_LT(s_va.row(0).cwiseAbs().maxCoeff(), 1e-9) << s_va;
  // And in simulation, under the model error and the load disturbance.
  EXPECT_LT(Chapter5FinalError(Chapter5Controller(false, true), false), 1e-6);
  EXPECT_LT(Chapter5FinalError(Chapter5Controller(true, true), true), 1e-6);
  EXPECT_GT(Chapter5FinalError(Chapter5Controller(true, false), true), 1e-3);
}

// ---- MPCfrsp: the loop's poles and sensitivities (mpc/analysis.h) ----------------------------

TEST(LoopAnalysis, StaticSensitivityMatchesTheClosedLoopAndChapter5) {
  const DiscreteModel plant2 = Chapter5Model(-0.2, -1.2, true);
  for (bool va : {false, true}) {
    const Controller c = Chapter5Controller(true, va);
    const LoopAnalysis a = AnalyzeLoop(c, plant2, 50);
    ASSERT_TRUE(a.stable);
    EXPECT_LT((a.S0 - StaticSensitivity(c, plant2)).cwiseAbs().maxCoeff(), 1e-12);
    if (va) EXPECT_LT(a.S0.row(0).cwiseAbs().maxCoeff(), 1e-9) << a.S0;
    else EXPECT_GT(a.S0.row(0).cwiseAbs().maxCoeff(), 1e-2) << a.S0;
    for (const FrequencyPoint& f : a.response) {
      EXPECT_LT((f.S + f.T - MatrixXcd::Identity(2, 2)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((f.S * (MatrixXcd::Identity(2, 2) + f.L) - MatrixXcd::Identity(2, 2)).cwiseAbs().maxCoeff(), 1e-9);
    }
    EXPECT_NEAR(a.response.back().w, M_PI / 0.1, 1e-9);  // up to the Nyquist frequency
  }
}

TEST(LoopAnalysis, QuadTankModesAndTheLowFrequencyLimit) {
  const QuadTank qt;
  for (ControlMode mode : {ControlMode::kObserver, ControlMode::kDisturbanceObserver}) {
    const Controller c = Controller::Make(qt.Spec(mode));
    const LoopAnalysis a = AnalyzeLoop(c, qt.md, 400, 1e-6);
    ASSERT_TRUE(a.stable);
    // Far below the loop's bandwidth S(e^{jωh}) tends to S(1): zero with the disturbance
    // observer's integrators (square plant), not without them.
    const MatrixXcd& s_low = a.response.front().S;
    if (mode == ControlMode::kDisturbanceObserver) {
      EXPECT_LT(a.S0.cwiseAbs().maxCoeff(), 1e-9) << a.S0;
      EXPECT_LT(s_low.cwiseAbs().maxCoeff(), 1e-3);
    } else {
      EXPECT_GT(a.S0.cwiseAbs().maxCoeff(), 1e-2) << a.S0;
      EXPECT_LT((s_low - a.S0.cast<std::complex<double>>()).cwiseAbs().maxCoeff(), 1e-3);
    }
  }
  // The same controller on a plant it cannot hold (its dynamics sped up and made unstable).
  DiscreteModel wrong = qt.md;
  wrong.A *= 1.2;
  const LoopAnalysis bad = AnalyzeLoop(Controller::Make(qt.Spec(ControlMode::kObserver)), wrong, 10);
  EXPECT_FALSE(bad.stable);
  EXPECT_GT(bad.poles.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_THROW(AnalyzeLoop(Controller::Make(qt.Spec(ControlMode::kObserver)), Chapter5Model(-0.2, -1.2, true), 10),
               std::invalid_argument);
}

}  // namespace
}  // namespace gradeflow::mpc

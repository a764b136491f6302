// Tests of plants/integrator.h: CVODE set up once per plant, piecewise-constant inputs, exact
// clamping at physical limits, tolerances, return codes and the RAII handles.

#include "plants/integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <string>
#include <type_traits>

#include "plants/autodiff_plant.h"
#include "plants/registry.h"

namespace gradeflow::plants {
namespace {

// dx = -x / tau + u: exact solution x(t) = u tau + (x0 - u tau) e^{-t/tau}. No limits.
class FirstOrder final : public AutoDiffPlant<FirstOrder> {
 public:
  explicit FirstOrder(double tau = 5.0) : AutoDiffPlant("first-order", "test"), tau_(tau) {
    DeclareState({"x", "m", "", -1e9, 1e9});
    DeclareInput({"u", "m/s", "", -10, 10});
    DeclareOutput({"y", "m", ""});
  }
  template <class T>
  void Dynamics(const Eigen::Matrix<T, -1, 1>& x, const Eigen::Matrix<T, -1, 1>& u,
                Eigen::Matrix<T, -1, 1>* dx) const {
    (*dx)(0) = -x(0) / tau_ + u(0);
  }
  template <class T>
  void Outputs(const Eigen::Matrix<T, -1, 1>& x, Eigen::Matrix<T, -1, 1>* y) const {
    (*y)(0) = x(0);
  }
  double tau_;
};

// A tank filled at rate u [cm/s] and drained at rate d [cm/s]: dx = u - d, held in [0, 20]
// (kHold below, kHoldAndAlarm above), so limit times are known exactly.
class Bucket final : public AutoDiffPlant<Bucket> {
 public:
  Bucket() : AutoDiffPlant("bucket", "test") {
    StateLimits l;
    l.lower.behavior = LimitBehavior::kHold;
    l.upper.behavior = LimitBehavior::kHoldAndAlarm;
    l.upper.alarm = "x_overflow";
    DeclareState({"x", "cm", "", 0, 20}, l);
    DeclareState({"free", "cm", ""});  // unbounded: integrates u
    DeclareInput({"u", "cm/s", "", -5, 5});
    DeclareOutput({"y", "cm", ""});
  }
  template <class T>
  void Dynamics(const Eigen::Matrix<T, -1, 1>& x, const Eigen::Matrix<T, -1, 1>& u,
                Eigen::Matrix<T, -1, 1>* dx) const {
    (*dx)(0) = u(0) + 0.0 * x(0);
    (*dx)(1) = u(0);
  }
  template <class T>
  void Outputs(const Eigen::Matrix<T, -1, 1>& x, Eigen::Matrix<T, -1, 1>* y) const {
    (*y)(0) = x(0);
  }
};

Eigen::VectorXd Vec(std::initializer_list<double> v) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double d : v) r(i++) = d;
  return r;
}

// Runs `steps` scans of length h with input u(k) from `inputs`, returns the final state.
Eigen::VectorXd RunScans(Integrator* in, double h, int steps,
                         const std::function<Eigen::VectorXd(int)>& inputs) {
  for (int k = 0; k < steps; ++k) {
    auto st = in->AdvanceTo((k + 1) * h, inputs(k));
    EXPECT_TRUE(st.ok) << st.message;
    if (!st.ok) break;
  }
  return in->state();
}

TEST(SundialsHandles, AreMoveOnlyWithOneOwner) {
  static_assert(!std::is_copy_constructible_v<sundials::Context>);
  static_assert(!std::is_copy_assignable_v<sundials::Vector>);
  static_assert(!std::is_copy_constructible_v<sundials::DenseMatrix>);
  static_assert(!std::is_copy_constructible_v<sundials::DenseLinearSolver>);
  static_assert(!std::is_copy_constructible_v<sundials::CvodeMemory>);
  static_assert(std::is_nothrow_move_constructible_v<sundials::Vector>);
  static_assert(std::is_nothrow_move_assignable_v<sundials::CvodeMemory>);
  sundials::Context ctx;
  sundials::Vector v(3, ctx);
  N_Vector raw = v.get();
  sundials::Vector w(std::move(v));
  EXPECT_EQ(v.get(), nullptr);  // NOLINT(bugprone-use-after-move): the moved-from handle is empty
  EXPECT_EQ(w.get(), raw);
  EXPECT_EQ(w.size(), 3);
  sundials::Vector z(2, ctx);
  z = std::move(w);  // frees z's own vector, takes w's
  EXPECT_EQ(z.get(), raw);
  sundials::CvodeMemory m(ctx);
  sundials::CvodeMemory m2;
  m2 = std::move(m);
  EXPECT_NE(m2.get(), nullptr);
  EXPECT_EQ(m.get(), nullptr);  // NOLINT(bugprone-use-after-move)
  sundials::Context c2(std::move(ctx));
  EXPECT_NE(c2.get(), nullptr);
}

TEST(CvodeMessage, MapsEveryReturnCodeWithItsName) {
  const int codes[] = {0,   1,   2,   99,  -1,  -2,  -3,  -4,  -5,  -6,  -7,  -8,  -9,  -10, -11,
                       -12, -13, -14, -15, -16, -20, -21, -22, -23, -24, -25, -26, -27, -28, -30,
                       -31, -32, -33, -34, -40, -41, -42, -43, -44, -45, -50, -51, -52, -53, -54,
                       -55, -56, -57, -58, -99, -101, -102, -103, -104, -105, -106, -107};
  std::set<std::string> names;
  for (int c : codes) {
    const std::string name = CvodeFlagName(c), msg = CvodeMessage(c);
    EXPECT_NE(name, "CV_UNKNOWN") << c;
    EXPECT_EQ(msg.rfind(name + ": ", 0), 0u) << msg;
    EXPECT_GT(msg.size(), name.size() + 10) << msg;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), std::size(codes));
  EXPECT_STREQ(CvodeFlagName(-1000), "CV_UNKNOWN");
  EXPECT_NE(std::string(CvodeMessage(-1000)).find("unknown"), std::string::npos);
  EXPECT_NE(std::string(CvodeMessage(-1)).find("max_steps"), std::string::npos);
}

TEST(IntegratorOptions, RejectsBadTolerances) {
  IntegratorOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.rtol = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("rtol"), std::string::npos);
  FirstOrder p;
  EXPECT_THROW(Integrator(p, o), std::invalid_argument);
  o = {};
  o.atol = -1;
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.max_steps = 0;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(Integrator, FirstOrderMatchesTheExactSolution) {
  FirstOrder p(5.0);
  IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  Integrator in(p, o);
  in.Reset(0, Vec({1.0}));
  // u = 2 for 10 s, then -1 for 10 s (an input jump at 10 s).
  const double h = 0.01;
  RunScans(&in, h, 1000, [](int) { return Vec({2.0}); });
  const double x10 = 10.0 + (1.0 - 10.0) * std::exp(-2.0);
  EXPECT_NEAR(in.state()(0), x10, 1e-8);
  for (int k = 1000; k < 2000; ++k) ASSERT_TRUE(in.AdvanceTo((k + 1) * h, Vec({-1.0})).ok);
  const double x20 = -5.0 + (x10 + 5.0) * std::exp(-2.0);
  EXPECT_NEAR(in.time(), 20.0, 1e-12);
  EXPECT_NEAR(in.state()(0), x20, 1e-8);
}

TEST(Integrator, ErrorsAreStatusesNotExceptions) {
  FirstOrder p;
  Integrator in(p, {});
  auto st = in.AdvanceTo(1, Vec({0.0}));
  EXPECT_FALSE(st.ok);
  EXPECT_NE(std::string(st.message).find("Reset"), std::string::npos);
  in.Reset(0, Vec({0.0}));
  st = in.AdvanceTo(1, Vec({0.0, 1.0}));
  EXPECT_FALSE(st.ok);
  EXPECT_NE(std::string(st.message).find("wrong size"), std::string::npos);
  in.Reset(2, Vec({0.0}));
  st = in.AdvanceTo(1, Vec({0.0}));
  EXPECT_FALSE(st.ok);
  EXPECT_NE(std::string(st.message).find("before"), std::string::npos);
  EXPECT_THROW(in.Reset(0, Vec({NAN})), std::invalid_argument);
  EXPECT_THROW(in.Reset(0, Vec({1.0, 2.0})), std::invalid_argument);

  // Too few steps allowed: CV_TOO_MUCH_WORK, reported with its message.
  IntegratorOptions o;
  o.max_steps = 2;
  Integrator tight(p, o);
  tight.Reset(0, Vec({0.0}));
  st = tight.AdvanceTo(1000, Vec({1.0}));
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.flag, -1);
  EXPECT_NE(std::string(st.message).find("CV_TOO_MUCH_WORK"), std::string::npos);
}

// Simulates the quadruple tank from grade A for 600 s with constant inputs, in scans of h.
Eigen::VectorXd QuadTankConstant(double h, IntegratorOptions o) {
  auto plant = MakePlant("quadtank");
  const Grade a = plant->SolveGrade(plant->grade_spec("A"));
  Integrator in(*plant, o);
  in.Reset(0, a.x);
  const Eigen::VectorXd u = a.u + Vec({0.4, -0.3});  // off the stationary point: levels move
  const int n = static_cast<int>(std::lround(600 / h));
  for (int k = 0; k < n; ++k) {
    auto st = in.AdvanceTo((k + 1) * h, u);
    EXPECT_TRUE(st.ok) << st.message;
  }
  return in.state();
}

TEST(Integrator, ConstantInputsResultDoesNotDependOnScanPeriod) {
  for (auto policy : {IntegratorOptions::InputChange::kReinitOnJump,
                      IntegratorOptions::InputChange::kReinit}) {
    IntegratorOptions o;
    o.input_change = policy;
    const Eigen::VectorXd one = QuadTankConstant(600, o);  // a single interval
    for (double h : {0.01, 0.1, 1.0, 7.5}) {
      const Eigen::VectorXd x = QuadTankConstant(h, o);
      EXPECT_LT((x - one).lpNorm<Eigen::Infinity>(), 1e-6) << "h = " << h;
    }
  }
}

// A piecewise-constant input sequence (new values every 10 ms, a jump every 50 s) from grade A.
struct Trajectory {
  Eigen::VectorXd x_end;
  double max_dev{0};
  IntegratorStats stats;
};

Trajectory QuadTankSequence(IntegratorOptions o, const std::vector<Eigen::VectorXd>* ref,
                            std::vector<Eigen::VectorXd>* record) {
  auto plant = MakePlant("quadtank");
  const Grade a = plant->SolveGrade(plant->grade_spec("A"));
  Integrator in(*plant, o);
  in.Reset(0, a.x);
  Trajectory tr;
  const double h = 0.01;
  Eigen::VectorXd u(2);
  for (int k = 0; k < 30000; ++k) {
    const double t = k * h;
    const double jump = (static_cast<int>(t / 50) % 2 == 0) ? 0.3 : -0.2;
    u(0) = a.u(0) + jump + 0.05 * std::sin(0.1 * t);
    u(1) = a.u(1) - jump + 0.05 * std::cos(0.13 * t);
    auto st = in.AdvanceTo((k + 1) * h, u);
    EXPECT_TRUE(st.ok) << st.message;
    if (record != nullptr && k % 100 == 99) record->push_back(in.state());
    if (ref != nullptr && k % 100 == 99)
      tr.max_dev = std::max(tr.max_dev,
                            (in.state() - (*ref)[static_cast<std::size_t>(k / 100)]).lpNorm<Eigen::Infinity>());
  }
  tr.x_end = in.state();
  tr.stats = in.stats();
  return tr;
}

TEST(Integrator, DefaultTolerancesAgreeWithATightReference) {
  IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-12;
  tight.input_change = IntegratorOptions::InputChange::kReinit;
  std::vector<Eigen::VectorXd> ref;
  QuadTankSequence(tight, nullptr, &ref);
  ASSERT_EQ(ref.size(), 300u);

  // The documented accuracy (docs/plants.md "Tolerances"): with the default options, within
  // 1e-4 cm of the reference over 300 s of inputs changing every 10 ms (measured: 3e-5 cm with
  // u as a parameter, 8e-5 cm with a re-init at every change), with either policy.
  for (auto policy : {IntegratorOptions::InputChange::kReinitOnJump,
                      IntegratorOptions::InputChange::kReinit}) {
    IntegratorOptions o;
    o.input_change = policy;
    const Trajectory tr = QuadTankSequence(o, &ref, nullptr);
    EXPECT_LT(tr.max_dev, 1e-4) << "policy " << static_cast<int>(policy);
    EXPECT_GT(tr.max_dev, 1e-9);  // not secretly as tight as the reference
    RecordProperty(policy == IntegratorOptions::InputChange::kReinit ? "dev_reinit" : "dev_jump",
                   std::to_string(tr.max_dev));
  }
  // Tighter tolerances buy accuracy: 1e-10 is within 5e-6 cm.
  IntegratorOptions tighter;
  tighter.rtol = 1e-10;
  tighter.atol = 1e-10;
  EXPECT_LT(QuadTankSequence(tighter, &ref, nullptr).max_dev, 5e-6);
}

TEST(Integrator, HoldPromiseAndBrokenPromisesStayAccurate) {
  // Inputs that change only every 10th scan of 10 ms (a DCS executing every 100 ms). With the
  // promise (hold_until = the next change), CVODE stops only at the changes; without it, it
  // steps freely between changes and re-inits at each one. Both agree with a tight reference.
  auto plant = MakePlant("quadtank");
  const Grade a = plant->SolveGrade(plant->grade_spec("A"));
  auto run = [&](IntegratorOptions o, bool promise, int break_every) {
    Integrator in(*plant, o);
    in.Reset(0, a.x);
    Eigen::VectorXd u = a.u;
    for (int k = 0; k < 20000; ++k) {
      const double t = k * 0.01;
      if (k % 10 == 0 || (break_every > 0 && k % break_every == 0)) {
        u(0) = a.u(0) + 0.3 * std::sin(0.05 * t);
        u(1) = a.u(1) + 0.3 * std::cos(0.07 * t) + (break_every > 0 ? 1e-9 * k : 0.0);
      }
      const double hold = promise ? (k / 10 + 1) * 0.1 : 0;
      auto st = in.AdvanceTo((k + 1) * 0.01, u, hold);
      EXPECT_TRUE(st.ok) << st.message;
    }
    return std::make_pair(Eigen::VectorXd(in.state()), in.stats());
  };
  IntegratorOptions tight;
  tight.rtol = tight.atol = 1e-12;
  tight.input_change = IntegratorOptions::InputChange::kReinit;
  const Eigen::VectorXd ref = run(tight, false, 0).first;
  IntegratorOptions param;
  param.input_change = IntegratorOptions::InputChange::kReinitOnJump;
  const auto [x_no, s_no] = run(param, false, 0);
  const auto [x_yes, s_yes] = run(param, true, 0);
  const auto [x_re, s_re] = run({}, true, 0);  // the default: re-init at each change
  EXPECT_LT((x_re - ref).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_GE(s_re.reinits, 2000);
  EXPECT_LT((x_no - ref).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_LT((x_yes - ref).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_LT(s_yes.reinits, 20);  // u as a parameter: no re-init at these small changes
  EXPECT_GE(s_no.reinits, 2000);  // CVODE ran ahead: every change re-inits
  // A broken promise (u changes before the promised time) re-inits and stays accurate.
  const Eigen::VectorXd ref_broken = run(tight, false, 7).first;
  const auto [x_broken, s_broken] = run(param, true, 7);
  EXPECT_LT((x_broken - ref_broken).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_GT(s_broken.reinits, 1000);
}

TEST(Integrator, TreatingInputsAsParametersReinitsOnlyOnJumps) {
  IntegratorOptions o;
  o.input_change = IntegratorOptions::InputChange::kReinitOnJump;
  const Trajectory jump = QuadTankSequence(o, nullptr, nullptr);
  o.input_change = IntegratorOptions::InputChange::kReinit;
  const Trajectory always = QuadTankSequence(o, nullptr, nullptr);
  // 30000 scans, every one with new inputs; 6 jumps of 0.5 V (> 1 % of 10 V) in 300 s.
  EXPECT_GE(always.stats.reinits, 30000);
  EXPECT_LE(jump.stats.reinits, 10);
  EXPECT_LT((jump.x_end - always.x_end).lpNorm<Eigen::Infinity>(), 1e-4);
}

TEST(Integrator, StateIsHeldExactlyAtItsLimitsAndReleased) {
  Bucket p;
  Integrator in(p, {});
  in.Reset(0, Vec({10.0, 0.0}));
  // Filling at 1 cm/s: reaches 20 at t = 10 and holds; the free state goes on.
  ASSERT_TRUE(in.AdvanceTo(15, Vec({1.0})).ok);
  EXPECT_EQ(in.state()(0), 20.0);
  EXPECT_EQ(in.held(0), 1);
  EXPECT_NEAR(in.state()(1), 15.0, 1e-9);
  EXPECT_EQ(in.stats().limit_events, 1);
  // Draining at 2 cm/s from 15 s: released at once (the inputs changed), empty at t = 25.
  ASSERT_TRUE(in.AdvanceTo(24, Vec({-2.0})).ok);
  EXPECT_EQ(in.held(0), 0);
  EXPECT_NEAR(in.state()(0), 2.0, 1e-8);
  ASSERT_TRUE(in.AdvanceTo(40, Vec({-2.0})).ok);
  EXPECT_EQ(in.state()(0), 0.0);
  EXPECT_EQ(in.held(0), -1);
  EXPECT_NEAR(in.state()(1), 15.0 - 50.0, 1e-8);
  // A state beyond its limit at Reset is clamped.
  in.Reset(0, Vec({25.0, 0.0}));
  EXPECT_EQ(in.state()(0), 20.0);
  ASSERT_TRUE(in.AdvanceTo(1, Vec({0.5})).ok);
  EXPECT_EQ(in.state()(0), 20.0);
  EXPECT_EQ(in.held(0), 1);
}

TEST(Integrator, ReachingTheLimitIsLocatedInTimeNotAtTheScan) {
  // With scans of 3 s the level reaches 20 at t = 10, inside the scan [9, 12]; the free state
  // is unaffected, and the held state is exact at 12.
  Bucket p;
  Integrator in(p, {});
  in.Reset(0, Vec({10.0, 0.0}));
  for (int k = 1; k <= 4; ++k) ASSERT_TRUE(in.AdvanceTo(3.0 * k, Vec({1.0})).ok);
  EXPECT_EQ(in.state()(0), 20.0);
  // Drain from t = 12 with -1: at t = 15 the level is 17 (released at 12, not at 10 + scans).
  ASSERT_TRUE(in.AdvanceTo(15, Vec({-1.0})).ok);
  EXPECT_NEAR(in.state()(0), 17.0, 1e-9);
}

TEST(Integrator, QuadTankLevelsStayWithinTheirLimitsUnderAnyInputs) {
  auto plant = MakePlant("quadtank");
  const Grade a = plant->SolveGrade(plant->grade_spec("A"));
  Integrator in(*plant, {});
  in.Reset(0, a.x);
  // Pumps at 10 V for an hour: every tank fills to 20 cm and holds there.
  const double h = 0.5;
  double t = 0;
  for (int k = 0; k < 7200; ++k) {
    t += h;
    ASSERT_TRUE(in.AdvanceTo(t, Vec({10.0, 10.0})).ok);
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(in.state()(i), 0.0);
      ASSERT_LE(in.state()(i), 20.0);
    }
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(in.state()(i), 20.0) << "x" << i + 1;
    EXPECT_EQ(in.held(i), 1);
  }
  // Pumps off until the tanks are empty.
  for (int k = 0; k < 7200; ++k) {
    t += h;
    ASSERT_TRUE(in.AdvanceTo(t, Vec({0.0, 0.0})).ok);
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(in.state()(i), 0.0);
      ASSERT_LE(in.state()(i), 20.0);
    }
  }
  for (int i = 0; i < 4; ++i) EXPECT_LT(in.state()(i), 1e-6) << "x" << i + 1;

  // Random inputs within the pump range, random scan lengths.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> volts(0, 10), len(0.001, 20);
  for (int k = 0; k < 3000; ++k) {
    t += len(rng);
    auto st = in.AdvanceTo(t, Vec({volts(rng), volts(rng)}));
    ASSERT_TRUE(st.ok) << st.message;
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(in.state()(i), 0.0);
      ASSERT_LE(in.state()(i), 20.0);
    }
  }
}

TEST(Integrator, UsesTheExactJacobian) {
  auto plant = MakePlant("quadtank");
  const Grade a = plant->SolveGrade(plant->grade_spec("A"));
  Integrator in(*plant, {});
  in.Reset(0, a.x);
  ASSERT_TRUE(in.AdvanceTo(100, a.u + Vec({0.5, 0.5})).ok);
  EXPECT_GT(in.stats().jac_evals, 0);
  // A finite-difference Jacobian would cost num_states extra f evaluations per Jacobian; CVODE
  // counts those in rhs_evals only for its own difference quotients, which are not used.
  EXPECT_LT(in.stats().rhs_evals, 4 * in.stats().steps + 50);
}

TEST(Integrator, OffsetActsAsAConstantExtraDerivative) {
  FirstOrder p(5.0);
  IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  Integrator in(p, o);
  in.Reset(0, Vec({0.0}));
  in.set_offset(Vec({1.0}));  // same as u = 1
  ASSERT_TRUE(in.AdvanceTo(5, Vec({0.0})).ok);
  EXPECT_NEAR(in.state()(0), 5.0 * (1 - std::exp(-1.0)), 1e-8);
  EXPECT_THROW(in.set_offset(Vec({1.0, 2.0})), std::invalid_argument);
}

}  // namespace
}  // namespace gradeflow::plants

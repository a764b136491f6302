// Tests of plants/simulator.h: the tag table surface, the order of a base scan, limits and
// their alarms, disturbances, noise and scan-period independence.

#include "plants/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "plants/registry.h"

namespace gradeflow::plants {
namespace {

DcsConfig QuadTankDcs() {
  DcsConfig c;
  std::vector<std::string> errors;
  EXPECT_TRUE(FindDcsConfig("quadtank", &c, &errors));
  return c;
}

struct Rig {
  std::unique_ptr<Plant> plant = MakePlant("quadtank");
  tags::TagTable table;
  std::unique_ptr<Simulator> sim;
  Grade a = plant->SolveGrade(plant->grade_spec("A"));

  explicit Rig(SimulatorOptions so = {}, DcsConfig dcs = QuadTankDcs()) {
    so.integrator = dcs.integrator;
    sim = std::make_unique<Simulator>(*plant, dcs, so, &table);
    sim->Start(0, a);
  }
  std::size_t tag(const std::string& n) const {
    auto i = table.Find(n);
    EXPECT_TRUE(i.has_value()) << n;
    return i.value_or(0);
  }
  double value(const std::string& n) const { return table.value(tag(n)); }
  void set(const std::string& n, double v) { table.Write(tag(n), v, sim->time(), "test"); }
  void RunTo(double t, double h = 0.01, const std::function<void()>& each = nullptr) {
    const int n = static_cast<int>(std::lround((t - sim->time()) / h));
    const double t0 = sim->time();
    for (int k = 1; k <= n; ++k) {
      const auto st = sim->Step(t0 + k * h);
      ASSERT_TRUE(st.ok) << st.message;
      if (each) each();
    }
  }
  // Both loops to manual, outputs as given (u1 = out of LC2, u2 = out of LC1).
  void Manual(double u1, double u2) {
    set("LC1.mode", 0);
    set("LC2.mode", 0);
    set("LC1.out", u2);
    set("LC2.out", u1);
  }
};

TEST(Simulator, DeclaresTheDocumentedTags) {
  Rig r;
  struct Expect {
    const char* name;
    const char* unit;
    ValueType type;
  };
  const Expect expected[] = {
      {"x1", "cm", ValueType::kReal},   {"x2", "cm", ValueType::kReal},
      {"x3", "cm", ValueType::kReal},   {"x4", "cm", ValueType::kReal},
      {"u1", "V", ValueType::kReal},    {"u2", "V", ValueType::kReal},
      {"y1", "V", ValueType::kReal},    {"y2", "V", ValueType::kReal},
      {"x1_overflow", "", ValueType::kBool}, {"x4_overflow", "", ValueType::kBool},
      {"LC1.sp", "cm", ValueType::kReal}, {"LC1.pv", "cm", ValueType::kReal},
      {"LC1.ff", "V", ValueType::kReal},  {"LC1.out", "V", ValueType::kReal},
      {"LC1.mode", "", ValueType::kInt},  {"LC1.alarm", "", ValueType::kBool},
      {"LC2.sp", "cm", ValueType::kReal}, {"LC2.out", "V", ValueType::kReal},
  };
  for (const Expect& e : expected) {
    const auto& info = r.table.info(r.tag(e.name));
    EXPECT_EQ(info.unit, e.unit) << e.name;
    EXPECT_EQ(info.type, e.type) << e.name;
    EXPECT_FALSE(info.description.empty()) << e.name;
  }
  EXPECT_EQ(r.table.size(), 4u + 2 + 2 + 4 + 2 * 6);
  EXPECT_EQ(*r.table.info(r.tag("x1")).max, 20.0);
  EXPECT_EQ(*r.table.info(r.tag("u2")).min, 0.0);
  // At the start: the grade, the loops at rest on it.
  EXPECT_DOUBLE_EQ(r.value("x1"), r.a.x(0));
  EXPECT_DOUBLE_EQ(r.value("LC1.sp"), r.a.x(0));
  EXPECT_DOUBLE_EQ(r.value("LC1.ff"), r.a.u(1));
  EXPECT_DOUBLE_EQ(r.value("LC2.ff"), r.a.u(0));
  EXPECT_EQ(r.value("LC1.mode"), 1);
  // A table that has the names already is refused.
  EXPECT_THROW(Simulator(*r.plant, QuadTankDcs(), {}, &r.table), std::invalid_argument);
}

TEST(Simulator, ScanOrderIsControlThenPlantThenMeasurements) {
  Rig r;
  r.set("LC1.ff", r.a.u(1) + 1.0);  // as a chart would, before the DCS runs
  r.sim->Control();
  // The loop read the new feedforward in this scan and the pump applies it ...
  EXPECT_NEAR(r.value("u2"), r.a.u(1) + 1.0, 1e-12);
  EXPECT_EQ(r.table.timestamp(r.tag("u2")), 0.0);
  // ... but the levels are those measured at the scan.
  EXPECT_DOUBLE_EQ(r.value("x3"), r.a.x(2));
  ASSERT_TRUE(r.sim->Advance(0.01).ok);
  EXPECT_GT(r.value("x3"), r.a.x(2));
  EXPECT_EQ(r.table.timestamp(r.tag("x3")), 0.01);
  EXPECT_EQ(r.table.owner(r.tag("x3")), "plant");
  EXPECT_FALSE(r.sim->Advance(0.01).ok);  // not after the present time
}

TEST(Simulator, ConstantInputsDoNotDependOnTheScanPeriod) {
  auto final_state = [](double h, double tol) {
    DcsConfig dcs = QuadTankDcs();
    if (tol > 0) dcs.integrator.rtol = dcs.integrator.atol = tol;
    Rig r({}, dcs);
    r.Manual(3.3, 2.1);
    r.RunTo(600, h);
    return Eigen::VectorXd(r.sim->state());
  };
  // Base scans up to the DCS period (0.1 s), with the tolerances of quadtank.json: CVODE takes
  // the same steps whatever the scan, so the results agree far below 1e-6 cm.
  const Eigen::VectorXd ref = final_state(0.01, 0);
  EXPECT_GT(std::abs(ref(0) - 7.0), 0.1);  // it moved
  for (double h : {0.02, 0.05, 0.1}) {
    EXPECT_LT((final_state(h, 0) - ref).lpNorm<Eigen::Infinity>(), 1e-6) << "h = " << h;
  }
  // Scans longer than the DCS period stop CVODE at different times (the DCS executes at every
  // scan); agreement to 1e-6 then needs the tolerance to be below it (docs/plants.md).
  const Eigen::VectorXd tight = final_state(0.01, 1e-8);
  for (double h : {0.5, 1.0, 3.0}) {
    EXPECT_LT((final_state(h, 1e-8) - tight).lpNorm<Eigen::Infinity>(), 1e-6) << "h = " << h;
  }
}

TEST(Simulator, LevelsStayWithinLimitsAndTheOverflowAlarmIsRaised) {
  Rig r;
  r.Manual(10, 10);  // both pumps at 10 V for an hour
  bool in_bounds = true;
  auto check = [&] {
    for (const char* x : {"x1", "x2", "x3", "x4"})
      in_bounds &= r.value(x) >= 0 && r.value(x) <= 20;
  };
  r.RunTo(3600, 0.01, check);
  EXPECT_TRUE(in_bounds);
  for (const char* x : {"x1", "x2", "x3", "x4"}) {
    EXPECT_EQ(r.value(x), 20.0) << x;
    EXPECT_EQ(r.value(std::string(x) + "_overflow"), 1) << x;
  }
  r.Manual(0, 0);  // pumps off until the tanks are empty
  r.RunTo(3600 + 7200, 0.01, check);
  EXPECT_TRUE(in_bounds);
  for (const char* x : {"x1", "x2", "x3", "x4"}) {
    EXPECT_LT(r.value(x), 1e-3) << x;
    EXPECT_GE(r.value(x), 0.0) << x;
    EXPECT_EQ(r.value(std::string(x) + "_overflow"), 0) << x;
  }
  // Pumps saturate: a manual output of 12 V is applied as 10 V.
  r.Manual(12, -3);
  r.RunTo(3600 + 7200 + 1);
  EXPECT_EQ(r.value("u1"), 10.0);
  EXPECT_EQ(r.value("u2"), 0.0);
}

TEST(Simulator, StateStepDisturbanceHappensAtItsExactTime) {
  // x3 jumps by +2 cm at t = 100.005 (between two scans of 10 ms, and inside one of 100 ms).
  auto run = [](double h) {
    SimulatorOptions so;
    so.disturbances.push_back(ParseDisturbance("x3:step:100.005:+2"));
    Rig r(so);
    r.Manual(r.a.u(0), r.a.u(1));
    r.RunTo(120, h);
    return Eigen::VectorXd(r.sim->state());
  };
  const Eigen::VectorXd fine = run(0.01), coarse = run(0.1);
  EXPECT_GT(fine(2), 3.17 + 1.0);  // it happened (x3 rose, and decays back with T3 = 32 s)
  EXPECT_LT((fine - coarse).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST(Simulator, StateRampDisturbanceIsAnExtraFlow) {
  SimulatorOptions so;
  so.disturbances.push_back(ParseDisturbance("x4:ramp:10:-0.05:20"));  // a leak for 20 s
  Rig r(so);
  r.Manual(r.a.u(0), r.a.u(1));
  r.RunTo(10);
  const double before = r.sim->state()(3);
  r.RunTo(30);
  // 20 s at -0.05 cm/s, partly compensated by the smaller outflow: about -1 cm.
  EXPECT_LT(r.sim->state()(3), before - 0.8);
  EXPECT_GT(r.sim->state()(3), before - 1.0);
  const double after = r.sim->state()(3);
  r.RunTo(1000);
  EXPECT_NEAR(r.sim->state()(3), r.a.x(3), 1e-3);  // the leak stopped: back to the grade
  (void)after;
}

TEST(Simulator, InputRampDisturbanceIsAddedAndSaturates) {
  SimulatorOptions so;
  so.disturbances.push_back(ParseDisturbance("u1:ramp:1:+1:5"));  // +1 V/s for 5 s, then holds
  Rig r(so);
  r.Manual(6, r.a.u(1));
  r.RunTo(3);
  EXPECT_NEAR(r.value("u1"), 6 + (2.99 - 1), 1e-9);  // sampled at the scan at 2.99 s
  r.RunTo(10);
  EXPECT_EQ(r.value("u1"), 10.0);  // 6 + 5 = 11 V: saturated
}

TEST(Simulator, DisturbanceSyntax) {
  Disturbance d = ParseDisturbance("u1:step:100:+0.2");
  EXPECT_EQ(d.target, "u1");
  EXPECT_EQ(d.kind, Disturbance::Kind::kStep);
  EXPECT_EQ(d.time, 100);
  EXPECT_EQ(d.amount, 0.2);
  d = ParseDisturbance("x3:ramp:50:-0.01:60");
  EXPECT_EQ(d.kind, Disturbance::Kind::kRamp);
  EXPECT_EQ(d.amount, -0.01);
  EXPECT_EQ(d.duration, 60);
  EXPECT_EQ(ToString(d), "x3:ramp:50:-0.01:60");
  for (const char* bad : {"u1:step:100", "u1:jump:1:2", "u1:step:-1:2", "u1:step:1:x",
                          "u1:step:1:2:3", ":step:1:2", "u1:ramp:1:2:0"}) {
    EXPECT_THROW(ParseDisturbance(bad), std::invalid_argument) << bad;
  }
  try {
    ParseDisturbance("u1:jump:1:2");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TARGET:step:TIME:AMOUNT"), std::string::npos);
  }
  SimulatorOptions so;
  so.disturbances.push_back(ParseDisturbance("q9:step:1:1"));
  auto plant = MakePlant("quadtank");
  tags::TagTable table;
  EXPECT_THROW(Simulator(*plant, QuadTankDcs(), so, &table), std::invalid_argument);
}

TEST(Simulator, NoiseIsSeededAndDoesNotTouchTheTrueState) {
  auto run = [](std::uint64_t seed, std::vector<double>* readings) {
    SimulatorOptions so;
    so.noise = {{"x1", 0.1}, {"y2", 0.05}};
    so.seed = seed;
    Rig r(so);
    r.Manual(r.a.u(0), r.a.u(1));  // open loop: the noise cannot reach the plant
    r.RunTo(100, 0.01, [&] { readings->push_back(r.value("x1")); });
    return Eigen::VectorXd(r.sim->state());
  };
  std::vector<double> a, b, c;
  const Eigen::VectorXd xa = run(42, &a), xb = run(42, &b);
  run(43, &c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_LT((xa - Eigen::VectorXd(Rig().a.x)).lpNorm<Eigen::Infinity>(), 1e-9);
  double mean = 0, var = 0;
  for (double v : a) mean += v;
  mean /= static_cast<double>(a.size());
  for (double v : a) var += (v - mean) * (v - mean);
  var /= static_cast<double>(a.size() - 1);
  EXPECT_NEAR(mean, 7.0, 0.01);
  EXPECT_NEAR(std::sqrt(var), 0.1, 0.005);

  SimulatorOptions bad;
  bad.noise = {{"u1", 0.1}};  // an input is not measured
  auto plant = MakePlant("quadtank");
  tags::TagTable table;
  EXPECT_THROW(Simulator(*plant, QuadTankDcs(), bad, &table), std::invalid_argument);
}

TEST(Simulator, ClosedLoopWithNoiseStaysNearTheGrade) {
  SimulatorOptions so;
  so.noise = {{"x1", 0.05}, {"x2", 0.05}};
  Rig r(so);
  double dev = 0;
  r.RunTo(1000, 0.01, [&] {
    dev = std::max(dev, std::abs(r.sim->state()(0) - 7.0) + std::abs(r.sim->state()(1) - 12.0));
  });
  EXPECT_LT(dev, 0.1);
  EXPECT_GT(dev, 1e-4);  // the noise did reach the pumps through the loops
}

TEST(Simulator, IntegrationFailureMarksTheMeasurementsBad) {
  IntegratorOptions io;
  io.max_steps = 1;
  DcsConfig dcs = QuadTankDcs();
  dcs.integrator = io;
  Rig r({}, dcs);
  r.Manual(10, 0);  // the levels move: more than one step is needed for 100 s
  const auto st = r.sim->Step(100);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(std::string(st.message).find("CV_TOO_MUCH_WORK"), std::string::npos);
  EXPECT_EQ(r.table.quality(r.tag("x1")), tags::Quality::kBad);
  EXPECT_FALSE(r.sim->Step(101).ok);  // needs a new Start
  r.sim->Start(100, r.a);
  EXPECT_EQ(r.table.quality(r.tag("x1")), tags::Quality::kGood);
}

}  // namespace
}  // namespace gradeflow::plants

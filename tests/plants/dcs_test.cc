// Tests of plants/dcs.h: the PID algorithm, the configuration files, and the loops of the
// quadruple tank closed through the tag table (pairing, disturbance rejection, bumpless
// transfer).

#include "plants/dcs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "plants/registry.h"
#include "plants/simulator.h"

namespace gradeflow::plants {
namespace {

bool Contains(const std::vector<std::string>& v, const std::string& part) {
  for (const auto& s : v)
    if (s.find(part) != std::string::npos) return true;
  return false;
}

LoopConfig Pi(double kp, double ti) {
  LoopConfig c;
  c.name = "L";
  c.kp = kp;
  c.ti = ti;
  return c;
}

TEST(PidStep, ProportionalPlusFeedforward) {
  LoopConfig c = Pi(2.0, 0);
  PidState s;
  PidInputs in{.sp = 5, .pv = 4, .ff = 1, .manual_out = 0, .mode = LoopMode::kAuto, .h = 0.1};
  const PidOutputs o = PidStep(c, 0, 10, in, &s);
  EXPECT_DOUBLE_EQ(o.out, 1 + 2.0 * (5 - 4));
  EXPECT_FALSE(o.saturated);
  EXPECT_DOUBLE_EQ(s.integral, 0);  // no integral action
}

TEST(PidStep, IntegralActionAccumulatesTheError) {
  LoopConfig c = Pi(0.5, 10);
  PidState s;
  PidInputs in{.sp = 1, .pv = 0, .ff = 0, .manual_out = 0, .mode = LoopMode::kAuto, .h = 0.1};
  PidStep(c, -100, 100, in, &s);  // the first execution has h = 0: no integration yet
  double out = 0;
  for (int k = 0; k < 100; ++k) out = PidStep(c, -100, 100, in, &s).out;
  // After 10 s with e = 1: I = kp·t/ti = 0.5 (forward Euler, 100 steps of 0.1 s; the last one
  // is added after its output), so out = P + I = 0.5 + 0.495.
  EXPECT_NEAR(out, 0.5 + 0.5 * 9.9 / 10, 1e-12);
  EXPECT_NEAR(s.integral, 0.5, 1e-12);
}

TEST(PidStep, AntiWindupRecoversQuicklyFromSaturation) {
  LoopConfig c = Pi(1.0, 10);
  PidState with, without;
  LoopConfig no_aw = c;
  no_aw.tt = 1e12;  // effectively no back-calculation
  PidInputs in{.sp = 10, .pv = 0, .ff = 0, .manual_out = 0, .mode = LoopMode::kAuto, .h = 0.1};
  for (int k = 0; k < 1000; ++k) {  // 100 s saturated at 1
    PidStep(c, 0, 1, in, &with);
    PidStep(no_aw, 0, 1, in, &without);
  }
  EXPECT_LT(with.integral, 2.0);       // held near the limit by tracking
  EXPECT_GT(without.integral, 50.0);   // wound up
  in.pv = 10.5;                         // the error reverses
  EXPECT_LT(PidStep(c, 0, 1, in, &with).out, 1.0);     // leaves the limit at once
  EXPECT_EQ(PidStep(no_aw, 0, 1, in, &without).out, 1.0);  // stuck at the limit
}

TEST(PidStep, ManualToAutoIsBumpless) {
  LoopConfig c = Pi(0.7, 30);
  c.td = 5;
  PidState s;
  PidInputs in{.sp = 3, .pv = 2.5, .ff = 1.2, .manual_out = 4.0, .mode = LoopMode::kManual, .h = 0.1};
  for (int k = 0; k < 50; ++k) EXPECT_DOUBLE_EQ(PidStep(c, 0, 10, in, &s).out, 4.0);
  in.mode = LoopMode::kAuto;
  EXPECT_NEAR(PidStep(c, 0, 10, in, &s).out, 4.0, 1e-12);
  // Manual output outside the limits is clamped.
  in.mode = LoopMode::kManual;
  in.manual_out = 12;
  EXPECT_EQ(PidStep(c, 0, 10, in, &s).out, 10.0);
}

TEST(PidStep, DerivativeActsOnTheMeasurementThroughAFilter) {
  LoopConfig c = Pi(1.0, 0);
  c.td = 2;
  c.n = 10;
  PidState s;
  PidInputs in{.sp = 0, .pv = 0, .ff = 0, .manual_out = 0, .mode = LoopMode::kAuto, .h = 0.1};
  PidStep(c, -100, 100, in, &s);
  in.pv = 1;  // a step in pv: the derivative kick is limited by the filter
  const double a = 2.0 / (2.0 + 10 * 0.1);
  const PidOutputs o = PidStep(c, -100, 100, in, &s);
  EXPECT_NEAR(o.out, -1.0 - 1.0 * 10 * a * 1.0, 1e-12);
  // A setpoint step does not kick (derivative on pv only).
  PidState s2;
  in = {.sp = 0, .pv = 0, .ff = 0, .manual_out = 0, .mode = LoopMode::kAuto, .h = 0.1};
  PidStep(c, -100, 100, in, &s2);
  in.sp = 1;
  EXPECT_NEAR(PidStep(c, -100, 100, in, &s2).out, 1.0, 1e-12);
}

TEST(DcsConfig, BuiltinConfigurationsParseAndFitTheirPlant) {
  const auto names = BuiltinDcsConfigNames();
  ASSERT_FALSE(names.empty());
  EXPECT_NE(std::find(names.begin(), names.end(), "quadtank"), names.end());
  for (const auto& n : names) {
    DcsConfig c;
    std::vector<std::string> errors;
    ASSERT_TRUE(FindDcsConfig(n, &c, &errors)) << n << ": " << (errors.empty() ? "" : errors[0]);
    EXPECT_EQ(c.name, n);
    auto plant = MakePlant(c.plant, c.plant_config);
    EXPECT_TRUE(CheckDcsConfig(c, *plant, &errors)) << n << ": " << (errors.empty() ? "" : errors[0]);
  }
}

TEST(DcsConfig, QuadTankUsesTheCrossedPairing) {
  DcsConfig c;
  std::vector<std::string> errors;
  ASSERT_TRUE(FindDcsConfig("quadtank", &c, &errors));
  ASSERT_EQ(c.loops.size(), 2u);
  EXPECT_EQ(c.loops[0].pv, "x1");
  EXPECT_EQ(c.loops[0].output, "u2");
  EXPECT_EQ(c.loops[1].pv, "x2");
  EXPECT_EQ(c.loops[1].output, "u1");
  // The reason: the relative gain of the straight pairing is negative at gamma1, gamma2 < 0.5.
  auto plant = MakePlant("quadtank");
  const double g1 = plant->parameter("gamma1"), g2 = plant->parameter("gamma2");
  const double lambda11 = g1 * g2 / (g1 * g2 - (1 - g1) * (1 - g2));
  EXPECT_NEAR(lambda11, -0.225, 1e-12);
}

TEST(DcsConfig, ReportsEveryProblemWithTheFile) {
  DcsConfig c;
  std::vector<std::string> errors;
  EXPECT_FALSE(ParseDcsConfig("{", "bad.json", &c, &errors));
  EXPECT_TRUE(Contains(errors, "bad.json: invalid JSON"));
  errors.clear();
  EXPECT_FALSE(ParseDcsConfig(R"({"plant": "quadtank", "loops": [{"name": "LC1", "pv": "x1",
      "output": "u2", "kp": "fast", "mode": "cascade", "gain": 1}], "speed": 2})",
                              "c.json", &c, &errors));
  EXPECT_TRUE(Contains(errors, "c.json: loops[0]: \"kp\" must be a number"));
  EXPECT_TRUE(Contains(errors, "\"mode\" must be \"auto\" or \"manual\""));
  EXPECT_TRUE(Contains(errors, "loops[0]: unknown key \"gain\""));
  EXPECT_TRUE(Contains(errors, "c.json: unknown key \"speed\""));
  errors.clear();
  EXPECT_FALSE(ParseDcsConfig(R"({"loops": [{"name": "LC1"}]})", "m.json", &c, &errors));
  EXPECT_TRUE(Contains(errors, "m.json: missing \"plant\""));
  EXPECT_TRUE(Contains(errors, "loops[0]: missing \"pv\""));
  errors.clear();
  EXPECT_FALSE(FindDcsConfig("no-such-config", &c, &errors));
  EXPECT_TRUE(Contains(errors, "unknown DCS configuration 'no-such-config'"));
  EXPECT_TRUE(Contains(errors, "quadtank"));
}

TEST(DcsConfig, CheckNamesWhatDoesNotFitThePlant) {
  auto plant = MakePlant("quadtank");
  DcsConfig c;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseDcsConfig(R"({"plant": "quadtank", "loops": [
      {"name": "LC1", "pv": "x9", "output": "u2"},
      {"name": "LC2", "pv": "x2", "output": "u2"},
      {"name": "LC2", "pv": "x2", "output": "u7", "out_max": 12},
      {"name": "1bad", "pv": "y1", "output": "u1", "ti": -1}]})",
                             "c.json", &c, &errors));
  EXPECT_FALSE(CheckDcsConfig(c, *plant, &errors));
  EXPECT_TRUE(Contains(errors, "pv 'x9' is not a state or output"));
  EXPECT_TRUE(Contains(errors, "input 'u2' is already driven by loop 'LC1'"));
  EXPECT_TRUE(Contains(errors, "loop 'LC2': duplicate loop name"));
  EXPECT_TRUE(Contains(errors, "output 'u7' is not an input"));
  EXPECT_TRUE(Contains(errors, "'1bad': the name must be an identifier"));
  EXPECT_TRUE(Contains(errors, "ti, td and tt must be >= 0"));
  tags::TagTable table;
  EXPECT_THROW(Dcs(c, *plant, &table), std::invalid_argument);
}

// ---- Closed loop on the quadruple tank ------------------------------------------------------

struct Rig {
  std::unique_ptr<Plant> plant;
  DcsConfig dcs;
  tags::TagTable table;
  std::unique_ptr<Simulator> sim;
  Grade a;

  explicit Rig(const std::string& config, SimulatorOptions so = {},
               const std::vector<ParameterScaling>& mismatch = {}) {
    std::vector<std::string> errors;
    EXPECT_TRUE(FindDcsConfig(config, &dcs, &errors));
    so.integrator = dcs.integrator;
    plant = MakePlant("quadtank", "", mismatch);
    a = MakePlant("quadtank")->SolveGrade(plant->grade_spec("A"));  // the nominal grade
    sim = std::make_unique<Simulator>(*plant, dcs, so, &table);
    sim->Start(0, a);
  }
  std::size_t tag(const std::string& n) const { return *table.Find(n); }
  double value(const std::string& n) const { return table.value(tag(n)); }
  void set(const std::string& n, double v) { table.Write(tag(n), v, sim->time(), "test"); }
  // Runs base scans of 10 ms until t; `each` is called after every scan.
  void RunTo(double t, const std::function<void()>& each = nullptr) {
    while (sim->time() < t - 1e-9) {
      const auto st = sim->Step(sim->time() + 0.01);
      ASSERT_TRUE(st.ok) << st.message;
      if (each) each();
    }
  }
};

TEST(QuadTankDcs, HoldsGradeAWithBothLoopsInAuto) {
  Rig r("quadtank");
  double dev = 0;
  r.RunTo(600, [&] { dev = std::max(dev, (r.sim->state() - r.a.x).lpNorm<Eigen::Infinity>()); });
  EXPECT_LT(dev, 1e-6);
  EXPECT_NEAR(r.value("LC1.out"), r.a.u(1), 1e-6);  // LC1 drives u2
  EXPECT_NEAR(r.value("LC2.out"), r.a.u(0), 1e-6);
}

TEST(QuadTankDcs, LoopRejectsAStepDisturbanceOnItsInputWithZeroSteadyStateError) {
  SimulatorOptions so;
  so.disturbances.push_back(ParseDisturbance("u2:step:50:+0.3"));   // LC1's input
  so.disturbances.push_back(ParseDisturbance("u1:step:1500:-0.2"));  // LC2's input
  Rig r("quadtank", so);
  double peak1 = 0;
  r.RunTo(1500, [&] { peak1 = std::max(peak1, std::abs(r.sim->state()(0) - 7.0)); });
  EXPECT_GT(peak1, 0.05);  // the disturbance did move x1
  EXPECT_NEAR(r.sim->state()(0), 7.0, 1e-3);
  EXPECT_NEAR(r.sim->state()(1), 12.0, 1e-3);
  // The loop output moved to cancel it: the pump sees out + 0.3 = its grade value.
  EXPECT_NEAR(r.value("LC1.out") + 0.3, r.a.u(1), 2e-3);
  r.RunTo(3500);
  EXPECT_NEAR(r.sim->state()(0), 7.0, 1e-3);
  EXPECT_NEAR(r.sim->state()(1), 12.0, 1e-3);
  EXPECT_NEAR(r.value("LC2.out") - 0.2, r.a.u(0), 2e-3);
}

TEST(QuadTankDcs, RejectsModelMismatch) {
  // The true plant's outlets are 5 % larger than the model's: the feedforward of grade A is
  // wrong, the integral action removes the error.
  Rig r("quadtank", {}, {{"a1", 1.05}, {"a2", 1.05}});
  r.RunTo(3000);
  EXPECT_NEAR(r.sim->state()(0), 7.0, 1e-3);
  EXPECT_NEAR(r.sim->state()(1), 12.0, 1e-3);
  EXPECT_GT(std::abs(r.value("LC1.out") - r.a.u(1)), 0.01);  // the DCS had to correct
}

TEST(QuadTankDcs, AutoManualAutoCausesNoBump) {
  Rig r("quadtank");
  r.set("LC1.sp", 7.5);  // the levels are moving, so that a bump would show
  r.RunTo(20);           // past the proportional kick of the setpoint step
  double max_step = 0, prev = r.value("LC1.out");
  int scan = 0;
  r.RunTo(400, [&] {
    ++scan;
    const double out = r.value("LC1.out");
    if (scan != 18000) max_step = std::max(max_step, std::abs(out - prev));
    if (scan == 8000) r.set("LC1.mode", 0);                // t = 100: to manual; out holds
    if (scan == 18000) r.set("LC1.out", out + 0.1);        // t = 200: the operator moves it
    if (scan == 23000) r.set("LC1.mode", 1);               // t = 250: back to auto
    prev = r.value("LC1.out");
  });
  // In automatic operation the output moves by a few mV per 100 ms execution; the switches to
  // manual and back add nothing beyond that.
  EXPECT_LT(max_step, 0.005);
  EXPECT_EQ(r.value("LC1.mode"), 1);
}

TEST(QuadTankDcs, ManualOutputIsAppliedAndHeld) {
  Rig r("quadtank");
  r.set("LC2.mode", 0);
  r.set("LC2.out", 3.5);
  r.RunTo(1);
  EXPECT_DOUBLE_EQ(r.sim->inputs()(0), 3.5);  // LC2 drives u1
  EXPECT_DOUBLE_EQ(r.value("u1"), 3.5);
  r.set("LC2.out", 15);  // beyond the limit: clamped
  r.RunTo(2);
  EXPECT_DOUBLE_EQ(r.sim->inputs()(0), 10.0);
  EXPECT_DOUBLE_EQ(r.value("LC2.out"), 10.0);
}

// Runs a setpoint step (x1 +0.5 cm, x2 +0.5 cm) from grade A with the loops in the given modes
// for 3000 s; returns the largest deviation of the auto-mode levels from their setpoints over
// the last 500 s, and whether the levels reached a limit.
struct StepResult {
  double final_error{0};
  bool hit_limit{false};
};
StepResult SetpointStep(const std::string& config, bool lc1_auto, bool lc2_auto) {
  Rig r(config);
  r.set("LC1.mode", lc1_auto ? 1 : 0);
  r.set("LC2.mode", lc2_auto ? 1 : 0);
  r.set("LC1.sp", 7.5);
  r.set("LC2.sp", 12.5);
  StepResult res;
  r.RunTo(3000, [&] {
    const auto& x = r.sim->state();
    for (int i = 0; i < 4; ++i) res.hit_limit |= x(i) <= 0 || x(i) >= 20;
    for (int i = 0; i < 2; ++i) res.hit_limit |= r.sim->inputs()(i) <= 0 || r.sim->inputs()(i) >= 10;
    if (r.sim->time() > 2500) {
      if (lc1_auto) res.final_error = std::max(res.final_error, std::abs(x(0) - 7.5));
      if (lc2_auto) res.final_error = std::max(res.final_error, std::abs(x(1) - 12.5));
    }
  });
  return res;
}

TEST(QuadTankDcs, CrossedPairingIsStableInAutoAndWithEitherLoopInManual) {
  for (auto [a1, a2] : {std::pair{true, true}, {true, false}, {false, true}}) {
    const StepResult s = SetpointStep("quadtank", a1, a2);
    EXPECT_FALSE(s.hit_limit) << a1 << a2;
    EXPECT_LT(s.final_error, 1e-3) << "LC1 " << (a1 ? "auto" : "manual") << ", LC2 "
                                   << (a2 ? "auto" : "manual");
  }
}

TEST(QuadTankDcs, StraightPairingFailsWithBothLoopsInAuto) {
  // Each straight loop alone is fine ...
  for (auto [a1, a2] : {std::pair{true, false}, {false, true}}) {
    const StepResult s = SetpointStep("quadtank-straight", a1, a2);
    EXPECT_LT(s.final_error, 1e-3) << a1 << a2;
  }
  // ... but with both in auto the negative relative gain drives the levels to their limits.
  const StepResult both = SetpointStep("quadtank-straight", true, true);
  EXPECT_TRUE(both.hit_limit);
  EXPECT_GT(both.final_error, 0.5);
}

TEST(QuadTankDcs, DeviationAlarmFollowsTheError) {
  Rig r("quadtank");
  r.RunTo(1);
  EXPECT_EQ(r.value("LC1.alarm"), 0);
  r.set("LC1.sp", 9.0);  // 2 cm above x1, the limit is 1 cm
  r.RunTo(1.2);
  EXPECT_EQ(r.value("LC1.alarm"), 1);
  r.set("LC1.sp", 7.0);
  r.RunTo(1.4);
  EXPECT_EQ(r.value("LC1.alarm"), 0);
}

TEST(QuadTankDcs, LoopsExecuteAtTheirPeriod) {
  Rig r("quadtank");
  ASSERT_DOUBLE_EQ(r.dcs.period, 0.1);
  r.RunTo(0.02);
  const double stamp = r.table.timestamp(r.tag("LC1.out"));
  r.set("LC1.sp", 8);
  r.RunTo(0.09);  // not due yet: the output was written at 0 and 0.1 is next
  EXPECT_EQ(r.table.timestamp(r.tag("LC1.out")), stamp);
  r.RunTo(0.11);
  EXPECT_NEAR(r.table.timestamp(r.tag("LC1.out")), 0.1, 1e-9);
  EXPECT_EQ(r.table.owner(r.tag("LC1.out")), Dcs::kOwner);
  EXPECT_EQ(r.table.owner(r.tag("x1")), "plant");
}

}  // namespace
}  // namespace gradeflow::plants

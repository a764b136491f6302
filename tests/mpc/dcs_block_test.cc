// The MPC as a block of the DCS (mpc/dcs_block.h): the built-in configuration `quadtank-mpc`
// (thesis Table 4.2 on the thesis-ch4 quadruple tank) run by the plant simulator on the tag
// table, against the controller run by `gradeflow mpc sim` (mpc/sim.h); auto/manual with
// bumpless transfer, a bad measurement, save and restore, and configurations that are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mpc/config.h"
#include "mpc/dcs_block.h"
#include "mpc/sim.h"
#include "plants/dcs.h"
#include "plants/registry.h"
#include "plants/simulator.h"

namespace gradeflow::mpc {
namespace {

using plants::DcsConfig;
using plants::Simulator;
using plants::SimulatorOptions;

DcsConfig BuiltIn(const std::string& name) {
  DcsConfig c;
  std::vector<std::string> errors;
  EXPECT_TRUE(plants::FindDcsConfig(name, &c, &errors)) << (errors.empty() ? "" : errors.front());
  return c;
}

struct Rig {
  std::unique_ptr<plants::Plant> plant = plants::MakePlant("quadtank", "thesis-ch4");
  DcsConfig dcs;
  tags::TagTable table;
  std::unique_ptr<Simulator> sim;
  plants::Grade p0;

  /// `same_integration`: mpc sim's integrator options (plants::IntegratorOptions{}) instead of
  /// the configuration's.
  explicit Rig(DcsConfig config = BuiltIn("quadtank-mpc"), SimulatorOptions so = {}, bool same_integration = false)
      : dcs(std::move(config)) {
    so.integrator = same_integration ? plants::IntegratorOptions{} : dcs.integrator;
    so.blocks = MakeDcsBlock;
    p0 = plant->SolveGrade(plant->grade_spec("P0"));
    sim = std::make_unique<Simulator>(*plant, dcs, so, &table);
    sim->Start(0, p0);
  }
  std::size_t tag(const std::string& n) const {
    auto k = table.Find(n);
    EXPECT_TRUE(k.has_value()) << n;
    return k.value_or(0);
  }
  double value(const std::string& n) const { return table.value(tag(n)); }
  void set(const std::string& n, double v) { table.Write(tag(n), v, sim->time(), "test"); }
  // Base scans of 0.5 s until t; `before` is called before every scan (at the scan's time).
  void RunTo(double t, const std::function<void()>& before = nullptr) {
    while (sim->time() < t - 1e-9) {
      if (before) before();
      const auto st = sim->Step(sim->time() + 0.5);
      ASSERT_TRUE(st.ok) << st.message;
    }
  }
};

TEST(MpcBlock, DeclaresItsTagsAndDrivesBothPumps) {
  Rig r;
  for (const char* n : {"MPC.mode", "MPC.y1_sp", "MPC.y2_sp", "MPC.y1_pv", "MPC.y1_pred", "MPC.u1_out", "MPC.u2_out",
                        "MPC.iterations", "MPC.solve_us", "MPC.active", "MPC.status", "MPC.fallback", "MPC.alarm"})
    EXPECT_TRUE(r.table.Find(n).has_value()) << n;
  EXPECT_EQ(r.sim->dcs().num_blocks(), 1u);
  EXPECT_EQ(r.sim->dcs().driver_name(0), "MPC");
  EXPECT_EQ(r.sim->dcs().driver_name(1), "MPC");
  // At rest at P0: set points at the measurements, outputs at the grade's inputs.
  EXPECT_NEAR(r.value("MPC.y1_sp"), r.value("y1"), 1e-12);
  EXPECT_NEAR(r.value("MPC.u1_out"), 3.0, 1e-12);
  EXPECT_EQ(r.value("MPC.mode"), 1);
  // The pumps are the block's, and its outputs are locked in auto.
  std::string why;
  EXPECT_EQ(r.table.CheckedWrite("u1", 4.0, 0, "operator", false, &why), tags::TagTable::WriteStatus::kReadOnly);
  EXPECT_NE(why.find("driven by block MPC"), std::string::npos) << why;
  EXPECT_EQ(r.table.CheckedWrite("MPC.u1_out", 4.0, 0, "operator", false, &why), tags::TagTable::WriteStatus::kReadOnly);
  EXPECT_FALSE(r.table.locked_by(r.tag("MPC.u1_out")).empty());
  // It holds P0.
  r.RunTo(300);
  EXPECT_NEAR(r.value("x1"), r.p0.x(0), 1e-6);
  EXPECT_NEAR(r.value("x2"), r.p0.x(1), 1e-6);
  EXPECT_EQ(r.value("MPC.alarm"), 0);
}

// Figure 4.6 (mode 4, the nonlinear plant) with the MPC in the DCS: the set point of level 1
// by +6 cm (+3 V) at 60 s, a unit step on pump 2 at 600 s. The block runs the same controller
// as `mpc sim` at the same samples: with the same integrator options the levels agree with it
// at every sample to 1e-9 cm (with the configuration's rtol = atol = 1e-6 they differ by about
// 2e-3 cm). The error at the end is below 1e-5 V; no level reaches 20 cm.
TEST(MpcBlock, Figure46InTheDcsAsInMpcSim) {
  SimulatorOptions so;
  so.disturbances.push_back(plants::ParseDisturbance("u2:step:600:1"));
  Rig r(BuiltIn("quadtank-mpc"), so, true);
  const double y1_0 = r.value("y1");
  std::vector<Eigen::VectorXd> levels;  // at each sample
  double max_level = 0, max_iterations = 0, max_active = 0, max_solve = 0;
  bool alarm = false;
  r.RunTo(1800, [&] {
    const double t = r.sim->time();
    if (std::abs(t - 60) < 1e-9) r.set("MPC.y1_sp", y1_0 + 3);
    const double k = t / 3.0;
    if (std::abs(k - std::round(k)) < 1e-9) levels.push_back(r.sim->state());
    max_level = std::max(max_level, r.sim->state().maxCoeff());
    max_iterations = std::max(max_iterations, r.value("MPC.iterations"));
    max_active = std::max(max_active, r.value("MPC.active"));
    max_solve = std::max(max_solve, r.value("MPC.solve_us"));
    alarm |= r.value("MPC.alarm") != 0;
  });
  EXPECT_LT(max_level, 20.0);
  EXPECT_FALSE(alarm);
  EXPECT_GT(max_active, 0);       // level 2 runs against its bound after the step
  EXPECT_GT(max_iterations, 0);
  EXPECT_GT(max_solve, 0);
  EXPECT_LT(std::abs(r.value("y1") - (y1_0 + 3)), 1e-5);
  EXPECT_LT(std::abs(r.value("y2") - r.value("MPC.y2_sp")), 1e-5);
  EXPECT_NEAR(r.value("MPC.y1_pv"), r.value("MPC.y1_sp"), 1e-4);

  // The same scenario through mpc sim.
  const auto block = nlohmann::json::parse(r.dcs.blocks.at(0).json);
  const MpcConfig cfg = MpcConfigFromJson(block["controller"], "quadtank-mpc");
  MpcScenario sc;
  sc.until = 1800;
  sc.set_points.push_back(ParseSetPointChange("y1:60:+3"));
  sc.disturbances.push_back(plants::ParseDisturbance("u2:step:600:1"));
  const MpcSimResult ref = SimulateMpc(cfg, sc, r.plant.get());
  ASSERT_TRUE(ref.error.empty()) << ref.error;
  ASSERT_EQ(levels.size(), 600u);  // 0, 3, ..., 1797 s
  ASSERT_EQ(ref.samples.size(), 601u);  // and 1800 s
  double worst = 0;
  for (std::size_t k = 0; k < levels.size(); ++k)
    worst = std::max(worst, (levels[k] - ref.samples[k].x).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-9) << "cm, the largest difference of a level at a sample";
}

TEST(MpcBlock, ManualAndBackToAutoAreBumpless) {
  Rig r;
  const double y1_0 = r.value("y1");
  r.RunTo(30);
  // To manual: the outputs hold, then follow the operator; the set points follow the levels.
  r.set("MPC.mode", 0);
  r.RunTo(33.5);
  EXPECT_TRUE(r.table.locked_by(r.tag("MPC.u1_out")).empty());
  const double u1 = r.value("MPC.u1_out");
  EXPECT_NEAR(r.sim->inputs()(0), u1, 1e-12);
  r.set("MPC.u1_out", u1 - 0.3);
  r.RunTo(900);
  EXPECT_NEAR(r.sim->inputs()(0), u1 - 0.3, 1e-12);
  EXPECT_NEAR(r.value("MPC.y1_sp"), r.value("MPC.y1_pv"), 1e-12);
  EXPECT_LT(r.value("MPC.y1_sp"), y1_0 - 0.1);  // the level fell with the pump
  EXPECT_LT(r.sim->state().maxCoeff(), 19.8);   // away from the bounds: nothing to correct
  // Back to auto: the automatic outputs stay where the operator left them.
  const Eigen::VectorXd manual = r.sim->inputs();
  r.set("MPC.mode", 1);
  r.RunTo(903.5);
  EXPECT_FALSE(r.table.locked_by(r.tag("MPC.u1_out")).empty());
  EXPECT_LT((r.sim->inputs() - manual).cwiseAbs().maxCoeff(), 0.01);
  r.RunTo(1200);
  EXPECT_LT((r.sim->inputs() - manual).cwiseAbs().maxCoeff(), 0.01);
}

TEST(MpcBlock, ABadMeasurementHoldsTheInputAndRaisesTheAlarm) {
  Rig r;
  r.RunTo(30, [&] { if (r.sim->time() == 3) r.set("MPC.y1_sp", r.value("MPC.y1_pv") + 1); });
  const Eigen::VectorXd before = r.sim->inputs();
  r.table.SetQuality(r.tag("y1"), tags::Quality::kBad);
  r.RunTo(33.5);  // the samples at 30 and 33 s
  EXPECT_EQ(r.value("MPC.alarm"), 1);
  EXPECT_EQ(r.value("MPC.fallback"), 2);
  EXPECT_LT((r.sim->inputs() - before).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(r.sim->inputs().allFinite());
  r.table.SetQuality(r.tag("y1"), tags::Quality::kGood);
  r.RunTo(40);
  EXPECT_EQ(r.value("MPC.alarm"), 0);
  EXPECT_EQ(r.value("MPC.fallback"), 0);
}

TEST(MpcBlock, SaveAndRestoreContinueTheRun) {
  Rig a;
  a.RunTo(30, [&] { if (a.sim->time() == 3) a.set("MPC.y1_sp", a.value("MPC.y1_pv") + 2); });
  a.RunTo(151);  // between two samples
  const plants::SimulatorState saved = a.sim->Save();
  ASSERT_EQ(saved.dcs.blocks.size(), 1u);
  a.RunTo(450);
  Rig b;
  b.sim->Restore(saved);
  b.RunTo(450);
  // The same run within the integrator's tolerance: CVODES, which integrated across the scans
  // while the pumps held, starts again at the restored state.
  EXPECT_LT((a.sim->state() - b.sim->state()).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_NEAR(a.value("MPC.u1_out"), b.value("MPC.u1_out"), 1e-4);
  EXPECT_EQ(a.value("MPC.mode"), b.value("MPC.mode"));

  // A state that does not fit is refused with the reason, and nothing changes.
  plants::SimulatorState bad = saved;
  auto j = nlohmann::json::parse(bad.dcs.blocks[0]);
  j["xi"].erase(0);
  bad.dcs.blocks[0] = j.dump();
  const Eigen::VectorXd x = b.sim->state();
  try {
    b.sim->Restore(bad);
    FAIL() << "restored a state of the wrong size";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("DCS block MPC: the state has"), std::string::npos) << e.what();
  }
  EXPECT_EQ(b.sim->state(), x);
  bad = saved;
  bad.dcs.blocks.clear();
  EXPECT_THROW(b.sim->Restore(bad), std::invalid_argument);
  // A sample count that does not fit its times (1e300 samples, or none since the start).
  for (double count : {1e300, 0.0}) {
    bad = saved;
    j = nlohmann::json::parse(bad.dcs.blocks[0]);
    j["count"] = count;
    bad.dcs.blocks[0] = j.dump();
    try {
      b.sim->Restore(bad);
      ADD_FAILURE() << "restored count " << count;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("\"count\" must be a whole number of samples"), std::string::npos) << e.what();
    }
  }
}

std::string FirstError(const std::string& json, const std::string& plant_config = "thesis-ch4") {
  DcsConfig c;
  std::vector<std::string> errors;
  if (!plants::ParseDcsConfig(json, "test.json", &c, &errors)) return errors.front();
  auto plant = plants::MakePlant("quadtank", plant_config);
  tags::TagTable table;
  SimulatorOptions so;
  so.blocks = MakeDcsBlock;
  try {
    Simulator sim(*plant, c, so, &table);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string WithBlock(const std::string& block, const std::string& loops = "[]") {
  return R"({"plant": "quadtank", "loops": )" + loops + R"(, "mpc": [)" + block + "]}";
}

TEST(MpcBlock, ConfigurationsThatDoNotFitAreRefusedWithTheReason) {
  const auto ctl = nlohmann::json::parse(BuiltIn("quadtank-mpc").blocks.at(0).json)["controller"].dump();
  EXPECT_EQ(FirstError(WithBlock(R"({"name": "MPC", "controller": )" + ctl + "}")), "");
  EXPECT_NE(FirstError(WithBlock(R"({"controller": )" + ctl + "}")).find("test.json: mpc[0]: missing \"name\""),
            std::string::npos);
  EXPECT_NE(FirstError(WithBlock(R"({"name": "MPC", "gain": 1, "controller": )" + ctl + "}")).find("unknown key \"gain\""),
            std::string::npos);
  EXPECT_NE(FirstError(WithBlock(R"({"name": "MPC", "mode": "cascade", "controller": )" + ctl + "}")).find("\"mode\" must be"),
            std::string::npos);
  EXPECT_NE(FirstError(WithBlock(R"({"name": "MPC"})")).find("missing \"controller\""), std::string::npos);
  EXPECT_NE(FirstError(WithBlock(R"({"name": "M-1", "controller": )" + ctl + "}")).find("must be an identifier"),
            std::string::npos);
  // A loop and the block on one pump.
  const std::string loop = R"([{"name": "LC1", "pv": "x1", "output": "u2", "kp": 0.3, "ti": 60}])";
  const std::string both = FirstError(WithBlock(R"({"name": "MPC", "controller": )" + ctl + "}", loop));
  EXPECT_NE(both.find("input 'u2' is already driven by loop or block LC1"), std::string::npos) << both;
  // A controller file with a name the plant does not have.
  auto c2 = nlohmann::json::parse(ctl);
  c2["measured"] = {"y1", "y9"};
  const std::string unknown = FirstError(WithBlock(R"({"name": "MPC", "controller": )" + c2.dump() + "}"));
  EXPECT_NE(unknown.find("y9"), std::string::npos) << unknown;
  // Without the MPC's factory (a command that runs the PI loops only), the block is named.
  DcsConfig c = BuiltIn("quadtank-mpc");
  auto plant = plants::MakePlant("quadtank", "thesis-ch4");
  tags::TagTable table;
  try {
    Simulator sim(*plant, c, {}, &table);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has a mpc block ('MPC')"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gradeflow::mpc

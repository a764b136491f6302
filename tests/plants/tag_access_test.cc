// Tests of who may write which tag (docs/plants.md, "Who writes what"): plant measurements and
// loop-driven inputs are read-only, a loop's output is locked while the loop is in auto, and
// charts are held to the same rules at validation, at start and at run time.

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "charts/xml.h"
#include "engine/command.h"
#include "engine/instance.h"
#include "plants/registry.h"
#include "plants/simulator.h"

namespace gradeflow::plants {
namespace {

using tags::TagTable;

struct Rig {
  std::unique_ptr<Plant> plant = MakePlant("quadtank");
  TagTable table;
  std::unique_ptr<Simulator> sim;
  Rig() {
    DcsConfig dcs;
    std::vector<std::string> errors;
    EXPECT_TRUE(FindDcsConfig("quadtank", &dcs, &errors));
    SimulatorOptions so;
    so.integrator = dcs.integrator;
    sim = std::make_unique<Simulator>(*plant, dcs, so, &table);
    sim->Start(0, plant->SolveGrade(plant->grade_spec("A")));
  }
  std::size_t tag(const std::string& n) const { return table.Find(n).value(); }
  void RunFor(double seconds) {
    const double t0 = sim->time();
    for (int k = 1; k <= static_cast<int>(seconds / 0.01 + 0.5); ++k)
      ASSERT_TRUE(sim->Step(t0 + 0.01 * k).ok);
  }
  TagTable::WriteStatus Write(const std::string& n, double v, bool takeover, std::string* why) {
    return table.CheckedWrite(n, v, sim->time(), "operator", takeover, why);
  }
};

std::string Chart(const std::string& body) {
  return std::string("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"t\">") + body +
         "</chart>";
}

TEST(TagAccess, MeasurementsAreReadOnlyEvenWithTakeover) {
  Rig r;
  const double x1 = r.table.value(r.tag("x1"));
  for (const char* name : {"x1", "x4", "y1", "x1_overflow", "LC1.pv", "LC1.alarm"}) {
    std::string why;
    EXPECT_EQ(r.Write(name, 5, true, &why), TagTable::WriteStatus::kReadOnly) << name;
    EXPECT_NE(why.find(name), std::string::npos) << why;
    EXPECT_NE(why.find("cannot be written"), std::string::npos) << why;
  }
  EXPECT_EQ(r.table.value(r.tag("x1")), x1);
  std::string why;
  r.Write("LC1.pv", 5, false, &why);
  EXPECT_NE(why.find("LC1's measurement of x1"), std::string::npos) << why;
}

TEST(TagAccess, LoopDrivenInputsAreReadOnly) {
  Rig r;
  std::string why;
  EXPECT_EQ(r.Write("u1", 3, false, &why), TagTable::WriteStatus::kReadOnly);
  EXPECT_NE(why.find("driven by loop LC2"), std::string::npos) << why;
  EXPECT_EQ(r.Write("u2", 3, false, &why), TagTable::WriteStatus::kReadOnly);
  EXPECT_NE(why.find("LC1"), std::string::npos) << why;
  // What the loops offer instead stays writable.
  EXPECT_EQ(r.Write("LC1.ff", 3, false, &why), TagTable::WriteStatus::kOk) << why;
  EXPECT_EQ(r.Write("LC1.sp", 7.5, false, &why), TagTable::WriteStatus::kOk) << why;
}

TEST(TagAccess, LoopOutputIsLockedInAutoAndWritableInManual) {
  Rig r;
  std::string why;
  EXPECT_EQ(r.table.value(r.tag("LC1.mode")), 1);
  EXPECT_EQ(r.Write("LC1.out", 4, true, &why), TagTable::WriteStatus::kReadOnly);
  EXPECT_NE(why.find("LC1.mode = 0"), std::string::npos) << why;
  EXPECT_EQ(r.Write("LC1.mode", 0, false, &why), TagTable::WriteStatus::kOk) << why;
  r.RunFor(2);  // the DCS sees manual mode at its next execution and releases LC1.out
  EXPECT_EQ(r.Write("LC1.out", 4, false, &why), TagTable::WriteStatus::kOk) << why;
  r.RunFor(2);
  EXPECT_DOUBLE_EQ(r.table.value(r.tag("u2")), 4);  // the manual output reaches the pump
  EXPECT_EQ(r.Write("LC1.mode", 1, false, &why), TagTable::WriteStatus::kOk) << why;
  r.RunFor(2);
  EXPECT_EQ(r.Write("LC1.out", 4, false, &why), TagTable::WriteStatus::kReadOnly);
}

TEST(TagAccess, ChartWritingAMeasurementIsRefusedByTheBuilder) {
  Rig r;
  const auto catalog = r.table.Catalog();
  charts::ChartBuilder::Options opt;
  opt.catalog = &catalog;
  std::vector<charts::Problem> problems;
  auto chart = charts::LoadChartXml(
      Chart(R"(<step id="S0" initial="true"><action qualifier="S">x1 = 3</action></step>
               <transition id="T" from="S0" to="R" condition="S0.t &gt; 1"/>
               <ramp id="R" tag="u1" target="3" duration="5"/>)"),
      opt, &problems);
  EXPECT_FALSE(chart);
  std::string all;
  for (const auto& p : problems) all += p.ToString() + "\n";
  EXPECT_NE(all.find("S0"), std::string::npos) << all;
  EXPECT_NE(all.find("writes 'x1', which is measured by the plant"), std::string::npos) << all;
  EXPECT_NE(all.find("R"), std::string::npos) << all;
  EXPECT_NE(all.find("writes 'u1', which is driven by loop LC2"), std::string::npos) << all;
}

TEST(TagAccess, ChartWritingAMeasurementIsRefusedAtStart) {
  Rig r;
  std::vector<charts::Problem> problems;  // built without the catalog: only start can tell
  auto chart = charts::LoadChartXml(
      Chart(R"(<step id="S0" initial="true"><action qualifier="S">x1 = 3</action></step>)"), {},
      &problems);
  ASSERT_TRUE(chart);
  engine::Instance in(chart, &r.table, {});
  std::string err;
  auto res = in.Apply(*engine::ParseCommand(R"({"cmd":"start"})", &err));
  EXPECT_EQ(res.status, engine::CommandResult::Status::kRefused);
  EXPECT_NE(res.message.find("read-only tags: x1 is measured by the plant"), std::string::npos)
      << res.message;
}

TEST(TagAccess, ChartWriteToALockedOutputIsDroppedWithAWarning) {
  Rig r;
  std::vector<charts::Problem> problems;
  auto chart = charts::LoadChartXml(
      Chart(R"(<step id="S0" initial="true"><action qualifier="P">LC1.out = 9</action></step>)"),
      {}, &problems);
  ASSERT_TRUE(chart);
  engine::Instance in(chart, &r.table, {});
  std::string err;
  ASSERT_EQ(in.Apply(*engine::ParseCommand(R"({"cmd":"start"})", &err)).status,
            engine::CommandResult::Status::kAccepted);
  const double before = r.table.value(r.tag("LC1.out"));
  for (int k = 1; k <= 3; ++k) {
    in.Scan(0.01 * k);
    ASSERT_TRUE(r.sim->Step(0.01 * k).ok);
  }
  EXPECT_NEAR(r.table.value(r.tag("LC1.out")), before, 0.05);  // the loop's, not 9
  int warnings = 0;
  for (const auto& e : in.events())
    if (e.type == engine::EventType::kWarning && e.text == "LC1.out") {
      ++warnings;
      EXPECT_NE(e.detail.find("in auto"), std::string::npos) << e.detail;
    }
  EXPECT_EQ(warnings, 1);  // said once, not every scan
}

}  // namespace
}  // namespace gradeflow::plants

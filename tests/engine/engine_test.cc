// Unit tests of the engine's boundaries: the command schema, binding, state save/restore,
// request descriptions, refusals and the manual-mode hand-back preview.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "charts/xml.h"
#include "engine/command.h"
#include "engine/instance.h"
#include "engine/json.h"
#include "engine/runtime.h"

#include <chrono>

namespace gradeflow {
namespace {

using engine::Command;
using engine::CommandKind;
using engine::Instance;

std::shared_ptr<const charts::Chart> Build(const std::string& body,
                                           const std::string& attributes = "") {
  std::string xml = std::string("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"t\"") +
                    attributes + ">" + body + "</chart>";
  std::vector<charts::Problem> problems;
  auto c = charts::LoadChartXml(xml, {}, &problems);
  EXPECT_TRUE(c) << (problems.empty() ? "" : problems[0].ToString());
  return c;
}

tags::TagTable TableFor(const charts::Chart& c) {
  tags::TagTable t;
  for (const auto& tag : c.tags()) {
    tags::TagInfo info;
    info.name = tag.name;
    info.unit = tag.name[0] == 'u' ? "V" : "";
    info.min = -100;
    info.max = 100;
    t.Declare(info);
  }
  return t;
}

Command Cmd(const char* json) {
  std::string err;
  auto c = engine::ParseCommand(json, &err);
  EXPECT_TRUE(c) << err;
  return c.value_or(Command{});
}

std::string ParseError(const char* json) {
  std::string err;
  auto c = engine::ParseCommand(json, &err);
  EXPECT_FALSE(c) << json;
  return err;
}

TEST(CommandSchema, RefusesMalformedCommandsNamingTheField) {
  EXPECT_NE(ParseError("{").find("malformed JSON"), std::string::npos);
  EXPECT_NE(ParseError("[1]").find("JSON object"), std::string::npos);
  EXPECT_NE(ParseError("{}").find("\"cmd\""), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"jump"})").find("unknown command \"jump\""), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"start","speed":3})").find("unknown field \"speed\""),
            std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"acknowledge"})").find("exactly one of"), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"acknowledge","request":1,"alarm":2})").find("exactly one of"),
            std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"acknowledge","request":0})").find("positive integer"),
            std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"set","tag":"u1"})").find("\"value\""), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"mode","mode":"fast"})").find("\"mode\""), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"fire"})").find("\"transition\""), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"step","step":"S1"})").find("\"on\""), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"hold","t":-1})").find("\"t\""), std::string::npos);
}

TEST(CommandSchema, PrintsWhatItParses) {
  for (const char* j :
       {R"({"cmd":"start","user":"op1","reason":"shift start"})", R"({"cmd":"acknowledge","request":3})",
        R"({"cmd":"acknowledge","alarm":2})", R"({"cmd":"fire","transition":"T1"})",
        R"({"cmd":"step","step":"S2","on":false})", R"({"cmd":"mode","mode":"semi","macro":"M"})",
        R"({"cmd":"mode","mode":"auto","confirm":true})", R"({"cmd":"set","t":2.5,"tag":"u1","value":2.5})"}) {
    Command c = Cmd(j);
    Command again = Cmd(engine::CommandToJson(c).c_str());
    EXPECT_EQ(engine::CommandToJson(c), engine::CommandToJson(again));
    EXPECT_EQ(nlohmann::json::parse(engine::CommandToJson(c)), nlohmann::json::parse(j)) << j;
  }
}

TEST(Instance, BindingNamesMissingTags) {
  auto chart = Build(R"(<step id="S0" initial="true"><action qualifier="S">u1 = 1; u2 = 2</action></step>)");
  tags::TagTable t;
  t.Declare({"u1", charts::ValueType::kReal, "", "", {}, {}, 0});
  try {
    Instance in(chart, &t, {});
    FAIL() << "expected a binding error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("u2"), std::string::npos);
  }
}

TEST(Instance, RefusedCommandChangesNothing) {
  auto chart = Build(R"(<step id="S0" initial="true"/><transition id="T" from="S0" to="S1" condition="a"/><step id="S1"/>)");
  auto table = TableFor(*chart);
  Instance in(chart, &table, {});
  auto before = in.state();
  auto r = in.Apply(Cmd(R"({"cmd":"hold"})"));
  EXPECT_EQ(r.status, engine::CommandResult::Status::kRefused);
  EXPECT_NE(r.message.find("'idle'"), std::string::npos);
  EXPECT_NE(r.message.find("valid: start"), std::string::npos);
  EXPECT_EQ(r.valid, (std::vector<std::string>{"start", "abort", "mode", "set", "break"}));
  EXPECT_EQ(in.state(), before);
  ASSERT_EQ(in.events().size(), 1u);
  EXPECT_EQ(in.events()[0].type, engine::EventType::kRefused);
  r = in.Apply(Cmd(R"({"cmd":"set","tag":"a","value":1000})"));
  EXPECT_NE(r.message.find("outside"), std::string::npos);
  EXPECT_EQ(table.value(*table.Find("a")), 0);
}

TEST(InstanceState, JsonRoundTripIsExact) {
  auto chart = Build(R"(
    <variable name="v" initial="0.1"/>
    <step id="S0" initial="true"><action qualifier="P">v = v / 3; u = 1 / 3</action></step>
    <transition id="T" from="S0" to="R" condition="S0.t &gt;= 0.05"/>
    <ramp id="R" tag="u" target="2.62" duration="0.3"/>)");
  auto table = TableFor(*chart);
  Instance in(chart, &table, {});
  in.Apply(Cmd(R"({"cmd":"start"})"));
  for (int k = 0; k < 10; ++k) in.Scan(0.01 * k);
  auto s = in.state();
  s.slots.back() = std::numeric_limits<double>::quiet_NaN();  // NaN survives too
  auto text = engine::StateToJson(s).dump();
  auto back = engine::StateFromJson(nlohmann::json::parse(text));
  EXPECT_TRUE(std::isnan(back.slots.back()));
  back.slots.back() = s.slots.back() = 0;
  EXPECT_EQ(back, s);
}

TEST(InstanceState, RestoreRefusesAStateOfAnotherChart) {
  auto a = Build(R"(<step id="S0" initial="true"/>)");
  auto b = Build(R"(<step id="S0" initial="true"/><transition id="T" from="S0" to="S1"/><step id="S1"/>)");
  auto ta = TableFor(*a), tb = TableFor(*b);
  Instance ia(a, &ta, {}), ib(b, &tb, {});
  EXPECT_THROW(ib.Restore(ia.state()), std::invalid_argument);
  EXPECT_THROW(engine::StateFromJson(nlohmann::json::parse(R"({"format":"x"})")),
               std::invalid_argument);
  auto j = engine::StateToJson(ia.state());
  j.erase("slots");
  try {
    engine::StateFromJson(j);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("slots"), std::string::npos);
  }
}

TEST(Requests, DescribeWhatTheNextStepsWillDo) {
  auto chart = Build(R"(
    <step id="S0" initial="true"/>
    <transition id="T1" from="S0" to="R C F"/>
    <ramp id="R" tag="u1" target="2.62" duration="45"/>
    <stepchange id="C" tag="u2" value="3.15"/>
    <functiontable id="F" tag="h1_sp"><point t="0" value="12.4"/><point t="90" value="14.1"/></functiontable>
    <transition id="T2" from="R C F" to="M"/>
    <macrostep id="M"><step id="E" enter="true"><action qualifier="S">u1 = 2.5</action></step>
      <transition id="TM" from="E" to="X"/><step id="X" exit="true"/></macrostep>)");
  // In plain units, rounded to each tag's resolution (0.01 for 0 … 10 V and 0 … 20 cm), with
  // the present value and what it becomes.
  tags::TagTable table;
  table.Declare({"u1", ValueType::kReal, "V", "pump 1", 0.0, 10.0, 0, "pump 1"});
  table.Declare({"u2", ValueType::kReal, "V", "pump 2", 0.0, 10.0, 0});
  table.Declare({"h1_sp", ValueType::kReal, "cm", "level set point", 0.0, 20.0, 0});
  table.Write(*table.Find("u1"), 2.8912, 0, "test");
  table.Write(*table.Find("u2"), 3.15, 0, "test");
  Instance in(chart, &table, {});
  EXPECT_EQ(in.Describe(chart->FindTransition("T1")),
            "ramp u1 (pump 1) 2.89 → 2.62 V over 45 s; keep u2 at 3.15 V; "
            "h1_sp follows its table 12.4 → 14.1 cm over 90 s");
  EXPECT_EQ(in.Describe(chart->FindTransition("T2")), "enter M: u1 (pump 1) 2.89 → 2.5 V");
}

TEST(Modes, LeavingManualShowsWhatWillBeWrittenFirst) {
  auto chart = Build(R"(
    <step id="S0" initial="true"/>
    <transition id="T1" from="S0" to="C R" condition="go"/>
    <stepchange id="C" tag="u2" value="3.15"/>
    <ramp id="R" tag="u1" target="3" duration="1"/>
    <transition id="T2" from="C R" to="S1" condition="false"/><step id="S1"/>)");
  auto table = TableFor(*chart);
  table.Write(*table.Find("u1"), 2.0, 0, "test");
  table.Write(*table.Find("u2"), 3.0, 0, "test");
  Instance in(chart, &table, {});
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"mode","mode":"manual"})")).accepted());
  in.Apply(Cmd(R"({"cmd":"start"})"));
  in.Scan(0);
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"fire","transition":"T1"})")).accepted());
  for (int k = 1; k <= 51; ++k) in.Scan(0.01 * k);  // half way through the ramp
  EXPECT_EQ(table.value(*table.Find("u2")), 3.0) << "manual mode writes nothing";
  EXPECT_EQ(table.value(*table.Find("u1")), 2.0);
  auto r = in.Apply(Cmd(R"({"cmd":"mode","mode":"auto"})"));
  ASSERT_EQ(r.status, engine::CommandResult::Status::kNeedsConfirmation);
  ASSERT_EQ(r.preview.size(), 2u);
  EXPECT_EQ(r.preview[0].tag, "u2");
  EXPECT_DOUBLE_EQ(r.preview[0].value, 3.15);
  EXPECT_DOUBLE_EQ(r.preview[0].distance(), 0.15);
  EXPECT_EQ(r.preview[1].tag, "u1");
  EXPECT_NEAR(r.preview[1].value, 2.5, 1e-9);
  EXPECT_EQ(in.state().mode, engine::Mode::kManual) << "not applied before confirmation";
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"mode","mode":"auto","confirm":true})")).accepted());
  EXPECT_DOUBLE_EQ(table.value(*table.Find("u2")), 3.15);
  in.Scan(0.52);
  EXPECT_NEAR(table.value(*table.Find("u1")), 2.5, 0.02);
}

}  // namespace
}  // namespace gradeflow

namespace gradeflow {
namespace {

// The JSON of the events that close requests and commands (docs/commands.md "Events").
TEST(Events, ClosingEventsSayWhatEndedTheRequestOrTheCommand) {
  auto chart = Build(R"(
    <step id="S0" initial="true"/>
    <transition id="Ta" from="S0" to="S1" condition="a"/>
    <transition id="Tb" from="S0" to="S2" condition="b"/>
    <step id="S1"/>
    <transition id="T1" from="S1" to="S0" condition="go"/>
    <step id="S2"/>
    <transition id="T2" from="S2" to="S0"/>)",
                     R"( alternatives="left-to-right")");
  auto table = TableFor(*chart);
  Instance in(chart, &table, {});
  auto find = [&](const char* type) {
    for (const auto& e : in.events()) {
      auto j = engine::EventToJson(in, e);
      if (j["type"] == type) return j;
    }
    return nlohmann::ordered_json();
  };
  // Semi-automatic: request 1, acknowledged; the firing carries the request it answers.
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"mode","mode":"semi"})")).accepted());
  in.Apply(Cmd(R"({"cmd":"start"})"));
  in.Scan(0);
  table.Write(*table.Find("a"), 1, 0, "test");
  in.Scan(0.1);
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"acknowledge","request":1})")).accepted());
  in.ClearEvents();
  in.Scan(0.2);
  auto firing = find("firing");
  EXPECT_EQ(firing["transition"], "Ta");
  EXPECT_EQ(firing["request"], 1);
  // Request 2 for T1, then the mode goes to manual: withdrawn at the next scan, with the reason.
  table.Write(*table.Find("go"), 1, 0, "test");
  in.Scan(0.3);
  ASSERT_EQ(in.state().requests.size(), 1u);
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"mode","mode":"manual"})")).accepted());
  in.ClearEvents();
  in.Scan(0.4);
  auto withdrawal = find("withdrawal");
  EXPECT_EQ(withdrawal["request"], 2);
  EXPECT_EQ(withdrawal["reason"], "the transition is no longer semi-automatic");
  EXPECT_TRUE(in.state().requests.empty());
  // Manual: fire T1 twice (the second refused), then a lapse names the firing that won.
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"fire","transition":"T1"})")).accepted());
  EXPECT_FALSE(in.Apply(Cmd(R"({"cmd":"fire","transition":"T1"})")).accepted());
  in.Scan(0.5);
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"fire","transition":"Tb"})")).accepted());
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"fire","transition":"Ta"})")).accepted());
  in.ClearEvents();
  in.Scan(0.6);
  auto lapse = find("lapse");
  EXPECT_EQ(lapse["command"], "fire");
  EXPECT_EQ(lapse["transition"], "Tb");
  EXPECT_EQ(lapse["by"], "Ta");
  EXPECT_EQ(lapse["reason"], "another firing took precedence: Ta");
  // A queued step switch cancelled by leaving manual mode.
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"step","step":"S2","on":true})")).accepted());
  in.ClearEvents();
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"mode","mode":"auto","confirm":true})")).accepted());
  lapse = find("lapse");
  EXPECT_EQ(lapse["command"], "step");
  EXPECT_EQ(lapse["step"], "S2");
  EXPECT_EQ(lapse["on"], true);
  EXPECT_EQ(lapse["reason"], "it left manual mode before the next scan");
  EXPECT_TRUE(in.state().forced_step.empty());
}

TEST(Clock, WallClockKeepsThePeriod) {
  engine::WallClock clock(0.01);
  auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 6; ++k) clock.WaitForScan(k);  // scan 5 is due at 50 ms
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(elapsed, 0.045);
  EXPECT_DOUBLE_EQ(clock.TimeOfScan(5), 0.05);
}

}  // namespace
}  // namespace gradeflow

namespace gradeflow {
namespace {

TEST(Ownership, ARunningChartOwnsTheTagsItWritesUntilTakenOver) {
  auto chart = Build(R"(
    <step id="S0" initial="true"><action qualifier="P">u = 1</action></step>
    <transition id="T" from="S0" to="S1" condition="done"/><step id="S1"/>)");
  auto table = TableFor(*chart);
  Instance in(chart, &table, {});
  const auto u = *table.Find("u");
  EXPECT_EQ(table.claimant(u), "");
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"start"})")).accepted());
  EXPECT_EQ(table.claimant(u), "chart");
  EXPECT_EQ(table.claimant(*table.Find("done")), "") << "read, not written: not owned";
  in.Scan(0);
  EXPECT_EQ(table.value(u), 1);
  auto r = in.Apply(Cmd(R"({"cmd":"set","tag":"u","value":2,"user":"op1"})"));
  ASSERT_FALSE(r.accepted());
  EXPECT_NE(r.message.find("owned by chart"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("takeover"), std::string::npos);
  EXPECT_EQ(table.value(u), 1) << "a refused write changes nothing";
  in.ClearEvents();
  r = in.Apply(Cmd(R"({"cmd":"set","tag":"u","value":2,"user":"op1","takeover":true})"));
  ASSERT_TRUE(r.accepted()) << r.message;
  ASSERT_EQ(in.events().size(), 2u);
  EXPECT_EQ(in.events()[1].type, engine::EventType::kTakeover);
  EXPECT_EQ(in.events()[1].text, "u");
  EXPECT_EQ(table.claimant(u), "op1");
  in.Scan(0.01);
  EXPECT_EQ(table.value(u), 2) << "the chart no longer writes a tag taken over";
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"set","tag":"done","value":1})")).accepted());
  in.Scan(0.02);
  EXPECT_EQ(in.state().run_state, engine::RunState::kComplete);
  EXPECT_EQ(table.claimant(*table.Find("u")), "op1");
}

TEST(Ownership, StartIsRefusedWhenAnotherOwnerHoldsATagTheChartWrites) {
  auto chart = Build(R"(<step id="S0" initial="true"><action qualifier="S">u = 1</action></step>)");
  auto table = TableFor(*chart);
  table.Claim(*table.Find("u"), "chart:other");
  Instance in(chart, &table, {});
  auto r = in.Apply(Cmd(R"({"cmd":"start"})"));
  ASSERT_FALSE(r.accepted());
  EXPECT_NE(r.message.find("u (chart:other)"), std::string::npos) << r.message;
  EXPECT_EQ(in.state().run_state, engine::RunState::kIdle);
}

TEST(Quality, AConditionReadingABadTagDoesNotFireAndSaysWhy) {
  auto chart = Build(R"(
    <step id="S0" initial="true"/>
    <transition id="T" from="S0" to="S1" condition="h &gt; 5 or S0.t &gt; 100"/><step id="S1"/>)");
  auto table = TableFor(*chart);
  const auto h = *table.Find("h");
  table.Write(h, 10, 0, "plant");
  table.SetQuality(h, tags::Quality::kBad);
  Instance in(chart, &table, {});
  in.Apply(Cmd(R"({"cmd":"start"})"));
  in.ClearEvents();
  for (int k = 0; k < 5; ++k) in.Scan(0.01 * k);
  EXPECT_TRUE(in.state().active[static_cast<std::size_t>(chart->FindStep("S0"))]);
  int quality_events = 0;
  for (const auto& e : in.events())
    if (e.type == engine::EventType::kQuality) {
      ++quality_events;
      EXPECT_EQ(e.code, 1);
      EXPECT_EQ(engine::EventToJson(in, e)["tag"], "h");
    }
  EXPECT_EQ(quality_events, 1) << "said once, not every scan";
  in.ClearEvents();
  table.SetQuality(h, tags::Quality::kGood);
  in.Scan(0.05);
  EXPECT_TRUE(in.state().active[static_cast<std::size_t>(chart->FindStep("S1"))]);
  ASSERT_GE(in.events().size(), 1u);
  EXPECT_EQ(in.events()[0].type, engine::EventType::kQuality);
  EXPECT_EQ(in.events()[0].code, 0);
}

TEST(DottedTags, DcsTagNamesReadAndWriteInExpressions) {
  std::vector<charts::Problem> problems;
  tags::TagTable table;
  table.Declare({"LC1.sp", charts::ValueType::kReal, "cm", "", {}, {}, 7});
  table.Declare({"LC1.pv", charts::ValueType::kReal, "cm", "", {}, {}, 7});
  auto catalog = table.Catalog();
  charts::ChartBuilder::Options opt;
  opt.catalog = &catalog;
  auto chart = charts::LoadChartXml(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="d">
    <step id="S0" initial="true"><action qualifier="S">LC1.sp = 9</action></step>
    <transition id="T" from="S0" to="S1" condition="abs(LC1.pv - LC1.sp) &lt; 0.5 and S0.t &gt;= 0"/>
    <ramp id="S1" tag="LC1.sp" target="12" duration="0"/></chart>)",
                                    opt, &problems);
  ASSERT_TRUE(chart) << (problems.empty() ? "" : problems[0].ToString());
  Instance in(chart, &table, {});
  in.Apply(Cmd(R"({"cmd":"start"})"));
  in.Scan(0);
  EXPECT_EQ(table.value(*table.Find("LC1.sp")), 9);
  in.Scan(0.01);
  EXPECT_FALSE(in.state().active[static_cast<std::size_t>(chart->FindStep("S1"))]) << "pv 7, sp 9";
  table.Write(*table.Find("LC1.pv"), 8.8, 0.01, "plant");
  in.Scan(0.02);
  EXPECT_EQ(table.value(*table.Find("LC1.sp")), 12);
  problems.clear();
  auto bad = charts::LoadChartXml(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="d">
    <step id="S0" initial="true"/><transition id="T" from="S0" to="S0" condition="LC2.sp &gt; 1"/></chart>)",
                                  opt, &problems);
  EXPECT_FALSE(bad);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems[0].message.find("unknown tag 'LC2.sp'"), std::string::npos) << problems[0].ToString();
}

// ---- Breakpoints and single scans (docs/semantics.md "Breakpoints and single scans") ----

std::shared_ptr<const charts::Chart> BreakChart() {
  return Build(R"(
    <step id="S0" initial="true"/>
    <transition id="T1" from="S0" to="S1" condition="a"/>
    <step id="S1"><action qualifier="S">u = 1</action></step>
    <transition id="T2" from="S1" to="S2" condition="S1.t &gt;= 0.05"/>
    <step id="S2" final="true"><action qualifier="S">u = 2</action></step>)");
}

std::vector<engine::EventType> Types(const Instance& in) {
  std::vector<engine::EventType> t;
  for (const auto& e : in.events()) t.push_back(e.type);
  return t;
}

bool Active(const Instance& in, const char* step) {
  return in.state().active[static_cast<std::size_t>(in.chart().FindStep(step))] != 0;
}

TEST(Breakpoints, ATransitionBreakpointHoldsTheRunBeforeItFiresAndResumeFiresIt) {
  auto chart = BreakChart();
  auto table = TableFor(*chart);
  Instance in(chart, &table, {});
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"break","transition":"T1"})")).accepted());
  in.Apply(Cmd(R"({"cmd":"start"})"));
  in.Scan(0);
  in.Scan(0.01);
  EXPECT_EQ(in.state().run_state, engine::RunState::kRunning);  // T1 is false: nothing to stop
  table.Write(*table.Find("a"), 1, 0, "test");
  in.ClearEvents();
  in.Scan(0.02);
  // Held before the firing: S0 still active, S1 not, the firing held back and said.
  EXPECT_EQ(in.state().run_state, engine::RunState::kHeld);
  EXPECT_TRUE(Active(in, "S0"));
  EXPECT_FALSE(Active(in, "S1"));
  EXPECT_EQ(in.state().paused_transition, chart->FindTransition("T1"));
  EXPECT_EQ(in.state().held_back, (std::vector<charts::Index>{chart->FindTransition("T1")}));
  EXPECT_EQ(Types(in), (std::vector<engine::EventType>{engine::EventType::kBreak,
                                                        engine::EventType::kRunState}));
  EXPECT_EQ(engine::EventToJson(in, in.events()[0]).at("transition"), "T1");
  const auto view = engine::View(in);
  EXPECT_EQ(view.paused_transition, "T1");
  EXPECT_EQ(view.break_transitions, std::vector<std::string>{"T1"});
  // Held: later scans do nothing, however long.
  for (int k = 3; k < 20; ++k) in.Scan(0.01 * k);
  EXPECT_TRUE(Active(in, "S0"));
  EXPECT_EQ(in.state().chart_time, 0.02);
  // The state with its breakpoint survives a save and a restore.
  auto back = engine::StateFromJson(nlohmann::json::parse(engine::StateToJson(in.state()).dump()));
  EXPECT_EQ(back, in.state());
  // Resume: the next scan fires past the breakpoint, the one after that honours it again.
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"resume"})")).accepted());
  EXPECT_EQ(in.state().paused_transition, charts::kNone);
  in.Scan(0.2);
  EXPECT_TRUE(Active(in, "S1"));
  EXPECT_EQ(table.value(*table.Find("u")), 1);
  for (int k = 21; k < 40 && in.state().run_state == engine::RunState::kRunning; ++k) in.Scan(0.01 * k);
  EXPECT_EQ(in.state().run_state, engine::RunState::kComplete);
}

TEST(Breakpoints, AdvanceRunsOneScanThenHoldsAgainAndAStepBreakpointHoldsAfterItsActivation) {
  auto chart = BreakChart();
  auto table = TableFor(*chart);
  Instance in(chart, &table, {});
  in.Apply(Cmd(R"({"cmd":"break","step":"S1"})"));
  in.Apply(Cmd(R"({"cmd":"start"})"));
  table.Write(*table.Find("a"), 1, 0, "test");
  in.Scan(0);     // activates S0
  in.Scan(0.01);  // T1 fires, S1 is activated: held at the end of this scan, its action done
  EXPECT_EQ(in.state().run_state, engine::RunState::kHeld);
  EXPECT_TRUE(Active(in, "S1"));
  EXPECT_EQ(table.value(*table.Find("u")), 1);
  EXPECT_EQ(engine::View(in).paused_step, "S1");
  // Advance is for held runs only, and one advance at a time.
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"advance"})")).accepted());
  EXPECT_FALSE(in.Apply(Cmd(R"({"cmd":"advance"})")).accepted());
  in.ClearEvents();
  in.Scan(0.02);  // the one scan: S1.t = 0.01, nothing fires; held again
  EXPECT_EQ(in.state().run_state, engine::RunState::kHeld);
  EXPECT_EQ(in.state().paused_step, charts::kNone);
  EXPECT_EQ(in.state().chart_time, 0.02);
  ASSERT_EQ(Types(in), std::vector<engine::EventType>{engine::EventType::kBreak});
  EXPECT_EQ(engine::EventToJson(in, in.events()[0]).at("advanced"), 1);
  EXPECT_EQ(in.traced_scan(), in.state().scan);
  in.Scan(0.03);  // held: nothing
  EXPECT_EQ(in.state().chart_time, 0.02);
  // Five scans: S1.t reaches 0.05 at the fourth, T2 fires, the run completes there.
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"advance","scans":5})")).accepted());
  for (int k = 4; k < 12; ++k) in.Scan(0.01 * k);
  EXPECT_EQ(in.state().run_state, engine::RunState::kComplete);
  EXPECT_EQ(table.value(*table.Find("u")), 2);
  // A reset keeps the breakpoints (they are the engineer's); clearing one takes it away.
  in.Apply(Cmd(R"({"cmd":"reset"})"));
  EXPECT_EQ(engine::View(in).break_steps, std::vector<std::string>{"S1"});
  in.Apply(Cmd(R"({"cmd":"break","step":"S1","on":false})"));
  EXPECT_TRUE(engine::View(in).break_steps.empty());
}

TEST(Breakpoints, CommandsNameWhatIsWrong) {
  auto chart = BreakChart();
  auto table = TableFor(*chart);
  Instance in(chart, &table, {});
  EXPECT_NE(ParseError(R"({"cmd":"break"})").find("exactly one of"), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"break","step":"S1","transition":"T1"})").find("exactly one of"),
            std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"advance","scans":0})").find("\"scans\""), std::string::npos);
  EXPECT_NE(ParseError(R"({"cmd":"advance","scans":1000000})").find("\"scans\""), std::string::npos);
  auto r = in.Apply(Cmd(R"({"cmd":"break","transition":"T9"})"));
  EXPECT_NE(r.message.find("unknown transition 'T9'"), std::string::npos);
  r = in.Apply(Cmd(R"({"cmd":"advance"})"));
  EXPECT_NE(r.message.find("not valid in state 'idle'"), std::string::npos);
  for (const char* j : {R"({"cmd":"break","transition":"T1","on":false})",
                        R"({"cmd":"advance","scans":3})", R"({"cmd":"advance"})"}) {
    Command c = Cmd(j);
    EXPECT_EQ(nlohmann::json::parse(engine::CommandToJson(Cmd(engine::CommandToJson(c).c_str()))),
              nlohmann::json::parse(engine::CommandToJson(c)));
  }
}

TEST(Breakpoints, AnOperatorFiringHeldBackByABreakpointStaysQueued) {
  auto chart = Build(R"(
    <step id="S0" initial="true"/>
    <transition id="T1" from="S0" to="S1" condition="a"/>
    <step id="S1"/>
    <step id="P0" initial="true"/>
    <transition id="T2" from="P0" to="P1" condition="false"/>
    <step id="P1"/>)");
  auto table = TableFor(*chart);
  Instance in(chart, &table, {});
  // A breakpoint holds every firing of its transition, the operator's too; the operator's
  // other firing of the same scan waits with it.
  in.Apply(Cmd(R"({"cmd":"break","transition":"T1"})"));
  in.Apply(Cmd(R"({"cmd":"mode","mode":"manual"})"));
  in.Apply(Cmd(R"({"cmd":"start"})"));
  in.Scan(0);
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"fire","transition":"T2"})")).accepted());
  ASSERT_TRUE(in.Apply(Cmd(R"({"cmd":"fire","transition":"T1"})")).accepted());
  in.ClearEvents();
  in.Scan(0.01);
  EXPECT_EQ(in.state().run_state, engine::RunState::kHeld);
  EXPECT_TRUE(Active(in, "S0"));
  EXPECT_TRUE(Active(in, "P0"));
  EXPECT_EQ(in.state().forced_fire.size(), 2u);  // both still queued: no lapse
  for (const auto& e : in.events()) EXPECT_NE(e.type, engine::EventType::kLapsed);
  in.Apply(Cmd(R"({"cmd":"resume"})"));
  in.Scan(0.02);
  EXPECT_TRUE(Active(in, "S1"));
  EXPECT_TRUE(Active(in, "P1"));
}

}  // namespace
}  // namespace gradeflow

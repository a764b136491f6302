// Tests of the drawing data (charts/layout.h): positions of steps, transitions, bars and links
// on generated and hand-written charts, and the words shown for each element.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "base/text.h"
#include "charts/chart.h"
#include "charts/layout.h"
#include "charts/sequence.h"
#include "charts/xml.h"

namespace gradeflow::charts {
namespace {

std::shared_ptr<const Chart> Load(std::string_view xml, const TagCatalog* catalog = nullptr) {
  ChartBuilder::Options opt;
  opt.file = "test.xml";
  opt.catalog = catalog;
  std::vector<Problem> problems;
  auto c = LoadChartXml(xml, opt, &problems);
  std::string listing;
  for (const auto& p : problems) listing += p.ToString() + "\n";
  EXPECT_NE(c, nullptr) << listing;
  return c;
}

std::shared_ptr<const Chart> LoadFile(const std::string& rel) {
  ChartBuilder::Options opt;
  std::vector<Problem> problems;
  auto c = LoadChartFile(std::string(GRADEFLOW_SOURCE_DIR) + "/" + rel, opt, &problems);
  EXPECT_NE(c, nullptr) << rel;
  return c;
}

/// The top level of a chart's drawing with the words of `catalog` (empty when the chart does
/// not load: Load has failed the test).
LevelLayout TopLevel(std::string_view xml, const TagCatalog& catalog) {
  auto c = Load(xml, &catalog);
  return c ? LayoutChart(*c, {}, &catalog).levels[0] : LevelLayout{};
}

const StepBox& StepOf(const LevelLayout& l, std::string_view id) {
  for (const auto& s : l.steps)
    if (s.id == id) return s;
  ADD_FAILURE() << "no step " << id;
  static StepBox none;
  return none;
}
const TransitionBar& TransitionOf(const LevelLayout& l, std::string_view id) {
  for (const auto& t : l.transitions)
    if (t.id == id) return t;
  ADD_FAILURE() << "no transition " << id;
  static TransitionBar none;
  return none;
}

// No two step boxes of a level overlap, and no transition bar sits inside a step box.
void ExpectNoOverlap(const LevelLayout& l) {
  for (std::size_t i = 0; i < l.steps.size(); ++i) {
    const auto& a = l.steps[i];
    EXPECT_GE(a.x - a.w / 2, 0) << a.id;
    EXPECT_GE(a.y - a.h / 2, 0) << a.id;
    EXPECT_LE(a.x + a.w / 2, l.width) << a.id;
    EXPECT_LE(a.y + a.h / 2, l.height) << a.id;
    for (std::size_t j = i + 1; j < l.steps.size(); ++j) {
      const auto& b = l.steps[j];
      const bool apart = std::abs(a.x - b.x) >= (a.w + b.w) / 2 ||
                         std::abs(a.y - b.y) >= (a.h + b.h) / 2;
      EXPECT_TRUE(apart) << a.id << " overlaps " << b.id;
    }
    for (const auto& t : l.transitions) {
      const bool inside = std::abs(a.x - t.x) < a.w / 2 && std::abs(a.y - t.y) < a.h / 2;
      EXPECT_FALSE(inside) << t.id << " inside " << a.id;
    }
  }
}

// A generated grade change: a macro step whose inside splits into `branches` parallel branches,
// branch k a sequence of k+1 ramps, then a parallel join.
std::string Generated(int branches) {
  std::string inside, join_from, split_to;
  for (int k = 0; k < branches; ++k) {
    const std::string b = "b" + std::to_string(k);
    split_to += (k ? " " : "") + b + "_0";
    for (int i = 0; i <= k; ++i) {
      const std::string s = b + "_" + std::to_string(i);
      inside += "<ramp id=\"" + s + "\" tag=\"u" + std::to_string(k) + "\" target=\"" +
                std::to_string(i + 1) + "\" duration=\"" + std::to_string(10 * (i + 1)) + "\"/>\n";
      if (i < k)
        inside += "<transition id=\"t_" + s + "\" from=\"" + s + "\" to=\"" + b + "_" +
                  std::to_string(i + 1) + "\" condition=\"" + s + ".t &gt;= " +
                  std::to_string(10 * (i + 1)) + "\"/>\n";
    }
    join_from += (k ? " " : "") + b + "_" + std::to_string(k);
  }
  return R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="generated">
<step id="A" initial="true" label="Grade A"/>
<transition id="go" from="A" to="M" condition="A.t &gt;= 10"/>
<macrostep id="M" label="change">
<step id="M_in" enter="true"/>
<transition id="split" from="M_in" to=")" +
         split_to + R"("/>
)" + inside +
         R"(<transition id="join" from=")" + join_from + R"(" to="M_out" condition="b0_0.t &gt;= 60"/>
<step id="M_out" exit="true"/>
</macrostep>
<transition id="done" from="M" to="B" condition="abs(x1 - 9) &lt; 0.05 and not alarm"/>
<step id="B"/>
</chart>)";
}

TEST(Layout, GeneratedChartHasBranchesSideBySide) {
  const int kBranches = 8;
  auto c = Load(Generated(kBranches));
  ASSERT_TRUE(c);
  const ChartLayout lay = LayoutChart(*c);
  ASSERT_EQ(lay.levels.size(), 2u);
  const LevelLayout& top = lay.levels[0];
  EXPECT_EQ(top.macro, "");
  EXPECT_FALSE(top.from_chart);
  // Top level: A, go, M, done, B straight down.
  EXPECT_DOUBLE_EQ(StepOf(top, "A").x, StepOf(top, "M").x);
  EXPECT_DOUBLE_EQ(StepOf(top, "M").x, StepOf(top, "B").x);
  EXPECT_LT(StepOf(top, "A").y, TransitionOf(top, "go").y);
  EXPECT_LT(TransitionOf(top, "go").y, StepOf(top, "M").y);
  EXPECT_LT(StepOf(top, "M").y, StepOf(top, "B").y);
  EXPECT_EQ(StepOf(top, "M").kind, StepKind::kMacro);

  const LevelLayout* in = lay.Find("M");
  ASSERT_NE(in, nullptr);
  EXPECT_EQ(in->label, "change");
  ExpectNoOverlap(*in);
  // The first step of every branch on one row, left to right in document order, one column
  // apart; each branch a straight vertical line.
  double prev = -1;
  for (int k = 0; k < kBranches; ++k) {
    const std::string b = "b" + std::to_string(k);
    const auto& first = StepOf(*in, b + "_0");
    EXPECT_DOUBLE_EQ(first.y, StepOf(*in, "b0_0").y);
    if (k > 0) {
      EXPECT_NEAR(first.x - prev, LayoutMetrics{}.column, 1e-9) << b;
    }
    prev = first.x;
    for (int i = 1; i <= k; ++i) {
      const auto& s = StepOf(*in, b + "_" + std::to_string(i));
      EXPECT_DOUBLE_EQ(s.x, first.x) << s.id;
      EXPECT_NEAR(s.y - first.y, i * LayoutMetrics{}.pitch, 1e-9) << s.id;
    }
  }
  // The join is below the longest branch, centred under the branches.
  const auto& join = TransitionOf(*in, "join");
  const auto& last = StepOf(*in, "b7_7");
  EXPECT_GT(join.y, last.y);
  EXPECT_NEAR(join.x, (StepOf(*in, "b0_0").x + StepOf(*in, "b7_0").x) / 2, 1e-9);
  EXPECT_DOUBLE_EQ(TransitionOf(*in, "split").x, join.x);
  // One parallel split bar spanning all branches, one parallel join bar.
  int splits = 0, joins = 0;
  for (const auto& b : in->bars) {
    if (b.kind == BranchBar::Kind::kParallelSplit) {
      ++splits;
      EXPECT_EQ(b.element, "split");
      EXPECT_LT(b.x1, StepOf(*in, "b0_0").x);
      EXPECT_GT(b.x2, StepOf(*in, "b7_0").x);
      EXPECT_GT(b.y, TransitionOf(*in, "split").y);
      EXPECT_LT(b.y, StepOf(*in, "b0_0").y - StepOf(*in, "b0_0").h / 2);
    }
    if (b.kind == BranchBar::Kind::kParallelJoin) {
      ++joins;
      EXPECT_EQ(b.element, "join");
      EXPECT_LT(b.y, join.y);
      EXPECT_GT(b.y, last.y + last.h / 2);
    }
  }
  EXPECT_EQ(splits, 1);
  EXPECT_EQ(joins, 1);
  // Every link is orthogonal, and the short branch b0 runs down to the join bar.
  bool b0_to_join = false;
  for (const auto& l : in->links) {
    ASSERT_GE(l.points.size(), 2u);
    for (std::size_t i = 1; i < l.points.size(); ++i) {
      const bool ortho = l.points[i].first == l.points[i - 1].first ||
                         l.points[i].second == l.points[i - 1].second;
      EXPECT_TRUE(ortho) << l.from << "->" << l.to;
    }
    if (l.from == "b0_0" && l.to == "join") {
      b0_to_join = true;
      EXPECT_DOUBLE_EQ(l.points.front().first, StepOf(*in, "b0_0").x);
      EXPECT_NEAR(l.points.back().second, join.y - 14, 1e-9);
    }
  }
  EXPECT_TRUE(b0_to_join);
}

TEST(Layout, WordsForElements) {
  TagCatalog cat;
  auto add = [&](const char* name, ValueType type, const char* unit) {
    TagCatalog::Entry e;
    e.name = name;
    e.type = type;
    e.unit = unit;
    cat.tags.push_back(e);
  };
  add("LC2.ff", ValueType::kReal, "V");
  add("LC1.ff", ValueType::kReal, "V");
  add("LC1.sp", ValueType::kReal, "cm");
  add("x1", ValueType::kReal, "cm");
  add("alarm", ValueType::kBool, "");
  auto c = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="words">
<step id="S0" initial="true"><action qualifier="S">LC1.ff = 2.5</action></step>
<transition id="T0" from="S0" to="R" condition="S0.t &gt;= 30"/>
<ramp id="R" tag="LC2.ff" target="2.62" duration="45"/>
<transition id="T1" from="R" to="C" condition="R.t &gt;= 45 and abs(x1 - 9) &lt; 0.05 &amp;&amp; !alarm"/>
<stepchange id="C" tag="LC1.ff" value="3.02"/>
<transition id="T2" from="C" to="F" condition="true"/>
<functiontable id="F" tag="LC1.sp"><point t="0" value="7"/><point t="50" value="9"/></functiontable>
<transition id="T3" from="F" to="S0" condition="F.t &gt; 50 or x1 &gt;= 9"/>
</chart>)",
                &cat);
  ASSERT_TRUE(c);
  const ChartLayout lay = LayoutChart(*c, {}, &cat);
  const LevelLayout& l = lay.levels[0];
  EXPECT_EQ(StepOf(l, "R").text, "ramp LC2.ff to 2.62 V over 45 s");
  EXPECT_EQ(StepOf(l, "R").tag, "LC2.ff");
  EXPECT_EQ(StepOf(l, "C").text, "set LC1.ff to 3.02 V");
  EXPECT_EQ(StepOf(l, "F").text, "LC1.sp follows a table 7 → 9 cm over 50 s");
  EXPECT_EQ(StepOf(l, "S0").text, "set LC1.ff to 2.5 V");
  const auto& t0 = TransitionOf(l, "T0");
  EXPECT_EQ(t0.text, "hold 30 s");
  EXPECT_TRUE(t0.is_hold);
  EXPECT_DOUBLE_EQ(t0.hold_seconds, 30);
  const auto& t1 = TransitionOf(l, "T1");
  EXPECT_FALSE(t1.is_hold);
  EXPECT_EQ(t1.text, "R active ≥ 45 s and |x1 − 9| < 0.05 and not alarm");
  ASSERT_EQ(t1.parts.size(), 3u);
  EXPECT_EQ(t1.parts[0].source, "R.t >= 45");
  EXPECT_EQ(t1.parts[1].source, "abs(x1 - 9) < 0.05");
  EXPECT_EQ(t1.parts[1].text, "|x1 − 9| < 0.05");
  EXPECT_EQ(t1.parts[2].source, "!alarm");
  EXPECT_EQ(TransitionOf(l, "T2").text, "immediately");
  // A top-level `or` is not split into parts; the loop back to S0 is a back link.
  const auto& t3 = TransitionOf(l, "T3");
  EXPECT_EQ(t3.parts.size(), 1u);
  EXPECT_EQ(t3.text, "F active > 50 s or x1 ≥ 9");
  int back = 0;
  for (const auto& k : l.links)
    if (k.back) {
      ++back;
      EXPECT_EQ(k.from, "T3");
      EXPECT_EQ(k.to, "S0");
      // Runs left of every element and comes down into the top of S0.
      for (const auto& p : k.points) EXPECT_LE(p.first, StepOf(l, "S0").x);
      EXPECT_DOUBLE_EQ(k.points.back().first, StepOf(l, "S0").x);
      EXPECT_DOUBLE_EQ(k.points.back().second, StepOf(l, "S0").y - StepOf(l, "S0").h / 2);
      EXPECT_LT(k.points[k.points.size() - 2].second, k.points.back().second);
    }
  EXPECT_EQ(back, 1);
  ExpectNoOverlap(l);
}

// Values are rounded to the tag's resolution and a tag that stands for a plant input says so:
// the optimizer's jump-then-ramp reads as one move, a value of 4.5e-18 V as 0 V.
TEST(Layout, WordsRoundToTheTagsResolution) {
  TagCatalog cat;
  cat.tags.push_back({"LC2.ff", ValueType::kReal, "V", false, "", ResolutionFor(0, 10, false), "u1"});
  cat.tags.push_back({"LC1.sp", ValueType::kReal, "cm", false, "", ResolutionFor(0, 20, false), ""});
  cat.tags.push_back({"LC1.ff", ValueType::kReal, "V", false, "", ResolutionFor(0, 10, false), "u2"});
  const LevelLayout l = TopLevel(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="words">
<step id="S0" initial="true"><action qualifier="S">LC1.ff = 3.024674834878635; LC1.sp = 9</action></step>
<transition id="T0" from="S0" to="R"/>
<ramp id="R" tag="LC2.ff" target="1.0332974117397025" duration="14.226547247956056"><action qualifier="S">LC2.ff = 0.4090655889067787</action></ramp>
<transition id="T1" from="R" to="Z"/>
<ramp id="Z" tag="LC1.ff" target="4.5459265662403236e-18" duration="9.854271278398002"/>
<transition id="T2" from="Z" to="F"/>
<functiontable id="F" tag="LC1.sp"><point t="0" value="7"/><point t="50.000001" value="9.0000004"/></functiontable>
<transition id="T3" from="F" to="S0"/>
</chart>)",
                                 cat);
  ASSERT_FALSE(l.steps.empty());
  EXPECT_EQ(StepOf(l, "S0").text, "set LC1.ff (u2) to 3.02 V, LC1.sp to 9 cm");
  EXPECT_EQ(StepOf(l, "R").text, "LC2.ff (u1) to 0.41 V, then ramp to 1.03 V over 14 s");
  EXPECT_EQ(StepOf(l, "Z").text, "ramp LC1.ff (u2) to 0 V over 9.9 s");
  EXPECT_EQ(StepOf(l, "F").text, "LC1.sp follows a table 7 → 9 cm over 50 s");
  // A table that dips below its ends, or rises above them, says how far.
  const LevelLayout d = TopLevel(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="tables">
<functiontable id="Dip" initial="true" tag="LC1.sp"><point t="0" value="7"/><point t="10" value="6.615"/><point t="50" value="9"/></functiontable>
<transition id="T0" from="Dip" to="Over"/>
<functiontable id="Over" tag="LC1.sp"><point t="0" value="12"/><point t="20" value="13.1234"/><point t="40" value="11.5"/><point t="50" value="12"/></functiontable>
<transition id="T1" from="Over" to="Dip"/>
</chart>)",
                                 cat);
  ASSERT_FALSE(d.steps.empty());
  EXPECT_EQ(StepOf(d, "Dip").text, "LC1.sp follows a table 7 → 9 cm over 50 s (lowest 6.62 cm)");
  EXPECT_EQ(StepOf(d, "Over").text,
            "LC1.sp follows a table 12 → 12 cm over 50 s (lowest 11.5 cm, highest 13.12 cm)");
}

TEST(Layout, ConditionTextHelpers) {
  EXPECT_EQ(ConditionText("Grade_A.t >= 10"), "Grade_A active ≥ 10 s");
  EXPECT_EQ(ConditionText("S1.x and not S2.x"), "S1 active and not S2 active");
  EXPECT_EQ(ConditionText("max(h1, h2) <= -1.5e0"), "max(h1, h2) ≤ −1.5");
  EXPECT_EQ(ConditionText("a == 1 || b != 2"), "a = 1 or b ≠ 2");
  EXPECT_EQ(ConditionText("not (LC1.alarm or LC2.alarm)"), "not (LC1.alarm or LC2.alarm)");
  EXPECT_EQ(ConditionText("x and(y)"), "x and (y)");
  const auto parts = ConditionParts("(a or b) and c > 1 and min(x, y) < 2");
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[0], "(a or b)");
  EXPECT_EQ(parts[1], "c > 1");
  EXPECT_EQ(parts[2], "min(x, y) < 2");
  EXPECT_EQ(ConditionParts("a and b ? c : d").size(), 1u);
  EXPECT_TRUE(ConditionParts("").empty());
}

TEST(Layout, AlternativeBranchesAndParallelFromExample) {
  auto c = LoadFile("examples/every-element.xml");
  ASSERT_TRUE(c);
  const ChartLayout lay = LayoutChart(*c);
  EXPECT_EQ(lay.levels.size(), 4u);  // top, Outer, Middle, Inner
  const LevelLayout& top = lay.levels[0];
  // Some elements have no x/y in this example: the layout is computed.
  EXPECT_FALSE(top.from_chart);
  ExpectNoOverlap(top);
  EXPECT_LT(StepOf(top, "FastRamp").x, StepOf(top, "SlowTable").x);
  EXPECT_DOUBLE_EQ(StepOf(top, "FastRamp").y, StepOf(top, "SlowTable").y);
  bool alt_split = false, alt_join = false, par_split = false, par_join = false;
  for (const auto& b : top.bars) {
    alt_split |= b.kind == BranchBar::Kind::kAlternativeSplit && b.element == "Prepare";
    alt_join |= b.kind == BranchBar::Kind::kAlternativeJoin && b.element == "Fork";
    par_split |= b.kind == BranchBar::Kind::kParallelSplit && b.element == "T_split";
    par_join |= b.kind == BranchBar::Kind::kParallelJoin && b.element == "T_join";
  }
  EXPECT_TRUE(alt_split);
  EXPECT_TRUE(alt_join);
  EXPECT_TRUE(par_split);
  EXPECT_TRUE(par_join);
  const LevelLayout* middle = lay.Find("Middle");
  ASSERT_NE(middle, nullptr);
  EXPECT_EQ(middle->parent, "Outer");
  for (const auto& l : lay.levels) ExpectNoOverlap(l);
}

TEST(Layout, ComputedWhenCoordinatesMissingOrCoincide) {
  // Same coordinates twice: the chart's placement cannot be used, a layout is computed.
  auto c = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="c">
<step id="S0" initial="true" x="0" y="0"/>
<transition id="T" from="S0" to="S1 S2" x="0" y="0"/>
<step id="S1" x="0" y="0"/><step id="S2" x="0" y="0"/>
<transition id="J" from="S1 S2" to="S0" x="0" y="0"/>
</chart>)");
  ASSERT_TRUE(c);
  const auto lay = LayoutChart(*c);
  const auto& l = lay.levels[0];
  EXPECT_FALSE(l.from_chart);
  ExpectNoOverlap(l);
  EXPECT_LT(StepOf(l, "S1").x, StepOf(l, "S2").x);
  EXPECT_DOUBLE_EQ(StepOf(l, "S1").y, StepOf(l, "S2").y);
}

// The library chart's start checks (six branches to final steps beside the change) are drawn in
// narrower columns with narrower boxes; the steps of the main column keep their width.
TEST(Layout, BranchesThatEndTheRunAreNarrower) {
  auto c = LoadFile("library/quadtank/A-B.xml");
  ASSERT_TRUE(c);
  const ChartLayout lay = LayoutChart(*c);
  const LevelLayout& top = lay.levels[0];
  ASSERT_TRUE(top.from_chart);
  const LayoutMetrics m;
  EXPECT_EQ(StepOf(top, "Grade_A").w, m.step_width);
  EXPECT_EQ(StepOf(top, "Grade_B").w, m.step_width) << "a final step in the main column keeps its width";
  EXPECT_LT(StepOf(top, "Refused_x1").w, m.step_width);
  const double gap = StepOf(top, "Refused_x2").x - StepOf(top, "Refused_x1").x;
  EXPECT_NEAR(gap, m.column * 0.8, 1e-9) << "between two narrow columns";
  EXPECT_NEAR(StepOf(top, "Refused_x1").x - StepOf(top, "Grade_A").x, m.column, 1e-9);
  EXPECT_LT(top.width, 7 * m.column + 2 * m.margin + m.text_room) << "narrower than seven full columns";
  ExpectNoOverlap(top);
}

TEST(Layout, ALevelIsAsWideAsItsRightmostWordsNeed) {
  auto c = LoadFile("library/quadtank/A-B.xml");
  ASSERT_TRUE(c);
  const ChartLayout lay = LayoutChart(*c);
  const LevelLayout* change = lay.Find("Change");
  ASSERT_NE(change, nullptr);
  const LayoutMetrics m;
  double right = 0;
  for (const auto& s : change->steps) right = std::max(right, s.x + s.w / 2);
  // The rightmost branch's transitions say "hold 50 s": room for those words, not text_room.
  EXPECT_LT(change->width, right + m.margin + m.text_room / 2);
  for (const auto& t : change->transitions)
    EXPECT_LE(t.x + m.transition_width / 2 + 8 + std::min(m.text_room, 6.3 * static_cast<double>(t.text.size()) + 8),
              change->width - m.margin + 1e-9)
        << t.id << ": its words fit";
}

TEST(Layout, QuadtankExampleJson) {
  auto c = LoadFile("examples/quadtank-a-to-b.xml");
  ASSERT_TRUE(c);
  const auto j = LayoutToJson(LayoutChart(*c));
  EXPECT_EQ(j["format"], "gradeflow-drawing-1");
  ASSERT_EQ(j["levels"].size(), 2u);
  const auto& top = j["levels"][0];
  EXPECT_EQ(top["macro"], "");
  EXPECT_EQ(top["steps"].size(), 3u);
  // Every element has x/y: the chart's placement is used, scaled to fit the boxes.
  EXPECT_TRUE(top["from_chart"]);
  EXPECT_TRUE(j["levels"][1]["from_chart"]);
  const auto& change = j["levels"][1];
  EXPECT_EQ(change["macro"], "Change");
  EXPECT_EQ(change["label"], "change A to B (50 s)");
  bool ff = false;
  for (const auto& s : change["steps"])
    if (s["id"] == "FF_u1") {
      ff = true;
      EXPECT_EQ(s["kind"], "functiontable");
      EXPECT_EQ(s["text"].get<std::string>().rfind("LC2.ff follows a table ", 0), 0u) << s["text"];
      EXPECT_EQ(s["tag"], "LC2.ff");
      EXPECT_TRUE(s["x"].is_number());
    }
  EXPECT_TRUE(ff);
  for (const auto& t : top["transitions"])
    if (t["id"] == "start_change") {
      EXPECT_EQ(t["text"], "hold 10 s");
    }
  for (const auto& k : change["links"]) EXPECT_GE(k["points"].size(), 2u);
}

TEST(Layout, FortyBranchesDoNotOverlap) {
  auto c = Load(Generated(40));
  ASSERT_TRUE(c);
  const auto lay = LayoutChart(*c);
  const auto* in = lay.Find("M");
  ASSERT_NE(in, nullptr);
  EXPECT_EQ(in->steps.size(), 2u + 40u * 41u / 2u);
  ExpectNoOverlap(*in);
}


// A chart made by the chart generator (charts/sequence.h) from six controls with different
// numbers of segments and two setpoint tables: the generator's own x/y are used, scaled, and
// every branch stays a column of its own.
TEST(Layout, ChartFromSequenceGenerator) {
  Sequence seq;
  seq.plant = "quadtank";
  seq.from_grade = "A";
  seq.to_grade = "B";
  seq.horizon = 60;
  for (int k = 0; k < 6; ++k) {
    ControlTrack c;
    c.name = "u" + std::to_string(k + 1);
    c.tag = "P" + std::to_string(k + 1) + ".ff";
    c.unit = "V";
    const int n = 1 + k % 3;
    for (int i = 0; i < n; ++i) {
      SequenceSegment g;
      g.start = 60.0 * i / n;
      g.duration = 60.0 / n;
      g.start_value = 1 + i;
      g.end_value = 2 + i;
      g.order = i % 2 == 0 ? 1 : 0;
      if (g.order == 0) g.end_value = g.start_value;
      c.segments.push_back(g);
    }
    seq.controls.push_back(c);
  }
  for (int k = 0; k < 2; ++k) {
    ReferenceTrack r;
    r.name = "x" + std::to_string(k + 1);
    r.tag = "LC" + std::to_string(k + 1) + ".sp";
    r.unit = "cm";
    r.points = {{0, 7}, {30, 8}, {60, 9}};
    seq.references.push_back(r);
  }
  ChartBuilder::Options opt;
  std::vector<Problem> problems;
  auto chart = BuildSequenceChart(seq, opt, &problems);
  std::string listing;
  for (const auto& p : problems) listing += p.ToString() + "\n";
  ASSERT_NE(chart, nullptr) << listing;
  const ChartLayout lay = LayoutChart(*chart);
  ASSERT_GE(lay.levels.size(), 2u);
  int ramps = 0, tables = 0;
  for (const auto& l : lay.levels) {
    ExpectNoOverlap(l);
    for (const auto& st : l.steps) {
      if (st.kind == StepKind::kRamp) {
        ++ramps;
        EXPECT_NE(st.text.find("ramp"), std::string::npos) << st.text;
        EXPECT_NE(st.text.find(" s"), std::string::npos) << st.text;
      }
      if (st.kind == StepKind::kFunctionTable) {
        ++tables;
        EXPECT_NE(st.text.find(" follows a table "), std::string::npos) << st.text;
        EXPECT_EQ(st.text.find(" follows a table "), st.text.find(' ')) << st.text;
      }
    }
    // Every link is orthogonal and starts and ends on the drawing.
    for (const auto& k : l.links)
      for (const auto& [x, y] : k.points) {
        EXPECT_GE(x, 0);
        EXPECT_LE(x, l.width);
        EXPECT_GE(y, 0);
        EXPECT_LE(y, l.height);
      }
  }
  EXPECT_GT(ramps, 0);
  EXPECT_EQ(tables, 2);
}

}  // namespace
}  // namespace gradeflow::charts

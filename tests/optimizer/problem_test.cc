// The problem description (JSON form, checks, hash), the solver's outcomes beyond Table 3.3
// (infeasible horizon, multistart, other algorithms) and the sequence for the chart.

#include <gtest/gtest.h>

#include <cmath>

#include "charts/sequence.h"
#include "optimizer/optimizer.h"
#include "optimizer/problem.h"
#include "optimizer/sequence.h"
#include "optimizer/study.h"
#include "plants/dcs.h"
#include "plants/registry.h"

namespace gradeflow::optimizer {
namespace {

/// A grade change of the quadruple tank with the default parameterization but its order (and,
/// when given, its segments and times).
Problem Change(const char* from, const char* to, double horizon, int order, int segments = 2,
               Times times = Times::kFree) {
  Problem p;
  p.from = from;
  p.to = to;
  p.horizon = horizon;
  p.default_control.order = order;
  p.default_control.segments = segments;
  p.default_control.times = times;
  return p;
}

using nlohmann::json;

bool Parse(const std::string& text, Problem* p, std::string* error) {
  return ProblemFromJson(json::parse(text), p, error);
}

std::string RefusedBefore(const std::string& text) {
  Problem p;
  std::string error;
  if (!Parse(text, &p, &error)) return error;
  Solution s;
  if (Solve(p, {}, &s, &error)) return "";
  EXPECT_EQ(s.status, Status::kNotSolved);
  return error;
}

TEST(Problem, DefaultsAreTable33s) {
  Problem p;
  EXPECT_DOUBLE_EQ(p.cost_scale, 1.0 / 200);
  EXPECT_TRUE(p.r.empty());  // R = I
  EXPECT_TRUE(p.terminal_states.empty());  // all four levels
  EXPECT_FALSE(p.u0_fixed);
  EXPECT_FALSE(p.common_times);
  EXPECT_EQ(p.plant, "quadtank");
  EXPECT_EQ(p.algorithm, Algorithm::kSlsqp);
  EXPECT_DOUBLE_EQ(p.min_segment, 1.0);
}

TEST(Problem, JsonRoundTripKeepsTheHash) {
  Problem p;
  std::string error;
  ASSERT_TRUE(Parse(R"({"from": "B", "to": "C", "horizon": 100, "cost": {"R": [1, 2], "scale": 0.01},
      "terminal": {"states": ["x1", "x2"], "tolerance": 1e-7},
      "parameterization": {"control": "pwc", "segments": 3, "times": "free", "min_segment": 2, "u0": "fixed"},
      "controls": {"u2": {"order": 1, "segments": 4, "times": "fixed", "max": 8}},
      "algorithm": "cobyla", "multistart": {"count": 2, "seed": 9}})", &p, &error)) << error;
  EXPECT_EQ(p.default_control.order, 0);
  EXPECT_EQ(p.controls.size(), 1u);
  EXPECT_EQ(p.controls[0].order, 1);
  EXPECT_EQ(*p.controls[0].max, 8);
  EXPECT_TRUE(p.u0_fixed);
  EXPECT_EQ(p.multistart, 2);
  Problem q;
  ASSERT_TRUE(ProblemFromJson(json::parse(ProblemToJson(p).dump()), &q, &error)) << error;
  EXPECT_EQ(ProblemHash(p), ProblemHash(q));
  EXPECT_EQ(ProblemToJson(p).dump(), ProblemToJson(q).dump());
  // Resolving the controls against the plant does not change the hash.
  auto plant = plants::MakePlant("quadtank");
  ASSERT_TRUE(ResolveControls(*plant, &q, &error)) << error;
  EXPECT_EQ(q.controls.size(), 2u);
  EXPECT_EQ(ProblemHash(p), ProblemHash(q));
  // Any change changes it.
  q.horizon = 101;
  EXPECT_NE(ProblemHash(p), ProblemHash(q));
  EXPECT_EQ(ProblemHash(p).size(), 16u);
}

TEST(Problem, EveryBadFieldIsRefusedBeforeSolvingNamingIt) {
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 50, "colour": 1})").find("colour: unknown field"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "Q", "horizon": 50})").find("to: unknown grade \"Q\""),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"plant": "boiler", "from": "A", "to": "B", "horizon": 50})").find("plant"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": -5})").find("horizon"), std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B"})").find("horizon"), std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": "50"})").find("horizon: must be a number"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 50, "cost": {"R": [1]}})").find("cost.R"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 50, "terminal": {"states": ["x9"]}})")
                .find("terminal.states"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 50, "parameterization": {"order": 2}})")
                .find("order"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 50, "controls": {"u7": {}}})").find("controls.u7"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 5, "parameterization": {"segments": 10}})")
                .find("do not fit"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 50, "algorithm": "magic"})").find("algorithm"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 50, "start": {"u1": {"values": [1]}}})")
                .find("start.u1.values: needs 3"),
            std::string::npos);
  EXPECT_NE(RefusedBefore(R"({"from": "A", "to": "B", "horizon": 50, "controls": {"u1": {"min": 5, "max": 4}}})")
                .find("controls.u1.min"),
            std::string::npos);
}

TEST(Solve, TooShortAHorizonIsReportedAsNotConvergedOrInfeasibleWithItsBestPoint) {
  Problem p = Change("A", "B", 3, 0);  // the pumps saturate long before the tanks can move 2 cm
  p.max_evaluations = 200;
  Solution s;
  std::string error;
  ASSERT_TRUE(Solve(p, {}, &s, &error)) << error;
  EXPECT_NE(s.status, Status::kConverged);
  EXPECT_GT(s.max_residual, 1e-3);
  EXPECT_EQ(s.controls.size(), 2u);  // the best point is still reported
  EXPECT_FALSE(s.trajectories.t.empty());
}

TEST(Solve, MultistartReportsEveryStartAndKeepsTheBest) {
  Problem p = Change("B", "C", 100, 0);
  p.multistart = 2;
  p.seed = 3;
  std::vector<StartResult> seen;
  SolveOptions o;
  o.trajectories = false;
  o.start_done = [&](const StartResult& r) { seen.push_back(r); };
  Solution s;
  std::string error;
  ASSERT_TRUE(Solve(p, o, &s, &error)) << error;
  ASSERT_EQ(s.starts.size(), 3u);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(s.status, Status::kConverged);
  for (const auto& r : s.starts) {
    if (r.status == Status::kConverged) {
      EXPECT_GE(r.cost, s.cost - 1e-9);
    }
  }
  EXPECT_NEAR(s.cost, 1.0672891652739942, 2e-4);
}

TEST(Solve, ProgressCanStopTheSolve) {
  Problem p = Change("A", "B", 50, 1);
  SolveOptions o;
  int calls = 0;
  o.progress = [&](const Progress&) { return ++calls < 3; };
  Solution s;
  std::string error;
  ASSERT_TRUE(Solve(p, o, &s, &error)) << error;
  EXPECT_EQ(s.status, Status::kNotConverged);
  EXPECT_LT(s.iterations, 10);
}

TEST(Solve, AuglagAlsoReachesThePwc2Optimum) {
  Problem p = Change("A", "B", 50, 0);
  p.algorithm = Algorithm::kAuglag;
  p.max_evaluations = 3000;
  SolveOptions o;
  o.trajectories = false;
  Solution s;
  std::string error;
  ASSERT_TRUE(Solve(p, o, &s, &error)) << error;
  EXPECT_EQ(s.algorithm, "auglag");
  EXPECT_LT(s.max_residual, 1e-6);
  EXPECT_NEAR(s.cost, 1.5308757663293546, 1e-3);
}

// Loose tolerances while the terminal constraints are far from met: less work, the same result
// (Table 3.3's B→C PWC-2: 26 of its 30 evaluations are in the loose phase).
TEST(Solve, AdaptiveAccuracyChangesTheWorkNotTheResult) {
  Problem p = Change("B", "C", 100, 0);
  Solution on, off;
  SolveOptions o;
  std::string error;
  ASSERT_TRUE(Solve(p, o, &on, &error)) << error;
  o.adaptive_accuracy = false;
  ASSERT_TRUE(Solve(p, o, &off, &error)) << error;
  EXPECT_EQ(on.status, Status::kConverged);
  EXPECT_EQ(off.status, Status::kConverged);
  EXPECT_NEAR(on.cost, off.cost, 1e-8);
  EXPECT_NEAR(on.cost, 1.0672891652739942, 2e-8);  // the scipy reference
  EXPECT_LT(on.max_residual, 1e-6);
  for (std::size_t j = 0; j < on.controls.size(); ++j)
    for (std::size_t k = 0; k < on.controls[j].segments.size(); ++k) {
      EXPECT_NEAR(on.controls[j].segments[k].start, off.controls[j].segments[k].start, 1e-5);
      EXPECT_NEAR(on.controls[j].segments[k].start_value, off.controls[j].segments[k].start_value, 1e-6);
    }
  EXPECT_LE(std::abs(on.iterations - off.iterations), 2);
  EXPECT_LT(on.integrator_steps, 0.8 * static_cast<double>(off.integrator_steps))
      << on.integrator_steps << " against " << off.integrator_steps;
  ASSERT_EQ(on.trajectories.t.size(), off.trajectories.t.size());
  EXPECT_NEAR(on.trajectories.x.back()[2], off.trajectories.x.back()[2], 1e-7);
}

// Thesis 3.9's comparison: each parameterization against a fine discretization; the case
// replaces the problem's own parameterization and start, the bounds stay.
TEST(Study, EveryCaseAgainstTheFineDiscretization) {
  Problem p = Change("C", "A", 70, 0, 7);  // replaced by every case
  StudyOptions o;
  o.cases = {"pwl-4-fixed", "pwc-2-free", "pwl-2-free"};
  o.fine_segments = 16;
  std::vector<std::string> seen;
  o.row_done = [&](const StudyRow& r) { seen.push_back(r.parameterization); };
  Study st;
  std::string error;
  ASSERT_TRUE(RunStudy(p, o, &st, &error)) << error;
  EXPECT_EQ(seen, (std::vector<std::string>{"pwl-16-fixed", "pwl-4-fixed", "pwc-2-free", "pwl-2-free"}));
  ASSERT_EQ(st.rows.size(), 4u);
  EXPECT_TRUE(st.rows[0].fine);
  const double fine = st.rows[0].solution.cost;
  const double expected[] = {0.7863621521443114, 0.9675558321468545, 0.788843};  // the reference
  for (std::size_t i = 1; i < st.rows.size(); ++i) {
    const auto& r = st.rows[i];
    EXPECT_FALSE(r.fine);
    EXPECT_EQ(r.solution.status, Status::kConverged) << r.parameterization;
    EXPECT_NEAR(r.solution.cost, expected[i - 1], 2e-6) << r.parameterization;
    EXPECT_DOUBLE_EQ(r.suboptimality, r.solution.cost - fine);
    EXPECT_GT(r.suboptimality, 0) << r.parameterization;
    EXPECT_DOUBLE_EQ(r.relative, r.suboptimality / fine);
    EXPECT_TRUE(r.solution.trajectories.t.empty());
  }
  // The finer discretization is cheaper still: 40 ramps reach the thesis's RIOTS value.
  EXPECT_LT(fine, 0.7863);
  const auto j = StudyToJson(p, st);
  EXPECT_EQ(j["study"]["cases"].size(), 3u);
  EXPECT_EQ(j["study"]["fine"]["parameterization"], "pwl-16-fixed");
  EXPECT_FALSE(j["study"]["fine"].contains("suboptimality"));
}

TEST(Study, BadCasesAreRefusedBeforeAnySolve) {
  Problem p = Change("A", "B", 50, 1);
  StudyOptions o;
  int solved = 0;
  o.row_done = [&](const StudyRow&) { ++solved; };
  Study st;
  std::string error;
  o.cases = {"pwc-2-free", "pwl-0-fixed"};
  EXPECT_FALSE(RunStudy(p, o, &st, &error));
  EXPECT_NE(error.find("\"pwl-0-fixed\" is not a parameterization"), std::string::npos) << error;
  o.cases = {"pwl-4-sometimes"};
  EXPECT_FALSE(RunStudy(p, o, &st, &error));
  o.cases = {"pwc-2-free"};
  o.fine_segments = 1;
  EXPECT_FALSE(RunStudy(p, o, &st, &error));
  EXPECT_NE(error.find("2 to 1000 segments"), std::string::npos) << error;
  o.fine_segments = 10;
  p.to = "Q";
  EXPECT_FALSE(RunStudy(p, o, &st, &error));
  EXPECT_NE(error.find("unknown grade"), std::string::npos) << error;
  EXPECT_EQ(solved, 0);
  EXPECT_TRUE(st.rows.empty());
  // The names round-trip.
  ControlSpec c;
  ASSERT_TRUE(ParseParameterization("pwl-12-free", &c, &error)) << error;
  Problem q;
  q.default_control = c;
  EXPECT_EQ(ParameterizationName(q), "pwl-12-free");
}

TEST(Sequence, FeedforwardsOfTheCrossedLoopsAndPredictedSetpoints) {
  Problem p = Change("A", "B", 50, 1, 4, Times::kFixed);
  Solution s;
  std::string error;
  ASSERT_TRUE(Solve(p, {}, &s, &error)) << error;
  auto plant = plants::MakePlant("quadtank");
  plants::DcsConfig dcs;
  std::vector<std::string> errors;
  ASSERT_TRUE(plants::FindDcsConfig("quadtank", &dcs, &errors));
  charts::Sequence q;
  ASSERT_TRUE(ToSequence(p, s, *plant, dcs, &q, &error)) << error;
  ASSERT_EQ(q.controls.size(), 2u);
  EXPECT_EQ(q.controls[0].tag, "LC2.ff");  // u1 is driven by LC2 (x2)
  EXPECT_EQ(q.controls[1].tag, "LC1.ff");  // u2 by LC1 (x1)
  EXPECT_EQ(q.controls[0].segments.size(), 4u);
  EXPECT_DOUBLE_EQ(q.controls[0].segments[1].start, 12.5);
  ASSERT_EQ(q.references.size(), 2u);
  EXPECT_EQ(q.references[0].tag, "LC1.sp");
  EXPECT_NEAR(q.references[0].points.front().value, 7.0, 1e-9);   // x1 at grade A
  EXPECT_NEAR(q.references[0].points.back().value, 9.0, 1e-6);    // x1 at grade B
  EXPECT_NEAR(q.references[0].points.back().t, 50, 1e-12);
  // The start check: the loops' levels within 1 % and the upper tanks' (no loop measures them)
  // within 1 % of the largest loop-measured level (x2 = 12 cm), all at grade A; both loops in
  // auto.
  ASSERT_EQ(q.start_check.values.size(), 4u);
  std::vector<std::string> checked;
  for (const auto& v : q.start_check.values) {
    checked.push_back(v.tag);
    const int i = plant->FindState(v.tag);
    ASSERT_GE(i, 0) << v.tag;
    EXPECT_DOUBLE_EQ(v.value, s.x0[static_cast<std::size_t>(i)]) << v.tag;
    const double scale = v.tag == "x3" || v.tag == "x4" ? 12.0 : v.value;
    EXPECT_NEAR(v.tolerance, 0.01 * scale, 1e-12) << v.tag;
    EXPECT_EQ(v.unit, "cm");
  }
  EXPECT_EQ(checked, (std::vector<std::string>{"x1", "x2", "x3", "x4"}));
  EXPECT_EQ(q.start_check.modes.size(), 2u);
  std::vector<charts::Problem> problems;
  auto chart = charts::BuildSequenceChart(q, {}, &problems);
  EXPECT_TRUE(chart != nullptr) << (problems.empty() ? "" : problems[0].ToString());
}

}  // namespace
}  // namespace gradeflow::optimizer

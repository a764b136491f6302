// The live core's typed answers and snapshots (host/views.h): what a reply and a published run
// carry, without JSON or HTTP. The host runs its scans without the loop thread (RunScans).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "engine/command.h"
#include "host/host.h"

namespace gradeflow::host {
namespace {

const std::string kLibrary = std::string(GRADEFLOW_SOURCE_DIR) + "/library/quadtank";

std::unique_ptr<Host> MakeHost(const std::string& grade = "A") {
  HostOptions ho;
  ho.plant.plant = "quadtank";
  ho.plant.grade = grade;
  std::vector<std::string> errors;
  auto h = Host::Create(ho, &errors);
  EXPECT_NE(h, nullptr) << (errors.empty() ? "" : errors[0]);
  if (!h) return h;
  std::vector<std::string> warnings;
  h->SetLibrary(LibrarySource::Load(kLibrary, {}, h->Catalog(), &warnings));
  return h;
}

/// Submits a request and runs one scan, in which it is applied. @returns its reply.
Reply Apply(Host& h, Request r) {
  std::optional<Reply> got;
  r.done = [&got](Reply reply) { got = std::move(reply); };
  EXPECT_TRUE(h.Submit(std::move(r)));
  h.RunScans(1);
  EXPECT_TRUE(got.has_value()) << "answered in the scan that applied it";
  return got ? *got : Reply{};
}

Reply StartRun(Host& h, const std::string& chart, charts::Mode mode = charts::Mode::kAuto) {
  Request r;
  r.op = Request::Op::kStartRun;
  r.chart = chart;
  r.mode = mode;
  r.user = "op1";
  return Apply(h, std::move(r));
}

Reply RunCommand(Host& h, const std::string& run, engine::Command cmd) {
  Request r;
  r.op = Request::Op::kCommand;
  r.run = run;
  r.command = std::move(cmd);
  return Apply(h, std::move(r));
}

TEST(HostViews, AStartAnswersWithTheRunCreatedAsPublished) {
  auto h = MakeHost();
  ASSERT_TRUE(h);
  const Reply r = StartRun(*h, "A-B");
  ASSERT_EQ(r.outcome, Outcome::kCreated) << r.refusal.error;
  EXPECT_EQ(r.op, RequestOp::kStartRun);
  ASSERT_TRUE(r.run);
  EXPECT_EQ(r.run->id, "r1");
  EXPECT_EQ(r.run->chart, "A-B");
  EXPECT_EQ(r.run->instance.run_state, engine::RunState::kRunning);
  EXPECT_EQ(r.run->instance.mode, charts::Mode::kAuto);
  EXPECT_TRUE(r.run->instance.active_steps.empty()) << "the initial steps activate at its first scan";
  EXPECT_FALSE(r.run->valid_commands.empty());
  EXPECT_FALSE(r.run->ended.has_value());
  ASSERT_TRUE(r.run->predicted);
  h->RunScans(1);
  const auto snap = h->snapshot();
  ASSERT_EQ(snap->runs.size(), 1u);
  EXPECT_EQ(snap->runs[0]->id, "r1");
  EXPECT_FALSE(snap->runs[0]->instance.active_steps.empty());
  EXPECT_EQ(snap->current_grade, "A");
  ASSERT_TRUE(snap->alarms);
}

TEST(HostViews, ARefusalNamesWhatIsInTheWayWithTheStateItIsIn) {
  auto h = MakeHost();
  ASSERT_TRUE(h);
  ASSERT_EQ(StartRun(*h, "A-B").outcome, Outcome::kCreated);
  Reply r = StartRun(*h, "A-C");
  EXPECT_EQ(r.outcome, Outcome::kConflict);
  EXPECT_EQ(r.refusal.run, "r1");
  ASSERT_TRUE(r.refusal.run_state.has_value());
  EXPECT_EQ(*r.refusal.run_state, engine::RunState::kRunning);
  EXPECT_NE(r.refusal.error.find("one grade change runs per plant unit at a time"), std::string::npos)
      << r.refusal.error;
  EXPECT_FALSE(r.run) << "a refusal carries no result";

  r = StartRun(*h, "no-such-chart");
  EXPECT_EQ(r.outcome, Outcome::kNotFound);
  EXPECT_EQ(r.refusal.field, "chart");

  engine::Command fire;
  fire.kind = engine::CommandKind::kFire;
  fire.transition = "NoSuchTransition";
  r = RunCommand(*h, "r1", fire);
  EXPECT_EQ(r.outcome, Outcome::kInvalid);
  EXPECT_EQ(r.refusal.field, "transition");
  EXPECT_NE(r.refusal.error.find("no transition 'NoSuchTransition' in chart 'A-B'"), std::string::npos)
      << r.refusal.error;

  engine::Command resume;
  resume.kind = engine::CommandKind::kResume;
  r = RunCommand(*h, "r1", resume);
  EXPECT_EQ(r.outcome, Outcome::kConflict) << "a running run cannot be resumed";
  ASSERT_TRUE(r.refusal.valid_commands.has_value());
  EXPECT_FALSE(r.refusal.valid_commands->empty());
  ASSERT_TRUE(r.refusal.run_state.has_value());
  EXPECT_EQ(*r.refusal.run_state, engine::RunState::kRunning);
}

TEST(HostViews, AStartAtAnotherGradeIsRefusedWithBothGrades) {
  auto h = MakeHost("A");
  ASSERT_TRUE(h);
  const Reply r = StartRun(*h, "B-A");
  ASSERT_EQ(r.outcome, Outcome::kConflict);
  EXPECT_EQ(r.refusal.field, "chart");
  ASSERT_TRUE(r.refusal.grade.has_value());
  EXPECT_EQ(r.refusal.grade->from_grade, "B");
  EXPECT_EQ(r.refusal.grade->current_grade, "A");
  EXPECT_TRUE(h->snapshot()->runs.empty());
}

TEST(HostViews, WritesAnswerWithTheValuesAfterThemAndRefuseAnOwnedTagWithItsOwner) {
  auto h = MakeHost();
  ASSERT_TRUE(h);
  Request w;
  w.op = Request::Op::kWriteTags;
  w.writes = {{"LC1.sp", 7.0}, {"LC1.sp", 7.5}};
  w.user = "op1";
  Reply r = Apply(*h, w);
  ASSERT_EQ(r.outcome, Outcome::kDone) << r.refusal.error;
  EXPECT_EQ(r.op, RequestOp::kWriteTags);
  ASSERT_EQ(r.values.size(), 1u) << "a tag written twice is listed once";
  EXPECT_EQ(r.values[0].first, "LC1.sp");
  EXPECT_DOUBLE_EQ(r.values[0].second, 7.5);

  w.writes = {{"no_such_tag", 1.0}};
  r = Apply(*h, w);
  EXPECT_EQ(r.outcome, Outcome::kNotFound);
  EXPECT_EQ(r.refusal.field, "no_such_tag");

  ASSERT_EQ(StartRun(*h, "A-B").outcome, Outcome::kCreated);
  h->RunScans(200);
  const auto snap = h->snapshot();
  std::string owned;
  for (std::size_t i = 0; i < snap->tags.size() && owned.empty(); ++i)
    if (snap->tags[i].owner == "chart:r1" && h->tag_info()[i].name.find(".sp") != std::string::npos)
      owned = h->tag_info()[i].name;
  ASSERT_FALSE(owned.empty()) << "the chart owns a set point";
  w.writes = {{owned, 8.0}};
  w.user = "op2";
  r = Apply(*h, w);
  EXPECT_EQ(r.outcome, Outcome::kConflict);
  EXPECT_EQ(r.refusal.owner, "chart:r1");
  EXPECT_EQ(r.refusal.field, owned);
}

TEST(HostViews, AnUnchangedRunAndAlarmListKeepTheirPointersAcrossPublications) {
  auto h = MakeHost();
  ASSERT_TRUE(h);
  ASSERT_EQ(StartRun(*h, "A-B").outcome, Outcome::kCreated);
  engine::Command abort;
  abort.kind = engine::CommandKind::kAbort;
  const Reply r = RunCommand(*h, "r1", abort);
  ASSERT_EQ(r.outcome, Outcome::kDone) << r.refusal.error;
  ASSERT_TRUE(r.run);
  EXPECT_EQ(r.run->instance.run_state, engine::RunState::kAborted);
  ASSERT_TRUE(r.run->ended.has_value());
  // The next run is the one scanned; the ended one no longer changes.
  ASSERT_EQ(StartRun(*h, "A-C").outcome, Outcome::kCreated);
  h->RunScans(20);
  const auto first = h->snapshot();
  h->RunScans(20);
  const auto second = h->snapshot();
  ASSERT_NE(first->seq, second->seq);
  ASSERT_EQ(second->runs.size(), 2u);
  EXPECT_EQ(first->runs[0], second->runs[0]) << "an ended run is published once";
  EXPECT_NE(first->runs[1], second->runs[1]) << "the running one anew";
  EXPECT_GT(second->runs[1]->instance.scan, first->runs[1]->instance.scan);
  EXPECT_EQ(first->alarms, second->alarms) << "an unchanged alarm list is shared";
}

// When the change begins (its first firing), the host forecasts it on the plant model: every
// state and input, to the end of the run. On a nominal plant in automatic mode the forecast is
// what then happens, sample for sample.
TEST(HostViews, AChangeIsForecastOnTheModelAndTheForecastIsWhatHappens) {
  auto h = MakeHost();
  ASSERT_TRUE(h);
  ASSERT_EQ(StartRun(*h, "A-B").outcome, Outcome::kCreated);
  std::shared_ptr<const RunView> run;
  auto forecast = [&](const std::string& tag) -> const PredictedTable* {
    for (const auto& p : *run->predicted)
      if (p.step == "forecast" && p.tag == tag) return &p;
    return nullptr;
  };
  // The forecast takes milliseconds on its own thread: scans until it is there, for up to 20 s
  // of wall time (sanitizers, a busy machine).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    h->RunScans(1);
    run = h->snapshot()->runs.at(0);
    if (forecast("x1")) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(run->change_started.has_value()) << "the start fired";
  for (const char* tag : {"x1", "x2", "x3", "x4", "u1", "u2"}) ASSERT_NE(forecast(tag), nullptr) << tag;
  const PredictedTable& x1 = *forecast("x1");
  EXPECT_NEAR(x1.points.front().first, *run->change_started, 0.011) << "it starts where the change began";
  EXPECT_NEAR(x1.points.back().second, 9.0, 0.05) << "grade B's x1 at the end";
  EXPECT_GT(x1.points.back().first, *run->change_started + 49) << "to the end of the 50 s change";
  // What happens: the same model, the same chart in the same mode.
  h->RunScans(static_cast<std::int64_t>((x1.points.back().first - h->snapshot()->time) / 0.01) + 10);
  const TrendWindow w = h->Trend(0, 1e9);
  std::size_t ix1 = 0, iu1 = 0;
  for (std::size_t i = 0; i < h->tag_info().size(); ++i) {
    if (h->tag_info()[i].name == "x1") ix1 = i;
    if (h->tag_info()[i].name == "u1") iu1 = i;
  }
  int compared = 0;
  for (const auto& [t, v] : x1.points) {
    for (std::size_t k = 0; k < w.t.size(); ++k) {
      if (std::abs(w.t[k] - t) > 1e-6) continue;
      EXPECT_NEAR(w.series[ix1][k], v, 1e-6) << "x1 at t = " << t;
      ++compared;
    }
  }
  EXPECT_GE(compared, 40) << "the forecast's points are compared with the trend's";
  const PredictedTable& u1 = *forecast("u1");
  for (const auto& [t, v] : u1.points)
    for (std::size_t k = 0; k < w.t.size(); ++k)
      if (std::abs(w.t[k] - t) < 1e-6) {
        EXPECT_NEAR(w.series[iu1][k], v, 1e-6) << "u1 at t = " << t;
      }
  // The event log says so.
  bool said = false;
  std::uint64_t last = 0;
  for (const auto& e : h->EventsSince(0, 100000, "", &last))
    if (e.contains("type") && e["type"] == "forecast") said = e.value("completed", false);
  EXPECT_TRUE(said) << "a forecast event of a completed change";
}

TEST(HostViews, AWhatIfOfAManualFiringForecastsThePlantWithItAndWithout) {
  auto h = MakeHost();
  ASSERT_TRUE(h);
  ASSERT_EQ(StartRun(*h, "A-B", charts::Mode::kManual).outcome, Outcome::kCreated);
  h->RunScans(2);
  const std::string id = h->snapshot()->runs.at(0)->id;
  auto preview = [&](const char* json) {
    std::string err;
    Request r;
    r.op = Request::Op::kPreview;
    r.run = id;
    r.command = *engine::ParseCommand(json, &err);
    // Answered from the what-if's thread (or at once, refused, from the loop's).
    auto answer = std::make_shared<std::promise<Reply>>();
    std::future<Reply> got = answer->get_future();
    r.done = [answer](Reply reply) { answer->set_value(std::move(reply)); };
    EXPECT_TRUE(h->Submit(std::move(r)));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (got.wait_for(std::chrono::milliseconds(2)) != std::future_status::ready &&
           std::chrono::steady_clock::now() < deadline)
      h->RunScans(1);
    EXPECT_EQ(got.wait_for(std::chrono::seconds(0)), std::future_status::ready) << "answered";
    return got.wait_for(std::chrono::seconds(0)) == std::future_status::ready ? got.get() : Reply{};
  };
  auto last = [](const std::vector<PredictedTable>& ts, const char* tag) -> double {
    for (const auto& t : ts)
      if (t.tag == tag) return t.points.back().second;
    return NAN;
  };
  const Reply fire = preview(R"({"cmd":"fire","transition":"Start"})");
  ASSERT_TRUE(fire.ok()) << fire.refusal.error;
  ASSERT_TRUE(fire.what_if);
  // Firing the start and following the chart: the change to grade B. Not firing: grade A stays.
  EXPECT_NEAR(last(fire.what_if->with, "x1"), 9.0, 0.1);
  EXPECT_NEAR(last(fire.what_if->without, "x1"), 7.0, 0.1);
  EXPECT_GT(fire.what_if->end, h->snapshot()->time + 49);
  // The run itself is untouched: still manual, still at Grade_A.
  const auto run = h->snapshot()->runs.at(0);
  EXPECT_EQ(run->instance.mode, charts::Mode::kManual);
  EXPECT_EQ(run->change_started, std::nullopt);
  // What would be refused is said, and what is not a manual action is not forecast.
  const Reply bad = preview(R"({"cmd":"fire","transition":"Hand_over"})");
  EXPECT_EQ(bad.outcome, Outcome::kConflict);
  EXPECT_NE(bad.refusal.error.find("not enabled"), std::string::npos) << bad.refusal.error;
  Request hold;
  hold.op = Request::Op::kPreview;
  hold.run = id;
  hold.command.kind = engine::CommandKind::kHold;
  EXPECT_EQ(Apply(*h, std::move(hold)).outcome, Outcome::kInvalid);
}

}  // namespace
}  // namespace gradeflow::host

// REST API tests, in process, against the real host: engine, DCS and CVODES plant running on the
// control-loop thread. Every refusal path is checked, and that a refusal changes nothing.

#include <set>

#include "web/http_util.h"
#include "web_test_util.h"

namespace gradeflow::web::testing {
namespace {

using ApiTest = HostFixture;

TEST_F(ApiTest, PlantTagsLoopsGrades) {
  auto r = Call("GET", "/api/v1/plant");
  ASSERT_EQ(r.status, 200);
  auto j = Body(r);
  EXPECT_EQ(j["plant"], "quadtank");
  EXPECT_EQ(j["start_grade"], "A");
  EXPECT_TRUE(j["loop"]["lateness_us"].contains("p99"));
  ASSERT_TRUE(j["loop"]["scan_us"].contains("p99"));
  EXPECT_LE(j["loop"]["scan_us"]["p50"].get<double>(), j["loop"]["scan_us"]["max"].get<double>());

  r = Call("GET", "/api/v1/tags");
  ASSERT_EQ(r.status, 200);
  std::set<std::string> names;
  for (const auto& t : Field(r, "tags")) names.insert(t["name"].get<std::string>());
  for (const char* n : {"x1", "x2", "u1", "LC1.sp", "LC1.pv", "LC2.ff", "LC1.mode"}) EXPECT_TRUE(names.count(n)) << n;

  r = Call("GET", "/api/v1/tags/x1");
  ASSERT_EQ(r.status, 200);
  EXPECT_NEAR(Body(r)["value"].get<double>(), 7.0, 0.05);
  EXPECT_FALSE(Body(r)["writable"].get<bool>());
  EXPECT_EQ(Call("GET", "/api/v1/tags/nope").status, 404);

  r = Call("GET", "/api/v1/loops");
  ASSERT_EQ(r.status, 200);
  ASSERT_EQ(Body(r)["loops"].size(), 2u);
  r = Call("GET", "/api/v1/loops/LC1");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(Body(r)["mode"], "auto");
  EXPECT_EQ(Body(r)["pv_tag"], "x1");
  EXPECT_EQ(Call("GET", "/api/v1/loops/LC9").status, 404);

  r = Call("GET", "/api/v1/grades");
  ASSERT_EQ(r.status, 200);
  EXPECT_GE(Body(r)["grades"].size(), 2u);
  EXPECT_EQ(Body(r)["current"], "A");
}

TEST_F(ApiTest, TagWritesAndTheirRefusals) {
  auto before = Body(Call("GET", "/api/v1/tags/LC1.sp"))["value"].get<double>();
  // Refusals: each leaves the tag as it was.
  struct Case {
    std::string target, body, ct;
    int status;
    std::string field;
  } cases[] = {
      {"/api/v1/tags/LC1.sp", R"({"value": 7.5, "extra": 1})", "application/json", 400, "extra"},
      {"/api/v1/tags/LC1.sp", R"({"value": "7.5"})", "application/json", 400, "value"},
      {"/api/v1/tags/LC1.sp", R"({"takeover": true})", "application/json", 400, "value"},
      {"/api/v1/tags/LC1.sp", R"({"value": 7.5, "takeover": 1})", "application/json", 400, "takeover"},
      {"/api/v1/tags/LC1.sp", R"({"value": 7.5)", "application/json", 400, ""},
      {"/api/v1/tags/LC1.sp", R"([7.5])", "application/json", 400, ""},
      {"/api/v1/tags/LC1.sp", R"({"value": 7.5})", "text/plain", 415, ""},
      {"/api/v1/tags/LC1.sp", R"({"value": 1e400})", "application/json", 400, ""},
      {"/api/v1/tags/LC1.sp", R"({"value": 500})", "application/json", 400, "LC1.sp"},
      {"/api/v1/tags/x1", R"({"value": 7.5})", "application/json", 403, "x1"},
      {"/api/v1/tags/LC1.pv", R"({"value": 7.5})", "application/json", 403, "LC1.pv"},
      {"/api/v1/tags/nope", R"({"value": 7.5})", "application/json", 404, ""},
  };
  for (const auto& c : cases) {
    auto r = Call("PUT", c.target, c.body, c.ct);
    EXPECT_EQ(r.status, c.status) << c.target << " " << c.body << ": " << r.body;
    auto j = Body(r);
    EXPECT_EQ(j["status"], c.status);
    EXPECT_TRUE(j["error"].is_string());
    if (!c.field.empty()) {
      EXPECT_EQ(j.value("field", ""), c.field) << r.body;
    }
  }
  // An oversized body.
  auto big = Call("PUT", "/api/v1/tags/LC1.sp", "{\"value\": 7.5, \"reason\": \"" + std::string(70000, 'x') + "\"}");
  EXPECT_EQ(big.status, 413);
  EXPECT_DOUBLE_EQ(Body(Call("GET", "/api/v1/tags/LC1.sp"))["value"].get<double>(), before);
  // No set event was logged by any of them.
  std::uint64_t last = 0;
  for (const auto& e : host_->EventsSince(0, 1000, "", &last)) EXPECT_NE(e["type"], "set") << e.dump();

  // A good write.
  auto r = Call("PUT", "/api/v1/tags/LC1.sp", R"({"value": 7.2, "user": "op1", "reason": "test"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_DOUBLE_EQ(Body(r)["value"].get<double>(), 7.2);
  EXPECT_TRUE(WaitFor([&] { return Body(Call("GET", "/api/v1/loops/LC1"))["sp"].get<double>() == 7.2; }));
}

TEST_F(ApiTest, LoopWrites) {
  // Manual with an output, then back to auto.
  auto r = Call("PUT", "/api/v1/loops/LC1", R"({"mode": "manual", "out": 3.0})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["mode"], "manual");
  EXPECT_TRUE(WaitFor([&] { return std::abs(Body(Call("GET", "/api/v1/tags/u2"))["value"].get<double>() - 3.0) < 1e-9; }));
  EXPECT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({"mode": "cascade"})").status, 400);
  EXPECT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({"sp": true})").status, 400);
  EXPECT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({"pv": 3})").status, 400);
  EXPECT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({})").status, 400);
  // One bad value refuses the whole request: the mode is not changed either.
  EXPECT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({"mode": "auto", "sp": 900})").status, 400);
  EXPECT_EQ(Body(Call("GET", "/api/v1/loops/LC1"))["mode"], "manual");
  r = Call("PUT", "/api/v1/loops/LC1", R"({"mode": "auto"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["mode"], "auto");
}

TEST_F(ApiTest, RoutesMethodsQueries) {
  EXPECT_EQ(Call("GET", "/api/v1/nothing").status, 404);
  auto r = Call("DELETE", "/api/v1/tags/x1");
  EXPECT_EQ(r.status, 405);
  bool allow = false;
  for (const auto& [k, v] : r.headers) allow = allow || (k == "Allow" && v.find("PUT") != std::string::npos);
  EXPECT_TRUE(allow);
  EXPECT_EQ(Call("POST", "/index.html", "{}").status, 405);
  EXPECT_EQ(Call("GET", "/api/v1/events?since=abc").status, 400);
  EXPECT_EQ(Body(Call("GET", "/api/v1/events?since=-1"))["field"], "since");
  EXPECT_EQ(Body(Call("GET", "/api/v1/events?foo=1"))["field"], "foo");
  EXPECT_EQ(Call("GET", "/api/v1/trend?since=x").status, 400);
  EXPECT_EQ(Call("GET", "/api/v1/tags/%zz").status, 400);
  EXPECT_EQ(Call("GET", "/api/v1/tags/LC1%2Esp").status, 200);
  // A bad escape in a query key is refused even when its value decodes.
  EXPECT_EQ(Call("GET", "/api/v1/events?since%zz=1").status, 400);
  EXPECT_EQ(Call("GET", "/api/v1/ws").status, 426);
  r = Call("GET", "/api/v1");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(Body(r)["routes"].size(), Api::Routes().size());
}

TEST_F(ApiTest, LibraryRoutes) {
  auto r = Call("GET", "/api/v1/library");
  ASSERT_EQ(r.status, 200);
  auto charts = Body(r)["charts"];
  ASSERT_EQ(charts.size(), 2u);
  Json ab;
  for (const auto& c : charts)
    if (c["id"] == "quadtank-a-to-b") ab = c;
  ASSERT_FALSE(ab.is_null());
  EXPECT_EQ(ab["from"], "A");
  EXPECT_EQ(ab["to"], "B");
  EXPECT_EQ(Body(Call("GET", "/api/v1/library/supervision"))["parameterization"], "none");
  EXPECT_EQ(Body(Call("GET", "/api/v1/library/supervision"))["cost"], 0.0);
  r = Call("GET", "/api/v1/library/quadtank-a-to-b/xml");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "application/xml");
  EXPECT_NE(r.body.find("<functiontable id=\"SP_x1\""), std::string::npos);
  EXPECT_EQ(Call("GET", "/api/v1/library/nope").status, 404);
  EXPECT_EQ(Call("GET", "/api/v1/library/nope/xml").status, 404);
  r = Call("GET", "/api/v1/library/quadtank-a-to-b/drawing");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(Body(r)["format"], "gradeflow-drawing-1");
  EXPECT_FALSE(Body(r)["levels"].empty());
}

TEST_F(ApiTest, RunLifecycleSemiAutomatic) {
  // Refusals of the start request.
  EXPECT_EQ(Call("POST", "/api/v1/runs", R"({})").status, 400);
  EXPECT_EQ(Body(Call("POST", "/api/v1/runs", R"({"chart": 3})"))["field"], "chart");
  EXPECT_EQ(Body(Call("POST", "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "mode": "fast"})"))["field"], "mode");
  EXPECT_EQ(Body(Call("POST", "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "speed": 2})"))["field"], "speed");
  EXPECT_EQ(Call("POST", "/api/v1/runs", R"({"chart": "nope"})").status, 404);
  EXPECT_EQ(Body(Call("GET", "/api/v1/runs"))["runs"].size(), 0u);

  auto r = Call("POST", "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "mode": "semi", "user": "op1"})");
  ASSERT_EQ(r.status, 201) << r.body;
  auto run = Body(r);
  EXPECT_EQ(run["id"], "r1");
  EXPECT_EQ(run["run_state"], "running");
  EXPECT_EQ(run["mode"], "semi");
  bool location = false;
  for (const auto& [k, v] : r.headers) location = location || (k == "Location" && v == "/api/v1/runs/r1");
  EXPECT_TRUE(location);
  // One grade change per plant unit.
  r = Call("POST", "/api/v1/runs", R"({"chart": "supervision"})");
  EXPECT_EQ(r.status, 409);
  EXPECT_EQ(Body(r)["run"], "r1");
  // The chart owns the setpoint now.
  r = Call("PUT", "/api/v1/tags/LC1.sp", R"({"value": 7.5})");
  EXPECT_EQ(r.status, 409) << r.body;
  EXPECT_EQ(Body(r)["owner"], "chart:r1");

  // Semi-automatic: the first request appears after Grade_A has been active 10 s.
  Json req;
  ASSERT_TRUE(WaitFor([&] {
    auto j = Body(Call("GET", "/api/v1/runs/r1"));
    if (j["requests"].empty()) return false;
    req = j["requests"][0];
    return true;
  }));
  EXPECT_EQ(req["transition"], "start_change");
  // Command refusals: malformed, unknown names, not valid now. None changes the run.
  struct Case {
    std::string body;
    int status;
    std::string field;
  } cases[] = {
      {R"({"cmd": "jump"})", 400, ""},
      {R"({"cmd": "hold", "bogus": 1})", 400, "bogus"},
      {R"({"cmd": "hold", "t": 5})", 400, "t"},
      {R"({"cmd": "fire", "transition": "nope"})", 400, "transition"},
      {R"({"cmd": "step", "step": "nope", "on": true})", 400, "step"},
      {R"({"cmd": "mode", "mode": "manual", "macro": "Grade_A"})", 400, "macro"},
      {R"({"cmd": "acknowledge", "request": "one"})", 400, ""},
      {R"({"cmd": "resume"})", 409, ""},
      {R"({"cmd": "reset"})", 409, ""},
      {R"({"cmd": "acknowledge", "request": 999})", 409, ""},
      {R"({"cmd": "fire", "transition": "start_change"})", 409, ""},
      {R"(not json)", 400, ""},
  };
  for (const auto& c : cases) {
    r = Call("POST", "/api/v1/runs/r1/commands", c.body);
    EXPECT_EQ(r.status, c.status) << c.body << ": " << r.body;
    auto j = Body(r);
    if (!c.field.empty()) {
      EXPECT_EQ(j.value("field", ""), c.field) << r.body;
    }
    if (c.status == 409) {
      EXPECT_EQ(j["run_state"], "running") << r.body;
      EXPECT_TRUE(j["valid_commands"].is_array());
      EXPECT_NE(std::find(j["valid_commands"].begin(), j["valid_commands"].end(), "hold"),
                j["valid_commands"].end());
    }
  }
  auto now = Body(Call("GET", "/api/v1/runs/r1"));
  EXPECT_EQ(now["run_state"], "running");
  EXPECT_EQ(now["active_steps"][0]["id"], "Grade_A");
  EXPECT_EQ(Call("POST", "/api/v1/runs/r9/commands", R"({"cmd": "hold"})").status, 404);

  // Acknowledge: the chart moves on into the macro step.
  r = Call("POST", "/api/v1/runs/r1/commands",
           Json{{"cmd", "acknowledge"}, {"request", req["request"]}, {"user", "op1"}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["status"], "accepted");
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& s : Field(Call("GET", "/api/v1/runs/r1"), "active_steps"))
      if (s["id"] == "Change") return true;
    return false;
  }));
  // The split into the parallel branches waits for its acknowledgement too.
  Json split;
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& q : Field(Call("GET", "/api/v1/runs/r1"), "requests"))
      if (q["transition"] == "split" && !q["acknowledged"].get<bool>()) split = q;
    return !split.is_null();
  }));
  r = Call("POST", "/api/v1/runs/r1/commands", Json{{"cmd", "acknowledge"}, {"request", split["request"]}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& st : Field(Call("GET", "/api/v1/runs/r1"), "active_steps"))
      if (st["id"] == "SP_x1") return true;
    return false;
  }));
  // Hold and resume.
  r = Call("POST", "/api/v1/runs/r1/commands", R"({"cmd": "hold"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["run"]["run_state"], "held");
  EXPECT_EQ(Body(r)["run"]["valid_commands"][0], "resume");
  r = Call("POST", "/api/v1/runs/r1/commands", R"({"cmd": "hold"})");
  EXPECT_EQ(r.status, 409);
  EXPECT_EQ(Body(r)["run_state"], "held");
  r = Call("POST", "/api/v1/runs/r1/commands", R"({"cmd": "resume"})");
  ASSERT_EQ(r.status, 200);
  // Manual in the macro step, then back to auto needs confirmation (the suggestion preview).
  r = Call("POST", "/api/v1/runs/r1/commands", R"({"cmd": "mode", "mode": "manual"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["run"]["mode"], "manual");
  // Events since a sequence number: monotonic, of this run, without gaps in what is returned.
  r = Call("GET", "/api/v1/runs/r1/events?since=0&limit=1000");
  ASSERT_EQ(r.status, 200);
  auto ev = Body(r)["events"];
  ASSERT_GT(ev.size(), 5u);
  std::uint64_t prev = 0;
  bool acknowledged = false;
  for (const auto& e : ev) {
    EXPECT_GT(e["seq"].get<std::uint64_t>(), prev);
    prev = e["seq"].get<std::uint64_t>();
    EXPECT_EQ(e["run"], "r1");
    acknowledged = acknowledged || e["type"] == "acknowledgement";
  }
  EXPECT_TRUE(acknowledged);
  r = Call("GET", "/api/v1/runs/r1/events?since=" + std::to_string(prev - 2));
  EXPECT_EQ(Body(r)["events"].size(), 2u);
  // Trend: columnar, from the run's start, with the predicted trajectories placed in time.
  ASSERT_TRUE(WaitFor([&] { return !Body(Call("GET", "/api/v1/runs/r1/trend"))["predicted"].empty(); }));
  auto tr = Body(Call("GET", "/api/v1/runs/r1/trend"));
  ASSERT_GT(tr["t"].size(), 5u);
  EXPECT_EQ(tr["t"].size(), tr["series"]["x1"].size());
  EXPECT_GE(tr["t"][0].get<double>(), tr["start"].get<double>() - 1e-9);
  bool sp = false;
  for (const auto& p : tr["predicted"]) sp = sp || p["tag"] == "LC1.sp";
  EXPECT_TRUE(sp);

  // Abort; then a new run can start.
  r = Call("POST", "/api/v1/runs/r1/commands", R"({"cmd": "abort", "reason": "test"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["run"]["run_state"], "aborted");
  EXPECT_FALSE(Body(r)["run"]["ended"].is_null());
  r = Call("POST", "/api/v1/runs", R"({"chart": "supervision", "start": false})");
  ASSERT_EQ(r.status, 201) << r.body;
  EXPECT_EQ(Body(r)["run_state"], "idle");
  EXPECT_EQ(Body(Call("GET", "/api/v1/runs"))["runs"].size(), 2u);
}

TEST_F(ApiTest, AlarmsFollowIsa182) {
  // A loop deviation alarm: LC1's setpoint 2 cm from the level (its limit is 1 cm).
  ASSERT_EQ(Call("PUT", "/api/v1/tags/LC1.sp", R"({"value": 9})").status, 200);
  Json alarm;
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& a : Field(Call("GET", "/api/v1/alarms"), "alarms"))
      if (a["kind"] == "loop" && a["source"] == "LC1") alarm = a;
    return !alarm.is_null();
  }));
  EXPECT_EQ(alarm["state"], "unack");
  const std::string id = std::to_string(alarm["id"].get<std::int64_t>());
  EXPECT_EQ(Call("POST", "/api/v1/alarms/999/acknowledge", "").status, 404);
  EXPECT_EQ(Call("POST", "/api/v1/alarms/x/acknowledge", "").status, 400);
  EXPECT_EQ(Body(Call("POST", "/api/v1/alarms/" + id + "/acknowledge", R"({"bogus": 1})"))["field"], "bogus");
  EXPECT_EQ(Body(Call("POST", "/api/v1/alarms/" + id + "/shelve", R"({"duration": -5})"))["field"], "duration");
  EXPECT_EQ(Call("POST", "/api/v1/alarms/" + id + "/unshelve", "").status, 409);
  // Shelve and unshelve.
  auto r = Call("POST", "/api/v1/alarms/" + id + "/shelve", R"({"duration": 600, "reason": "maintenance"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["state"], "shelved");
  EXPECT_EQ(Call("POST", "/api/v1/alarms/" + id + "/shelve", "").status, 409);
  EXPECT_EQ(Call("POST", "/api/v1/alarms/" + id + "/acknowledge", "").status, 409);
  r = Call("POST", "/api/v1/alarms/" + id + "/unshelve", "");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["state"], "unack");
  // Acknowledge while active: ack.
  r = Call("POST", "/api/v1/alarms/" + id + "/acknowledge", R"({"user": "op1"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["state"], "ack");
  EXPECT_EQ(Call("POST", "/api/v1/alarms/" + id + "/acknowledge", "").status, 409);
  // The level follows the setpoint, the alarm clears; acknowledged, it leaves the list.
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& a : Field(Call("GET", "/api/v1/alarms"), "alarms"))
      if (a["id"] == alarm["id"]) return false;
    return true;
  }, 30));
  // History in the event log.
  std::uint64_t last = 0;
  std::vector<std::string> states;
  for (const auto& e : host_->EventsSince(0, 1000, "", &last))
    if (e["type"] == "alarm-state" && e["alarm"] == alarm["id"]) states.push_back(e["state"]);
  ASSERT_GE(states.size(), 4u);
  EXPECT_EQ(states.front(), "unack");
  EXPECT_EQ(states.back(), "normal");
}

TEST_F(ApiTest, SupervisionAlarmAcknowledgesTheChart) {
  auto r = Call("POST", "/api/v1/runs", R"({"chart": "supervision"})");
  ASSERT_EQ(r.status, 201) << r.body;
  Json alarm;
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& a : Field(Call("GET", "/api/v1/alarms"), "alarms"))
      if (a["kind"] == "supervision") alarm = a;
    return !alarm.is_null();
  }));
  EXPECT_EQ(alarm["source"], "Wait");
  EXPECT_EQ(alarm["run"], "r1");
  r = Call("POST", "/api/v1/alarms/" + std::to_string(alarm["id"].get<int>()) + "/acknowledge", "");
  ASSERT_EQ(r.status, 200) << r.body;
  // The chart's alarm is acknowledged too; the condition clears and the alarm leaves the list.
  ASSERT_TRUE(WaitFor([&] {
    auto run = Body(Call("GET", "/api/v1/runs/r1"));
    return Body(Call("GET", "/api/v1/alarms"))["alarms"].empty();
  }));
  std::uint64_t last = 0;
  bool engine_ack = false;
  for (const auto& e : host_->EventsSince(0, 1000, "r1", &last)) engine_ack = engine_ack || e["type"] == "alarm-acknowledgement";
  EXPECT_TRUE(engine_ack);
}

class DeviationTest : public HostFixture {
 protected:
  DeviationTest() { band_ = 0.002; }  // cm: the levels lag the predicted trajectory by more
};

TEST_F(DeviationTest, LevelOutsideTheBandAroundThePrediction) {
  // Automatic A -> B: the chart drives LC1.sp / LC2.sp with the optimizer's predicted levels.
  auto r = Call("POST", "/api/v1/runs", R"({"chart": "quadtank-a-to-b"})");
  ASSERT_EQ(r.status, 201) << r.body;
  Json alarm;
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& a : Field(Call("GET", "/api/v1/alarms"), "alarms"))
      if (a["kind"] == "deviation") alarm = a;
    return !alarm.is_null();
  }, 20));
  EXPECT_EQ(alarm["run"], "r1");
  EXPECT_TRUE(alarm["source"] == "x1" || alarm["source"] == "x2") << alarm.dump();
  EXPECT_NE(alarm["message"].get<std::string>().find("predicted"), std::string::npos);
  // No deviation alarm is raised while no chart drives the setpoints.
  r = Call("POST", "/api/v1/runs/r1/commands", R"({"cmd": "abort"})");
  ASSERT_EQ(r.status, 200);
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& a : Field(Call("GET", "/api/v1/alarms"), "alarms"))
      if (a["kind"] == "deviation" && a["active"].get<bool>()) return false;
    return true;
  }));
}

/// The fixture's host made again, with other plant options and more charts in its library.
class CustomHostTest : public HostFixture {
 protected:
  void Remake(host::HostOptions ho, const std::vector<std::pair<std::string, std::string>>& charts) {
    api_.reset();
    host_->Stop();
    host_.reset();
    for (const auto& [file, text] : charts) std::ofstream(dir_ / file) << text;
    if (ho.plant.plant.empty()) ho.plant.plant = "quadtank";
    if (ho.plant.grade.empty()) ho.plant.grade = "A";
    ho.speed = speed_;
    ho.publish_every = 0.01;
    std::vector<std::string> errors, warnings;
    host_ = host::Host::Create(ho, &errors);
    ASSERT_NE(host_, nullptr) << (errors.empty() ? "" : errors.front());
    host_->SetLibrary(host::LibrarySource::Load(dir_.string(), extra_charts_, host_->Catalog(), &warnings));
    for (const auto& w : warnings) ADD_FAILURE() << w;
    host_->Start();
    ApiOptions ao;
    ao.static_dir = (dir_ / "static").string();
    ao.write_rate = 0;
    ao.read_rate = 0;
    api_ = std::make_unique<Api>(host_.get(), ao);
  }
  /// Charts given by file beside the library folder's.
  std::vector<std::string> extra_charts_{std::string(GRADEFLOW_SOURCE_DIR) + "/examples/quadtank-a-to-b.xml"};
  /// The listed alarms of one kind.
  std::vector<Json> AlarmsOf(const std::string& kind) {
    std::vector<Json> out;
    for (const auto& a : Field(Call("GET", "/api/v1/alarms"), "alarms"))
      if (a["kind"] == kind) out.push_back(a);
    return out;
  }
  std::vector<std::string> AlarmStates(std::int64_t id) {
    std::uint64_t last = 0;
    std::vector<std::string> states;
    for (const auto& e : host_->EventsSince(0, 100000, "", &last))
      if (e["type"] == "alarm-state" && e["alarm"] == id) states.push_back(e["state"]);
    return states;
  }
};

/// The MPC as the DCS (docs/api.md "blocks"): the block with its live values, its Bode data,
/// writes of mode, set points and manual outputs checked before anything is written.
TEST_F(CustomHostTest, MpcBlockRoutes) {
  host::HostOptions ho;
  ho.plant.config = "thesis-ch4";
  ho.plant.dcs = "quadtank-mpc";
  ho.plant.grade = "P0";
  extra_charts_.clear();
  for (const auto& e : std::filesystem::directory_iterator(dir_))  // the fixture's charts are for the PI loops
    if (e.path().extension() == ".xml") std::filesystem::remove(e.path());
  std::filesystem::copy_file(GRADEFLOW_SOURCE_DIR "/examples/mpc/quadtank-mpc-step.xml", dir_ / "quadtank-mpc-step.xml");
  Remake(ho, {});
  auto r = Call("GET", "/api/v1/blocks");
  ASSERT_EQ(r.status, 200) << r.body;
  const Json blocks = Body(r)["blocks"];
  ASSERT_EQ(blocks.size(), 1u);
  const Json& b = blocks[0];
  EXPECT_EQ(b["name"], "MPC");
  EXPECT_EQ(b["mode"], "auto");
  EXPECT_EQ(b["sample"], 3.0);
  EXPECT_EQ(b["control_mode"], "disturbance observer (mode 4)");
  ASSERT_EQ(b["controlled"].size(), 2u);
  EXPECT_EQ(b["controlled"][0]["name"], "y1");
  EXPECT_EQ(b["controlled"][0]["unit"], "V");
  EXPECT_NEAR(b["controlled"][0]["sp"].get<double>(), b["controlled"][0]["pv"].get<double>(), 1e-6);
  EXPECT_EQ(b["inputs"][1]["out_tag"], "MPC.u2_out");
  EXPECT_EQ(b["fallback"], "none");
  EXPECT_TRUE(b["stable"].get<bool>());
  EXPECT_EQ(Call("GET", "/api/v1/blocks/NOPE").status, 404);
  // The loop on the design model: S(0) = 0 with the disturbance observer, |S| ≤ a few dB.
  r = Call("GET", "/api/v1/blocks/MPC/bode");
  ASSERT_EQ(r.status, 200) << r.body;
  const Json bode = Body(r);
  EXPECT_EQ(bode["w"].size(), 120u);
  EXPECT_EQ(bode["S_db"]["y1"].size(), 120u);
  for (const auto& s0 : bode["static_sensitivity"]) EXPECT_LT(std::abs(s0.get<double>()), 1e-6);
  EXPECT_LT(bode["S_db"]["y1"][0].get<double>(), -20) << "integral action: |S| small at low frequency";
  EXPECT_GT(bode["sensitivity_peak"]["db"].get<double>(), 0);

  // Writes: a set point, checked first; a bad name, value or field refuses the whole request.
  const double y1 = b["controlled"][0]["pv"].get<double>();
  EXPECT_EQ(Call("PUT", "/api/v1/blocks/MPC", R"({"sp": {"y9": 1}})").status, 400);
  EXPECT_NE(Call("PUT", "/api/v1/blocks/MPC", R"({"sp": {"y9": 1}})").body.find("MPC has no such controlled output (y1, y2)"),
            std::string::npos);
  EXPECT_EQ(Call("PUT", "/api/v1/blocks/MPC", R"({"mode": "manual", "sp": {"y1": 99}})").status, 400);
  EXPECT_EQ(Body(Call("GET", "/api/v1/blocks/MPC"))["mode"], "auto") << "nothing was written";
  EXPECT_EQ(Call("PUT", "/api/v1/blocks/MPC", R"({"sp": 3})").status, 400);
  EXPECT_EQ(Call("PUT", "/api/v1/blocks/MPC", R"({"gain": 3})").status, 400);
  EXPECT_EQ(Call("PUT", "/api/v1/blocks/MPC", R"({})").status, 400);
  EXPECT_EQ(Call("PUT", "/api/v1/blocks/MPC", R"({"out": {"u1": 2}})").status, 403) << "locked in auto";
  r = Call("PUT", "/api/v1/blocks/MPC", Json{{"sp", {{"y1", y1 + 0.5}}}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_NEAR(Body(r)["controlled"][0]["sp"].get<double>(), y1 + 0.5, 1e-12);
  EXPECT_TRUE(WaitFor([&] { return Body(Call("GET", "/api/v1/tags/y1"))["value"].get<double>() > y1 + 0.25; }));
  // Manual with an output in one request: the output is written once the block released it.
  r = Call("PUT", "/api/v1/blocks/MPC", R"({"mode": "manual", "out": {"u1": 2.5}, "user": "otto"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["mode"], "manual");
  EXPECT_TRUE(WaitFor([&] { return std::abs(Body(Call("GET", "/api/v1/tags/u1"))["value"].get<double>() - 2.5) < 1e-9; }));
  EXPECT_EQ(Body(Call("GET", "/api/v1/tags/MPC.u1_out"))["writer"], "otto") << "the delayed write is the same user's";
  r = Call("PUT", "/api/v1/blocks/MPC", R"({"mode": "auto"})");
  ASSERT_EQ(r.status, 200) << r.body;
}

TEST_F(CustomHostTest, OverflowAlarmRaisedAcknowledgedReturnsToNormal) {
  speed_ = 60;
  Remake({}, {});
  // Both pumps at full voltage in manual: the upper tanks fill past their 20 cm and spill.
  ASSERT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({"mode": "manual", "out": 10})").status, 200);
  ASSERT_EQ(Call("PUT", "/api/v1/loops/LC2", R"({"mode": "manual", "out": 10})").status, 200);
  std::vector<Json> raised;
  ASSERT_TRUE(WaitFor([&] { return (raised = AlarmsOf("overflow")).size() >= 2; }, 30))
      << Call("GET", "/api/v1/alarms").body;
  for (const auto& a : raised) {
    EXPECT_EQ(a["state"], "unack") << a.dump();
    EXPECT_EQ(a["priority"], "high");
    EXPECT_TRUE(a["active"].get<bool>());
    const std::string tag = a["source"];
    ASSERT_EQ(tag.substr(tag.size() - 9), "_overflow") << tag;
    EXPECT_EQ(a["message"], "tank " + tag.substr(0, tag.size() - 9) + " overflows");
    // The alarm tag is raised, written by the plant only; the level holds at the top.
    auto t = Body(Call("GET", "/api/v1/tags/" + tag));
    EXPECT_EQ(t["value"], 1.0) << t.dump();
    EXPECT_FALSE(t["writable"].get<bool>());
    EXPECT_EQ(Call("PUT", "/api/v1/tags/" + tag, R"({"value": 0})").status, 403);
    EXPECT_NEAR(Body(Call("GET", "/api/v1/tags/" + tag.substr(0, tag.size() - 9)))["value"].get<double>(), 20.0, 1e-6);
  }
  // The first acknowledged while active; the second left unacknowledged.
  const Json first = raised[0], second = raised[1];
  const std::string id1 = std::to_string(first["id"].get<std::int64_t>());
  const std::string id2 = std::to_string(second["id"].get<std::int64_t>());
  auto r = Call("POST", "/api/v1/alarms/" + id1 + "/acknowledge", R"({"reason": "pumps on manual test"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["state"], "ack");
  EXPECT_TRUE(Body(r)["active"].get<bool>());
  // The pumps off: the levels fall, the tanks stop spilling.
  ASSERT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({"out": 0})").status, 200);
  ASSERT_EQ(Call("PUT", "/api/v1/loops/LC2", R"({"out": 0})").status, 200);
  // Acknowledged and returned to normal: it leaves the list. Unacknowledged: rtn-unack.
  Json rtn;
  ASSERT_TRUE(WaitFor([&] {
    bool first_listed = false;
    for (const auto& a : AlarmsOf("overflow")) {
      if (a["id"] == first["id"]) first_listed = true;
      if (a["id"] == second["id"] && a["state"] == "rtn-unack") rtn = a;
    }
    return !first_listed && !rtn.is_null();
  }, 30)) << Call("GET", "/api/v1/alarms").body;
  EXPECT_FALSE(rtn["active"].get<bool>());
  EXPECT_TRUE(rtn["cleared"].is_number());
  EXPECT_EQ(Body(Call("GET", "/api/v1/tags/" + second["source"].get<std::string>()))["value"], 0.0);
  r = Call("POST", "/api/v1/alarms/" + id2 + "/acknowledge", "");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(WaitFor([&] {
    for (const auto& a : AlarmsOf("overflow"))
      if (a["id"] == second["id"]) return false;
    return true;
  }));
  EXPECT_EQ(Call("POST", "/api/v1/alarms/" + id2 + "/acknowledge", "").status, 404);
  // The history in the event log, from raised to normal.
  auto s1 = AlarmStates(first["id"]), s2 = AlarmStates(second["id"]);
  ASSERT_GE(s1.size(), 2u);
  EXPECT_EQ(s1.front(), "unack");
  EXPECT_EQ(s1.back(), "normal");
  ASSERT_GE(s2.size(), 3u);
  EXPECT_EQ(s2.front(), "unack");
  EXPECT_NE(std::find(s2.begin(), s2.end(), "rtn-unack"), s2.end());
  EXPECT_EQ(s2.back(), "normal");
}

TEST_F(CustomHostTest, BadQualityAlarmWhenThePlantSimulationFails) {
  // An inflow into tank 3 at a rate no integrator can follow: CVODES fails at t = 2 s, and the
  // simulator marks every measurement (states and outputs) bad.
  host::HostOptions ho;
  ho.plant.disturb = {"x3:ramp:2:1e300"};
  Remake(ho, {});
  std::vector<Json> bad;
  ASSERT_TRUE(WaitFor([&] { return (bad = AlarmsOf("bad-quality")).size() >= 6; }, 20))
      << Call("GET", "/api/v1/alarms").body;
  std::set<std::string> sources;
  for (const auto& a : bad) {
    sources.insert(a["source"].get<std::string>());
    EXPECT_EQ(a["state"], "unack");
    EXPECT_EQ(a["priority"], "high");
    EXPECT_EQ(a["message"], "tag " + a["source"].get<std::string>() + " has bad quality");
  }
  EXPECT_EQ(sources, (std::set<std::string>{"x1", "x2", "x3", "x4", "y1", "y2"}));
  EXPECT_EQ(Body(Call("GET", "/api/v1/tags/x3"))["quality"], "bad");
  EXPECT_EQ(Body(Call("GET", "/api/v1/tags/u1"))["quality"], "good");
  auto plant = Body(Call("GET", "/api/v1/snapshot"));
  ASSERT_TRUE(plant["plant_error"].is_string()) << plant["plant_error"];
  EXPECT_NE(plant["plant_error"].get<std::string>().find("plant simulation failed at t = 2"), std::string::npos)
      << plant["plant_error"];
  // Acknowledged, it stays listed: the simulation does not recover, so the quality stays bad
  // and the alarm active (there is no return to normal without a restart).
  const std::string id = std::to_string(bad[0]["id"].get<std::int64_t>());
  auto r = Call("POST", "/api/v1/alarms/" + id + "/acknowledge", "");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["state"], "ack");
  const double t0 = Body(Call("GET", "/api/v1/snapshot"))["time"].get<double>();
  ASSERT_TRUE(WaitFor([&] { return Body(Call("GET", "/api/v1/snapshot"))["time"].get<double>() > t0 + 2; }));
  bool listed = false;
  for (const auto& a : AlarmsOf("bad-quality"))
    if (a["id"] == bad[0]["id"]) listed = a["state"] == "ack" && a["active"].get<bool>();
  EXPECT_TRUE(listed);
  EXPECT_EQ(AlarmsOf("bad-quality").size(), 6u) << "one alarm per tag, not one per evaluation";
}

/// The supervision chart, but from grade B.
std::string FromGradeB() {
  std::string c = kSupervisionChart;
  c.replace(c.find("from=\"A\""), 8, "from=\"B\"");
  return c;
}

TEST_F(CustomHostTest, StartRefusedWhenThePlantIsNotAtTheChartsFromGrade) {
  speed_ = 40;  // the level's way back to grade A
  Remake({}, {{"from-b.xml", FromGradeB()}});
  ASSERT_EQ(Body(Call("GET", "/api/v1/grades"))["current"], "A");
  // At grade A, a chart from B is refused before anything starts.
  auto r = Call("POST", "/api/v1/runs", R"({"chart": "from-b", "mode": "auto"})");
  ASSERT_EQ(r.status, 409) << r.body;
  auto j = Body(r);
  EXPECT_EQ(j["error"], "chart 'from-b' starts from grade B, but the plant is at grade A; nothing was started");
  EXPECT_EQ(j["field"], "chart");
  EXPECT_EQ(j["from_grade"], "B");
  EXPECT_EQ(j["current_grade"], "A");
  EXPECT_TRUE(Body(Call("GET", "/api/v1/runs"))["runs"].empty());
  // Off grade A (x1 led to 7.3 cm): between grades; A -> B is refused too.
  ASSERT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({"sp": 7.3})").status, 200);
  ASSERT_TRUE(WaitFor([&] { return Body(Call("GET", "/api/v1/grades"))["current"].is_null(); }, 20));
  r = Call("POST", "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "mode": "semi"})");
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_NE(Body(r)["error"].get<std::string>().find("starts from grade A, but the plant is between grades"),
            std::string::npos) << r.body;
  EXPECT_TRUE(Body(r)["current_grade"].is_null());
  EXPECT_TRUE(Body(Call("GET", "/api/v1/runs"))["runs"].empty());
  // Created without starting it is allowed; its start command is refused the same way.
  r = Call("POST", "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "start": false})");
  ASSERT_EQ(r.status, 201) << r.body;
  r = Call("POST", "/api/v1/runs/r1/commands", R"({"cmd": "start"})");
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_EQ(Body(r)["run_state"], "idle");
  EXPECT_EQ(Body(r)["from_grade"], "A");
  EXPECT_EQ(Body(Call("GET", "/api/v1/runs/r1"))["run_state"], "idle");
  // Back at grade A the same command starts it.
  ASSERT_EQ(Call("PUT", "/api/v1/loops/LC1", R"({"sp": 7})").status, 200);
  ASSERT_TRUE(WaitFor([&] { return Body(Call("GET", "/api/v1/grades"))["current"] == "A"; }, 30));
  r = Call("POST", "/api/v1/runs/r1/commands", R"({"cmd": "start"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["run"]["run_state"], "running");
}

/// A chart that waits on three conditions at once (docs/operator-ui.md, "Waiting on").
const char* const kPartsChart = R"xml(<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="parts test">
  <metadata><grades from="A" to="A"/></metadata>
  <step id="Wait" initial="true"/>
  <transition id="go" from="Wait" to="Done" condition="Wait.t &gt;= 1 and LC1.sp &gt; 7.5 and not (LC1.alarm or x1 &gt; 15)"/>
  <step id="Done"/>
</chart>
)xml";

TEST_F(CustomHostTest, RunStateSaysWhichPartOfAWaitedOnConditionIsFalse) {
  Remake({}, {{"parts.xml", kPartsChart}});
  auto r = Call("POST", "/api/v1/runs", R"({"chart": "parts"})");
  ASSERT_EQ(r.status, 201) << r.body;
  ASSERT_TRUE(Body(r)["waiting_on"].is_array());
  // After the step's second, only the setpoint part is false: the engine's own evaluation.
  Json w;
  ASSERT_TRUE(WaitFor([&] {
    auto run = Body(Call("GET", "/api/v1/runs/r1"));
    if (run["waiting_on"].size() != 1) return false;
    w = run["waiting_on"][0];
    return w["parts"].size() == 3 && w["parts"][0]["value"] == true;
  })) << w.dump();
  EXPECT_EQ(w["transition"], "go");
  EXPECT_EQ(w["value"], false);
  EXPECT_EQ(w["parts"][0]["source"], "Wait.t >= 1");
  EXPECT_EQ(w["parts"][1]["source"], "LC1.sp > 7.5");
  EXPECT_EQ(w["parts"][1]["value"], false);
  EXPECT_EQ(w["parts"][2]["source"], "not (LC1.alarm or x1 > 15)");
  EXPECT_EQ(w["parts"][2]["value"], true);
  // The parts are the drawing's, which the page shows.
  auto d = Body(Call("GET", "/api/v1/library/parts/drawing"));
  Json drawn = Json::array();
  for (const auto& t : d["levels"][0]["transitions"])
    if (t["id"] == "go")
      for (const auto& p : t["parts"]) drawn.push_back(p["source"]);
  ASSERT_EQ(drawn.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(drawn[k], w["parts"][k]["source"]);
  // The same in the WebSocket snapshot.
  auto msg = Json::parse(api_->SnapshotMessage(*host_->snapshot(), std::nullopt));
  ASSERT_EQ(msg["runs"].size(), 1u);
  EXPECT_EQ(msg["runs"][0]["waiting_on"][0]["transition"], "go");
  // The setpoint part becomes true: the transition fires, the chart waits on nothing.
  ASSERT_EQ(Call("PUT", "/api/v1/tags/LC1.sp", R"({"value": 7.8})").status, 200);
  ASSERT_TRUE(WaitFor([&] {
    auto run = Body(Call("GET", "/api/v1/runs/r1"));
    for (const auto& s : run["active_steps"])
      if (s["id"] == "Done") return run["waiting_on"].empty();
    return false;
  }));
}

TEST_F(ApiTest, StaticFiles) {
  auto r = Call("GET", "/");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "text/html; charset=utf-8");
  r = Call("GET", "/app.js");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(Call("GET", "/sub/s.css").content_type, "text/css; charset=utf-8");
  for (const char* bad : {"/../secret.txt", "/sub/../../secret.txt", "/%2e%2e/secret.txt", "/.hidden",
                          "/sub/..%2f..%2fsecret.txt", "/nothing.html"}) {
    r = Call("GET", bad);
    EXPECT_NE(r.status, 200) << bad;
    EXPECT_EQ(r.body.find("TOP-SECRET"), std::string::npos) << bad;
  }
}

TEST_F(ApiTest, RateLimit) {
  ApiOptions ao;
  ao.write_rate = 5;
  ao.write_burst = 5;
  ao.read_rate = 1;  // slow refill: the 40 reads are over the burst however slow each one is
  ao.read_burst = 20;
  Api limited(host_.get(), ao);
  int ok = 0, limited_count = 0;
  for (int i = 0; i < 40; ++i) {
    auto r = Call(limited, "GET", "/api/v1/plant");
    (r.status == 200 ? ok : limited_count) += 1;
    if (r.status == 429) {
      EXPECT_EQ(Body(r)["status"], 429);
    }
  }
  EXPECT_GE(ok, 20);
  EXPECT_GT(limited_count, 0);
  int writes = 0;
  for (int i = 0; i < 10; ++i) writes += Call(limited, "PUT", "/api/v1/tags/LC1.sp", R"({"value": 7})").status == 200;
  EXPECT_LE(writes, 6);
  EXPECT_GE(writes, 5);
}

TEST_F(ApiTest, OpenApiMatchesTheRoutes) {
  auto r = Call("GET", "/api/v1/openapi.json");
  ASSERT_EQ(r.status, 200);
  auto doc = Body(r);
  EXPECT_EQ(doc["openapi"].get<std::string>().substr(0, 2), "3.");
  std::set<std::string> documented, served;
  for (const auto& [path, ops] : doc["paths"].items())
    for (const auto& [method, op] : ops.items()) {
      std::string m = method;
      for (auto& c : m) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      documented.insert(m + " " + path);
      EXPECT_TRUE(op.contains("responses")) << path;
      // Every path parameter is declared.
      for (std::size_t i = path.find('{'); i != std::string::npos; i = path.find('{', i + 1)) {
        const std::string name = path.substr(i + 1, path.find('}', i) - i - 1);
        bool declared = false;
        for (const auto& p : op.value("parameters", Json::array())) declared = declared || p["name"] == name;
        EXPECT_TRUE(declared) << path << " " << name;
      }
    }
  for (const auto& rt : Api::Routes()) served.insert(rt.method + " " + rt.pattern);
  EXPECT_EQ(documented, served);
  // And each served route answers something other than 404 "no such resource" on its pattern.
  for (const auto& rt : Api::Routes()) {
    if (rt.method != "GET") continue;
    std::string path = rt.pattern;
    for (auto i = path.find('{'); i != std::string::npos; i = path.find('{')) path.replace(i, path.find('}') - i + 1, "x");
    auto resp = Call("GET", path);
    EXPECT_EQ(Body(resp).value("error", std::string()).find("no such resource"), std::string::npos) << path;
  }
  // Every $ref resolves.
  std::function<void(const Json&)> refs = [&](const Json& j) {
    if (j.is_object()) {
      if (j.contains("$ref")) {
        const std::string ref = j["$ref"];
        EXPECT_TRUE(doc["components"]["schemas"].contains(ref.substr(ref.rfind('/') + 1))) << ref;
      }
      for (const auto& [k, v] : j.items()) refs(v);
    } else if (j.is_array()) {
      for (const auto& v : j) refs(v);
    }
  };
  refs(doc);
}

TEST_F(ApiTest, SnapshotsAreMonotonicAndTheLoopKeepsTime) {
  auto a = host_->snapshot();
  ASSERT_TRUE(WaitFor([&] { return host_->snapshot()->seq > a->seq + 5; }));
  auto b = host_->snapshot();
  EXPECT_GT(b->time, a->time);
  EXPECT_EQ(b->tags.size(), host_->tag_info().size());
  // Plant time runs at the speed factor (20) of the wall clock. Each end of the window reads a
  // snapshot up to one publication (50 ms, 1 s of plant time) old, and a loaded machine can
  // delay the loop's catching up: over 1 s of wall time the ratio is within 12–24 (speed 1 or
  // 40 would be far outside).
  const auto t0 = host_->snapshot()->time;
  const auto w0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const double dt = host_->snapshot()->time - t0;
  const double dw = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  EXPECT_GT(dt / dw, 12.0);
  EXPECT_LT(dt / dw, 24.0);
  auto msg = Json::parse(api_->SnapshotMessage(*b, std::nullopt));
  EXPECT_EQ(msg["type"], "snapshot");
  EXPECT_TRUE(msg["tags"].contains("x1"));
  auto up = Json::parse(api_->UpdateMessage(*a, *b));
  EXPECT_EQ(up["type"], "update");
  EXPECT_EQ(up["seq"], b->seq);
}

}  // namespace
}  // namespace gradeflow::web::testing

namespace gradeflow::web::testing {
namespace {

TEST(LibrarySourceTest, IndexOfTheQuadtankLibrary) {
  const std::string dir = std::string(GRADEFLOW_SOURCE_DIR) + "/library/quadtank";
  if (!std::filesystem::exists(dir + "/index.json")) GTEST_SKIP() << "no library index at " << dir;
  host::HostOptions ho;
  ho.plant.plant = "quadtank";
  ho.plant.grade = "A";
  std::vector<std::string> errors, warnings;
  auto h = host::Host::Create(ho, &errors);
  ASSERT_NE(h, nullptr);
  auto lib = host::LibrarySource::Load(dir, {}, h->Catalog(), &warnings);
  ASSERT_FALSE(lib.charts().empty());
  for (const auto& w : warnings) ADD_FAILURE() << w;
  const host::LibraryChart* ab = lib.Find("A-B");
  ASSERT_NE(ab, nullptr);
  EXPECT_EQ(ab->info["from"], "A");
  EXPECT_EQ(ab->info["to"], "B");
  EXPECT_TRUE(ab->info["cost"].is_number());
  EXPECT_GT(ab->info["horizon"].get<double>(), 0);
  EXPECT_TRUE(ab->info["parameterization"].is_string());
  EXPECT_TRUE(ab->info["made"].is_string());
  EXPECT_EQ(Json::parse(ab->drawing)["format"], "gradeflow-drawing-1");
}

TEST(LibrarySourceTest, BadChartsAreWarnings) {
  const auto dir = std::filesystem::temp_directory_path() / ("gradeflow-lib-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bad.xml") << "<chart>";
  std::ofstream(dir / "good.xml") << kSupervisionChart;
  host::HostOptions ho;
  ho.plant.plant = "quadtank";
  std::vector<std::string> errors, warnings;
  auto h = host::Host::Create(ho, &errors);
  ASSERT_NE(h, nullptr);
  auto lib = host::LibrarySource::Load(dir.string(), {(dir / "good.xml").string(), (dir / "missing.xml").string()},
                                       h->Catalog(), &warnings);
  EXPECT_EQ(lib.charts().size(), 1u);
  ASSERT_EQ(warnings.size(), 3u);  // bad.xml, the duplicate id "good", missing.xml
  EXPECT_NE(warnings[0].find("bad.xml"), std::string::npos);
  EXPECT_NE(warnings[2].find("missing.xml"), std::string::npos);
  auto none = host::LibrarySource::Load((dir / "nope").string(), {}, h->Catalog(), &warnings);
  EXPECT_TRUE(none.charts().empty());
  EXPECT_NE(warnings.back().find("no such folder"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// The route table's matcher and query check (web/routes.h), on a table of their own.
TEST(RoutesTest, MatchPrefersLiteralSegmentsAndNamesTheAllowedMethods) {
  std::vector<Route> table(4);
  table[0].method = "GET", table[0].pattern = "/api/v1/library/{id}";
  table[1].method = "GET", table[1].pattern = "/api/v1/library/approvals";
  table[2].method = "POST", table[2].pattern = "/api/v1/library/{id}/approve";
  table[3].method = "PUT", table[3].pattern = "/api/v1/library/{id}";
  std::map<std::string, std::string> params;
  std::vector<std::string> allowed;
  EXPECT_EQ(MatchRoute(table, "GET", Split("/api/v1/library/approvals"), &params, &allowed), &table[1]);
  EXPECT_TRUE(params.empty());
  EXPECT_EQ(MatchRoute(table, "HEAD", Split("/api/v1/library/A-B"), &params, &allowed), &table[0]);
  EXPECT_EQ(params["id"], "A-B");
  allowed.clear();
  EXPECT_EQ(MatchRoute(table, "DELETE", Split("/api/v1/library/A-B"), &params, &allowed), nullptr);
  EXPECT_EQ(allowed, (std::vector<std::string>{"GET", "PUT"}));
  allowed.clear();
  EXPECT_EQ(MatchRoute(table, "GET", Split("/api/v1/library/A-B/approve/x"), &params, &allowed), nullptr);
  EXPECT_TRUE(allowed.empty());
}

TEST(RoutesTest, QueryRefusesWhatTheRouteDoesNotAccept) {
  const std::vector<QueryParam> accepted = {{"since", Json{{"type", "integer"}}}, {"until", Json{{"type", "number"}}}};
  Query q;
  HttpResponse err;
  ASSERT_TRUE(q.Parse("/x?since=3&until=2.5", accepted, &err));
  std::uint64_t since = 0;
  double until = 0;
  EXPECT_TRUE(q.Unsigned("since", &since, &err));
  EXPECT_TRUE(q.Number("until", &until, &err));
  EXPECT_EQ(since, 3u);
  EXPECT_EQ(until, 2.5);
  Query bad;
  EXPECT_FALSE(bad.Parse("/x?since=1&limit=5", accepted, &err));
  EXPECT_EQ(err.status, 400);
  EXPECT_EQ(Json::parse(err.body)["error"], "unknown query parameter 'limit' (accepted: since, until)");
  EXPECT_EQ(Json::parse(err.body)["field"], "limit");
  Query nan;
  ASSERT_TRUE(nan.Parse("/x?until=nan", accepted, &err));
  EXPECT_FALSE(nan.Number("until", &until, &err));
  EXPECT_EQ(Json::parse(err.body)["field"], "until");
  Query enc;
  EXPECT_FALSE(enc.Parse("/x?since=%zz", accepted, &err));
  EXPECT_EQ(err.status, 400);
}

/// Every route of the table has a handler, a summary and a known role-matrix action, and no
/// two routes share a method and pattern.
TEST(RoutesTest, TheTableIsComplete) {
  std::set<std::string> seen;
  for (const Route& rt : Api::Routes()) {
    const std::string what = rt.method + " " + rt.pattern;
    EXPECT_TRUE(seen.insert(what).second) << what << " twice";
    EXPECT_NE(rt.handler, nullptr) << what;
    EXPECT_FALSE(rt.summary.empty()) << what;
    if (rt.access != Access::kAnyone && rt.permission != "command") {
      EXPECT_NE(std::string(PermissionFor(rt.permission).action), "unknown") << what << ": " << rt.permission;
    }
  }
}

}  // namespace
}  // namespace gradeflow::web::testing

// REST API tests, in process, against the real host: engine, DCS and CVODES plant running on the
// control-loop thread. Every refusal path is checked, and that a refusal changes nothing.

#include <set>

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
  ao.read_rate = 1000;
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
  // Plant time runs at the speed factor (20) of the wall clock, within a margin.
  const auto t0 = host_->snapshot()->time;
  const auto w0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double dt = host_->snapshot()->time - t0;
  const double dw = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  EXPECT_NEAR(dt / dw, 20.0, 3.0);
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

}  // namespace
}  // namespace gradeflow::web::testing

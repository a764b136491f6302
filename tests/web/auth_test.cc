// Access control, in process, against the real host and a real store (SQLite in a temporary
// folder, Argon2id passwords, the Recorder's thread): every role against every state-changing
// route and command, sessions (login, logout, idle and absolute expiry, forged tokens), CSRF,
// API keys, brute-force back-off, electronic signatures, reasons, and the audit trail of all of
// it, refusals included.

#include <algorithm>
#include <atomic>
#include <iostream>
#include <set>
#include <thread>

#include "store/recorder.h"
#include "store/store.h"
#include "store/utf8.h"
#include "web/auth.h"
#include "web_test_util.h"

namespace gradeflow::web::testing {
namespace {

/// Credentials of one caller.
struct Who {
  std::string cookie;  ///< "gradeflow_session=..."
  std::string csrf;
  std::string key;     ///< API key (Bearer)
  std::string client{"127.0.0.1"};
};

class AuthTest : public HostFixture {
 protected:
  void SetUp() override {
    HostFixture::SetUp();
    if (HasFatalFailure()) return;
    std::ofstream(dir_ / "static" / "login.html") << "<!doctype html><title>login</title>";
    store::StoreOptions so;
    so.path = (dir_ / "records.db").string();
    so.key_file = (dir_ / "records.key").string();
    std::string error;
    store_ = store::Store::Open(so, &error);
    ASSERT_NE(store_, nullptr) << error;
    for (const char* role : {"viewer", "operator", "engineer", "admin"})
      ASSERT_TRUE(store_->AddUser(Name(role), *store::ParseRole(role), Password(Name(role)), &error)) << error;
    recorder_ = std::make_unique<store::Recorder>(store_.get());
    secure_ = MakeApi({});
  }
  void TearDown() override {
    secure_.reset();
    if (host_) host_->Stop();
    if (recorder_) recorder_->Flush();
    recorder_.reset();
    store_.reset();
    HostFixture::TearDown();
  }

  static std::string Password(const std::string& user) { return "secret-" + user + "-pw"; }
  /// The test user of a role.
  static std::string Name(const std::string& role) {
    if (role == "viewer") return "vera";
    if (role == "operator") return "otto";
    if (role == "engineer") return "erin";
    return "ada";
  }

  std::unique_ptr<Api> MakeApi(AuthOptions auth) {
    ApiOptions ao;
    ao.static_dir = (dir_ / "static").string();
    ao.write_rate = 0;
    ao.read_rate = 0;
    ao.store = store_.get();
    ao.recorder = recorder_.get();
    ao.auth = auth;
    return std::make_unique<Api>(host_.get(), ao);
  }

  HttpResponse As(Api& api, const Who& who, const std::string& method, const std::string& target,
                  const std::string& body = "") {
    HttpRequest r;
    r.method = method;
    r.target = target;
    r.body = body;
    r.content_type = body.empty() ? "" : "application/json";
    r.client = who.client;
    r.cookie = who.cookie;
    r.csrf = who.csrf;
    if (!who.key.empty()) r.authorization = "Bearer " + who.key;
    auto p = std::make_shared<std::promise<HttpResponse>>();
    auto f = p->get_future();
    api.Handle(r, [p](HttpResponse resp) { p->set_value(std::move(resp)); });
    EXPECT_EQ(f.wait_for(std::chrono::seconds(20)), std::future_status::ready) << method << " " << target;
    return f.get();
  }
  HttpResponse As(const Who& who, const std::string& method, const std::string& target,
                  const std::string& body = "") {
    return As(*secure_, who, method, target, body);
  }

  static std::string Header(const HttpResponse& r, const std::string& name) {
    for (const auto& [k, v] : r.headers)
      if (k == name) return v;
    return "";
  }

  /// Logs in; fails the test when refused.
  Who Login(Api& api, const std::string& user, const std::string& client = "127.0.0.1") {
    Who anon;
    anon.client = client;
    auto r = As(api, anon, "POST", "/api/v1/session",
                Json{{"user", user}, {"password", Password(user)}}.dump());
    EXPECT_EQ(r.status, 200) << r.body;
    Who w;
    w.client = client;
    const std::string c = Header(r, "Set-Cookie");
    w.cookie = c.substr(0, c.find(';'));
    if (r.status == 200) w.csrf = Body(r)["csrf"];
    return w;
  }
  Who Login(const std::string& user) { return Login(*secure_, user); }

  static store::AuditQuery Q(const std::string& user, const std::string& action, const std::string& result) {
    store::AuditQuery q;
    q.user = user;
    q.action = action;
    q.result = result;
    return q;
  }
  std::vector<store::AuditEntry> AuditQ(const std::string& user, const std::string& action,
                                        const std::string& result) {
    return Audit(Q(user, action, result));
  }
  std::vector<store::AuditEntry> Audit(store::AuditQuery q = {}) {
    recorder_->Flush();
    std::string error;
    auto v = store_->Audit(q, &error);
    EXPECT_TRUE(error.empty()) << error;
    return v;
  }

  std::unique_ptr<store::Store> store_;
  std::unique_ptr<store::Recorder> recorder_;
  std::unique_ptr<Api> secure_;  ///< with access control (api_ is the fixture's open one)
};

TEST_F(AuthTest, WithoutCredentialsOnlyTheLoginIsOpen) {
  Who anon;
  for (const char* t : {"/api/v1/tags", "/api/v1/plant", "/api/v1/session", "/api/v1/runs", "/api/v1/users",
                        "/api/v1", "/app.js"}) {
    auto r = As(anon, "GET", t);
    EXPECT_EQ(r.status, 401) << t << ": " << r.body;
    EXPECT_TRUE(Body(r)["error"].get<std::string>().find("log in") != std::string::npos) << r.body;
  }
  EXPECT_EQ(As(anon, "GET", "/api/v1/openapi.json").status, 200);
  EXPECT_EQ(As(anon, "GET", "/login.html").status, 200);
  auto page = As(anon, "GET", "/");
  EXPECT_EQ(page.status, 303);
  EXPECT_EQ(Header(page, "Location"), "/login.html");
  // A write without credentials changes nothing and is audited (with no user).
  const double before = Body(Call("GET", "/api/v1/tags/LC1.sp"))["value"];  // the open fixture Api
  auto w = As(anon, "PUT", "/api/v1/tags/LC1.sp", R"({"value": 9})");
  EXPECT_EQ(w.status, 401);
  EXPECT_DOUBLE_EQ(Body(Call("GET", "/api/v1/tags/LC1.sp"))["value"].get<double>(), before);
  auto refused = AuditQ("", "", "refused");
  ASSERT_FALSE(refused.empty());
  EXPECT_EQ(refused.back().user, "");
  EXPECT_EQ(refused.back().status, 401);
  EXPECT_EQ(refused.back().target, "PUT /api/v1/tags/LC1.sp");
  // Unauthenticated reads are not audited.
  for (const auto& e : Audit()) EXPECT_NE(e.target, "GET /api/v1/tags") << "reads without a user are noise";
}

TEST_F(AuthTest, LoginSessionLogout) {
  Who anon;
  auto r = As(anon, "POST", "/api/v1/session", Json{{"user", "otto"}, {"password", Password("otto")}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const std::string cookie = Header(r, "Set-Cookie");
  EXPECT_EQ(cookie.rfind("gradeflow_session=", 0), 0u) << cookie;
  for (const char* attr : {"HttpOnly", "SameSite=Strict", "Path=/"})
    EXPECT_NE(cookie.find(attr), std::string::npos) << cookie;
  EXPECT_EQ(cookie.find("Secure"), std::string::npos) << "not over TLS";
  auto j = Body(r);
  EXPECT_EQ(j["user"], "otto");
  EXPECT_EQ(j["role"], "operator");
  EXPECT_EQ(j["csrf"].get<std::string>().size(), 64u);
  EXPECT_GT(j["expires"].get<double>(), store::WallNow() + 11 * 3600);
  EXPECT_EQ(r.body.find("password"), std::string::npos);

  Who op{cookie.substr(0, cookie.find(';')), j["csrf"], "", "127.0.0.1"};
  auto me = As(op, "GET", "/api/v1/session");
  ASSERT_EQ(me.status, 200);
  EXPECT_EQ(Body(me)["user"], "otto");
  EXPECT_EQ(Body(me)["via"], "session");
  EXPECT_EQ(Body(me)["csrf"], j["csrf"]);
  EXPECT_TRUE(Body(me)["permissions"]["command.hold"]["allowed"].get<bool>());
  EXPECT_EQ(Body(me)["permissions"]["command.step"]["refusal"], "forcing a step needs the engineer role; you are operator");
  EXPECT_EQ(As(op, "GET", "/api/v1/tags/x1").status, 200);
  EXPECT_EQ(As(op, "GET", "/").status, 200);

  // Logout needs the CSRF token too; afterwards the cookie is worthless.
  EXPECT_EQ(As(Who{op.cookie, "", "", op.client}, "DELETE", "/api/v1/session").status, 403);
  auto out = As(op, "DELETE", "/api/v1/session");
  EXPECT_EQ(out.status, 200) << out.body;
  EXPECT_NE(Header(out, "Set-Cookie").find("Max-Age=0"), std::string::npos);
  EXPECT_EQ(As(op, "GET", "/api/v1/tags/x1").status, 401);
  // ...also for a fresh server on the same store (the session is gone from it).
  auto api2 = MakeApi({});
  EXPECT_EQ(As(*api2, op, "GET", "/api/v1/tags/x1").status, 401);

  // Wrong password, unknown user: the same answer.
  auto bad = As(anon, "POST", "/api/v1/session", R"({"user": "otto", "password": "nope-nope"})");
  EXPECT_EQ(bad.status, 401);
  auto unknown = As(anon, "POST", "/api/v1/session", R"({"user": "mallory", "password": "nope-nope"})");
  EXPECT_EQ(unknown.status, 401);
  EXPECT_EQ(Body(bad)["error"], Body(unknown)["error"]);
  EXPECT_EQ(As(anon, "POST", "/api/v1/session", R"({"user": "otto"})").status, 400);
  EXPECT_EQ(As(anon, "POST", "/api/v1/session", R"({"user": "otto", "password": "x", "role": "admin"})").status, 400);

  // The audit trail: the login, the logout, the failed logins (never a password).
  auto entries = Audit();
  int logins = 0, failed = 0, logouts = 0;
  for (const auto& e : entries) {
    EXPECT_EQ(e.what.dump().find("secret-"), std::string::npos) << e.what.dump();
    EXPECT_EQ(e.what.dump().find("nope-nope"), std::string::npos) << e.what.dump();
    if (e.action == "login" && e.result == "accepted") {
      ++logins;
      EXPECT_EQ(e.user, "otto");
    }
    if (e.action == "login" && e.result == "refused" && e.status == 401) {
      ++failed;
      EXPECT_EQ(e.user, "");
    }
    if (e.action == "logout" && e.result == "accepted") ++logouts;
  }
  EXPECT_EQ(logins, 1);
  EXPECT_EQ(failed, 2);
  EXPECT_EQ(logouts, 1);
}

TEST_F(AuthTest, ForgedAndExpiredSessions) {
  Who forged{"gradeflow_session=" + std::string(64, 'a'), std::string(64, 'b'), "", "127.0.0.1"};
  EXPECT_EQ(As(forged, "GET", "/api/v1/tags").status, 401);
  EXPECT_EQ(As(forged, "PUT", "/api/v1/tags/LC1.sp", R"({"value": 7})").status, 401);
  Who junk{"gradeflow_session=<script>", "", "", "127.0.0.1"};
  EXPECT_EQ(As(junk, "GET", "/api/v1/tags").status, 401);

  // Idle time-out.
  AuthOptions idle;
  idle.idle_timeout = 1;
  auto api = MakeApi(idle);
  Who w = Login(*api, "vera");
  EXPECT_EQ(As(*api, w, "GET", "/api/v1/tags/x1").status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(1300));
  auto r = As(*api, w, "GET", "/api/v1/tags/x1");
  EXPECT_EQ(r.status, 401);
  EXPECT_NE(Body(r)["error"].get<std::string>().find("log in again"), std::string::npos) << r.body;

  // Absolute lifetime: requests keep it from idling, not from ending.
  AuthOptions life;
  life.lifetime = 1.5;
  life.idle_timeout = 60;
  auto api2 = MakeApi(life);
  Who v = Login(*api2, "vera");
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(As(*api2, v, "GET", "/api/v1/tags/x1").status, 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(900));
  r = As(*api2, v, "GET", "/api/v1/tags/x1");
  EXPECT_EQ(r.status, 401);
  EXPECT_NE(Body(r)["error"].get<std::string>().find("lifetime"), std::string::npos) << r.body;
}

TEST_F(AuthTest, CsrfTokenRequiredWithCookies) {
  Who op = Login("otto");
  const double before = Body(Call("GET", "/api/v1/tags/LC1.sp"))["value"];
  Who missing = op;
  missing.csrf = "";
  auto r = As(missing, "PUT", "/api/v1/tags/LC1.sp", R"({"value": 7.2})");
  EXPECT_EQ(r.status, 403);
  EXPECT_NE(Body(r)["error"].get<std::string>().find("X-CSRF-Token"), std::string::npos);
  Who wrong = op;
  wrong.csrf = std::string(64, '0');
  EXPECT_EQ(As(wrong, "PUT", "/api/v1/tags/LC1.sp", R"({"value": 7.2})").status, 403);
  EXPECT_DOUBLE_EQ(Body(Call("GET", "/api/v1/tags/LC1.sp"))["value"].get<double>(), before);
  // Reads need none; a right token writes.
  EXPECT_EQ(As(missing, "GET", "/api/v1/tags/LC1.sp").status, 200);
  r = As(op, "PUT", "/api/v1/tags/LC1.sp", R"({"value": 7.2, "user": "someone-else"})");
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["writer"], "otto") << "the identified user writes, not the body's `user`";
  auto refused = AuditQ("", "", "refused");
  int csrf = 0;
  for (const auto& e : refused) csrf += e.status == 403 && e.message.find("X-CSRF-Token") != std::string::npos && e.user == "otto";
  EXPECT_EQ(csrf, 2);
  auto accepted = AuditQ("", "tag.write", "accepted");
  ASSERT_EQ(accepted.size(), 1u);
  EXPECT_EQ(accepted[0].user, "otto");
  EXPECT_EQ(accepted[0].role, "operator");
  EXPECT_EQ(accepted[0].target, "LC1.sp");
  EXPECT_DOUBLE_EQ(accepted[0].old_value.get<double>(), before);
  EXPECT_DOUBLE_EQ(accepted[0].new_value.get<double>(), 7.2);
  EXPECT_EQ(accepted[0].status, 200);
}

/// The role checks come from the route table (web/routes.h): every route but those open to
/// anyone refuses a request without credentials, and those answer it; every route whose
/// role-matrix action needs more than a viewer refuses a viewer with that action's words,
/// before its handler reads anything.
TEST_F(AuthTest, EveryRouteIsCheckedAsItsTableEntrySays) {
  const Who viewer = Login(Name("viewer"));
  Principal v;
  v.role = store::Role::kViewer;
  int anyone = 0, refused = 0;
  for (const Route& rt : Api::Routes()) {
    std::string path = rt.pattern;
    for (auto i = path.find('{'); i != std::string::npos; i = path.find('{')) path.replace(i, path.find('}') - i + 1, "x1");
    const std::string what = rt.method + " " + path;
    const auto anon = As(Who{}, rt.method, path, rt.body.is_null() ? "" : "{}");
    if (rt.access == Access::kAnyone) {
      EXPECT_NE(anon.status, 401) << what << " -> " << anon.body;
      ++anyone;
    } else {
      EXPECT_EQ(anon.status, 401) << what << " -> " << anon.body;
    }
    const Permission& p = PermissionFor(rt.permission);
    if (rt.access != Access::kRole || p.role == store::Role::kViewer) continue;
    const auto r = As(viewer, rt.method, path, rt.body.is_null() ? "" : "{}");
    EXPECT_EQ(r.status, 403) << what << " -> " << r.body;
    EXPECT_EQ(Body(r).value("error", std::string()), RoleRefusal(p, v)) << what;
    ++refused;
  }
  EXPECT_EQ(anyone, 2);     // logging in, the OpenAPI document
  // stats reset, tag, loop and controller block writes, run start, a run's what-if, 3 alarm
  // actions, 3 user and 3 key routes, the audit trail (JSON, CSV) and its check
  EXPECT_EQ(refused, 18);
}

/// Every role against every state-changing route and command.
TEST_F(AuthTest, RoleMatrix) {
  std::map<std::string, Who> as;
  for (const char* role : {"viewer", "operator", "engineer", "admin"}) as[role] = Login(Name(role));
  // A run in manual mode, so that every command can be valid.
  auto run = As(as["admin"], "POST", "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "mode": "manual"})");
  ASSERT_EQ(run.status, 201) << run.body;
  const std::string id = Body(run)["id"];
  const std::string cmds = "/api/v1/runs/" + id + "/commands";
  struct Case {
    std::string method, target, body;
    std::string least;  ///< the least role allowed
    std::string words;  ///< the refusal names it
  };
  const double sp = Body(Call("GET", "/api/v1/tags/LC1.sp"))["value"];
  const std::string spv = Json(sp).dump();
  std::vector<Case> cases = {
      {"PUT", "/api/v1/tags/LC1.sp", R"({"value": )" + spv + "}", "operator", "writing a tag"},
      {"PUT", "/api/v1/loops/LC1", R"({"sp": )" + spv + "}", "operator", "changing a loop"},
      {"POST", "/api/v1/runs", R"({"chart": "supervision", "start": false})", "operator", "starting a grade change"},
      {"POST", cmds, R"({"cmd": "hold"})", "operator", "holding a run"},
      {"POST", cmds, R"({"cmd": "resume"})", "operator", "resuming a run"},
      {"POST", cmds, R"({"cmd": "start"})", "operator", "starting a run"},
      {"POST", cmds, R"({"cmd": "acknowledge", "request": 99})", "operator", "acknowledging a request or an alarm"},
      {"POST", cmds, R"({"cmd": "fire", "transition": "nope"})", "operator", "firing a transition"},
      {"POST", cmds, R"({"cmd": "mode", "mode": "manual"})", "operator", "changing a mode"},
      {"POST", cmds, R"({"cmd": "set", "tag": "LC2.sp", "value": 12.4})", "operator", "writing a tag"},
      {"POST", cmds, R"({"cmd": "stop", "reason": "test"})", "operator", "stopping a run"},
      {"POST", cmds, R"({"cmd": "reset"})", "operator", "resetting a run"},
      {"POST", cmds, R"({"cmd": "abort", "reason": "test"})", "operator", "aborting a run"},
      {"POST", "/api/v1/alarms/999/acknowledge", "", "operator", "acknowledging an alarm"},
      {"POST", "/api/v1/alarms/999/shelve", R"({"duration": 60, "reason": "test"})", "operator", "shelving an alarm"},
      {"POST", "/api/v1/alarms/999/unshelve", "", "operator", "unshelving an alarm"},
      {"POST", "/api/v1/stats/reset", "", "engineer", "resetting the loop statistics"},
      {"GET", "/api/v1/users", "", "admin", "listing users"},
      {"POST", "/api/v1/users",
       Json{{"name", "newbie"}, {"role", "viewer"}, {"new_password", "newbie-password"}, {"password", Password("ada")}}.dump(),
       "admin", "adding a user"},
      {"PUT", "/api/v1/users/vera", Json{{"disabled", false}, {"password", Password("ada")}}.dump(), "admin",
       "changing a user"},
      {"GET", "/api/v1/keys", "", "admin", "listing API keys"},
      {"POST", "/api/v1/keys", R"({"name": "dcs-gateway", "role": "viewer"})", "admin", "creating an API key"},
      {"DELETE", "/api/v1/keys/k_nope", "", "admin", "revoking an API key"},
  };
  const std::vector<std::string> order = {"viewer", "operator", "engineer", "admin"};
  auto rank = [&](const std::string& r) { return std::find(order.begin(), order.end(), r) - order.begin(); };
  for (const auto& c : cases)
    for (const auto& role : order) {
      auto r = As(as[role], c.method, c.target, c.body);
      const std::string what = role + " " + c.method + " " + c.target + " " + c.body + " -> " + r.body;
      if (rank(role) < rank(c.least)) {
        EXPECT_EQ(r.status, 403) << what;
        EXPECT_EQ(Body(r)["error"], c.words + " needs the " + c.least + " role; you are " + role) << what;
      } else {
        EXPECT_NE(r.status, 403) << what;
        EXPECT_NE(r.status, 401) << what;
      }
    }
  // Forcing a step: engineer, with the password re-entered (an electronic signature).
  const std::string step = R"({"cmd": "step", "step": "Grade_A", "on": true)";
  auto r = As(as["operator"], "POST", cmds, step + R"(, "password": ")" + Password("otto") + "\"}");
  EXPECT_EQ(r.status, 403);
  EXPECT_EQ(Body(r)["error"], "forcing a step needs the engineer role; you are operator");
  r = As(as["engineer"], "POST", cmds, step + "}");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(Body(r)["field"], "password");
  r = As(as["engineer"], "POST", cmds, step + R"(, "password": "wrong-password"})");
  EXPECT_EQ(r.status, 403) << r.body;
  EXPECT_NE(Body(r)["error"].get<std::string>().find("signature"), std::string::npos);
  r = As(as["engineer"], "POST", cmds, step + R"(, "password": ")" + Password("erin") + "\"}");
  EXPECT_NE(r.status, 403) << r.body;
  EXPECT_NE(r.status, 401) << r.body;
  r = As(as["admin"], "POST", cmds, step + R"(, "password": ")" + Password("ada") + "\"}");
  EXPECT_NE(r.status, 403) << r.body;

  // The audit trail holds the refusals with who, role and what in the command schema.
  auto refused = AuditQ("vera", "", "refused");
  EXPECT_GE(refused.size(), cases.size());
  bool hold = false;
  for (const auto& e : refused)
    if (e.action == "command" && e.what.value("cmd", "") == "hold") {
      hold = true;
      EXPECT_EQ(e.role, "viewer");
      EXPECT_EQ(e.target, id);
      EXPECT_EQ(e.status, 403);
      EXPECT_EQ(e.message, "holding a run needs the operator role; you are viewer");
    }
  EXPECT_TRUE(hold);
  auto steps = AuditQ("erin", "command", "");
  int signed_ = 0;
  for (const auto& e : steps) {
    EXPECT_EQ(e.what.dump().find("password"), std::string::npos) << e.what.dump();
    signed_ += e.what.value("cmd", "") == "step";
  }
  EXPECT_EQ(signed_, 3);
}

TEST_F(AuthTest, ReasonsRequired) {
  Who op = Login("otto");
  auto run = As(op, "POST", "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "mode": "semi"})");
  ASSERT_EQ(run.status, 201) << run.body;
  const std::string cmds = "/api/v1/runs/" + Body(run)["id"].get<std::string>() + "/commands";
  for (const char* body : {R"({"cmd": "abort"})", R"({"cmd": "stop", "reason": "  "})"}) {
    auto r = As(op, "POST", cmds, body);
    EXPECT_EQ(r.status, 400) << body;
    EXPECT_EQ(Body(r)["field"], "reason") << r.body;
  }
  EXPECT_EQ(Body(As(op, "GET", "/api/v1/runs/" + Body(run)["id"].get<std::string>()))["run_state"], "running");
  auto r = As(op, "PUT", "/api/v1/tags/LC1.sp", R"({"value": 7, "takeover": true})");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(Body(r)["field"], "reason");
  r = As(op, "POST", "/api/v1/alarms/1/shelve", R"({"duration": 60})");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(Body(r)["field"], "reason");
  r = As(op, "POST", cmds, R"({"cmd": "abort", "reason": "pump 2 trips"})");
  EXPECT_EQ(r.status, 200) << r.body;
  auto aborts = AuditQ("", "command", "accepted");
  ASSERT_FALSE(aborts.empty());
  EXPECT_EQ(aborts.back().reason, "pump 2 trips");
  EXPECT_EQ(aborts.back().what["cmd"], "abort");
  EXPECT_EQ(aborts.back().what["user"], "otto");
}

TEST_F(AuthTest, ApiKeys) {
  Who admin = Login("ada");
  auto r = As(admin, "POST", "/api/v1/keys", R"({"name": "historian", "role": "operator"})");
  ASSERT_EQ(r.status, 201) << r.body;
  const std::string key = Body(r)["key"], id = Body(r)["id"];
  r = As(admin, "POST", "/api/v1/keys", R"({"name": "display", "role": "viewer"})");
  ASSERT_EQ(r.status, 201) << r.body;
  const std::string viewer_key = Body(r)["key"];
  auto list = As(admin, "GET", "/api/v1/keys");
  ASSERT_EQ(list.status, 200);
  EXPECT_EQ(Body(list)["keys"].size(), 2u);
  EXPECT_EQ(list.body.find(key), std::string::npos) << "the secret is shown only once";

  Who k{"", "", key, "10.0.0.7"};
  auto me = As(k, "GET", "/api/v1/session");
  EXPECT_EQ(Body(me)["via"], "api-key");
  EXPECT_EQ(Body(me)["role"], "operator");
  // No CSRF token needed with a key.
  r = As(k, "PUT", "/api/v1/loops/LC2", R"({"sp": 12.5})");
  EXPECT_EQ(r.status, 200) << r.body;
  Who vk{"", "", viewer_key, "10.0.0.8"};
  r = As(vk, "PUT", "/api/v1/loops/LC2", R"({"sp": 12.6})");
  EXPECT_EQ(r.status, 403);
  EXPECT_EQ(Body(r)["error"], "changing a loop needs the operator role; you are viewer");
  // A key cannot sign.
  Who bad{"", "", key + "x", "10.0.0.7"};
  EXPECT_EQ(As(bad, "GET", "/api/v1/tags").status, 401);
  EXPECT_EQ(As(Who{"", "", "", "10.0.0.7"}, "GET", "/api/v1/tags").status, 401);
  // Revoked: refused at once.
  r = As(admin, "DELETE", "/api/v1/keys/" + id);
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(Body(r)["revoked"].get<bool>());
  r = As(k, "GET", "/api/v1/tags");
  EXPECT_EQ(r.status, 401);
  EXPECT_EQ(As(admin, "DELETE", "/api/v1/keys/k_unknown").status, 404);
  auto entries = AuditQ("", "loop.write", "");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].user, "historian");
  EXPECT_EQ(entries[0].client, "10.0.0.7");
  EXPECT_EQ(entries[0].new_value["sp"], 12.5);
  EXPECT_EQ(entries[1].result, "refused");
  for (const auto& e : AuditQ("", "key.add", "")) EXPECT_EQ(e.what.dump().find(key), std::string::npos);
}

// The command line is another process with its own connection to the database: a key it
// revokes, a user it disables or gives another role, takes effect at the server's next request
// (the access revision), and the server's WebSockets of that key or session close.
TEST_F(AuthTest, ChangesByAnotherConnectionTakeEffectAtTheNextRequest) {
  std::string error;
  auto cli = store::Store::Open(store_->options(), &error);  // as `gradeflow users` opens it
  ASSERT_NE(cli, nullptr) << error;
  std::string key, key2;
  const auto made = cli->CreateApiKey("historian", store::Role::kOperator, &key, &error);
  ASSERT_TRUE(made.has_value()) << error;
  const auto made2 = cli->CreateApiKey("display", store::Role::kViewer, &key2, &error);
  ASSERT_TRUE(made2.has_value()) << error;
  Who k{"", "", key, "10.0.0.7"}, k2{"", "", key2, "10.0.0.8"};
  EXPECT_EQ(As(k, "GET", "/api/v1/tags").status, 200);
  EXPECT_EQ(As(k, "GET", "/api/v1/tags").status, 200) << "known: answered from memory";
  EXPECT_EQ(As(k2, "GET", "/api/v1/tags").status, 200);
  Who otto = Login("otto");
  EXPECT_EQ(As(otto, "PUT", "/api/v1/tags/LC2.sp", R"({"value": 12.4})").status, 200);
  Who vera = Login("vera");
  EXPECT_EQ(As(vera, "GET", "/api/v1/tags").status, 200);

  // Revoked by the other connection: refused at the next request, not a minute later.
  ASSERT_TRUE(cli->RevokeApiKey(made->id, &error)) << error;
  auto r = As(k, "GET", "/api/v1/tags");
  EXPECT_EQ(r.status, 401) << r.body;
  EXPECT_EQ(Body(r)["error"], "the API key is not valid or has been revoked");
  EXPECT_EQ(As(k2, "GET", "/api/v1/tags").status, 200) << "the other key still works";
  Principal pk{"historian", store::Role::kOperator, "api-key", made->id, "10.0.0.7"};
  EXPECT_FALSE(secure_->Alive(pk, "")) << "its WebSockets close";

  // Another role: read at the next request.
  ASSERT_TRUE(cli->SetRole("otto", store::Role::kViewer, &error)) << error;
  r = As(otto, "PUT", "/api/v1/tags/LC2.sp", R"({"value": 12.5})");
  EXPECT_EQ(r.status, 403) << r.body;
  EXPECT_EQ(Body(r)["error"], "writing a tag needs the operator role; you are viewer");
  EXPECT_EQ(Body(As(otto, "GET", "/api/v1/session"))["role"], "viewer");
  ASSERT_TRUE(cli->SetRole("otto", store::Role::kOperator, &error)) << error;
  EXPECT_EQ(As(otto, "PUT", "/api/v1/tags/LC2.sp", R"({"value": 12.5})").status, 200);

  // Disabled: its sessions end at the next request.
  ASSERT_TRUE(cli->SetDisabled("otto", true, &error)) << error;
  r = As(otto, "GET", "/api/v1/tags");
  EXPECT_EQ(r.status, 401) << r.body;
  EXPECT_EQ(As(vera, "GET", "/api/v1/tags").status, 200) << "other users' sessions go on";
  ASSERT_TRUE(cli->SetDisabled("otto", false, &error)) << error;
  EXPECT_EQ(As(otto, "GET", "/api/v1/tags").status, 401) << "enabling does not bring sessions back";

  // A WebSocket only (no request): its session is found ended by the check after the change.
  const std::string token = vera.cookie.substr(vera.cookie.find('=') + 1);
  Principal pv{"vera", store::Role::kViewer, "session", "", "127.0.0.1"};
  EXPECT_TRUE(secure_->Alive(pv, token));
  ASSERT_TRUE(cli->SetDisabled("vera", true, &error)) << error;
  bool closed = false;
  for (int i = 0; i < 400 && !closed; ++i) {
    closed = !secure_->Alive(pv, token);
    if (!closed) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(closed) << "the disabled user's WebSocket closes";
  Principal pk2{"display", store::Role::kViewer, "api-key", made2->id, "10.0.0.8"};
  EXPECT_TRUE(secure_->Alive(pk2, ""));
  ASSERT_TRUE(cli->RevokeApiKey(made2->id, &error)) << error;
  closed = false;
  for (int i = 0; i < 400 && !closed; ++i) {
    closed = !secure_->Alive(pk2, "");
    if (!closed) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(closed) << "the revoked key's WebSocket closes";
}

// The access revision is read for every request answered from memory: it stays cheap, also
// while the Recorder commits on the main connection.
TEST_F(AuthTest, TheAccessRevisionIsCheap) {
  std::string error;
  const auto before = store_->AccessRevision(&error);
  ASSERT_TRUE(before.has_value()) << error;
  ASSERT_TRUE(store_->RevokeApiKey(
      store_->CreateApiKey("x", store::Role::kViewer, nullptr, &error)->id, &error)) << error;
  EXPECT_EQ(store_->AccessRevision(&error), *before + 1);
  std::atomic<bool> stop{false};
  std::thread writer([&] {  // audit entries committed meanwhile, as during a grade change
    while (!stop) {
      store::AuditEntry e;
      e.action = "test";
      e.result = "accepted";
      recorder_->Push(std::move(e));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  std::vector<double> us;
  for (int i = 0; i < 2000; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(store_->AccessRevision(&error).has_value()) << error;
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  stop = true;
  writer.join();
  std::sort(us.begin(), us.end());
  std::cout << "AccessRevision: median " << us[us.size() / 2] << " us, p99 " << us[us.size() * 99 / 100]
            << " us (2000 reads, audit commits meanwhile)\n";
  EXPECT_LT(us[us.size() / 2], 500.0) << "a read of one row on its own connection";
}

TEST_F(AuthTest, UsersAdministration) {
  Who admin = Login("ada");
  const std::string pw = Password("ada");
  auto r = As(admin, "POST", "/api/v1/users",
              Json{{"name", "op2"}, {"role", "operator"}, {"new_password", "op2-password"}}.dump());
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(Body(r)["field"], "password");
  r = As(admin, "POST", "/api/v1/users",
         Json{{"name", "op2"}, {"role", "operator"}, {"new_password", "op2-password"}, {"password", "wrong-pw"}}.dump());
  EXPECT_EQ(r.status, 403);
  r = As(admin, "POST", "/api/v1/users",
         Json{{"name", "op2"}, {"role", "operator"}, {"new_password", "op2-password"}, {"password", pw}}.dump());
  ASSERT_EQ(r.status, 201) << r.body;
  EXPECT_EQ(Body(r)["role"], "operator");
  r = As(admin, "POST", "/api/v1/users",
         Json{{"name", "op2"}, {"role", "operator"}, {"new_password", "op2-password"}, {"password", pw}}.dump());
  EXPECT_EQ(r.status, 409);
  auto users = As(admin, "GET", "/api/v1/users");
  EXPECT_EQ(Body(users)["users"].size(), 5u);

  // op2 logs in, then is made a viewer: the session reads the new role at once.
  Who anon;
  auto l = As(anon, "POST", "/api/v1/session", R"({"user": "op2", "password": "op2-password"})");
  ASSERT_EQ(l.status, 200);
  Who op2{Header(l, "Set-Cookie").substr(0, Header(l, "Set-Cookie").find(';')), Body(l)["csrf"], "", "127.0.0.1"};
  EXPECT_EQ(As(op2, "PUT", "/api/v1/tags/LC2.sp", R"({"value": 12.4})").status, 200);
  r = As(admin, "PUT", "/api/v1/users/op2", Json{{"role", "viewer"}, {"password", pw}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(As(op2, "PUT", "/api/v1/tags/LC2.sp", R"({"value": 12.4})").status, 403);
  r = As(admin, "PUT", "/api/v1/users/op2", Json{{"disabled", true}, {"password", pw}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(As(op2, "GET", "/api/v1/tags").status, 401) << "a disabled user's sessions end";
  // The last admin stays.
  r = As(admin, "PUT", "/api/v1/users/ada", Json{{"role", "engineer"}, {"password", pw}}.dump());
  EXPECT_EQ(r.status, 409) << r.body;
  EXPECT_EQ(As(admin, "PUT", "/api/v1/users/nobody", Json{{"role", "viewer"}, {"password", pw}}.dump()).status, 404);
  EXPECT_EQ(As(admin, "PUT", "/api/v1/users/op2", Json{{"role", "boss"}, {"password", pw}}.dump()).status, 400);
  auto changes = AuditQ("", "user.change", "accepted");
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].old_value["role"], "operator");
  EXPECT_EQ(changes[0].new_value["role"], "viewer");
  for (const auto& e : Audit()) EXPECT_EQ(e.what.dump().find("op2-password"), std::string::npos);
}

TEST_F(AuthTest, BruteForceBacksOff) {
  // A first back-off of 2 s: longer than a password check on a loaded machine.
  AuthOptions o;
  o.first_backoff = 2;
  secure_ = MakeApi(o);
  Who anon;
  anon.client = "192.0.2.1";
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(As(anon, "POST", "/api/v1/session", R"({"user": "otto", "password": "guess-guess"})").status, 401);
  // The fourth attempt from this address for this user is refused without a check, even with
  // the right password.
  auto r = As(anon, "POST", "/api/v1/session", Json{{"user", "otto"}, {"password", Password("otto")}}.dump());
  EXPECT_EQ(r.status, 429) << r.body;
  EXPECT_GE(std::stoi(Header(r, "Retry-After")), 1);
  EXPECT_NE(Body(r)["error"].get<std::string>().find("for this user from this address"), std::string::npos) << r.body;
  // The guesser cannot lock the real user out: otto logs in from his own address, and the
  // guesser's address may still log in as another user.
  Who other;
  other.client = "192.0.2.2";
  EXPECT_EQ(As(other, "POST", "/api/v1/session", Json{{"user", "otto"}, {"password", Password("otto")}}.dump()).status, 200);
  EXPECT_EQ(As(anon, "POST", "/api/v1/session", Json{{"user", "vera"}, {"password", Password("vera")}}.dump()).status, 200);
  // Back-off grows: after it, one more failure doubles it.
  std::this_thread::sleep_for(std::chrono::milliseconds(2100));
  EXPECT_EQ(As(anon, "POST", "/api/v1/session", R"({"user": "otto", "password": "guess-guess"})").status, 401);
  r = As(anon, "POST", "/api/v1/session", R"({"user": "otto", "password": "guess-guess"})");
  EXPECT_EQ(r.status, 429);
  EXPECT_GE(std::stoi(Header(r, "Retry-After")), 3);
  // A success clears the (user, address) counter.
  std::this_thread::sleep_for(std::chrono::milliseconds(4100));
  EXPECT_EQ(As(anon, "POST", "/api/v1/session", Json{{"user", "otto"}, {"password", Password("otto")}}.dump()).status, 200);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(As(anon, "POST", "/api/v1/session", R"({"user": "otto", "password": "guess-guess"})").status, 401)
        << "three free checks again after the success (" << i << ")";
  auto throttled = AuditQ("", "login", "refused");
  int n429 = 0;
  for (const auto& e : throttled) n429 += e.status == 429;
  EXPECT_EQ(n429, 2);
  EXPECT_EQ(throttled.front().target, "otto");
}

// Attempts are counted when they arrive, not when their password check is done: a burst of
// concurrent wrong logins gets `free_failures` checks, and the rest are refused at once.
TEST_F(AuthTest, ConcurrentLoginsAreCountedWhenTheyArrive) {
  constexpr int kBurst = 40;
  std::vector<std::future<HttpResponse>> answers;
  for (int i = 0; i < kBurst; ++i) {
    HttpRequest r;
    r.method = "POST";
    r.target = "/api/v1/session";
    r.body = R"({"user": "ada", "password": "guess-guess"})";
    r.content_type = "application/json";
    r.client = "192.0.2.7";
    auto p = std::make_shared<std::promise<HttpResponse>>();
    answers.push_back(p->get_future());
    secure_->Handle(r, [p](HttpResponse resp) { p->set_value(std::move(resp)); });
  }
  int n401 = 0, n429 = 0;
  for (auto& f : answers) {
    ASSERT_EQ(f.wait_for(std::chrono::seconds(60)), std::future_status::ready);
    const HttpResponse r = f.get();
    if (r.status == 401) ++n401;
    if (r.status == 429) {
      ++n429;
      EXPECT_GE(std::stoi(Header(r, "Retry-After")), 1);
    }
  }
  EXPECT_EQ(n401, 3) << "password checks made";
  EXPECT_EQ(n429, kBurst - 3);
  // Signatures are counted the same way (and against the same counters).
  Auth auth(store_.get(), AuthOptions{});
  std::vector<std::future<int>> signed_;
  for (int i = 0; i < 10; ++i) {
    auto p = std::make_shared<std::promise<int>>();
    signed_.push_back(p->get_future());
    auth.CheckSignature("erin", "guess-guess", "192.0.2.8",
                        [p](int status, std::string, double) { p->set_value(status); });
  }
  int n403 = 0;
  n429 = 0;
  for (auto& f : signed_) {
    ASSERT_EQ(f.wait_for(std::chrono::seconds(60)), std::future_status::ready);
    const int status = f.get();
    n403 += status == 403;
    n429 += status == 429;
  }
  EXPECT_EQ(n403, 3);
  EXPECT_EQ(n429, 7);
}

// Per address (whatever the user) and per user (from every address together): a guesser that
// sprays users from one address, and one that spreads over many addresses, are slowed; the
// per-user counter never holds back an address that has not failed for the user.
TEST_F(AuthTest, AddressAndUserCountersSlowSprayedAndDistributedGuessing) {
  AuthOptions o;
  o.address_free_failures = 4;
  o.user_free_failures = 5;
  o.user_max_backoff = 30;
  o.first_backoff = 4;  // longer than a password check on a loaded machine
  auto api = MakeApi(o);
  auto login = [&](const std::string& client, const std::string& user, const std::string& password) {
    Who w;
    w.client = client;
    return As(*api, w, "POST", "/api/v1/session", Json{{"user", user}, {"password", password}}.dump());
  };
  // One address, a different user each time: the address counter.
  for (const char* u : {"u1", "u2", "u3", "u4"}) EXPECT_EQ(login("198.51.100.1", u, "guess-guess").status, 401);
  auto r = login("198.51.100.1", "vera", Password("vera"));
  EXPECT_EQ(r.status, 429) << r.body;
  EXPECT_NE(Body(r)["error"].get<std::string>().find("from this address"), std::string::npos) << r.body;
  // Many addresses, one user: after 5 failures, the addresses that failed for otto wait...
  for (int i = 0; i < 5; ++i) EXPECT_EQ(login("198.51.100." + std::to_string(10 + i), "otto", "guess-guess").status, 401);
  r = login("198.51.100.10", "otto", "guess-guess");
  EXPECT_EQ(r.status, 429) << r.body;
  EXPECT_NE(Body(r)["error"].get<std::string>().find("for this user (from several addresses)"), std::string::npos) << r.body;
  // ... but the real user, from an address that has not failed, logs in.
  EXPECT_EQ(login("198.51.100.99", "otto", Password("otto")).status, 200);
  // The per-user back-off is capped short: 6 more failures would make it 4 s * 2^6, but it
  // stays at user_max_backoff (30 s).
  for (int i = 0; i < 6; ++i) {
    r = login("198.51.100." + std::to_string(20 + i), "otto", "guess-guess");
    EXPECT_EQ(r.status, 401) << "a fresh address is checked (" << i << ")";
  }
  r = login("198.51.100.20", "otto", "guess-guess");
  ASSERT_EQ(r.status, 429) << r.body;
  EXPECT_LE(std::stoi(Header(r, "Retry-After")), 30);
  EXPECT_GE(std::stoi(Header(r, "Retry-After")), 25);
}

// A password change ends the user's other sessions: changed by an admin (the API), by the user
// (the API: the session that made the change goes on), or by `gradeflow users passwd` (another
// connection to the database).
TEST_F(AuthTest, PasswordChangeEndsTheUsersSessions) {
  Who admin = Login(*secure_, "ada", "127.0.0.1");
  Who admin2 = Login(*secure_, "ada", "127.0.0.2");
  Who otto = Login("otto");
  Who vera = Login("vera");
  ASSERT_EQ(As(otto, "GET", "/api/v1/tags").status, 200);
  auto r = As(admin, "PUT", "/api/v1/users/otto",
              Json{{"new_password", "otto-new-password"}, {"password", Password("ada")}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  r = As(otto, "GET", "/api/v1/tags");
  EXPECT_EQ(r.status, 401) << "otto's session ended with his password: " << r.body;
  EXPECT_EQ(As(vera, "GET", "/api/v1/tags").status, 200) << "other users' sessions go on";
  // Her own password: the session that changed it goes on, her other one ends.
  const std::string token = admin.cookie.substr(admin.cookie.find('=') + 1);
  const std::string token2 = admin2.cookie.substr(admin2.cookie.find('=') + 1);
  r = As(admin, "PUT", "/api/v1/users/ada", Json{{"new_password", "ada-new-password"}, {"password", Password("ada")}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(As(admin, "GET", "/api/v1/tags").status, 200) << "the session that made the change";
  EXPECT_TRUE(secure_->Alive({"ada", store::Role::kAdmin, "session", "", "127.0.0.1"}, token));
  EXPECT_EQ(As(admin2, "GET", "/api/v1/tags").status, 401) << "her other session";
  EXPECT_FALSE(secure_->Alive({"ada", store::Role::kAdmin, "session", "", "127.0.0.2"}, token2)) << "its WebSocket closes";
  // From the command line (Store::SetPassword on another connection): at the next request.
  Who anon;
  r = As(anon, "POST", "/api/v1/session", R"({"user": "otto", "password": "otto-new-password"})");
  ASSERT_EQ(r.status, 200) << r.body;
  Who otto2;
  const std::string c = Header(r, "Set-Cookie");
  otto2.cookie = c.substr(0, c.find(';'));
  ASSERT_EQ(As(otto2, "GET", "/api/v1/tags").status, 200);
  std::string error;
  auto cli = store::Store::Open(store_->options(), &error);
  ASSERT_NE(cli, nullptr) << error;
  ASSERT_TRUE(cli->SetPassword("otto", "otto-third-password", &error)) << error;
  EXPECT_EQ(As(otto2, "GET", "/api/v1/tags").status, 401);
  EXPECT_EQ(As(vera, "GET", "/api/v1/tags").status, 200);
}

TEST_F(AuthTest, MalformedAndOversizedStillRefused) {
  Who op = Login("otto");
  EXPECT_EQ(As(op, "PUT", "/api/v1/tags/LC1.sp", R"({"value": )").status, 400);
  EXPECT_EQ(As(op, "PUT", "/api/v1/tags/LC1.sp", "{\"value\": 7, \"reason\": \"" + std::string(70000, 'x') + "\"}").status, 413);
  EXPECT_EQ(As(op, "POST", "/api/v1/session", "[1]").status, 400);
  EXPECT_EQ(As(op, "POST", "/api/v1/runs/r9/commands", R"({"cmd": "hold"})").status, 404);
  auto refused = AuditQ("otto", "", "refused");
  std::set<int> statuses;
  for (const auto& e : refused) statuses.insert(e.status);
  EXPECT_TRUE(statuses.count(400));
  EXPECT_TRUE(statuses.count(413));
  EXPECT_TRUE(statuses.count(404));
  // The chain of all of it verifies.
  recorder_->Flush();
  EXPECT_TRUE(store_->Verify().ok) << store_->Verify().message;
}

/// An answer that is JSON, valid UTF-8, with an error naming what was wrong (issue: a byte that
/// is not UTF-8 stopped the server, its message could not be serialized).
void ExpectCleanRefusal(const HttpResponse& r, int status, const std::string& says) {
  EXPECT_EQ(r.status, status) << r.body;
  EXPECT_TRUE(IsUtf8(r.body)) << r.body;
  Json j = Json::parse(r.body, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.body;
  EXPECT_NE(j.value("error", "").find(says), std::string::npos) << r.body;
}

TEST_F(AuthTest, BytesThatAreNotUtf8AreRefusedNotFatal) {
  Who anon;
  // The login body and its Content-Type, without credentials.
  ExpectCleanRefusal(As(anon, "POST", "/api/v1/session", "{\"user\": \"\xFF\", \"password\": \"x\"}"), 400,
                     "not valid UTF-8: byte 0xFF at offset 10");
  {
    HttpRequest r;
    r.method = "POST";
    r.target = "/api/v1/session";
    r.content_type = "application/\xFF\xFE";
    r.body = R"({"user": "ada", "password": "x"})";
    r.client = "127.0.0.1";
    auto p = std::make_shared<std::promise<HttpResponse>>();
    auto f = p->get_future();
    secure_->Handle(r, [p](HttpResponse resp) { p->set_value(std::move(resp)); });
    ASSERT_EQ(f.wait_for(std::chrono::seconds(20)), std::future_status::ready);
    ExpectCleanRefusal(f.get(), 415, "not 'application/\xEF\xBF\xBD\xEF\xBF\xBD'");
  }
  // A state-changing request to a raw 0xFF path, without credentials: refused and audited...
  ExpectCleanRefusal(As(anon, "POST", "/api/v1/\xFF"), 401, "log in");
  // ... and every read of the audit trail answers, through every records route.
  Who eng = Login("erin");
  for (const char* t : {"/api/v1/audit", "/api/v1/audit?order=desc&limit=5", "/api/v1/audit.csv",
                        "/api/v1/audit/verify"}) {
    auto r = As(eng, "GET", t);
    EXPECT_EQ(r.status, 200) << t << ": " << r.body;
    EXPECT_TRUE(IsUtf8(r.body)) << t;
  }
  auto trail = As(eng, "GET", "/api/v1/audit?action=request");
  bool found = false;
  for (const auto& e : Field(trail, "entries")) found = found || e["target"] == "POST /api/v1/\xEF\xBF\xBD";
  EXPECT_TRUE(found) << trail.body;
  EXPECT_EQ(Body(As(eng, "GET", "/api/v1/audit/verify"))["ok"], true);
  // Logged in: a tag path, a query key and value, a JSON string, raw and percent-encoded.
  Who op = Login("otto");
  ExpectCleanRefusal(As(op, "GET", "/api/v1/tags/%ff"), 400, "invalid UTF-8 in the path");
  ExpectCleanRefusal(As(op, "GET", "/api/v1/tags/\xFF"), 400, "invalid UTF-8 in the path");
  ExpectCleanRefusal(As(op, "GET", "/api/v1/events?%ff=1"), 400, "invalid UTF-8 in the query");
  ExpectCleanRefusal(As(op, "GET", "/api/v1/events?since=\xFF"), 400, "invalid UTF-8 in the query");
  ExpectCleanRefusal(As(eng, "GET", "/api/v1/audit?user=%ff"), 400, "invalid UTF-8 in the query");
  ExpectCleanRefusal(As(op, "PUT", "/api/v1/tags/LC1.sp", "{\"value\": 7, \"reason\": \"x\xC3\"}"), 400,
                     "byte 0xC3 at offset 25");
  ExpectCleanRefusal(As(op, "POST", "/api/v1/runs", "{\"chart\": \"\xF0\x9F\"}"), 400, "not valid UTF-8");
  ExpectCleanRefusal(As(op, "PUT", "/api/v1/tags/LC1.sp", "{\"v\xFF\": 1}"), 400, "not valid UTF-8");
  // Deeply nested JSON: refused before it is parsed; audited by its size only.
  const std::string deep = "{\"a\": " + std::string(30000, '[') + std::string(30000, ']') + "}";
  ExpectCleanRefusal(As(op, "PUT", "/api/v1/tags/LC1.sp", deep), 400, "nested deeper than 64 levels");
  ExpectCleanRefusal(As(anon, "PUT", "/api/v1/tags/LC1.sp", deep), 401, "log in");
  // Long input is echoed cut short.
  auto longer = As(op, "GET", "/api/v1/tags/" + std::string(5000, 'x'));
  EXPECT_EQ(longer.status, 404);
  EXPECT_LT(Body(longer)["error"].get<std::string>().size(), 300u) << longer.body;
  // Everything stored is valid UTF-8, and the chain verifies.
  for (const auto& e : Audit()) {
    EXPECT_TRUE(IsUtf8(e.target) && IsUtf8(e.message)) << e.seq;
    EXPECT_NO_THROW((void)e.what.dump()) << e.seq;
  }
  recorder_->Flush();
  EXPECT_TRUE(store_->Verify().ok) << store_->Verify().message;
  EXPECT_EQ(As(op, "GET", "/api/v1/tags/LC1.sp").status, 200);
}

TEST_F(AuthTest, OpenModeActsAsAdmin) {
  auto r = Call("GET", "/api/v1/session");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(Body(r)["access_control"], false);
  EXPECT_EQ(Body(r)["via"], "open");
  EXPECT_EQ(Body(r)["role"], "admin");
  EXPECT_EQ(Call("POST", "/api/v1/session", R"({"user": "a", "password": "b"})").status, 404);
  EXPECT_EQ(Call("GET", "/api/v1/users").status, 404);
}

TEST(RoleMatrix, EveryRowNamesItsRole) {
  std::set<std::string> seen;
  for (const auto& p : Permissions()) {
    EXPECT_TRUE(seen.insert(p.action).second) << "twice: " << p.action;
    Principal viewer;
    viewer.role = store::Role::kViewer;
    if (p.role != store::Role::kViewer) {
      EXPECT_EQ(RoleRefusal(p, viewer), std::string(p.words) + " needs the " + store::RoleName(p.role) + " role; you are viewer");
    }
  }
  EXPECT_EQ(PermissionFor("command.step").role, store::Role::kEngineer);
  EXPECT_TRUE(PermissionFor("command.step").signature);
  EXPECT_TRUE(PermissionFor("command.abort").reason);
  EXPECT_EQ(PermissionFor("no.such.action").role, store::Role::kAdmin);
  EXPECT_EQ(Auth::CookieValue("a=1; gradeflow_session=abc; b=2", "gradeflow_session"), "abc");
  EXPECT_EQ(Auth::CookieValue("xgradeflow_session=abc", "gradeflow_session"), "");
  EXPECT_TRUE(Auth::SafeEqual("abc", "abc"));
  EXPECT_FALSE(Auth::SafeEqual("abc", "abd"));
  EXPECT_FALSE(Auth::SafeEqual("abc", "ab"));
}

}  // namespace
}  // namespace gradeflow::web::testing

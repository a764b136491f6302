// The records routes (web/records_api.h), in process, against the real host (engine, DCS and
// CVODES plant on its control-loop thread) and a real store (SQLite, HMAC chain, Argon2id) in a
// temporary folder: every route's answer, the filters, CSV quoting, refusals of bad parameters
// and of roles, approvals signed with the password, and the wiring into Api.

#include <sqlite3.h>

#include <map>
#include <set>

#include "base/text.h"
#include "base/file.h"
#include "store/internal.h"
#include "store/utf8.h"
#include "web/records_api.h"
#include "web_test_util.h"

namespace gradeflow::web::testing {
namespace {

using store::Role;

constexpr const char* kEngPassword = "correct horse battery";
constexpr const char* kTricky = "a, \"quoted\" text\nsecond line";

/// RFC 4180: records end with CRLF; quoted fields may hold commas, quotes ("") and line breaks.
/// Fails the test on anything else (an unterminated record or quote).
std::vector<std::vector<std::string>> ParseCsv(const std::string& s) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, in_field = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quoted) {
      if (c == '"' && i + 1 < s.size() && s[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"' && !in_field) {
      quoted = in_field = true;
    } else if (c == ',') {
      row.push_back(std::move(field));
      field.clear();
      in_field = false;
    } else if (c == '\r' && i + 1 < s.size() && s[i + 1] == '\n') {
      row.push_back(std::move(field));
      rows.push_back(std::move(row));
      row.clear();
      field.clear();
      in_field = false;
      ++i;
    } else {
      EXPECT_NE(c, '\n') << "a bare LF outside quotes at byte " << i;
      EXPECT_NE(c, '"') << "a quote inside an unquoted field at byte " << i;
      field += c;
      in_field = true;
    }
  }
  EXPECT_FALSE(quoted) << "unterminated quote";
  EXPECT_TRUE(row.empty() && field.empty()) << "the last record does not end with CRLF";
  return rows;
}

std::string Header(const HttpResponse& r, const std::string& name) {
  for (const auto& [k, v] : r.headers)
    if (k == name) return v;
  return "";
}

Principal Who(const std::string& user, Role role, const std::string& via = "session") {
  Principal p;
  p.user = user;
  p.role = role;
  p.via = via;
  p.client = "127.0.0.1";
  return p;
}

class RecordsTest : public HostFixture {
 protected:
  void SetUp() override {
    HostFixture::SetUp();
    if (HasFatalFailure()) return;
    store::StoreOptions so;
    so.path = (dir_ / "records.db").string();
    so.key_file = (dir_ / "audit.key").string();
    so.synchronous_full = false;  // a test database: no fsync per commit
    std::string error;
    store_ = store::Store::Open(so, &error);
    ASSERT_NE(store_, nullptr) << error;
    recorder_ = std::make_unique<store::Recorder>(store_.get());
    ASSERT_TRUE(store_->AddUser("eng", Role::kEngineer, kEngPassword, &error)) << error;
    ctx_ = {store_.get(), recorder_.get(), host_.get(), nullptr};
  }
  void TearDown() override {
    auth_.reset();
    recorder_.reset();
    store_.reset();
    HostFixture::TearDown();
  }

  /// One request to HandleRecords; fails the test when it is not handled or not answered.
  HttpResponse Rec(const std::string& method, const std::string& target, const Principal& who,
                   const std::string& body = "", const RecordsContext* ctx = nullptr) {
    HttpRequest r;
    r.method = method;
    r.target = target;
    r.body = body;
    r.content_type = body.empty() ? "" : "application/json";
    r.client = "127.0.0.1";
    auto p = std::make_shared<std::promise<HttpResponse>>();
    auto f = p->get_future();
    std::function<void(HttpResponse)> done = [p](HttpResponse resp) { p->set_value(std::move(resp)); };
    const bool handled = HandleRecords(r, who, ctx ? *ctx : ctx_, done);
    EXPECT_TRUE(handled) << method << " " << target;
    if (!handled) return Api::Error(599, "not handled");
    EXPECT_EQ(f.wait_for(std::chrono::seconds(20)), std::future_status::ready) << method << " " << target;
    return f.get();
  }
  HttpResponse Eng(const std::string& method, const std::string& target, const std::string& body = "") {
    return Rec(method, target, Who("eng", Role::kEngineer), body);
  }

  /// Appends n audit entries in one transaction; entry i (1-based) is at time 1e9 + i.
  void AppendAudit(int n) {
    std::vector<store::AuditEntry> v;
    for (int i = 1; i <= n; ++i) {
      store::AuditEntry e;
      e.time = 1e9 + i;
      e.user = i % 3 == 0 ? "alice" : "bob";
      e.role = "operator";
      e.client = "10.0.0.7";
      e.action = i % 2 == 0 ? "command" : "tag.write";
      e.target = i == 3 || i == 7 ? "rare" : "LC1.sp";
      e.what = Json{{"value", i}, {"note", "x,y"}};
      e.old_value = i;
      e.new_value = i + 1;
      e.reason = i == 5 ? kTricky : "";
      e.result = i % 10 == 0 ? "refused" : "accepted";
      e.status = i % 10 == 0 ? 409 : 200;
      e.message = i % 10 == 0 ? "not valid now" : "";
      v.push_back(std::move(e));
    }
    std::string error;
    ASSERT_TRUE(store_->AppendBatch(&v, &error)) << error;
  }

  static std::vector<std::int64_t> Seqs(const HttpResponse& r) {
    std::vector<std::int64_t> s;
    for (const auto& e : Field(r, "entries")) s.push_back(e["seq"].get<std::int64_t>());
    return s;
  }

  std::vector<store::AuditEntry> AuditOf(const std::string& action) {
    EXPECT_TRUE(recorder_->Flush());
    store::AuditQuery q;
    q.action = action;
    std::string error;
    auto v = store_->Audit(q, &error);
    EXPECT_EQ(error, "");
    return v;
  }

  std::string ChartBytesHash() {
    std::string bytes;
    EXPECT_TRUE(ReadTextFile(std::string(GRADEFLOW_SOURCE_DIR) + "/examples/quadtank-a-to-b.xml", &bytes));
    return store::ContentHash(bytes);
  }

  std::unique_ptr<store::Store> store_;
  std::unique_ptr<store::Recorder> recorder_;
  std::unique_ptr<Auth> auth_;
  RecordsContext ctx_;
};

TEST_F(RecordsTest, OffWithoutAStoreAndOtherRoutesLeftAlone) {
  RecordsContext off{nullptr, nullptr, host_.get(), nullptr};
  const Principal open = Who("", Role::kAdmin, "open");
  for (const auto& [m, t] : std::vector<std::pair<std::string, std::string>>{
           {"GET", "/api/v1/audit"}, {"GET", "/api/v1/audit.csv"}, {"GET", "/api/v1/records/runs/r1/events"},
           {"GET", "/api/v1/library/approvals"}, {"POST", "/api/v1/library/quadtank-a-to-b/approve"}}) {
    auto r = Rec(m, t, open, "", &off);
    EXPECT_EQ(r.status, 404) << t;
    EXPECT_NE(Body(r)["error"].get<std::string>().find("records are off: start the server with --store"),
              std::string::npos)
        << r.body;
  }
  // Not ours: the request and its callback are left to the API.
  for (const auto& [m, t] : std::vector<std::pair<std::string, std::string>>{
           {"GET", "/api/v1/tags"}, {"POST", "/api/v1/audit"}, {"GET", "/api/v1/library/A-B"},
           {"GET", "/api/v1/records"}, {"DELETE", "/api/v1/library/quadtank-a-to-b/approve"}}) {
    HttpRequest r;
    r.method = m;
    r.target = t;
    bool called = false;
    std::function<void(HttpResponse)> done = [&](HttpResponse) { called = true; };
    EXPECT_FALSE(HandleRecords(r, open, ctx_, done)) << m << " " << t;
    EXPECT_TRUE(static_cast<bool>(done)) << t;
    EXPECT_FALSE(called);
  }
}

TEST_F(RecordsTest, AuditTrailFiltersOrderAndLimits) {
  AppendAudit(600);
  auto r = Eng("GET", "/api/v1/audit");
  ASSERT_EQ(r.status, 200) << r.body;
  auto seqs = Seqs(r);
  ASSERT_EQ(seqs.size(), 600u) << r.body.substr(0, 300);
  EXPECT_EQ(seqs.front(), 1);
  EXPECT_EQ(seqs.back(), 600);
  auto e5 = Body(r)["entries"][4];
  EXPECT_EQ(e5["reason"], kTricky);
  EXPECT_EQ(e5["what"]["note"], "x,y");
  EXPECT_EQ(e5["user"], "bob");
  EXPECT_EQ(e5["old_value"], 5);
  EXPECT_EQ(e5["mac"].get<std::string>().size(), 64u);

  auto count = [&](const std::string& q) { return Seqs(Eng("GET", "/api/v1/audit?" + q)).size(); };
  EXPECT_EQ(count("user=alice"), 200u);
  EXPECT_EQ(count("action=command&user=alice"), 100u);
  EXPECT_EQ(count("result=refused"), 60u);
  EXPECT_EQ(count("since=1000000100&until=1000000109"), 10u);
  EXPECT_EQ(Seqs(Eng("GET", "/api/v1/audit?after=595")), (std::vector<std::int64_t>{596, 597, 598, 599, 600}));
  // Newest first, with filters, reading backwards over the whole trail when they are rare.
  EXPECT_EQ(Seqs(Eng("GET", "/api/v1/audit?order=desc&limit=3")), (std::vector<std::int64_t>{600, 599, 598}));
  EXPECT_EQ(Seqs(Eng("GET", "/api/v1/audit?order=desc&result=refused&limit=4")),
            (std::vector<std::int64_t>{600, 590, 580, 570}));
  EXPECT_EQ(Seqs(Eng("GET", "/api/v1/audit?order=desc&target=rare")), (std::vector<std::int64_t>{7, 3}));
  EXPECT_EQ(Seqs(Eng("GET", "/api/v1/audit?order=desc&before=11&limit=3")), (std::vector<std::int64_t>{10, 9, 8}));
  EXPECT_EQ(Seqs(Eng("GET", "/api/v1/audit?order=desc&after=597")), (std::vector<std::int64_t>{600, 599, 598}));
  EXPECT_EQ(Seqs(Eng("GET", "/api/v1/audit?before=3")), (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(count("user=nobody"), 0u);
  EXPECT_EQ(count("user=nobody&order=desc"), 0u);
  // A limit above the cap is capped, not refused.
  r = Eng("GET", "/api/v1/audit?limit=999999");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(Body(r)["limit"], 10000);

  // Bad parameters: 400 naming the parameter.
  for (const auto& [q, field] : std::vector<std::pair<std::string, std::string>>{
           {"bogus=1", "bogus"}, {"after=-1", "after"}, {"after=x", "after"}, {"limit=0", "limit"},
           {"limit=", "limit"}, {"since=abc", "since"}, {"until=1e999", "until"}, {"result=maybe", "result"},
           {"order=up", "order"}, {"before=0", "before"}}) {
    auto b = Eng("GET", "/api/v1/audit?" + q);
    EXPECT_EQ(b.status, 400) << q;
    EXPECT_EQ(Body(b).value("field", ""), field) << q << ": " << b.body;
    EXPECT_NE(Body(b)["error"].get<std::string>().find(field), std::string::npos) << b.body;
  }
  EXPECT_EQ(Eng("GET", "/api/v1/audit?%zz=1").status, 400);
  EXPECT_EQ(Eng("GET", "/api/v1/audit/verify?x=1").status, 400);
}

TEST_F(RecordsTest, AuditCsvQuotesFieldsPerRfc4180) {
  AppendAudit(12);
  auto r = Eng("GET", "/api/v1/audit.csv");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.content_type.rfind("text/csv", 0), 0u);
  EXPECT_EQ(Header(r, "Content-Disposition"), "attachment; filename=\"audit.csv\"");
  auto rows = ParseCsv(r.body);
  ASSERT_EQ(rows.size(), 13u);
  const std::vector<std::string> header = {"seq", "time_utc", "time", "user", "role", "client", "action", "target",
                                           "what", "old_value", "new_value", "reason", "result", "status",
                                           "message", "mac"};
  EXPECT_EQ(rows[0], header);
  for (const auto& row : rows) EXPECT_EQ(row.size(), header.size());
  const auto& five = rows[5];
  EXPECT_EQ(five[0], "5");
  EXPECT_EQ(five[11], kTricky);  // comma, quotes and a line break survive
  EXPECT_EQ(Json::parse(five[8]), (Json{{"value", 5}, {"note", "x,y"}}));
  EXPECT_EQ(five[1], "2001-09-09T01:46:45.000Z");  // 1e9 + 5 s
  EXPECT_EQ(rows[10][12], "refused");
  EXPECT_EQ(rows[10][13], "409");
  // The same filters as the JSON route.
  rows = ParseCsv(Eng("GET", "/api/v1/audit.csv?result=refused&order=desc").body);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][0], "10");
  EXPECT_EQ(Eng("GET", "/api/v1/audit.csv?limit=x").status, 400);

  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\r\nlines"), "\"two\r\nlines\"");
  EXPECT_EQ(CsvField(" padded"), "\" padded\"");
  EXPECT_EQ(CsvField(""), "");
}

TEST_F(RecordsTest, VerifyReportsAnIntactAndABrokenChain) {
  AppendAudit(5);
  auto r = Eng("GET", "/api/v1/audit/verify");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(Body(r)["ok"].get<bool>()) << r.body;
  EXPECT_EQ(Body(r)["entries"], 5);
  EXPECT_EQ(Body(r)["first_bad"], 0);
  EXPECT_FALSE(Body(r)["message"].get<std::string>().empty());
  // Someone edits entry 3 behind the product's back (dropping the append-only trigger first).
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "records.db").c_str(), &db), SQLITE_OK);
  char* msg = nullptr;
  const int rc = sqlite3_exec(db, "DROP TRIGGER audit_no_update; UPDATE audit SET reason = 'edited' WHERE seq = 3;",
                              nullptr, nullptr, &msg);
  EXPECT_EQ(rc, SQLITE_OK) << (msg ? msg : "");
  sqlite3_free(msg);
  sqlite3_close(db);
  r = Eng("GET", "/api/v1/audit/verify");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_FALSE(Body(r)["ok"].get<bool>()) << r.body;
  EXPECT_EQ(Body(r)["first_bad"], 3) << r.body;
}

TEST_F(RecordsTest, RolesAreCheckedAndRefusalsAudited) {
  AppendAudit(3);
  for (Role role : {Role::kViewer, Role::kOperator}) {
    const Principal p = Who("someone", role);
    for (const char* t : {"/api/v1/audit", "/api/v1/audit.csv", "/api/v1/audit/verify"}) {
      auto r = Rec("GET", t, p);
      EXPECT_EQ(r.status, 403) << t;
      EXPECT_NE(Body(r)["error"].get<std::string>().find("needs the engineer role"), std::string::npos) << r.body;
    }
    EXPECT_EQ(Rec("GET", "/api/v1/records/runs", p).status, 200);
    EXPECT_EQ(Rec("GET", "/api/v1/library/approvals", p).status, 200);
    auto a = Rec("POST", "/api/v1/library/quadtank-a-to-b/approve", p, R"({"password": "whatever"})");
    EXPECT_EQ(a.status, 403);
    EXPECT_NE(Body(a)["error"].get<std::string>().find("engineer"), std::string::npos) << a.body;
  }
  EXPECT_EQ(Rec("GET", "/api/v1/audit", Who("root", Role::kAdmin)).status, 200);
  // The refusals are in the trail; the password is not.
  auto reads = AuditOf("read");
  EXPECT_EQ(reads.size(), 6u);
  auto approvals = AuditOf("approve");
  ASSERT_EQ(approvals.size(), 2u);
  for (const auto& e : approvals) {
    EXPECT_EQ(e.result, "refused");
    EXPECT_EQ(e.status, 403);
    EXPECT_EQ(e.user, "someone");
    EXPECT_EQ(e.target, "quadtank-a-to-b");
    EXPECT_EQ(e.what.dump().find("whatever"), std::string::npos);
  }
  EXPECT_FALSE(store_->FindApproval(ChartBytesHash(), nullptr).has_value());
}

// OWASP "CSV Injection": a text cell beginning with =, +, -, @, tab or CR gets a single quote
// before it in the CSV exports, so that a spreadsheet shows it instead of evaluating it; numbers
// stay numbers; the JSON route keeps every value exactly.
TEST_F(RecordsTest, CsvCellsThatLookLikeFormulasAreExportedAsText) {
  const std::vector<std::string> risky = {"=HYPERLINK(\"http://example.com\",\"x\")", "+1+2", "-2+3",
                                          "@SUM(A1:A2)", "\tTAB", "\rCR"};
  std::vector<store::AuditEntry> v;
  for (const std::string& text : risky) {
    store::AuditEntry e;
    e.user = text;
    e.role = "operator";
    e.client = "10.0.0.7";
    e.action = "tag.write";
    e.target = text;
    e.what = text;         // a JSON string
    e.old_value = -1.5;    // a number: not changed
    e.new_value = Json{{"v", text}};
    e.reason = text;
    e.result = "accepted";
    e.message = text;
    v.push_back(std::move(e));
  }
  std::string error;
  ASSERT_TRUE(store_->AppendBatch(&v, &error)) << error;
  auto rows = ParseCsv(Eng("GET", "/api/v1/audit.csv").body);
  ASSERT_EQ(rows.size(), risky.size() + 1);
  for (std::size_t i = 0; i < risky.size(); ++i) {
    const auto& row = rows[i + 1];
    SCOPED_TRACE(row[3]);
    for (std::size_t c : {3u, 7u, 8u, 11u, 14u}) EXPECT_EQ(row[c], "'" + risky[i]) << "column " << c;
    EXPECT_EQ(row[9], "-1.5") << "a number stays a number";
    EXPECT_EQ(Json::parse(row[10]), (Json{{"v", risky[i]}}));
    EXPECT_EQ(row[0], std::to_string(i + 1));
  }
  auto json = Field(Eng("GET", "/api/v1/audit"), "entries");
  ASSERT_EQ(json.size(), risky.size());
  for (std::size_t i = 0; i < risky.size(); ++i) {
    EXPECT_EQ(json[i]["user"], risky[i]) << "JSON stays exact";
    EXPECT_EQ(json[i]["reason"], risky[i]);
    EXPECT_EQ(json[i]["what"], risky[i]);
  }
  // A run's events: the event type and the event's JSON text.
  store::RunRecord run;
  run.id = "r1";
  run.chart_id = "A-B";
  run.started = 1000;
  ASSERT_TRUE(store_->BeginRun(run, {"-x"}, &error)) << error;
  ASSERT_TRUE(store_->AddEvents({store::EventRecord{"r1", 1, 1000, Json{{"t", -1.0}, {"type", "=cmd"}}}},
                                &error)) << error;
  ASSERT_TRUE(store_->AddTrend({store::TrendRecord{"r1", -0.5, {-2.25}}}, &error)) << error;
  const Principal viewer = Who("v", Role::kViewer);
  rows = ParseCsv(Rec("GET", "/api/v1/records/runs/r1/events.csv", viewer).body);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][3], "-1.0");
  EXPECT_EQ(rows[1][4], "'=cmd");
  rows = ParseCsv(Rec("GET", "/api/v1/records/runs/r1/trend.csv", viewer).body);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "'-x"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"-0.5", "-2.25"}));

  EXPECT_EQ(CsvText("plain"), "plain");
  EXPECT_EQ(CsvText("=1+2"), "'=1+2");
  EXPECT_EQ(CsvText("=a,b"), "\"'=a,b\"");
  EXPECT_EQ(CsvText(""), "");
  EXPECT_EQ(CsvText("a=b"), "a=b");
  EXPECT_TRUE(CsvFormulaLike("\tx"));
  EXPECT_FALSE(CsvFormulaLike("'=x"));
}

// GET /api/v1/library/approvals is the approvals' route, so a chart file approvals.xml (chart id
// "approvals") could never be read at GET /api/v1/library/{id}: the library refuses to load it
// and says why, naming the file; the other charts load.
TEST_F(RecordsTest, AChartNamedApprovalsIsNotLoaded) {
  namespace fs = std::filesystem;
  const fs::path lib = dir_ / "reserved";
  fs::create_directories(lib);
  const std::string chart = GRADEFLOW_SOURCE_DIR "/examples/quadtank-a-to-b.xml";
  fs::copy_file(chart, lib / "approvals.xml");
  fs::copy_file(chart, lib / "a-to-b.xml");
  std::vector<std::string> warnings;
  const auto source = host::LibrarySource::Load(lib.string(), {}, host_->Catalog(), &warnings);
  ASSERT_EQ(source.charts().size(), 1u);
  EXPECT_EQ(source.charts()[0].id, "a-to-b");
  EXPECT_EQ(source.Find("approvals"), nullptr);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], (lib / "approvals.xml").string() +
                             ": the chart id 'approvals' is reserved (GET /api/v1/library/approvals "
                             "lists the approvals); not loaded: rename the file");
  // Given as a single file too.
  warnings.clear();
  const auto single = host::LibrarySource::Load("", {(lib / "approvals.xml").string()},
                                                host_->Catalog(), &warnings);
  EXPECT_TRUE(single.charts().empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("is reserved"), std::string::npos) << warnings[0];
  // The route stays the approvals' list.
  auto r = Rec("GET", "/api/v1/library/approvals", Who("v", Role::kViewer));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(Body(r).contains("approvals")) << r.body;
}

TEST_F(RecordsTest, RunHistoryEventsAndTrend) {
  std::string error;
  store::RunRecord r1;
  r1.id = "r1";
  r1.chart_id = "A-B";
  r1.chart_hash = ChartBytesHash();
  r1.from_grade = "A";
  r1.to_grade = "B";
  r1.mode = "semi";
  r1.user = "op1";
  r1.started = 1000;
  r1.plant_started = 12.5;
  ASSERT_TRUE(store_->BeginRun(r1, {"x1", "LC1.sp"}, &error)) << error;
  std::vector<store::EventRecord> events;
  for (int i = 1; i <= 5; ++i) {
    store::EventRecord e;
    e.run = "r1";
    e.seq = 10 + i;
    e.wall = 1000 + i;
    e.event = {{"t", 12.5 + i}, {"type", i == 3 ? "command" : "step"}, {"step", "S" + std::to_string(i)}};
    if (i == 3) e.event["reason"] = kTricky;
    events.push_back(e);
  }
  ASSERT_TRUE(store_->AddEvents(events, &error)) << error;
  std::vector<store::TrendRecord> trend;
  for (int i = 0; i < 4; ++i) trend.push_back({"r1", 12.5 + 0.5 * i, {7.0 + 0.1 * i, 7.0 + 0.2 * i}});
  ASSERT_TRUE(store_->AddTrend(trend, &error)) << error;
  ASSERT_TRUE(store_->EndRun("r1", 1100, "complete", &error)) << error;
  store::RunRecord r2 = r1;
  r2.id = "r2";
  r2.chart_id = "supervision";
  r2.started = 2000;
  ASSERT_TRUE(store_->BeginRun(r2, {"x1"}, &error)) << error;

  const Principal viewer = Who("v", Role::kViewer);
  auto ids = [&](const std::string& q) {
    std::vector<std::string> v;
    auto r = Rec("GET", "/api/v1/records/runs" + q, viewer);
    EXPECT_EQ(r.status, 200) << r.body;
    for (const auto& run : Field(r, "runs")) v.push_back(run["id"].get<std::string>());
    return v;
  };
  EXPECT_EQ(ids(""), (std::vector<std::string>{"r2", "r1"}));
  EXPECT_EQ(ids("?chart=A-B"), (std::vector<std::string>{"r1"}));
  EXPECT_EQ(ids("?since=1500"), (std::vector<std::string>{"r2"}));
  EXPECT_EQ(ids("?until=1500"), (std::vector<std::string>{"r1"}));
  EXPECT_EQ(ids("?limit=1"), (std::vector<std::string>{"r2"}));
  EXPECT_EQ(Rec("GET", "/api/v1/records/runs?limit=abc", viewer).status, 400);
  EXPECT_EQ(Rec("GET", "/api/v1/records/runs?user=x", viewer).status, 400);

  auto run = Rec("GET", "/api/v1/records/runs/r1", viewer);
  ASSERT_EQ(run.status, 200) << run.body;
  auto j = Body(run);
  EXPECT_EQ(j["chart"], "A-B");
  EXPECT_EQ(j["from"], "A");
  EXPECT_EQ(j["to"], "B");
  EXPECT_EQ(j["mode"], "semi");
  EXPECT_EQ(j["user"], "op1");
  EXPECT_EQ(j["ended"], 1100.0);
  EXPECT_EQ(j["final_state"], "complete");
  EXPECT_EQ(j["chart_hash"], ChartBytesHash());
  j = Body(Rec("GET", "/api/v1/records/runs/r2", viewer));
  EXPECT_TRUE(j["ended"].is_null());
  EXPECT_TRUE(j["final_state"].is_null());
  for (const char* t : {"/api/v1/records/runs/nope", "/api/v1/records/runs/nope/events",
                        "/api/v1/records/runs/nope/trend.csv"}) {
    auto r = Rec("GET", t, viewer);
    EXPECT_EQ(r.status, 404) << t << " " << r.body;
    EXPECT_NE(r.body.find("no recorded run 'nope'"), std::string::npos) << r.body;
  }

  auto ev = Rec("GET", "/api/v1/records/runs/r1/events", viewer);
  ASSERT_EQ(ev.status, 200) << ev.body;
  ASSERT_EQ(Body(ev)["events"].size(), 5u);
  EXPECT_EQ(Body(ev)["events"][2]["reason"], kTricky);
  EXPECT_EQ(Body(ev)["events"][2]["seq"], 13);
  EXPECT_EQ(Body(ev)["events"][2]["run"], "r1");
  EXPECT_EQ(Body(ev)["events"][2]["wall"], 1003.0);
  EXPECT_EQ(Body(ev)["last"], 15);
  ev = Rec("GET", "/api/v1/records/runs/r1/events?after=13&limit=1", viewer);
  ASSERT_EQ(Body(ev)["events"].size(), 1u);
  EXPECT_EQ(Body(ev)["events"][0]["seq"], 14);
  EXPECT_EQ(Body(ev)["last"], 14);
  auto bad = Rec("GET", "/api/v1/records/runs/r1/events?since=1", viewer);
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(Body(bad)["field"], "since");

  auto csv = Rec("GET", "/api/v1/records/runs/r1/events.csv", viewer);
  ASSERT_EQ(csv.status, 200) << csv.body;
  EXPECT_EQ(Header(csv, "Content-Disposition"), "attachment; filename=\"run-r1-events.csv\"");
  auto rows = ParseCsv(csv.body);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"seq", "wall_utc", "wall", "t", "type", "event"}));
  EXPECT_EQ(rows[3][0], "13");
  EXPECT_EQ(rows[3][3], "15.5");
  EXPECT_EQ(rows[3][4], "command");
  EXPECT_EQ(Json::parse(rows[3][5]), events[2].event);  // the whole event round-trips

  auto tr = Rec("GET", "/api/v1/records/runs/r1/trend", viewer);
  ASSERT_EQ(tr.status, 200) << tr.body;
  j = Body(tr);
  EXPECT_EQ(j["columns"], (Json{"x1", "LC1.sp"}));
  EXPECT_EQ(j["t"], (Json{12.5, 13.0, 13.5, 14.0}));
  EXPECT_DOUBLE_EQ(j["series"]["LC1.sp"][3].get<double>(), 7.0 + 0.2 * 3);
  j = Body(Rec("GET", "/api/v1/records/runs/r1/trend?since=13&until=13.5", viewer));
  EXPECT_EQ(j["t"], (Json{13.0, 13.5}));
  EXPECT_EQ(Rec("GET", "/api/v1/records/runs/r1/trend?since=later", viewer).status, 400);
  csv = Rec("GET", "/api/v1/records/runs/r1/trend.csv?until=13", viewer);
  ASSERT_EQ(csv.status, 200);
  rows = ParseCsv(csv.body);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "x1", "LC1.sp"}));
  EXPECT_EQ(rows[2][0], "13.0");
  EXPECT_DOUBLE_EQ(std::stod(rows[2][2]), 7.2);
}

TEST_F(RecordsTest, ApprovalsSignedWithThePassword) {
  const std::string hash = ChartBytesHash();
  const Principal viewer = Who("v", Role::kViewer);
  auto list = Body(Rec("GET", "/api/v1/library/approvals", viewer));
  ASSERT_EQ(list["charts"].size(), 2u);
  Json ab;
  for (const auto& c : list["charts"])
    if (c["id"] == "quadtank-a-to-b") ab = c;
  ASSERT_FALSE(ab.is_null()) << list.dump();
  EXPECT_EQ(ab["hash"], hash);  // the content hash of the chart file's bytes
  EXPECT_TRUE(ab["approval"].is_null());
  EXPECT_EQ(list["approvals"].size(), 0u);

  // Malformed bodies: 400 naming the field, 415; not audited (nothing was attempted).
  for (const auto& [body, field] : std::vector<std::pair<std::string, std::string>>{
           {R"({"password": 5})", "password"}, {R"({"pw": "x"})", "pw"}, {R"({})", "password"},
           {R"({"password": "x", "meaning": ["a"]})", "meaning"}}) {
    auto r = Eng("POST", "/api/v1/library/quadtank-a-to-b/approve", body);
    EXPECT_EQ(r.status, 400) << body;
    EXPECT_EQ(Body(r).value("field", ""), field) << r.body;
  }
  {
    HttpRequest r;
    r.method = "POST";
    r.target = "/api/v1/library/quadtank-a-to-b/approve";
    r.body = R"({"password": "x"})";
    r.content_type = "text/plain";
    std::promise<HttpResponse> p;
    std::function<void(HttpResponse)> done = [&](HttpResponse resp) { p.set_value(std::move(resp)); };
    ASSERT_TRUE(HandleRecords(r, Who("eng", Role::kEngineer), ctx_, done));
    EXPECT_EQ(p.get_future().get().status, 415);
  }
  EXPECT_EQ(AuditOf("approve").size(), 0u);

  // A wrong password: refused, audited, nothing approved.
  auto r = Eng("POST", "/api/v1/library/quadtank-a-to-b/approve", R"({"password": "wrong password", "meaning": "m"})");
  EXPECT_EQ(r.status, 403) << r.body;
  EXPECT_NE(Body(r)["error"].get<std::string>().find("signature"), std::string::npos) << r.body;
  EXPECT_FALSE(store_->FindApproval(hash, nullptr).has_value());
  auto trail = AuditOf("approve");
  ASSERT_EQ(trail.size(), 1u);
  EXPECT_EQ(trail[0].result, "refused");
  EXPECT_EQ(trail[0].status, 403);
  EXPECT_EQ(trail[0].user, "eng");
  EXPECT_EQ(trail[0].what["hash"], hash);
  EXPECT_EQ(trail[0].what.dump().find("wrong password"), std::string::npos);

  // The right one: approved by hash.
  r = Eng("POST", "/api/v1/library/quadtank-a-to-b/approve",
          R"({"password": "correct horse battery", "meaning": "approved for production", "reason": "reviewed"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["approval"]["user"], "eng");
  EXPECT_EQ(Body(r)["approval"]["meaning"], "approved for production");
  auto a = store_->FindApproval(hash, nullptr);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->user, "eng");
  EXPECT_EQ(a->chart_id, "quadtank-a-to-b");
  EXPECT_EQ(a->meaning, "approved for production");
  trail = AuditOf("approve");
  ASSERT_EQ(trail.size(), 2u);
  EXPECT_EQ(trail[1].result, "accepted");
  EXPECT_EQ(trail[1].reason, "reviewed");
  EXPECT_EQ(trail[1].new_value["chart_hash"], hash);

  list = Body(Rec("GET", "/api/v1/library/approvals", viewer));
  for (const auto& c : list["charts"]) {
    if (c["id"] == "quadtank-a-to-b") EXPECT_EQ(c["approval"]["user"], "eng");
    else EXPECT_TRUE(c["approval"].is_null());
  }
  ASSERT_EQ(list["approvals"].size(), 1u);
  EXPECT_TRUE(list["approvals"][0]["in_library"].get<bool>());
  // The default meaning, a second approval, an unknown chart.
  r = Eng("POST", "/api/v1/library/supervision/approve", R"({"password": "correct horse battery"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["approval"]["meaning"], "approved for operation");
  EXPECT_EQ(Eng("POST", "/api/v1/library/quadtank-a-to-b/approve", R"({"password": "correct horse battery"})").status, 409);
  EXPECT_EQ(Eng("POST", "/api/v1/library/nope/approve", R"({"password": "correct horse battery"})").status, 404);

  // Who cannot sign: an API key, an open server.
  auto k = Rec("POST", "/api/v1/library/quadtank-a-to-b/revoke", Who("plant-mes", Role::kAdmin, "api-key"),
               R"({"password": "x", "reason": "r"})");
  EXPECT_EQ(k.status, 403);
  EXPECT_NE(Body(k)["error"].get<std::string>().find("API key"), std::string::npos) << k.body;
  EXPECT_EQ(Rec("POST", "/api/v1/library/quadtank-a-to-b/revoke", Who("", Role::kAdmin, "open"),
                R"({"password": "x", "reason": "r"})").status,
            403);

  // Revoke: a reason is required; then the approval is no longer in force.
  auto nr = Eng("POST", "/api/v1/library/quadtank-a-to-b/revoke", R"({"password": "correct horse battery"})");
  EXPECT_EQ(nr.status, 400);
  EXPECT_EQ(Body(nr)["field"], "reason");
  EXPECT_EQ(Eng("POST", "/api/v1/library/quadtank-a-to-b/revoke", R"({"password": "nope nope", "reason": "x"})").status, 403);
  ASSERT_TRUE(store_->FindApproval(hash, nullptr).has_value());
  r = Eng("POST", "/api/v1/library/quadtank-a-to-b/revoke", R"({"password": "correct horse battery", "reason": "model changed"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(Body(r)["approval"].is_null());
  EXPECT_EQ(Body(r)["revoked"]["user"], "eng");
  EXPECT_FALSE(store_->FindApproval(hash, nullptr).has_value());
  EXPECT_EQ(Eng("POST", "/api/v1/library/quadtank-a-to-b/revoke", R"({"password": "correct horse battery", "reason": "again"})").status,
            409);
  auto revokes = AuditOf("revoke");
  ASSERT_EQ(revokes.size(), 5u);  // api key, open, wrong password, accepted, nothing to revoke
  EXPECT_EQ(revokes[3].result, "accepted");
  EXPECT_EQ(revokes[3].reason, "model changed");
  EXPECT_EQ(revokes[3].old_value["user"], "eng");
  list = Body(Rec("GET", "/api/v1/library/approvals", viewer));
  EXPECT_EQ(list["approvals"].size(), 2u);
  // And the chain of all this is intact.
  EXPECT_TRUE(Body(Eng("GET", "/api/v1/audit/verify"))["ok"].get<bool>());
}

TEST_F(RecordsTest, SignaturesThroughTheAccessControlsWorkers) {
  auth_ = std::make_unique<Auth>(store_.get(), AuthOptions{});
  RecordsContext ctx = ctx_;
  ctx.auth = auth_.get();
  const Principal eng = Who("eng", Role::kEngineer);
  auto r = Rec("POST", "/api/v1/library/quadtank-a-to-b/approve", eng, R"({"password": "not it at all"})", &ctx);
  EXPECT_EQ(r.status, 403) << r.body;
  r = Rec("POST", "/api/v1/library/quadtank-a-to-b/approve", eng, R"({"password": "correct horse battery"})", &ctx);
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(store_->FindApproval(ChartBytesHash(), nullptr).has_value());
  r = Rec("GET", "/api/v1/audit?action=approve", eng, "", &ctx);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r)["entries"].size(), 2u);
  EXPECT_TRUE(Body(Rec("GET", "/api/v1/audit/verify", eng, "", &ctx))["ok"].get<bool>());
}

TEST_F(RecordsTest, ThroughTheApiWithAccessControl) {
  ApiOptions ao;
  ao.store = store_.get();
  ao.recorder = recorder_.get();
  ao.write_rate = 0;
  ao.read_rate = 0;
  Api api(host_.get(), ao);
  auto call = [&](const std::string& method, const std::string& target, const std::string& body,
                  const std::string& cookie, const std::string& csrf) {
    HttpRequest r;
    r.method = method;
    r.target = target;
    r.body = body;
    r.content_type = body.empty() ? "" : "application/json";
    r.client = "127.0.0.1";
    r.cookie = cookie;
    r.csrf = csrf;
    auto p = std::make_shared<std::promise<HttpResponse>>();
    auto f = p->get_future();
    api.Handle(r, [p](HttpResponse resp) { p->set_value(std::move(resp)); });
    EXPECT_EQ(f.wait_for(std::chrono::seconds(20)), std::future_status::ready) << method << " " << target;
    return f.get();
  };
  // Without credentials: 401 from the access control, before the records routes.
  EXPECT_EQ(call("GET", "/api/v1/audit", "", "", "").status, 401);
  auto login = call("POST", "/api/v1/session", R"({"user": "eng", "password": "correct horse battery"})", "", "");
  ASSERT_EQ(login.status, 200) << login.body;
  std::string cookie = Header(login, "Set-Cookie");
  cookie = cookie.substr(0, cookie.find(';'));
  const std::string csrf = Body(login)["csrf"];
  auto audit = call("GET", "/api/v1/audit?action=login", "", cookie, "");
  ASSERT_EQ(audit.status, 200) << audit.body;
  ASSERT_EQ(Body(audit)["entries"].size(), 1u);
  EXPECT_EQ(Body(audit)["entries"][0]["user"], "eng");
  // A signature without the CSRF token is refused by the access control; with it, accepted.
  const std::string approve = "/api/v1/library/quadtank-a-to-b/approve";
  EXPECT_EQ(call("POST", approve, R"({"password": "correct horse battery"})", cookie, "").status, 403);
  EXPECT_FALSE(store_->FindApproval(ChartBytesHash(), nullptr).has_value());
  auto ok = call("POST", approve, R"({"password": "correct horse battery"})", cookie, csrf);
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_TRUE(store_->FindApproval(ChartBytesHash(), nullptr).has_value());
  // Audited once, by the records routes (not a second time as a generic request).
  auto approvals = AuditOf("approve");
  ASSERT_EQ(approvals.size(), 1u);
  EXPECT_EQ(approvals[0].result, "accepted");
  EXPECT_EQ(approvals[0].client, "127.0.0.1");
  // The merged route list and OpenAPI document hold the records routes.
  std::set<std::string> routes;
  for (const auto& rt : Api::Routes()) routes.insert(rt.method + " " + rt.pattern);
  for (const auto& rt : RecordRoutes()) EXPECT_TRUE(routes.count(rt.method + " " + rt.pattern)) << rt.pattern;
  EXPECT_TRUE(OpenApi()["paths"].contains("/api/v1/audit.csv"));
  // A method the records routes do not serve: 405 from the API, naming the one allowed.
  auto wrong = call("DELETE", "/api/v1/audit", "", cookie, csrf);
  EXPECT_EQ(wrong.status, 405);
  EXPECT_EQ(Header(wrong, "Allow"), "GET");
  api.Shutdown();
}

TEST_F(RecordsTest, ABadRowWrittenBeforeIsReadNotFatal) {
  AppendAudit(3);
  // A row with raw 0xFF bytes, as an older version stored an unauthenticated request to
  // "/api/v1/\xFF" (INSERT is not refused by the triggers; its MAC is not right).
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "records.db").string().c_str(), &db), SQLITE_OK);
  char* msg = nullptr;
  const int rc = sqlite3_exec(
      db,
      "INSERT INTO audit(seq, time, user, role, client, action, target, what, old_value, new_value, "
      "reason, result, status, message, mac) VALUES(4, 1000000004, '', '', '127.0.0.1', 'request', "
      "CAST(X'504F5354202F6170692F76312FFF' AS TEXT), CAST(X'7B22FF' AS TEXT), 'null', 'null', "
      "CAST(X'FF2C3D' AS TEXT), 'refused', 401, CAST(X'FE' AS TEXT), 'x')",
      nullptr, nullptr, &msg);
  EXPECT_EQ(rc, SQLITE_OK) << (msg ? msg : "");
  sqlite3_free(msg);
  sqlite3_close(db);
  for (const char* t : {"/api/v1/audit", "/api/v1/audit?order=desc", "/api/v1/audit.csv",
                        "/api/v1/audit?action=request"}) {
    auto r = Eng("GET", t);
    EXPECT_EQ(r.status, 200) << t << ": " << r.body;
    EXPECT_TRUE(IsUtf8(r.body)) << t;
    EXPECT_NE(r.body.find("POST /api/v1/\xEF\xBF\xBD"), std::string::npos) << t << ": " << r.body;
  }
  auto v = Eng("GET", "/api/v1/audit/verify");
  ASSERT_EQ(v.status, 200) << v.body;
  EXPECT_EQ(Body(v)["ok"], false);
  EXPECT_EQ(Body(v)["first_bad"], 4);
}

TEST_F(RecordsTest, OpenApiPathsAreTheRoutes) {
  std::set<std::string> documented, served;
  // The records' part of the OpenAPI document: the paths the records routes have.
  std::set<std::string> record_paths;
  for (const auto& rt : RecordRoutes()) record_paths.insert(rt.pattern);
  Json paths = Json::object();
  for (const auto& [path, ops] : OpenApi()["paths"].items())
    if (record_paths.count(path)) paths[path] = ops;
  for (const auto& [path, ops] : paths.items())
    for (const auto& [method, op] : ops.items()) {
      std::string m = method;
      for (auto& c : m) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      documented.insert(m + " " + path);
      EXPECT_TRUE(op.contains("responses"));
      for (std::size_t i = path.find('{'); i != std::string::npos; i = path.find('{', i + 1)) {
        const std::string name = path.substr(i + 1, path.find('}', i) - i - 1);
        bool declared = false;
        for (const auto& p : op.value("parameters", Json::array())) declared = declared || p["name"] == name;
        EXPECT_TRUE(declared) << path << " " << name;
      }
    }
  for (const auto& rt : RecordRoutes()) served.insert(rt.method + " " + rt.pattern);
  EXPECT_EQ(documented, served);
  EXPECT_EQ(served.size(), 12u);
}

}  // namespace
}  // namespace gradeflow::web::testing

namespace gradeflow::web::testing {
namespace {

/// An Api with access control over a store of its own with a size quota (a full disk, when
/// reached), and an operator's API key.
class FullDiskTest : public HostFixture {
 protected:
  void SetUp() override {
    HostFixture::SetUp();
    if (HasFatalFailure()) return;
    store::StoreOptions so;
    so.path = (dir_ / "full.db").string();
    so.synchronous_full = false;
    so.max_bytes = 1 << 20;
    std::string error;
    store_ = store::Store::Open(so, &error);
    ASSERT_NE(store_, nullptr) << error;
    recorder_ = std::make_unique<store::Recorder>(store_.get());
    ASSERT_TRUE(store_->CreateApiKey("dcs", Role::kOperator, &key_, &error)) << error;
    ApiOptions ao;
    ao.store = store_.get();
    ao.recorder = recorder_.get();
    ao.write_rate = 0;
    ao.read_rate = 0;
    api_ = std::make_unique<Api>(host_.get(), ao);
  }
  void TearDown() override {
    if (api_) api_->Shutdown();
    api_.reset();
    recorder_.reset();
    store_.reset();
    HostFixture::TearDown();
  }
  HttpResponse As(const std::string& method, const std::string& target, const std::string& body,
                  const std::string& authorization, const std::string& client = "127.0.0.1") {
    HttpRequest r;
    r.method = method;
    r.target = target;
    r.body = body;
    r.content_type = "application/json";
    r.client = client;
    r.authorization = authorization;
    auto p = std::make_shared<std::promise<HttpResponse>>();
    auto f = p->get_future();
    api_->Handle(r, [p](HttpResponse resp) { p->set_value(std::move(resp)); });
    EXPECT_EQ(f.wait_for(std::chrono::seconds(20)), std::future_status::ready) << method << " " << target;
    return f.get();
  }
  HttpResponse Write(double sp) {
    return As("PUT", "/api/v1/tags/LC1.sp", Json{{"value", sp}}.dump(), "Bearer " + key_);
  }
  double Setpoint() {
    const auto r = As("GET", "/api/v1/tags/LC1.sp", "", "Bearer " + key_);
    return Body(r)["value"].get<double>();
  }
  /// Fills the store up to its quota, with smaller and smaller entries until none fits.
  void Fill() {
    std::string error;
    for (std::size_t size : {8000, 1000, 100, 0}) {
      for (int i = 0; i < 2000; ++i) {
        store::AuditEntry e;
        e.client = "test";
        e.action = "filler";
        e.what = Json{{"padding", std::string(size, 'p')}};
        e.result = "accepted";
        if (!store_->Append(&e, &error)) break;
      }
      ASSERT_NE(error.find("full"), std::string::npos) << error;
    }
  }

  std::unique_ptr<store::Store> store_;
  std::unique_ptr<store::Recorder> recorder_;
  std::string key_;
};

// When the records cannot be written, no command is answered "accepted": the first one, which
// took effect before its audit entry failed, gets 503 saying so; the following ones are refused
// with 503 before they are carried out, while the plant runs on; once the records can be
// written again, commands are accepted again.
TEST_F(FullDiskTest, CommandsFailClosedWhileTheRecordsCannotBeWritten) {
  ASSERT_EQ(Write(7.0).status, 200);
  Fill();
  auto r = Write(7.1);
  EXPECT_EQ(r.status, 503) << r.body;
  EXPECT_NE(r.body.find("records unavailable: the request was carried out, but its audit entry could not be written"),
            std::string::npos) << r.body;
  EXPECT_FALSE(recorder_->healthy());
  const double t0 = host_->snapshot()->time;
  r = Write(7.2);
  EXPECT_EQ(r.status, 503) << r.body;
  EXPECT_NE(r.body.find("records unavailable: the durable records cannot be written"), std::string::npos) << r.body;
  EXPECT_EQ(Header(r, "Retry-After"), "5");
  EXPECT_TRUE(WaitFor([&] { return host_->snapshot()->time > t0 + 1; })) << "the plant runs on";
  EXPECT_DOUBLE_EQ(Setpoint(), 7.1) << "a refused command is not carried out";
  // Reads still work.
  EXPECT_EQ(As("GET", "/api/v1/snapshot", "", "Bearer " + key_).status, 200);
  // Space again: the next refusal's audit entry is written, and commands are accepted again.
  {
    std::lock_guard lock(store::StoreAccess::impl(*store_).mutex);
    ASSERT_EQ(sqlite3_exec(store::StoreAccess::impl(*store_).db, "PRAGMA max_page_count=1000000",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
  }
  EXPECT_EQ(Write(7.3).status, 503);
  EXPECT_TRUE(WaitFor([&] { return recorder_->healthy(); }));
  r = Write(7.4);
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(store_->Verify().ok) << store_->Verify().message;
}

// Unauthenticated state-changing requests are audited as a bounded summary (size and type,
// never the body), at most ten per address and minute one by one; the rest are counted into
// one "request.flood" entry per address and minute.
TEST_F(FullDiskTest, RefusedRequestsAreAuditedBoundedAndFloodsAggregated) {
  std::string error;
  ASSERT_TRUE(recorder_->Flush());
  const auto before = std::filesystem::file_size(dir_ / "full.db");
  const std::string big(60000, 'x');
  for (const char* client : {"10.0.0.1", "10.0.0.2"})
    for (int i = 0; i < 40; ++i)
      EXPECT_EQ(As("POST", "/api/v1/runs", "{\"chart\": \"" + big + "\"}", "", client).status, 401);
  api_->Shutdown();  // closes the counting windows
  ASSERT_TRUE(recorder_->Flush());
  store::AuditQuery q;
  q.limit = 100000;
  std::map<std::string, std::int64_t> individual, counted;
  std::size_t bytes = 0;
  for (const auto& e : store_->Audit(q, &error)) {
    bytes += e.what.dump().size() + e.target.size() + e.message.size();
    if (e.action == "request") {
      ++individual[e.client];
      EXPECT_EQ(e.what["body_bytes"], big.size() + 13);
      EXPECT_FALSE(e.what.contains("chart")) << "the body is not kept";
    } else if (e.action == "request.flood") {
      counted[e.client] += e.what["refused"].get<std::int64_t>();
    }
  }
  for (const char* client : {"10.0.0.1", "10.0.0.2"}) {
    EXPECT_LE(individual[client], 20) << client << ": ten a minute (the test may span two minutes)";
    EXPECT_GE(individual[client], 10) << client;
    EXPECT_EQ(individual[client] + counted[client], 40) << client << ": every refusal is counted";
  }
  EXPECT_LT(bytes, 40000u) << "80 refused 60 KB requests are audited in a few KB";
  EXPECT_LT(std::filesystem::file_size(dir_ / "full.db"), before + 200000);
}

}  // namespace
}  // namespace gradeflow::web::testing

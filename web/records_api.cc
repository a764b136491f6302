#include "web/records_api.h"
#include "web/http_util.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <iostream>
#include <initializer_list>
#include <map>
#include <memory>
#include <string_view>
#include <system_error>
#include <utility>

#include "store/utf8.h"

namespace gradeflow::web {

namespace {

constexpr std::size_t kDefaultLimit = 1000;
constexpr std::size_t kMaxLimit = 10000;       ///< JSON pages
constexpr std::size_t kMaxCsvLimit = 100000;   ///< CSV exports (also their default)
constexpr std::size_t kBodyLimit = 64 * 1024;  ///< request bodies
const char* const kRecordsOff = "records are off: start the server with --store";
const char* const kDefaultMeaning = "approved for operation";

// ---- requests ---------------------------------------------------------------------------


// ---- records as JSON and CSV --------------------------------------------------------------

Json Nullable(double v) { return v != 0 ? Json(v) : Json(nullptr); }
Json Nullable(const std::string& s) { return s.empty() ? Json(nullptr) : Json(s); }

Json AuditJson(const store::AuditEntry& e) {
  Json j;
  j["seq"] = e.seq;
  j["time"] = e.time;
  j["user"] = e.user;
  j["role"] = e.role;
  j["client"] = e.client;
  j["action"] = e.action;
  j["target"] = e.target;
  j["what"] = e.what;
  j["old_value"] = e.old_value;
  j["new_value"] = e.new_value;
  j["reason"] = e.reason;
  j["result"] = e.result;
  j["status"] = e.status;
  j["message"] = e.message;
  j["mac"] = e.mac;
  return j;
}

Json RunJson(const store::RunRecord& r) {
  Json j;
  j["id"] = r.id;
  j["chart"] = r.chart_id;
  j["chart_hash"] = r.chart_hash;
  j["from"] = r.from_grade;
  j["to"] = r.to_grade;
  j["mode"] = r.mode;
  j["user"] = r.user;
  j["started"] = r.started;
  j["ended"] = Nullable(r.ended);
  j["final_state"] = Nullable(r.final_state);
  j["plant_started"] = r.plant_started;
  return j;
}

Json ApprovalJson(const store::Approval& a) {
  Json j;
  j["chart"] = a.chart_id;
  j["chart_hash"] = a.chart_hash;
  j["user"] = a.user;
  j["time"] = a.time;
  j["meaning"] = a.meaning;
  j["revoked"] = a.revoked;
  return j;
}

/// JSON values in CSV: strings as they are, null as an empty field, the rest as compact JSON;
/// strings and JSON text through CsvText (formula-like cells quoted), numbers as they are.
std::string CsvJson(const Json& j) {
  if (j.is_null()) return "";
  if (j.is_string()) return CsvText(j.get<std::string>());
  if (j.is_number()) return CsvField(j.dump());
  return CsvText(Dump(j));
}

std::string CsvNumber(double v) { return std::isfinite(v) ? Json(v).dump() : ""; }

constexpr const char* kAuditCsvHeader =
    "seq,time_utc,time,user,role,client,action,target,what,old_value,new_value,reason,result,"
    "status,message,mac\r\n";

void AuditCsvRow(const store::AuditEntry& e, std::string* out) {
  *out += std::to_string(e.seq) + ',' + IsoTime(e.time) + ',' + CsvNumber(e.time) + ',' +
          CsvText(e.user) + ',' + CsvText(e.role) + ',' + CsvText(e.client) + ',' +
          CsvText(e.action) + ',' + CsvText(e.target) + ',' + CsvJson(e.what) + ',' +
          CsvJson(e.old_value) + ',' + CsvJson(e.new_value) + ',' + CsvText(e.reason) + ',' +
          CsvText(e.result) + ',' + std::to_string(e.status) + ',' + CsvText(e.message) + ',' +
          CsvField(e.mac) + "\r\n";
}

/// A file name for Content-Disposition: [A-Za-z0-9._-] only.
std::string SafeName(const std::string& s) {
  std::string out;
  for (unsigned char c : s) out += std::isalnum(c) || c == '.' || c == '_' || c == '-' ? static_cast<char>(c) : '_';
  return out.empty() ? "records" : out;
}

HttpResponse CsvResponse(std::string body, const std::string& file) {
  HttpResponse r;
  r.content_type = "text/csv; charset=utf-8";
  r.body = std::move(body);
  r.headers.push_back({"Content-Disposition", "attachment; filename=\"" + SafeName(file) + "\""});
  return r;
}

HttpResponse StoreError(const std::string& what, const std::string& error) {
  return Api::Error(500, "records: " + what + ": " + error);
}

// ---- access -------------------------------------------------------------------------------

/// Runs `job` off the calling thread, on the access control's workers. Without them (only
/// when HandleRecords is called directly, without an Api) it runs on the calling thread.
/// @returns false when the workers' queue is full; `job` is not run then.
bool Aside(const RecordsContext& ctx, std::function<void()> job) {
  if (ctx.auth) return ctx.auth->Post(std::move(job));
  job();
  return true;
}

HttpResponse Busy() {
  HttpResponse r = Api::Error(503, "the server is checking other signatures or the audit chain; retry in a second");
  r.headers.push_back({"Retry-After", "1"});
  return r;
}

using Done = std::shared_ptr<std::function<void(HttpResponse)>>;

void Answer(const Done& done, HttpResponse r) {
  r.headers.push_back({"Cache-Control", "no-store"});
  (*done)(std::move(r));
}

/// Writes an audit entry, then answers `resp` — or 500 when the entry could not be written.
void AuditThenAnswer(const RecordsContext& ctx, store::AuditEntry entry, HttpResponse resp, Done done) {
  auto fail = [](const std::string& why) {
    return Api::Error(500, "the audit entry could not be written (" + why + "); see the server log");
  };
  if (ctx.recorder) {
    auto r = std::make_shared<HttpResponse>(std::move(resp));
    auto cb = [r, done, fail](bool committed) {
      Guarded("the answer after its audit entry", *done,
              [&] { Answer(done, committed ? std::move(*r) : fail("its transaction failed")); });
    };
    store::AuditEntry copy = entry;
    if (ctx.recorder->Push(std::move(copy), cb)) return;
    resp = std::move(*r);  // the queue is full: write it directly
  }
  std::string error;
  if (!ctx.store->Append(&entry, &error)) return Answer(done, fail(error));
  Answer(done, std::move(resp));
}

// ---- audit queries ------------------------------------------------------------------------

/// The highest audit seq (0 when the trail is empty): seqs are 1, 2, ... without gaps, so
/// "an entry with seq >= k exists" is monotone in k; exponential then binary search.
std::int64_t LastSeq(const store::Store& s, std::string* error) {
  auto exists = [&](std::int64_t k) {
    store::AuditQuery q;
    q.after_seq = k - 1;
    q.limit = 1;
    return !s.Audit(q, error).empty();
  };
  if (!exists(1)) return 0;
  std::int64_t lo = 1, hi = 2;
  while (error->empty() && exists(hi)) {
    lo = hi;
    hi *= 2;
  }
  while (error->empty() && hi - lo > 1) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    (exists(mid) ? lo : hi) = mid;
  }
  return lo;
}

/// Entries matching `filter` with after < seq < before (before 0: no bound), newest first, at
/// most `limit`: reads windows of seqs backwards from the newest, doubling their size.
std::vector<store::AuditEntry> NewestAudit(const store::Store& s, const store::AuditQuery& filter,
                                           std::int64_t before, std::size_t limit, std::string* error) {
  std::vector<store::AuditEntry> out;
  std::int64_t hi = LastSeq(s, error);
  if (before > 0) hi = std::min(hi, before - 1);
  std::int64_t window = static_cast<std::int64_t>(std::max<std::size_t>(limit, 256));
  while (error->empty() && hi > filter.after_seq && out.size() < limit) {
    const std::int64_t lo = std::max(filter.after_seq, hi - window);  // the window is (lo, hi]
    store::AuditQuery q = filter;
    q.after_seq = lo;
    q.limit = static_cast<std::size_t>(hi - lo);
    auto got = s.Audit(q, error);
    for (auto it = got.rbegin(); it != got.rend() && out.size() < limit; ++it)
      if (it->seq <= hi) out.push_back(std::move(*it));
    hi = lo;
    window = std::min<std::int64_t>(window * 2, 65536);
  }
  return out;
}

/// The audit filters of a query (after, before, since, until, user, action, target, result,
/// limit, order). *newest: order=desc.
bool AuditFilters(const Query& q, std::size_t def_limit, std::size_t cap, store::AuditQuery* a,
                  std::int64_t* before, bool* newest, HttpResponse* err) {
  std::string order;
  if (!q.Integer("after", 0, &a->after_seq, err) || !q.Integer("before", 1, before, err) ||
      !q.Number("since", &a->since, err) || !q.Number("until", &a->until, err) ||
      !q.OneOf("result", {"accepted", "refused"}, &a->result, err) ||
      !q.OneOf("order", {"asc", "desc"}, &order, err) || !q.Limit(def_limit, cap, &a->limit, err))
    return false;
  a->user = q.String("user");
  a->action = q.String("action");
  a->target = q.String("target");
  *newest = order == "desc";
  return true;
}

std::vector<store::AuditEntry> RunAudit(const store::Store& s, const store::AuditQuery& a,
                                        std::int64_t before, bool newest, std::string* error) {
  if (newest) return NewestAudit(s, a, before, a.limit, error);
  auto v = s.Audit(a, error);
  if (before > 0) v.erase(std::remove_if(v.begin(), v.end(), [&](const auto& e) { return e.seq >= before; }), v.end());
  return v;
}

// ---- library ------------------------------------------------------------------------------

/// The content hash of a library chart: the host's, when its library entry carries one, else
/// computed from the chart file's bytes (the same value).
template <class C>
std::string ChartHash(const C& c) {
  if constexpr (requires { c.content_hash; }) {
    if (!c.content_hash.empty()) return c.content_hash;
  } else if constexpr (requires { c.hash; }) {
    if (!c.hash.empty()) return c.hash;
  }
  if (c.info.contains("hash") && c.info["hash"].is_string()) return c.info["hash"].template get<std::string>();
  return store::ContentHash(c.xml);
}

Json ChartApprovalJson(const host::LibraryChart& c, const std::string& hash,
                       const std::optional<store::Approval>& a) {
  Json j;
  j["id"] = c.id;
  j["name"] = c.info.value("name", Json(c.id));
  j["file"] = c.file;
  j["from"] = c.info.value("from", Json(nullptr));
  j["to"] = c.info.value("to", Json(nullptr));
  j["hash"] = hash;
  j["approval"] = a ? ApprovalJson(*a) : Json(nullptr);
  return j;
}

// ---- handlers -----------------------------------------------------------------------------

/// A role refusal of a read, audited (as the rest of the API audits the refusals of identified
/// users) when access control is on.
void RefuseRead(const HttpRequest& r, const Principal& who, const RecordsContext& ctx, HttpResponse err,
                const Done& done) {
  if (who.via.empty() || who.via == "open") return Answer(done, std::move(err));
  store::AuditEntry e;
  e.user = who.user;
  e.role = store::RoleName(who.role);
  e.client = who.client.empty() ? r.client : who.client;
  e.action = "read";
  e.target = r.method + " " + r.target.substr(0, r.target.find('?'));
  e.result = "refused";
  e.status = err.status;
  e.message = Json::parse(err.body).value("error", "");
  AuditThenAnswer(ctx, std::move(e), std::move(err), done);
}

void Audit(const RecordsContext& ctx, const Query& q, bool csv, const Done& done) {
  HttpResponse err;
  store::AuditQuery a;
  std::int64_t before = 0;
  bool newest = false;
  if (!AuditFilters(q, csv ? kMaxCsvLimit : kDefaultLimit, csv ? kMaxCsvLimit : kMaxLimit, &a,
                    &before, &newest, &err))
    return Answer(done, err);
  std::string error;
  auto entries = RunAudit(*ctx.store, a, before, newest, &error);
  if (!error.empty()) return Answer(done, StoreError("the audit trail", error));
  if (csv) {
    std::string out = kAuditCsvHeader;
    for (const auto& e : entries) AuditCsvRow(e, &out);
    return Answer(done, CsvResponse(std::move(out), "audit.csv"));
  }
  Json list = Json::array();
  for (const auto& e : entries) list.push_back(AuditJson(e));
  Json j;
  j["entries"] = std::move(list);
  j["order"] = newest ? "desc" : "asc";
  j["limit"] = a.limit;
  Answer(done, JsonResponse(200, j));
}

void Verify(const RecordsContext& ctx, const Done& done) {
  store::Store* s = ctx.store;
  if (!Aside(ctx, [s, done] {
        Guarded("the audit chain check", *done, [&] {
          const store::VerifyReport v = s->Verify();
          Json j;
          j["ok"] = v.ok;
          j["entries"] = v.entries;
          j["first_bad"] = v.first_bad;
          j["message"] = v.message;
          Answer(done, JsonResponse(200, j));
        });
      }))
    Answer(done, Busy());
}

void Runs(const RecordsContext& ctx, const Query& q, const Done& done) {
  HttpResponse err;
  store::RunQuery rq;
  if (!q.Number("since", &rq.since, &err) || !q.Number("until", &rq.until, &err) ||
      !q.Limit(kDefaultLimit, kMaxLimit, &rq.limit, &err))
    return Answer(done, err);
  rq.chart_id = q.String("chart");
  // Newest first, at most `limit` (the store's order).
  std::string error;
  const auto runs = ctx.store->Runs(rq, &error);
  if (!error.empty()) return Answer(done, StoreError("the runs", error));
  Json list = Json::array();
  for (const auto& run : runs) list.push_back(RunJson(run));
  Answer(done, JsonResponse(200, Json{{"runs", list}}));
}

void RunRoutes(const Route& spec, const std::string& id, const RecordsContext& ctx, const Query& q,
               const Done& done) {
  std::string error;
  auto run = ctx.store->FindRun(id, &error);
  if (!run) {  // not recorded (the store says so in *error), or the query failed
    if (error.empty() || error.find("is recorded") != std::string::npos)
      return Answer(done, Api::Error(404, "no recorded run '" + Echo(id) + "'"));
    return Answer(done, StoreError("run '" + id + "'", error));
  }
  error.clear();
  const std::string& pat = spec.pattern;
  HttpResponse err;
  if (pat == "/api/v1/records/runs/{id}") return Answer(done, JsonResponse(200, RunJson(*run)));
  if (pat.find("/events") != std::string::npos) {
    const bool csv = pat.ends_with(".csv");
    std::int64_t after = 0;
    std::size_t limit = 0;
    if (!q.Integer("after", 0, &after, &err) ||
        !q.Limit(csv ? kMaxCsvLimit : kDefaultLimit, csv ? kMaxCsvLimit : kMaxLimit, &limit, &err))
      return Answer(done, err);
    auto events = ctx.store->Events(id, after, limit, &error);
    if (!error.empty()) return Answer(done, StoreError("the events of run '" + id + "'", error));
    if (csv) {
      std::string out = "seq,wall_utc,wall,t,type,event\r\n";
      for (const auto& e : events) {
        const Json& ev = e.event;
        const double t = ev.contains("t") && ev["t"].is_number() ? ev["t"].get<double>() : NAN;
        out += std::to_string(e.seq) + ',' + IsoTime(e.wall) + ',' + CsvNumber(e.wall) + ',' +
               CsvNumber(t) + ',' + CsvJson(ev.is_object() ? ev.value("type", Json("")) : Json("")) + ',' + CsvText(Dump(ev)) + "\r\n";
      }
      return Answer(done, CsvResponse(std::move(out), "run-" + id + "-events.csv"));
    }
    Json list = Json::array();
    std::int64_t last = after;
    for (const auto& e : events) {
      Json ev = e.event.is_object() ? e.event : Json{{"event", e.event}};
      ev["seq"] = e.seq;
      ev["run"] = e.run;
      ev["wall"] = e.wall;
      list.push_back(std::move(ev));
      last = std::max(last, e.seq);
    }
    return Answer(done, JsonResponse(200, Json{{"run", id}, {"events", list}, {"last", last}}));
  }
  // trend
  const bool csv = pat.ends_with(".csv");
  std::optional<double> since, until;
  if (!q.Number("since", &since, &err) || !q.Number("until", &until, &err)) return Answer(done, err);
  std::vector<std::string> columns;
  std::vector<store::TrendRecord> samples;
  if (!ctx.store->Trend(id, since.value_or(-1e300), until.value_or(1e300), &columns, &samples, &error))
    return Answer(done, StoreError("the trend of run '" + id + "'", error));
  if (csv) {
    std::string out = "t";
    for (const auto& c : columns) out += ',' + CsvText(c);
    out += "\r\n";
    for (const auto& s : samples) {
      out += CsvNumber(s.time);
      for (std::size_t i = 0; i < columns.size(); ++i) out += ',' + (i < s.values.size() ? CsvNumber(s.values[i]) : "");
      out += "\r\n";
    }
    return Answer(done, CsvResponse(std::move(out), "run-" + id + "-trend.csv"));
  }
  Json t = Json::array();
  Json series = Json::object();
  for (const auto& c : columns) series[c] = Json::array();
  for (const auto& s : samples) {
    t.push_back(s.time);
    for (std::size_t i = 0; i < columns.size(); ++i)
      series[columns[i]].push_back(i < s.values.size() && std::isfinite(s.values[i]) ? Json(s.values[i]) : Json(nullptr));
  }
  Answer(done, JsonResponse(200, Json{{"run", id}, {"columns", columns}, {"t", t}, {"series", series}}));
}

void Approvals(const RecordsContext& ctx, const Done& done) {
  std::string error;
  Json charts = Json::array();
  std::vector<std::string> hashes;
  if (ctx.host) {
    for (const auto& c : ctx.host->library().charts()) {
      const std::string hash = ChartHash(c);
      auto a = ctx.store->FindApproval(hash, &error);
      if (!error.empty()) return Answer(done, StoreError("the approval of chart '" + c.id + "'", error));
      charts.push_back(ChartApprovalJson(c, hash, a));
      hashes.push_back(hash);
    }
  }
  auto all = ctx.store->Approvals(&error);
  if (!error.empty()) return Answer(done, StoreError("the approvals", error));
  Json list = Json::array();
  for (const auto& a : all) {
    Json j = ApprovalJson(a);
    j["in_library"] = std::find(hashes.begin(), hashes.end(), a.chart_hash) != hashes.end();
    list.push_back(std::move(j));
  }
  Answer(done, JsonResponse(200, Json{{"charts", charts}, {"approvals", list}}));
}

/// POST /api/v1/library/{id}/approve and /revoke.
void Sign(const Route& route, const HttpRequest& r, const Principal& who, const RecordsContext& ctx,
          const std::string& id, bool approve, const Done& done) {
  const char* action = approve ? "approve" : "revoke";
  HttpResponse err;
  JsonBody b;
  std::string password, meaning, reason;
  if (!b.Parse(r, kBodyLimit, &err) ||
      !(approve ? b.Only({"password", "meaning", "reason"}, &err) : b.Only({"password", "reason"}, &err)) ||
      !b.String("password", true, &password, &err) || !b.String("meaning", false, &meaning, &err) ||
      !b.String("reason", !approve, &reason, &err))
    return Answer(done, err);
  if (approve && meaning.empty()) meaning = kDefaultMeaning;

  // Everything after a well-formed body is audited, refusals too.
  store::AuditEntry e;
  e.user = who.user;
  e.role = store::RoleName(who.role);
  e.client = who.client.empty() ? r.client : who.client;
  e.action = action;
  e.target = id;
  e.reason = reason;
  e.what = Json{{"chart", id}};
  if (approve) e.what["meaning"] = meaning;
  if (!reason.empty()) e.what["reason"] = reason;
  auto refuse = [&](HttpResponse resp) {
    e.result = "refused";
    e.status = resp.status;
    e.message = Json::parse(resp.body).value("error", "");
    AuditThenAnswer(ctx, e, std::move(resp), done);
  };

  if (!RouteAllowed(route, who, &err)) return refuse(err);
  if (who.user.empty() || who.via == "open")
    return refuse(Api::Error(403, std::string("an electronic signature needs a signed-in user: ") +
                                      "sign in with your user name and password first"));
  if (who.via == "api-key")
    return refuse(Api::Error(403, "an API key cannot sign: approvals are signed by a user with their password"));
  const host::LibraryChart* c = ctx.host ? ctx.host->library().Find(id) : nullptr;
  if (!c) return refuse(Api::Error(404, "no chart '" + Echo(id) + "' in the library"));
  const std::string hash = ChartHash(*c);
  e.what["hash"] = hash;

  // The password check (Argon2id) runs aside; the writes follow on the same thread.
  store::Store* s = ctx.store;
  const RecordsContext rc = ctx;
  const host::LibraryChart chart = *c;
  const std::string user = who.user;
  auto signed_ = [=](int status, const std::string& why, double retry_after) {
    Guarded("the signature", *done, [&] {
      auto refuse_aside = [&](HttpResponse resp) {
        store::AuditEntry x = e;
        x.result = "refused";
        x.status = resp.status;
        x.message = Json::parse(resp.body).value("error", "");
        AuditThenAnswer(rc, std::move(x), std::move(resp), done);
      };
      if (status != 200) {
        HttpResponse resp = Api::Error(status, "the signature was refused: " + why + "; chart '" + id +
                                                   "' was not " + (approve ? "approved" : "revoked"));
        if (retry_after > 0)
          resp.headers.push_back({"Retry-After", std::to_string(static_cast<long>(std::ceil(retry_after)))});
        return refuse_aside(std::move(resp));
      }
      std::string error;
      auto current = s->FindApproval(hash, &error);
      if (!error.empty()) return refuse_aside(StoreError("the approval of chart '" + id + "'", error));
      store::AuditEntry x = e;
      x.result = "accepted";
      x.status = 200;
      if (approve) {
        if (current)
          return refuse_aside(Api::Error(409, "chart '" + id + "' is already approved (by " + current->user + ", " +
                                                  IsoTime(current->time) + ", \"" + current->meaning + "\")"));
        store::Approval a;
        a.chart_hash = hash;
        a.chart_id = id;
        a.user = user;
        a.time = store::WallNow();
        a.meaning = meaning;
        if (!s->Approve(a, &error)) return refuse_aside(StoreError("approving chart '" + id + "'", error));
        x.new_value = ApprovalJson(a);
        x.message = "chart '" + id + "' approved";
        AuditThenAnswer(rc, std::move(x), JsonResponse(200, ChartApprovalJson(chart, hash, a)), done);
      } else {
        if (!current) return refuse_aside(Api::Error(409, "chart '" + id + "' has no approval in force to revoke"));
        if (!s->Revoke(hash, user, &error)) return refuse_aside(StoreError("revoking chart '" + id + "'", error));
        x.old_value = ApprovalJson(*current);
        x.message = "approval of chart '" + id + "' revoked";
        Json j = ChartApprovalJson(chart, hash, std::nullopt);
        store::Approval was = *current;
        was.revoked = true;
        j["revoked"] = ApprovalJson(was);
        AuditThenAnswer(rc, std::move(x), JsonResponse(200, j), done);
      }
    });
  };
  if (ctx.auth) return ctx.auth->CheckSignature(user, password, e.client, signed_);
  // Without the access control's workers (HandleRecords called directly): here.
  std::string why;
  const bool right = s->CheckPassword(user, password, &why).has_value();
  signed_(right ? 200 : 403, right ? "" : "the password (electronic signature) is wrong", 0);
}

}  // namespace

std::string CsvField(std::string_view s) {
  const bool quote = s.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!s.empty() && (s.front() == ' ' || s.back() == ' '));
  if (!quote) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

bool CsvFormulaLike(std::string_view s) {
  return !s.empty() && (s.front() == '=' || s.front() == '+' || s.front() == '-' ||
                        s.front() == '@' || s.front() == '\t' || s.front() == '\r');
}

std::string CsvText(std::string_view s) {
  if (!CsvFormulaLike(s)) return CsvField(s);
  std::string safe = "'";
  safe += s;
  return CsvField(safe);
}

std::string IsoTime(double t) {
  if (!std::isfinite(t)) return "";
  double whole = std::floor(t);
  long long ms = std::llround((t - whole) * 1000);
  if (ms >= 1000) {
    whole += 1;
    ms -= 1000;
  }
  const std::time_t secs = static_cast<std::time_t>(whole);
  std::tm tm{};
  if (!gmtime_r(&secs, &tm)) return "";
  char buf[128];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03lldZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return buf;
}

namespace {

Done Shared(RouteCall& c) { return std::make_shared<std::function<void(HttpResponse)>>(std::move(c.done)); }

/// The answers of a records route beyond the common ones (web/routes.h).
std::vector<std::pair<int, Json>> RecordResponses(const std::string& method, const std::string& pattern,
                                                  bool has_query) {
  using namespace schema;
  const Json error = Ref("Error");
  std::vector<std::pair<int, Json>> rs;
  const bool csv = pattern.ends_with(".csv");
  rs.push_back({200, csv ? Resp("CSV (RFC 4180) with a header line", T("string"), "text/csv")
                         : Resp("the records", T("object"))});
  if (has_query) rs.push_back({400, Resp("unknown query parameter or bad value", error)});
  if (pattern.find("{id}") != std::string::npos) rs.push_back({404, Resp("unknown run or chart; or records are off", error)});
  else rs.push_back({404, Resp("records are off (the server runs without --store)", error)});
  if (pattern.rfind("/api/v1/audit", 0) == 0 || method == "POST")
    rs.push_back({403, Resp("the role needed (named in the message) is missing", error)});
  if (pattern == "/api/v1/audit/verify" || method == "POST") rs.push_back({503, Resp("busy checking; retry", error)});
  if (method == "POST") {
    rs.push_back({409, Resp("already approved / no approval to revoke", error)});
    rs.push_back({400, Resp("bad body", error)});
  }
  return rs;
}

Route RecordRoute(std::string method, std::string pattern, std::string summary, std::string permission,
                  std::vector<QueryParam> query, RouteHandler handler) {
  Route r;
  r.responses = RecordResponses(method, pattern, !query.empty());
  r.method = std::move(method);
  r.pattern = std::move(pattern);
  r.summary = std::move(summary);
  r.permission = std::move(permission);
  r.query = std::move(query);
  r.handler = handler;
  r.records = true;
  return r;
}

/// POST /api/v1/library/{id}/approve and /revoke: the role is checked after the body is read
/// (a refusal is audited with what was asked), and the password is the signature.
Route SignRoute(bool approve) {
  using namespace schema;
  Json props = {{"password", T("string")}, {"reason", T("string")}};
  if (approve) props["meaning"] = T("string");
  Route r = RecordRoute("POST", approve ? "/api/v1/library/{id}/approve" : "/api/v1/library/{id}/revoke",
                        approve ? "Approves a chart's present content (electronic signature)"
                                : "Revokes a chart's approval (electronic signature)",
                        approve ? "chart.approve" : "chart.revoke", {},
                        approve ? RouteHandler([](RouteCall& c) {
                          Sign(c.route, c.request, c.principal(), *c.records, c.param("id"), true, Shared(c));
                        })
                                : RouteHandler([](RouteCall& c) {
                                    Sign(c.route, c.request, c.principal(), *c.records, c.param("id"), false, Shared(c));
                                  }));
  r.access = Access::kHandler;
  r.body = {{"type", "object"},
            {"properties", props},
            {"required", approve ? Json{"password"} : Json{"password", "reason"}},
            {"additionalProperties", false}};
  return r;
}

}  // namespace

const std::vector<Route>& RecordRoutes() {
  using schema::Enum;
  using schema::T;
  static const std::vector<Route> routes = [] {
    const std::vector<QueryParam> audit_query = {
        {"after", T("integer")}, {"before", T("integer")}, {"since", T("number")},  {"until", T("number")},
        {"user", T("string")},   {"action", T("string")},  {"target", T("string")}, {"result", Enum({"accepted", "refused"})},
        {"limit", T("integer")}, {"order", Enum({"asc", "desc"})}};
    const std::vector<QueryParam> events_query = {{"after", T("integer")}, {"limit", T("integer")}};
    const std::vector<QueryParam> trend_query = {{"since", T("number")}, {"until", T("number")}};
    auto run = [](RouteCall& c) { RunRoutes(c.route, c.param("id"), *c.records, c.query, Shared(c)); };
    return std::vector<Route>{
        RecordRoute("GET", "/api/v1/audit", "Audit trail entries (engineer or admin)", "audit.read", audit_query,
                    [](RouteCall& c) { Audit(*c.records, c.query, false, Shared(c)); }),
        RecordRoute("GET", "/api/v1/audit.csv", "Audit trail entries as CSV (engineer or admin)", "audit.read",
                    audit_query, [](RouteCall& c) { Audit(*c.records, c.query, true, Shared(c)); }),
        RecordRoute("GET", "/api/v1/audit/verify", "Checks the audit trail's MAC chain (engineer or admin)",
                    "audit.verify", {}, [](RouteCall& c) { Verify(*c.records, Shared(c)); }),
        RecordRoute("GET", "/api/v1/records/runs", "Recorded runs, newest first", "read",
                    {{"since", T("number")}, {"until", T("number")}, {"chart", T("string")}, {"limit", T("integer")}},
                    [](RouteCall& c) { Runs(*c.records, c.query, Shared(c)); }),
        RecordRoute("GET", "/api/v1/records/runs/{id}", "One recorded run", "read", {}, run),
        RecordRoute("GET", "/api/v1/records/runs/{id}/events", "A recorded run's events, oldest first", "read",
                    events_query, run),
        RecordRoute("GET", "/api/v1/records/runs/{id}/events.csv", "A recorded run's events as CSV", "read",
                    events_query, run),
        RecordRoute("GET", "/api/v1/records/runs/{id}/trend", "A recorded run's sampled trend, columnar", "read",
                    trend_query, run),
        RecordRoute("GET", "/api/v1/records/runs/{id}/trend.csv", "A recorded run's sampled trend as CSV", "read",
                    trend_query, run),
        RecordRoute("GET", "/api/v1/library/approvals", "Library charts with their approval, and every approval given",
                    "read", {}, [](RouteCall& c) { Approvals(*c.records, Shared(c)); }),
        SignRoute(true),
        SignRoute(false),
    };
  }();
  return routes;
}

void CallRecords(const Route& route, std::map<std::string, std::string> params, const HttpRequest& r,
                 const Principal& who, const RecordsContext& ctx, std::function<void(HttpResponse)> done) {
  Done d = std::make_shared<std::function<void(HttpResponse)>>(std::move(done));
  if (!ctx.store) return Answer(d, Api::Error(404, kRecordsOff));
  auto job = [&route, params = std::move(params), r, who, ctx, d] {
    Guarded("the records request", *d, [&] {
      AuthResult auth;
      auth.principal = who;
      RouteCall call{route, r, auth, params, Query{}, [d](HttpResponse resp) { (*d)(std::move(resp)); }};
      call.records = &ctx;
      HttpResponse err;
      if (!call.query.Parse(r.target, route.query, &err)) return Answer(d, err);
      if (route.access == Access::kRole && !RouteAllowed(route, who, &err)) return RefuseRead(r, who, ctx, err, d);
      route.handler(call);
    });
  };
  // With the access control, every store call runs on its workers (never on an I/O thread).
  if (!ctx.auth) job();
  else if (!ctx.auth->Post(job)) Answer(d, Busy());
}

bool HandleRecords(const HttpRequest& r, const Principal& who, const RecordsContext& ctx,
                   std::function<void(HttpResponse)>& done) {
  const std::string raw_path = r.target.substr(0, r.target.find('?'));
  bool ok = true;
  std::vector<std::string> seg;
  for (auto& s : Split(raw_path)) seg.push_back(Decode(s, &ok));
  if (!ok) return false;  // the API answers bad encodings
  std::map<std::string, std::string> params;
  std::vector<std::string> allowed;
  const Route* route = MatchRoute(RecordRoutes(), r.method, seg, &params, &allowed);
  if (!route) return false;
  CallRecords(*route, std::move(params), r, who, ctx, std::move(done));
  return true;
}

}  // namespace gradeflow::web

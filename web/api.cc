#include "web/api.h"
#include "web/http_util.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "engine/command.h"
#include "store/utf8.h"
#include "web/records_api.h"

namespace gradeflow::web {

namespace {

using host::Reply;
using host::Request;

// ---- small helpers ----


HttpResponse FromReply(const Reply& rep) { return JsonResponse(rep.status, rep.body); }


Json Bound(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

/// The parsed query string; refuses unknown parameters and bad numbers.
struct Query {
  std::map<std::string, std::string> values;
  std::string error, field;
  bool Unsigned(const std::string& name, std::uint64_t* out) {
    auto it = values.find(name);
    if (it == values.end()) return true;
    const std::string& s = it->second;
    auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
      error = "query parameter '" + Echo(name) + "': expected a non-negative integer, got '" + Echo(s) + "'";
      field = name;
      return false;
    }
    return true;
  }
  bool Number(const std::string& name, double* out) {
    auto it = values.find(name);
    if (it == values.end()) return true;
    const std::string& s = it->second;
    auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(*out)) {
      error = "query parameter '" + Echo(name) + "': expected a number, got '" + Echo(s) + "'";
      field = name;
      return false;
    }
    return true;
  }
};

using Answer = std::function<void(HttpResponse)>;

/// The answer of a users or keys route: `Cache-Control: no-store` on every answer.
std::shared_ptr<Answer> NoStoreAnswer(Answer done) {
  return std::make_shared<Answer>([inner = std::move(done)](HttpResponse r) mutable {
    r.headers.push_back({"Cache-Control", "no-store"});
    inner(std::move(r));
  });
}

/// Runs `job` on the access control's workers and answers its result; 503 at once when their
/// queue is full.
void OnWorker(Auth& auth, const std::shared_ptr<Answer>& cb, std::function<HttpResponse()> job) {
  if (!auth.Post([cb, job] { Guarded("a worker's job", *cb, [&] { (*cb)(job()); }); })) {
    HttpResponse r = Api::Error(503, "the server is busy; retry shortly");
    r.headers.push_back({"Retry-After", "1"});
    (*cb)(std::move(r));
  }
}

Json TagJson(const host::Host& h, const host::Snapshot& s, std::size_t i) {
  const auto& info = h.tag_info()[i];
  const auto& v = s.tags[i];
  Json j;
  j["name"] = info.name;
  j["type"] = charts::ValueTypeName(info.type);
  j["unit"] = info.unit;
  j["description"] = info.description;
  j["min"] = Bound(info.min);
  j["max"] = Bound(info.max);
  j["value"] = v.value;
  j["timestamp"] = v.timestamp;
  j["quality"] = tags::QualityName(v.quality);
  j["writer"] = v.writer;
  j["owner"] = v.owner;
  j["writable"] = v.writable;
  j["role"] = h.tag_writer_role(i);
  return j;
}

Json LoopJson(const host::Host& h, const host::Snapshot& s, std::size_t k) {
  const auto& l = h.dcs().loops[k];
  auto val = [&](const std::string& f) { return s.tags[*h.FindTag(l.name + "." + f)].value; };
  auto own = [&](const std::string& f) { return s.tags[*h.FindTag(l.name + "." + f)].owner; };
  Json j;
  j["name"] = l.name;
  j["description"] = l.description;
  j["pv_tag"] = l.pv;
  j["output_input"] = l.output;
  j["mode"] = val("mode") != 0 ? "auto" : "manual";
  j["sp"] = val("sp");
  j["pv"] = val("pv");
  j["ff"] = val("ff");
  j["out"] = val("out");
  j["alarm"] = val("alarm") != 0;
  j["out_min"] = h.loop_out_min(k);
  j["out_max"] = h.loop_out_max(k);
  j["kp"] = l.kp;
  j["ti"] = l.ti;
  j["td"] = l.td;
  j["owner"] = {{"sp", own("sp")}, {"ff", own("ff")}, {"out", own("out")}, {"mode", own("mode")}};
  return j;
}

Json LoopStats(const host::Snapshot& s, const host::Host& h) {
  Json j;
  j["lateness_us"] = {{"p50", s.loop.p50_us}, {"p99", s.loop.p99_us}, {"max", s.loop.max_us}};
  j["scan_us"] = {{"p50", s.loop.work_p50_us}, {"p99", s.loop.work_p99_us}, {"max", s.loop.work_max_us}};
  j["scans"] = s.loop.scans;
  j["overruns"] = s.loop.overruns;
  j["queue"] = {{"capacity", h.options().queue_capacity}, {"length", s.queue_length}};
  j["realtime"] = h.realtime_active();
  return j;
}

const Json* FindRunJson(const host::Snapshot& s, const std::string& id) {
  for (const auto& r : s.runs)
    if ((*r)["id"] == id) return r.get();
  return nullptr;
}

Json TagsObject(const host::Host& h, const host::Snapshot& s, const host::Snapshot* prev) {
  Json t = Json::object();
  for (std::size_t i = 0; i < s.tags.size(); ++i) {
    const auto& v = s.tags[i];
    if (prev) {
      const auto& p = prev->tags[i];
      if (p.value == v.value && p.quality == v.quality && p.owner == v.owner) continue;
    }
    t[h.tag_info()[i].name] = {{"value", v.value}, {"quality", tags::QualityName(v.quality)}, {"owner", v.owner}};
  }
  return t;
}

bool IsWrite(const std::string& method) { return method != "GET" && method != "HEAD"; }

/// Static files a client may load before logging in: the login page and what it needs.
bool PublicStatic(const std::string& path) {
  return path == "/login.html" || path == "/favicon.ico" || path.rfind("/css/", 0) == 0 ||
         path == "/js/login.js" || path == "/js/api.js";
}

/// A body without the passwords it may carry (what the audit trail keeps).
Json WithoutSecrets(Json j) {
  if (j.is_object()) {
    const bool had = j.contains("new_password");
    j.erase("password");
    j.erase("new_password");
    if (had) j["new_password"] = "(set)";
  }
  return j;
}

Json BodyForAudit(const HttpRequest& r) {
  if (r.body.empty()) return nullptr;
  if (JsonNesting(r.body) > kMaxJsonNesting) return Json{{"body_bytes", r.body.size()}};
  Json j = Json::parse(r.body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Json{{"body_bytes", r.body.size()}};
  return WithoutSecrets(std::move(j));
}

/// At most `n` bytes of s as valid UTF-8 ("…" when cut).
std::string Bounded(const std::string& s, std::size_t n) { return ToUtf8(s, n); }

/// What the audit trail keeps of a refused request: its size and type, never its body.
Json RequestSummary(const HttpRequest& r) {
  Json j;
  j["body_bytes"] = r.body.size();
  if (!r.content_type.empty()) j["content_type"] = Bounded(r.content_type, 100);
  return j;
}

std::string Trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

/// The role-matrix action of a route (commands: decided by the command, "command").
std::string RoutePermission(const std::string& pat, const std::string& method) {
  if (pat == "/api/v1/session") return method == "DELETE" ? "session.logout" : "read";
  if (pat == "/api/v1/users") return method == "POST" ? "user.add" : "user.list";
  if (pat == "/api/v1/users/{name}") return "user.change";
  if (pat == "/api/v1/keys") return method == "POST" ? "key.add" : "key.list";
  if (pat == "/api/v1/keys/{id}") return "key.revoke";
  if (!IsWrite(method)) return "read";
  if (pat == "/api/v1/stats/reset") return "stats.reset";
  if (pat == "/api/v1/tags/{name}") return "tag.write";
  if (pat == "/api/v1/loops/{name}") return "loop.write";
  if (pat == "/api/v1/runs") return "run.start";
  if (pat == "/api/v1/runs/{id}/commands") return "command";
  if (pat.rfind("/api/v1/alarms/{id}/", 0) == 0) return "alarm." + pat.substr(pat.rfind('/') + 1);
  return "unknown";
}

/// The audit trail's action of a role-matrix action.
std::string AuditAction(const std::string& perm) {
  if (perm.rfind("command", 0) == 0) return "command";
  if (perm.rfind("alarm.", 0) == 0) return "alarm";
  if (perm == "tag.takeover") return "tag.write";
  if (perm == "loop.takeover") return "loop.write";
  if (perm == "session.logout") return "logout";
  return perm;
}

std::string SetCookie(const std::string& value, bool secure, bool clear) {
  std::string c = std::string(Auth::kCookie) + "=" + value + "; Path=/; HttpOnly; SameSite=Strict";
  if (clear) c += "; Max-Age=0";
  if (secure) c += "; Secure";
  return c;
}

}  // namespace

struct Api::AuditContext {
  bool record{false};
  store::AuditEntry entry;
};

// ---- Api ----

Api::Api(host::Host* host, ApiOptions options) : host_(host), options_(std::move(options)) {
  if (options_.store) auth_ = std::make_unique<Auth>(options_.store, options_.auth);
}

Api::~Api() { Shutdown(); }

void Api::Shutdown() {
  FlushRefusals();
  if (auth_) auth_->Stop();
}

bool Api::Alive(const Principal& p, const std::string& token) {
  return !auth_ || auth_->Alive(p, token);
}

void Api::AuthenticateSocket(const HttpRequest& r, std::function<void(AuthResult)> done) {
  if (!auth_) {
    AuthResult a;
    a.principal.role = store::Role::kAdmin;
    a.principal.via = "open";
    a.principal.client = r.client;
    return done(std::move(a));
  }
  auth_->Authenticate(r.cookie, r.authorization, r.client, std::move(done));
}

store::AuditEntry Api::FloodEntry(const std::string& client, const RefusalWindow& w, double now) {
  store::AuditEntry e;
  e.time = std::min(now, w.minute + 60);
  e.client = client;
  e.action = "request.flood";
  e.target = "unauthenticated state-changing requests";
  e.what = Json{{"refused", w.suppressed}, {"from", w.minute}, {"to", w.minute + 60}};
  e.result = "refused";
  e.status = 401;
  e.message = std::to_string(w.suppressed) + " more refused request(s) from " + client +
              " in this minute (the first " + std::to_string(kRefusalsAuditedPerMinute) +
              " are audited one by one)";
  return e;
}

bool Api::AuditRefusal(const std::string& client) {
  if (!options_.recorder && !options_.store) return false;
  const double now = store::WallNow();
  const double minute = std::floor(now / 60) * 60;
  std::vector<store::AuditEntry> summaries;
  bool individually = false;
  {
    std::lock_guard<std::mutex> lock(refusal_mutex_);
    // Windows that have ended are closed by the first request of a new minute (each window
    // kept is of the minute of the last sweep), or all at once when there are too many.
    if (minute != refusals_minute_ || refusals_.size() >= kRefusalClients) {
      for (auto it = refusals_.begin(); it != refusals_.end();) {
        if (it->second.minute < minute || refusals_.size() >= kRefusalClients) {
          if (it->second.suppressed > 0) summaries.push_back(FloodEntry(it->first, it->second, now));
          it = refusals_.erase(it);
        } else {
          ++it;
        }
      }
      refusals_minute_ = minute;
    }
    RefusalWindow& w = refusals_[client];
    if (w.minute != minute) w = RefusalWindow{minute, 0, 0};
    if (w.written < kRefusalsAuditedPerMinute) {
      ++w.written;
      individually = true;
    } else {
      ++w.suppressed;
    }
  }
  for (auto& e : summaries) PushAudit(std::move(e));
  return individually;
}

void Api::FlushRefusals() {
  std::vector<store::AuditEntry> summaries;
  {
    std::lock_guard<std::mutex> lock(refusal_mutex_);
    for (const auto& [who, w] : refusals_) {
      if (w.suppressed > 0) summaries.push_back(FloodEntry(who, w, store::WallNow()));
    }
    refusals_.clear();
  }
  for (auto& e : summaries) PushAudit(std::move(e));
}

void Api::PushAudit(store::AuditEntry e) {
  if (e.time == 0) e.time = store::WallNow();
  if (options_.recorder) {
    if (!options_.recorder->Push(std::move(e)))
      std::cerr << "gradeflow serve: the audit queue is full; a flood summary was dropped\n";
    return;
  }
  std::string error;
  if (options_.store && !options_.store->Append(&e, &error))
    std::cerr << "gradeflow serve: audit: " << error << "\n";
}

void Api::Audit(store::AuditEntry e, HttpResponse resp, Done done) {
  e.status = resp.status;
  e.result = resp.status < 400 ? "accepted" : "refused";
  if (resp.status >= 400) {
    Json b = Json::parse(resp.body, nullptr, false);
    if (b.is_object() && b.contains("error") && b["error"].is_string()) e.message = b["error"].get<std::string>();
  }
  if (e.time == 0) e.time = store::WallNow();
  auto cb = std::make_shared<Done>(std::move(done));
  auto r = std::make_shared<HttpResponse>(std::move(resp));
  if (options_.recorder) {
    store::Recorder* rec = options_.recorder;
    if (rec->Push(std::move(e), [cb, r, rec](bool committed) {
          Guarded("the answer after its audit entry", *cb, [&] {
            if (!committed) {
              const std::string why = rec->last_error();
              std::cerr << "gradeflow serve: an audit entry could not be written (status " << r->status
                        << "): " << why << "\n";
              // Fail closed: what is not recorded is not answered as accepted.
              if (r->status < 400) return (*cb)(RecordsUnavailable(why, true));
            }
            (*cb)(std::move(*r));
          });
        }))
      return;
    std::cerr << "gradeflow serve: the audit queue is full; an entry was dropped\n";
    if (r->status < 400) return (*cb)(RecordsUnavailable("the recorder's queue is full", true));
    return (*cb)(std::move(*r));
  }
  // A store without a recorder: append on a worker.
  store::Store* st = options_.store;
  auto entry = std::make_shared<store::AuditEntry>(std::move(e));
  if (!auth_->Post([st, entry, cb, r] {
        Guarded("the audit entry", *cb, [&] {
          std::string error;
          if (!st->Append(entry.get(), &error)) std::cerr << "gradeflow serve: audit: " << error << "\n";
          (*cb)(std::move(*r));
        });
      })) {
    std::string error;
    if (!st->Append(entry.get(), &error)) std::cerr << "gradeflow serve: audit: " << error << "\n";
    (*cb)(std::move(*r));
  }
}

HttpResponse Api::RecordsUnavailable(const std::string& why, bool carried_out) {
  HttpResponse r = Error(
      503, std::string("records unavailable: ") +
               (carried_out ? "the request was carried out, but its audit entry could not be written ("
                            : "the durable records cannot be written (") +
               (why.empty() ? std::string("unknown error") : why) +
               "); state-changing requests are refused until the records can be written again; "
               "the plant runs on under its loops (see the 'records' alarm)");
  r.headers.push_back({"Retry-After", "5"});
  r.headers.push_back({"Cache-Control", "no-store"});
  return r;
}

HttpResponse Api::Error(int status, const std::string& message, const std::string& field) {
  // Messages quote input: valid UTF-8 and bounded, whatever the input was.
  Json j;
  j["status"] = status;
  j["error"] = ToUtf8(message, 2000);
  if (!field.empty()) j["field"] = ToUtf8(field, 200);
  return JsonResponse(status, j);
}

const std::vector<Route>& Api::Routes() {
  static const std::vector<Route> routes = [] {
  std::vector<Route> base = {
      {"GET", "/api/v1"},
      {"GET", "/api/v1/openapi.json"},
      {"GET", "/api/v1/plant"},
      {"GET", "/api/v1/snapshot"},
      {"POST", "/api/v1/stats/reset"},
      {"GET", "/api/v1/tags"},
      {"GET", "/api/v1/tags/{name}"},
      {"PUT", "/api/v1/tags/{name}"},
      {"GET", "/api/v1/loops"},
      {"GET", "/api/v1/loops/{name}"},
      {"PUT", "/api/v1/loops/{name}"},
      {"GET", "/api/v1/grades"},
      {"GET", "/api/v1/library"},
      {"GET", "/api/v1/library/{id}"},
      {"GET", "/api/v1/library/{id}/xml"},
      {"GET", "/api/v1/library/{id}/drawing"},
      {"GET", "/api/v1/runs"},
      {"POST", "/api/v1/runs"},
      {"GET", "/api/v1/runs/{id}"},
      {"POST", "/api/v1/runs/{id}/commands"},
      {"GET", "/api/v1/runs/{id}/events"},
      {"GET", "/api/v1/runs/{id}/trend"},
      {"GET", "/api/v1/events"},
      {"GET", "/api/v1/trend"},
      {"GET", "/api/v1/alarms"},
      {"POST", "/api/v1/alarms/{id}/acknowledge"},
      {"POST", "/api/v1/alarms/{id}/shelve"},
      {"POST", "/api/v1/alarms/{id}/unshelve"},
      {"GET", "/api/v1/ws"},
      {"GET", "/api/v1/session"},
      {"POST", "/api/v1/session"},
      {"DELETE", "/api/v1/session"},
      {"GET", "/api/v1/users"},
      {"POST", "/api/v1/users"},
      {"PUT", "/api/v1/users/{name}"},
      {"GET", "/api/v1/keys"},
      {"POST", "/api/v1/keys"},
      {"DELETE", "/api/v1/keys/{id}"},
  };
  for (const auto& r : RecordRoutes()) base.push_back(r);
  return base;
  }();
  return routes;
}

bool Api::Allow(const std::string& client, bool write) {
  const double rate = write ? options_.write_rate : options_.read_rate;
  const double burst = write ? options_.write_burst : options_.read_burst;
  if (rate <= 0) return true;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(limit_mutex_);
  if (buckets_.size() > 10000) buckets_.clear();  // bounded memory
  auto [it, fresh] = buckets_.try_emplace(client);
  Bucket& b = write ? it->second.first : it->second.second;
  if (fresh || b.last.time_since_epoch().count() == 0) {
    it->second.first = {options_.write_burst, now};
    it->second.second = {options_.read_burst, now};
  }
  b.tokens = std::min(burst, b.tokens + rate * std::chrono::duration<double>(now - b.last).count());
  b.last = now;
  if (b.tokens < 1) return false;
  b.tokens -= 1;
  return true;
}

bool Api::AllowConnection(const std::string& client) { return Allow(client, false); }

HttpResponse Api::Static(const HttpRequest& r) const {
  if (options_.static_dir.empty()) return Error(404, "no such resource: " + Echo(r.target));
  std::string path = r.target.substr(0, r.target.find('?'));
  bool ok = true;
  path = Decode(path, &ok);
  std::string file, why;
  if (!ok || !ResolveStaticPath(options_.static_dir, path, &file, &why))
    return Error(ok ? 404 : 400, ok ? why : "bad percent-encoding or invalid UTF-8 in the path");
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error(404, "no such file: " + Echo(path));
  std::ostringstream ss;
  ss << in.rdbuf();
  HttpResponse resp;
  resp.content_type = ContentType(file);
  resp.body = ss.str();
  resp.headers.push_back({"Content-Security-Policy",
                          "default-src 'self'; style-src 'self' 'unsafe-inline'; frame-ancestors 'none'"});
  resp.headers.push_back({"Cache-Control", "no-cache"});
  return resp;
}

void Api::Handle(const HttpRequest& req, std::function<void(HttpResponse)> done) {
  // One answer per request: after an exception's 500 (Guarded) a late answer is dropped.
  auto answered = std::make_shared<std::atomic<bool>>(false);
  Done once = [answered, inner = std::move(done)](HttpResponse r) {
    if (answered->exchange(true)) return;
    inner(std::move(r));
  };
  Guarded("the request", once, [&] { Start(req, once); });
}

void Api::Start(const HttpRequest& req, Done done) {
  const bool write = IsWrite(req.method);
  if (!Allow(req.client.empty() ? "-" : req.client, write)) {
    HttpResponse r = Error(429, std::string("too many ") + (write ? "state-changing requests" : "requests") +
                                    " from this client; retry in a second");
    r.headers.push_back({"Retry-After", "1"});
    return done(std::move(r));
  }
  if (!auth_) {  // open: no users, every request acts as admin (loopback only)
    AuthResult a;
    a.principal.role = store::Role::kAdmin;
    a.principal.via = "open";
    a.principal.client = req.client;
    return Dispatch(req, a, std::move(done));
  }
  const std::string path = req.target.substr(0, req.target.find('?'));
  if (!write && PublicStatic(path)) return done(Static(req));
  auth_->Authenticate(req.cookie, req.authorization, req.client,
                      [this, req, done = std::move(done)](AuthResult a) mutable {
                        Guarded("the request", done, [&] { Continue(req, std::move(a), done); });
                      });
}

void Api::Continue(const HttpRequest& req, AuthResult a, Done done) {
  const bool write = IsWrite(req.method);
  const std::string path = req.target.substr(0, req.target.find('?'));
  const bool is_api = path.rfind("/api/", 0) == 0 || path == "/api";
  if (a.status != 200) {
    const bool open_route = (path == "/api/v1/session" && req.method == "POST") ||
                            (path == "/api/v1/openapi.json" && !write);
    if (!open_route) {
      if (!is_api && !write && (path == "/" || path.ends_with(".html"))) {
        HttpResponse r;  // a browser's page: to the login page
        r.status = 303;
        r.content_type = "text/plain; charset=utf-8";
        r.body = "log in first: /login.html";
        r.headers.push_back({"Location", "/login.html"});
        r.headers.push_back({"Cache-Control", "no-store"});
        return done(std::move(r));
      }
      HttpResponse r = Error(a.status, a.error);
      if (a.status == 401) r.headers.push_back({"WWW-Authenticate", "Bearer realm=\"gradeflow\""});
      if (a.status == 503) r.headers.push_back({"Retry-After", "1"});
      r.headers.push_back({"Cache-Control", "no-store"});
      // Unauthenticated reads are not audited (noise); state-changing attempts are, as a
      // bounded summary (never the body), and a flood as one count per address and minute.
      if (!write || !is_api) return done(std::move(r));
      if (!AuditRefusal(req.client)) return done(std::move(r));
      store::AuditEntry e;
      e.client = req.client;
      e.action = "request";
      e.target = Bounded(req.method, 16) + " " + Bounded(path, 200);
      e.what = RequestSummary(req);
      return Audit(std::move(e), std::move(r), std::move(done));
    }
    AuthResult anonymous;
    anonymous.status = 0;
    anonymous.principal.client = req.client;
    a = std::move(anonymous);
  } else if (write && a.principal.via == "session" && !Auth::SafeEqual(req.csrf, a.csrf)) {
    HttpResponse r = Error(403, req.csrf.empty()
                                    ? "missing X-CSRF-Token header: a state-changing request with a session "
                                      "cookie must carry the session's CSRF token (GET /api/v1/session)"
                                    : "wrong X-CSRF-Token header: it is not this session's CSRF token");
    r.headers.push_back({"Cache-Control", "no-store"});
    store::AuditEntry e;
    e.user = a.principal.user;
    e.role = store::RoleName(a.principal.role);
    e.client = req.client;
    e.action = "request";
    e.target = Bounded(req.method, 16) + " " + Bounded(path, 200);
    e.what = RequestSummary(req);
    return Audit(std::move(e), std::move(r), std::move(done));
  }
  // Fail closed: while the records cannot be written, nothing that changes state is carried
  // out (logging in and out excepted). The refusal's own audit entry tries the store again.
  if (write && options_.recorder && !options_.recorder->healthy() && path != "/api/v1/session") {
    store::AuditEntry e;
    e.user = a.principal.user;
    e.role = store::RoleName(a.principal.role);
    e.client = req.client;
    e.action = "request";
    e.target = req.method + " " + path;
    return Audit(std::move(e), RecordsUnavailable(options_.recorder->last_error(), false), std::move(done));
  }
  Dispatch(req, a, std::move(done));
}

void Api::Submit(Request r, Done done) {
  auto cb = std::make_shared<Done>(std::move(done));
  r.done = [cb](Reply rep) {
    Guarded("the control loop's reply", *cb, [&] {
      HttpResponse resp = FromReply(rep);
      resp.headers.push_back({"Cache-Control", "no-store"});
      (*cb)(std::move(resp));
    });
  };
  if (!host_->Submit(std::move(r))) {
    HttpResponse resp = Error(503, "the control loop's command queue is full; retry shortly");
    resp.headers.push_back({"Retry-After", "1"});
    (*cb)(std::move(resp));
  }
}

void Api::Dispatch(const HttpRequest& req, const AuthResult& who, Done done) {
  const Principal& principal = who.principal;
  const bool write = IsWrite(req.method);
  const std::string raw_path = req.target.substr(0, req.target.find('?'));
  // The durable records' routes (web/records_api.h) audit what they do themselves.
  if (raw_path.rfind("/api/", 0) == 0) {
    RecordsContext rc;
    rc.store = options_.store;
    rc.recorder = options_.recorder;
    rc.host = host_;
    rc.auth = auth_.get();
    if (HandleRecords(req, principal, rc, done)) return;
  }
  auto ctx = std::make_shared<AuditContext>();
  if (auth_) {
    ctx->record = write;
    ctx->entry.user = principal.user;
    ctx->entry.role = principal.via.empty() ? "" : store::RoleName(principal.role);
    ctx->entry.client = req.client;
    ctx->entry.action = "request";
    ctx->entry.target = req.method + " " + raw_path;
    ctx->entry.what = BodyForAudit(req);
    done = [this, ctx, inner = std::move(done)](HttpResponse r) mutable {
      if (!ctx->record) return inner(std::move(r));
      Audit(ctx->entry, std::move(r), std::move(inner));
    };
  }
  auto finish = [&done](HttpResponse r) {
    r.headers.push_back({"Cache-Control", "no-store"});
    done(std::move(r));
  };
  if (raw_path.rfind("/api/", 0) != 0 && raw_path != "/api") {
    if (req.method != "GET" && req.method != "HEAD") {
      HttpResponse r = Error(405, "method " + req.method + " is not allowed on " + Echo(raw_path));
      r.headers.push_back({"Allow", "GET, HEAD"});
      return done(std::move(r));
    }
    return done(Static(req));
  }
  // Path segments and query.
  bool ok = true;
  std::vector<std::string> seg;
  for (auto& s : Split(raw_path)) {
    seg.push_back(Decode(s, &ok));
    if (!ok) return finish(Error(400, "bad percent-encoding or invalid UTF-8 in the path"));
  }
  Query q;
  if (auto qm = req.target.find('?'); qm != std::string::npos) {
    std::string_view qs(req.target);
    qs.remove_prefix(qm + 1);
    while (!qs.empty()) {
      auto amp = qs.find('&');
      std::string_view kv = qs.substr(0, amp);
      auto eq = kv.find('=');
      const std::string k = Decode(kv.substr(0, eq), &ok);
      const std::string v = eq == std::string_view::npos ? "" : Decode(kv.substr(eq + 1), &ok);
      if (!ok) return finish(Error(400, "bad percent-encoding or invalid UTF-8 in the query"));
      if (!k.empty()) q.values[k] = v;
      if (amp == std::string_view::npos) break;
      qs.remove_prefix(amp + 1);
    }
  }
  // Route match.
  const Route* route = nullptr;
  std::map<std::string, std::string> params;
  std::vector<std::string> allowed;
  for (const auto& r : Routes()) {
    auto ps = Split(r.pattern);
    if (ps.size() != seg.size()) continue;
    std::map<std::string, std::string> p;
    bool match = true;
    for (std::size_t i = 0; i < ps.size() && match; ++i) {
      if (ps[i].front() == '{') p[ps[i].substr(1, ps[i].size() - 2)] = seg[i];
      else match = ps[i] == seg[i];
    }
    if (!match) continue;
    allowed.push_back(r.method);
    if (r.method == req.method || (req.method == "HEAD" && r.method == "GET")) {
      route = &r;
      params = std::move(p);
      break;
    }
  }
  if (!route) {
    if (allowed.empty()) return finish(Error(404, "no such resource: " + Echo(raw_path)));
    std::string a;
    for (const auto& m : allowed) a += (a.empty() ? "" : ", ") + m;
    HttpResponse r = Error(405, "method " + req.method + " is not allowed on " + Echo(raw_path) + " (allowed: " + a + ")");
    r.headers.push_back({"Allow", a});
    return finish(std::move(r));
  }
  // Query parameters each route accepts.
  std::vector<std::string> accepted;
  const std::string& pat = route->pattern;
  if (pat == "/api/v1/runs/{id}/events" || pat == "/api/v1/events") accepted = {"since", "limit"};
  if (pat == "/api/v1/runs/{id}/trend" || pat == "/api/v1/trend") accepted = {"since", "until"};
  for (const auto& [k, v] : q.values)
    if (std::find(accepted.begin(), accepted.end(), k) == accepted.end())
      return finish(Error(400, "unknown query parameter '" + Echo(k) + "'", k));

  // Access control: the role matrix (web/auth.cc).
  const std::string perm = RoutePermission(pat, req.method);
  ctx->entry.action = AuditAction(perm);
  if (params.count("name")) ctx->entry.target = params["name"];
  if (params.count("id")) ctx->entry.target = params["id"];
  if (pat == "/api/v1/session") {
    ctx->entry.action = req.method == "POST" ? "login" : req.method == "DELETE" ? "logout" : "session";
    ctx->entry.target = "";
    return Session(req, who, ctx, std::move(done));
  }
  if (perm != "command" && !Allowed(PermissionFor(perm), principal)) {
    ctx->record = auth_ != nullptr;  // refusals of identified users are audited, reads too
    return finish(Error(403, RoleRefusal(PermissionFor(perm), principal)));
  }
  if (pat == "/api/v1/users" || pat == "/api/v1/users/{name}")
    return Users(req, who, params["name"], ctx, std::move(done));
  if (pat == "/api/v1/keys" || pat == "/api/v1/keys/{id}")
    return Keys(req, who, params["id"], ctx, std::move(done));
  // The user acting: with access control, the one identified (a body's `user` is ignored).
  auto acting = [&](std::string* user) {
    if (auth_) *user = principal.user;
  };
  // A required reason (with access control): @returns false when refused.
  auto reason_ok = [&](const char* action, const std::string& reason) {
    const Permission& p = PermissionFor(action);
    if (!auth_ || !p.reason || !Trimmed(reason).empty()) return true;
    finish(Error(400, std::string("field 'reason' is required: ") + p.words + " needs a reason", "reason"));
    return false;
  };

  auto snap = host_->snapshot();
  const host::Host& h = *host_;

  // A request to the control loop; the answer comes back from the loop thread.
  auto submit = [&](Request r) { Submit(std::move(r), std::move(done)); };
  HttpResponse err;

  if (pat == "/api/v1") {
    Json j;
    j["name"] = "gradeflow";
    j["api"] = "v1";
    Json rs = Json::array();
    for (const auto& r : Routes()) rs.push_back(r.method + " " + r.pattern);
    j["routes"] = rs;
    return finish(JsonResponse(200, j));
  }
  if (pat == "/api/v1/openapi.json") return finish(JsonResponse(200, OpenApi()));
  if (pat == "/api/v1/plant") {
    Json j = h.plant_json();
    j["time"] = snap->time;
    j["scan"] = snap->scan;
    j["current_grade"] = snap->current_grade;
    j["plant_error"] = snap->plant_error.empty() ? Json(nullptr) : Json(snap->plant_error);
    j["loop"] = LoopStats(*snap, h);
    return finish(JsonResponse(200, j));
  }
  if (pat == "/api/v1/snapshot") {
    HttpResponse r;
    r.body = SnapshotMessage(*snap, std::nullopt);
    return finish(std::move(r));
  }
  if (pat == "/api/v1/stats/reset") {
    JsonBody b;
    if (!b.Parse(req, options_.body_limit, &err) || !b.Only({}, &err)) return finish(err);
    Request r;
    r.op = Request::Op::kResetStats;
    return submit(std::move(r));
  }
  if (pat == "/api/v1/tags") {
    Json a = Json::array();
    for (std::size_t i = 0; i < snap->tags.size(); ++i) a.push_back(TagJson(h, *snap, i));
    return finish(JsonResponse(200, Json{{"time", snap->time}, {"tags", a}}));
  }
  if (pat == "/api/v1/tags/{name}") {
    auto i = h.FindTag(params["name"]);
    if (!i) return finish(Error(404, "no tag '" + Echo(params["name"]) + "'"));
    if (req.method == "GET" || req.method == "HEAD") return finish(JsonResponse(200, TagJson(h, *snap, *i)));
    JsonBody b;
    if (!b.Parse(req, options_.body_limit, &err) ||
        !b.Only({"value", "takeover", "user", "reason"}, &err))
      return finish(err);
    Request r;
    r.op = Request::Op::kWriteTags;
    double v = 0;
    if (!b.Has("value")) return finish(Error(400, "field 'value' is required", "value"));
    if (b.json()["value"].is_boolean()) {
      v = b.json()["value"].get<bool>() ? 1 : 0;
    } else if (!b.Number("value", &v, &err)) {
      return finish(err);
    }
    if (!b.Bool("takeover", &r.takeover, &err) || !b.String("user", &r.user, &err) ||
        !b.String("reason", &r.reason, &err))
      return finish(err);
    acting(&r.user);
    ctx->entry.target = h.tag_info()[*i].name;
    ctx->entry.old_value = snap->tags[*i].value;
    ctx->entry.new_value = v;
    ctx->entry.reason = r.reason;
    if (r.takeover && !reason_ok("tag.takeover", r.reason)) return;
    r.writes.push_back({h.tag_info()[*i].name, v});
    const std::size_t idx = *i;
    auto cb = std::make_shared<std::function<void(HttpResponse)>>(std::move(done));
    host::Host* hp = host_;
    r.done = [cb, hp, idx](Reply rep) {
      Guarded("the control loop's reply", *cb, [&] {
        if (rep.status == 200) rep.body = TagJson(*hp, *hp->snapshot(), idx);
        HttpResponse resp = FromReply(rep);
        resp.headers.push_back({"Cache-Control", "no-store"});
        (*cb)(std::move(resp));
      });
    };
    if (!host_->Submit(std::move(r))) (*cb)(Error(503, "the control loop's command queue is full; retry shortly"));
    return;
  }
  if (pat == "/api/v1/loops") {
    Json a = Json::array();
    for (std::size_t k = 0; k < h.dcs().loops.size(); ++k) a.push_back(LoopJson(h, *snap, k));
    return finish(JsonResponse(200, Json{{"time", snap->time}, {"loops", a}}));
  }
  if (pat == "/api/v1/loops/{name}") {
    std::optional<std::size_t> k;
    for (std::size_t i = 0; i < h.dcs().loops.size(); ++i)
      if (h.dcs().loops[i].name == params["name"]) k = i;
    if (!k) return finish(Error(404, "no loop '" + Echo(params["name"]) + "'"));
    if (req.method == "GET" || req.method == "HEAD") return finish(JsonResponse(200, LoopJson(h, *snap, *k)));
    JsonBody b;
    if (!b.Parse(req, options_.body_limit, &err) ||
        !b.Only({"mode", "sp", "ff", "out", "takeover", "user", "reason"}, &err))
      return finish(err);
    Request r;
    r.op = Request::Op::kWriteTags;
    const std::string& L = h.dcs().loops[*k].name;
    std::string mode;
    if (!b.String("mode", &mode, &err)) return finish(err);
    if (b.Has("mode")) {
      if (mode != "auto" && mode != "manual")
        return finish(Error(400, "field 'mode': expected \"auto\" or \"manual\", got \"" + Echo(mode) + "\"", "mode"));
    }
    double out = 0;
    for (const char* f : {"sp", "ff", "out"}) {
      double v = 0;
      if (!b.Number(f, &v, &err)) return finish(err);
      if (!b.Has(f)) continue;
      const auto& info = h.tag_info()[*h.FindTag(L + "." + f)];
      if ((info.min && v < *info.min) || (info.max && v > *info.max))
        return finish(Error(400, "field '" + std::string(f) + "': " + Json(v).dump() + " is outside the limits of " + info.name, f));
      if (std::string(f) == "out") out = v;
      else r.writes.push_back({L + "." + f, v});
    }
    if (b.Has("mode")) r.writes.push_back({L + ".mode", mode == "auto" ? 1.0 : 0.0});
    if (b.Has("out")) {
      if (b.Has("mode") && mode == "manual") {
        // The loop releases its output at its next execution in manual: write it then.
        auto second = std::make_shared<Request>();
        second->op = Request::Op::kWriteTags;
        second->writes.push_back({L + ".out", out});
        second->wait_unlock = 2.0;  // the loop's next execution in manual releases its output
        r.next = second;
      } else {
        r.writes.insert(r.writes.begin(), {L + ".out", out});
      }
    }
    if (r.writes.empty()) return finish(Error(400, "nothing to write: give mode, sp, ff or out"));
    if (!b.Bool("takeover", &r.takeover, &err) || !b.String("user", &r.user, &err) ||
        !b.String("reason", &r.reason, &err))
      return finish(err);
    acting(&r.user);
    {
      Json before = Json::object(), after = Json::object();
      for (const char* f : {"mode", "sp", "ff", "out"}) {
        if (!b.Has(f)) continue;
        const double present = snap->tags[*h.FindTag(L + "." + f)].value;
        if (std::string(f) == "mode") before[f] = present != 0 ? "auto" : "manual";
        else before[f] = present;
        after[f] = b.json()[f];
      }
      ctx->entry.old_value = before;
      ctx->entry.new_value = after;
      ctx->entry.reason = r.reason;
    }
    if (r.takeover && !reason_ok("loop.takeover", r.reason)) return;
    const std::size_t loop = *k;
    auto cb = std::make_shared<std::function<void(HttpResponse)>>(std::move(done));
    host::Host* hp = host_;
    r.done = [cb, hp, loop](Reply rep) {
      Guarded("the control loop's reply", *cb, [&] {
        if (rep.status == 200) rep.body = LoopJson(*hp, *hp->snapshot(), loop);
        HttpResponse resp = FromReply(rep);
        resp.headers.push_back({"Cache-Control", "no-store"});
        (*cb)(std::move(resp));
      });
    };
    if (!host_->Submit(std::move(r))) (*cb)(Error(503, "the control loop's command queue is full; retry shortly"));
    return;
  }
  if (pat == "/api/v1/grades")
    return finish(JsonResponse(200, Json{{"grades", h.grades_json()}, {"current", snap->current_grade}}));
  if (pat == "/api/v1/library") {
    Json a = Json::array();
    for (const auto& c : h.library().charts()) a.push_back(c.info);
    return finish(JsonResponse(200, Json{{"charts", a}}));
  }
  if (pat.rfind("/api/v1/library/{id}", 0) == 0) {
    const host::LibraryChart* c = h.library().Find(params["id"]);
    if (!c) return finish(Error(404, "no chart '" + Echo(params["id"]) + "' in the library"));
    if (pat == "/api/v1/library/{id}") return finish(JsonResponse(200, c->info));
    if (pat == "/api/v1/library/{id}/xml") {
      HttpResponse r;
      r.content_type = "application/xml";
      r.body = c->xml;
      return finish(std::move(r));
    }
    HttpResponse d;
    d.body = c->drawing;
    return finish(std::move(d));
  }
  if (pat == "/api/v1/runs") {
    if (req.method == "GET" || req.method == "HEAD") {
      Json a = Json::array();
      for (const auto& r : snap->runs) a.push_back(*r);
      return finish(JsonResponse(200, Json{{"runs", a}}));
    }
    JsonBody b;
    if (!b.Parse(req, options_.body_limit, &err) ||
        !b.Only({"chart", "mode", "start", "user", "reason"}, &err))
      return finish(err);
    Request r;
    r.op = Request::Op::kStartRun;
    if (!b.Has("chart")) return finish(Error(400, "field 'chart' is required (a library id)", "chart"));
    std::string mode = "auto";
    if (!b.String("chart", &r.chart, &err) || !b.String("mode", &mode, &err) ||
        !b.Bool("start", &r.start, &err) || !b.String("user", &r.user, &err) ||
        !b.String("reason", &r.reason, &err))
      return finish(err);
    acting(&r.user);
    ctx->entry.target = r.chart;
    ctx->entry.reason = r.reason;
    auto m = charts::ParseMode(mode);
    if (!m) return finish(Error(400, "field 'mode': expected auto, semi or manual, got \"" + Echo(mode) + "\"", "mode"));
    r.mode = *m;
    if (!h.library().Find(r.chart))
      return finish(Error(404, "field 'chart': no chart '" + r.chart + "' in the library", "chart"));
    auto cb = std::make_shared<std::function<void(HttpResponse)>>(std::move(done));
    r.done = [cb](Reply rep) {
      Guarded("the control loop's reply", *cb, [&] {
        HttpResponse resp = FromReply(rep);
        if (rep.status == 201) resp.headers.push_back({"Location", "/api/v1/runs/" + rep.body["id"].get<std::string>()});
        resp.headers.push_back({"Cache-Control", "no-store"});
        (*cb)(std::move(resp));
      });
    };
    if (!host_->Submit(std::move(r))) (*cb)(Error(503, "the control loop's command queue is full; retry shortly"));
    return;
  }
  if (pat.rfind("/api/v1/runs/{id}", 0) == 0) {
    const Json* run = FindRunJson(*snap, params["id"]);
    if (!run) return finish(Error(404, "no run '" + Echo(params["id"]) + "'"));
    if (pat == "/api/v1/runs/{id}") return finish(JsonResponse(200, *run));
    if (pat == "/api/v1/runs/{id}/commands") {
      JsonBody b;
      if (!b.Parse(req, options_.body_limit, &err)) return finish(err);
      if (b.Has("t"))
        return finish(Error(400, "field 't': script times are not accepted here; commands apply at once", "t"));
      // `password` is the electronic signature, not part of the command.
      std::string password;
      const bool signed_ = b.Has("password");
      if (!b.String("password", &password, &err)) return finish(err);
      Json plain = b.json();
      plain.erase("password");
      std::string why;
      auto cmd = engine::ParseCommand(signed_ ? plain.dump() : req.body, &why);
      if (!cmd) {
        std::string field;
        // The engine's message names the field in quotes: 'mode' or "bogus".
        if (auto a = why.find_first_of("'\""); a != std::string::npos)
          if (auto e = why.find(why[a], a + 1); e != std::string::npos) field = why.substr(a + 1, e - a - 1);
        return finish(Error(400, why, field));
      }
      acting(&cmd->user);
      std::string action = std::string("command.") + engine::CommandName(cmd->kind);
      if (cmd->kind == engine::CommandKind::kSet && cmd->takeover) action = "tag.takeover";
      ctx->entry.target = params["id"];
      ctx->entry.what = Json::parse(engine::CommandToJson(*cmd), nullptr, false);
      ctx->entry.reason = cmd->reason;
      if (cmd->kind == engine::CommandKind::kSet) {
        if (auto ti = h.FindTag(cmd->tag)) ctx->entry.old_value = snap->tags[*ti].value;
        ctx->entry.new_value = cmd->value;
      }
      const Permission& p = PermissionFor(action);
      if (!Allowed(p, principal)) return finish(Error(403, RoleRefusal(p, principal)));
      if (!reason_ok(action.c_str(), cmd->reason)) return;
      Request r;
      r.op = Request::Op::kCommand;
      r.run = params["id"];
      r.command = *cmd;
      if (auth_ && p.signature) {
        if (principal.via != "session")
          return finish(Error(403, std::string(p.words) + " needs an electronic signature (a user's password); "
                                   "an API key cannot sign"));
        if (!signed_)
          return finish(Error(400, std::string("field 'password' is required: ") + p.words +
                                       " needs your password again (electronic signature)", "password"));
        auto cb = std::make_shared<Done>(std::move(done));
        auto rq = std::make_shared<Request>(std::move(r));
        auth_->CheckSignature(principal.user, password, req.client,
                              [this, cb, rq](int status, std::string error, double retry) {
                                Guarded("the signed command", *cb, [&] {
                                  if (status == 200) return Submit(std::move(*rq), *cb);
                                  HttpResponse resp = Error(status, error, status == 403 ? "password" : "");
                                  if (retry > 0) resp.headers.push_back({"Retry-After", std::to_string(static_cast<long>(retry))});
                                  resp.headers.push_back({"Cache-Control", "no-store"});
                                  (*cb)(std::move(resp));
                                });
                              });
        return;
      }
      return submit(std::move(r));
    }
    if (pat == "/api/v1/runs/{id}/events") {
      std::uint64_t since = 0, limit = 1000;
      if (!q.Unsigned("since", &since) || !q.Unsigned("limit", &limit)) return finish(Error(400, q.error, q.field));
      limit = std::clamp<std::uint64_t>(limit, 1, 1000);
      std::uint64_t last = 0;
      auto ev = h.EventsSince(since, limit, params["id"], &last);
      Json a = Json::array();
      for (auto& e : ev) a.push_back(std::move(e));
      return finish(JsonResponse(200, Json{{"events", a}, {"last", last}}));
    }
    if (pat == "/api/v1/runs/{id}/trend") {
      double since = (*run)["started"].get<double>();
      double until = (*run)["ended"].is_null() ? snap->time : (*run)["ended"].get<double>();
      if (!q.Number("since", &since) || !q.Number("until", &until)) return finish(Error(400, q.error, q.field));
      Json j = h.Trend(std::max(since, (*run)["started"].get<double>()), until);
      j["start"] = (*run)["started"];
      j["end"] = (*run)["ended"];
      j["predicted"] = (*run)["predicted"];
      return finish(JsonResponse(200, j));
    }
  }
  if (pat == "/api/v1/events") {
    std::uint64_t since = 0, limit = 1000;
    if (!q.Unsigned("since", &since) || !q.Unsigned("limit", &limit)) return finish(Error(400, q.error, q.field));
    limit = std::clamp<std::uint64_t>(limit, 1, 1000);
    std::uint64_t last = 0;
    auto ev = h.EventsSince(since, limit, "", &last);
    Json a = Json::array();
    for (auto& e : ev) a.push_back(std::move(e));
    return finish(JsonResponse(200, Json{{"events", a}, {"last", last}}));
  }
  if (pat == "/api/v1/trend") {
    double since = 0, until = snap->time;
    if (!q.Number("since", &since) || !q.Number("until", &until)) return finish(Error(400, q.error, q.field));
    return finish(JsonResponse(200, h.Trend(since, until)));
  }
  if (pat == "/api/v1/alarms") return finish(JsonResponse(200, Json{{"alarms", *snap->alarms}}));
  if (pat.rfind("/api/v1/alarms/{id}/", 0) == 0) {
    std::uint64_t id = 0;
    const std::string& s = params["id"];
    auto rr = std::from_chars(s.data(), s.data() + s.size(), id);
    if (s.empty() || rr.ec != std::errc() || rr.ptr != s.data() + s.size())
      return finish(Error(400, "alarm id '" + Echo(s) + "': expected a positive integer"));
    JsonBody b;
    Request r;
    r.op = Request::Op::kAlarm;
    r.alarm = static_cast<std::int64_t>(id);
    r.action = pat.substr(pat.rfind('/') + 1);
    const bool shelve = r.action == "shelve";
    if (!b.Parse(req, options_.body_limit, &err)) return finish(err);
    if (shelve ? !b.Only({"duration", "user", "reason"}, &err) : !b.Only({"user", "reason"}, &err))
      return finish(err);
    if (!b.String("user", &r.user, &err) || !b.String("reason", &r.reason, &err) ||
        !b.Number("duration", &r.duration, &err))
      return finish(err);
    if (shelve && !(r.duration > 0))
      return finish(Error(400, "field 'duration': expected a positive number of seconds", "duration"));
    acting(&r.user);
    ctx->entry.reason = r.reason;
    {
      Json w = b.json();
      w.erase("user");
      w["action"] = r.action;
      ctx->entry.what = w;
    }
    if (!reason_ok(("alarm." + r.action).c_str(), r.reason)) return;
    return submit(std::move(r));
  }
  if (pat == "/api/v1/ws")
    return finish(Error(426, "this route is a WebSocket: send an upgrade request"));
  finish(Error(404, "no such resource: " + Echo(raw_path)));
}

// ---- sessions, users, API keys ----

namespace {

Json UserJson(const store::User& u) {
  return Json{{"name", u.name}, {"role", store::RoleName(u.role)}, {"created", u.created}, {"disabled", u.disabled}};
}

Json KeyJson(const store::ApiKey& k) {
  return Json{{"id", k.id}, {"name", k.name}, {"role", store::RoleName(k.role)}, {"created", k.created},
              {"revoked", k.revoked}};
}

Json PermissionsJson(const Principal& p) {
  Json j = Json::object();
  for (const auto& perm : Permissions()) {
    Json e;
    e["allowed"] = Allowed(perm, p);
    e["role"] = store::RoleName(perm.role);
    e["reason"] = perm.reason;
    e["signature"] = perm.signature;
    if (!Allowed(perm, p)) e["refusal"] = RoleRefusal(perm, p);
    j[perm.action] = e;
  }
  return j;
}

constexpr const char* kNoStore =
    "access control is off (the server runs without a store): there are no users, sessions or API keys";

}  // namespace

void Api::Session(const HttpRequest& req, const AuthResult& a, const std::shared_ptr<AuditContext>& ctx,
                  Done done) {
  auto finish = [&done](HttpResponse r) {
    r.headers.push_back({"Cache-Control", "no-store"});
    done(std::move(r));
  };
  const Principal& p = a.principal;
  HttpResponse err;
  if (req.method == "GET" || req.method == "HEAD") {
    Json j;
    j["access_control"] = auth_ != nullptr;
    j["user"] = p.user;
    j["role"] = store::RoleName(p.role);
    j["via"] = p.via;
    if (p.via == "session") {
      j["csrf"] = a.csrf;
      j["expires"] = a.expires;
      j["idle_timeout"] = auth_->options().idle_timeout;
    }
    j["permissions"] = PermissionsJson(p);
    return finish(JsonResponse(200, j));
  }
  if (!auth_) return finish(Error(404, kNoStore));
  if (req.method == "DELETE") {
    JsonBody b;
    if (!b.Parse(req, options_.body_limit, &err) || !b.Only({}, &err)) return finish(err);
    if (p.via != "session")
      return finish(Error(400, "there is no session to end: this request is authenticated by an API key"));
    auth_->Logout(a.session_token);
    HttpResponse r = JsonResponse(200, Json{{"status", "logged out"}, {"user", p.user}});
    r.headers.push_back({"Set-Cookie", SetCookie("", req.secure, true)});
    return finish(std::move(r));
  }
  // POST: log in.
  ctx->record = true;
  ctx->entry.user.clear();
  ctx->entry.role.clear();
  JsonBody b;
  std::string user, password;
  if (!b.Parse(req, options_.body_limit, &err) || !b.Only({"user", "password"}, &err) ||
      !b.String("user", &user, &err) || !b.String("password", &password, &err))
    return finish(err);
  ctx->entry.target = user;
  ctx->entry.what = Json{{"user", user}};
  if (user.empty()) return finish(Error(400, "field 'user' is required", "user"));
  if (!b.Has("password")) return finish(Error(400, "field 'password' is required", "password"));
  auto cb = std::make_shared<Done>(std::move(done));
  const bool secure = req.secure;
  auth_->Login(user, password, req.client, [cb, ctx, secure](LoginResult lr) {
    Guarded("the login", *cb, [&] {
      HttpResponse r;
      if (lr.status == 200) {
        ctx->entry.user = lr.session.user;
        ctx->entry.role = lr.role;
        Json j{{"user", lr.session.user}, {"role", lr.role}, {"csrf", lr.session.csrf},
               {"expires", lr.session.expires}};
        r = JsonResponse(200, j);
        r.headers.push_back({"Set-Cookie", SetCookie(lr.session.token, secure, false)});
      } else {
        r = Error(lr.status, lr.error);
        if (lr.retry_after > 0) r.headers.push_back({"Retry-After", std::to_string(static_cast<long>(lr.retry_after))});
        if (lr.status == 503) r.headers.push_back({"Retry-After", "1"});
      }
      r.headers.push_back({"Cache-Control", "no-store"});
      (*cb)(std::move(r));
    });
  });
}

void Api::Users(const HttpRequest& req, const AuthResult& a, const std::string& name,
                const std::shared_ptr<AuditContext>& ctx, Done done) {
  auto cb = NoStoreAnswer(std::move(done));
  if (!auth_) return (*cb)(Error(404, kNoStore));
  const Principal& p = a.principal;
  store::Store* st = options_.store;
  Auth* auth = auth_.get();
  auto on_worker = [auth, cb](std::function<HttpResponse()> job) { OnWorker(*auth, cb, std::move(job)); };
  if (req.method == "GET" || req.method == "HEAD") {
    return on_worker([st] {
      std::string error;
      auto users = st->Users(&error);
      if (!error.empty()) return Error(500, "cannot read the users: " + error);
      Json arr = Json::array();
      for (const auto& u : users) arr.push_back(UserJson(u));
      return JsonResponse(200, Json{{"users", arr}});
    });
  }
  HttpResponse err;
  JsonBody b;
  const bool add = req.method == "POST";
  std::string user = name, role_s, new_password, password;
  bool disabled = false;
  if (!b.Parse(req, options_.body_limit, &err)) return (*cb)(err);
  if (add ? !b.Only({"name", "role", "new_password", "password"}, &err)
          : !b.Only({"role", "disabled", "new_password", "password"}, &err))
    return (*cb)(err);
  if ((add && !b.String("name", &user, &err)) || !b.String("role", &role_s, &err) ||
      !b.String("new_password", &new_password, &err) || !b.String("password", &password, &err) ||
      !b.Bool("disabled", &disabled, &err))
    return (*cb)(err);
  ctx->entry.target = user;
  std::optional<store::Role> role;
  if (b.Has("role")) {
    role = store::ParseRole(role_s);
    if (!role)
      return (*cb)(Error(400, "field 'role': expected viewer, operator, engineer or admin, got \"" + Echo(role_s) + "\"", "role"));
  }
  if (add) {
    if (user.empty()) return (*cb)(Error(400, "field 'name' is required", "name"));
    if (!role) return (*cb)(Error(400, "field 'role' is required", "role"));
    if (!b.Has("new_password")) return (*cb)(Error(400, "field 'new_password' is required (the new user's password)", "new_password"));
  } else if (!b.Has("role") && !b.Has("disabled") && !b.Has("new_password")) {
    return (*cb)(Error(400, "nothing to change: give role, disabled or new_password"));
  }
  const Permission& perm = PermissionFor(add ? "user.add" : "user.change");
  if (p.via != "session")
    return (*cb)(Error(403, std::string(perm.words) + " needs an electronic signature (a user's password); an API key cannot sign"));
  if (!b.Has("password"))
    return (*cb)(Error(400, std::string("field 'password' is required: ") + perm.words +
                                " needs your password again (electronic signature)", "password"));
  auth_->CheckSignature(p.user, password, req.client,
      [cb, ctx, st, auth, add, user, role, disabled, has_disabled = b.Has("disabled"),
       has_password = b.Has("new_password"), new_password,
       // A password change ends the user's sessions, but for the one that made the change.
       keep = p.user == name ? a.session_token : std::string()](int status, std::string error, double retry) {
        Guarded("the user change", *cb, [&] {
          if (status != 200) {
            HttpResponse r = Error(status, error, status == 403 ? "password" : "");
            if (retry > 0) r.headers.push_back({"Retry-After", std::to_string(static_cast<long>(retry))});
            return (*cb)(std::move(r));
          }
          // On a worker thread now (the password was checked there).
          std::string e;
          auto present = st->FindUser(user, &e);
          if (add) {
            if (present) return (*cb)(Error(409, "user '" + Echo(user) + "' exists already"));
            if (!st->AddUser(user, *role, new_password, &e)) return (*cb)(Error(400, e));
            ctx->entry.new_value = Json{{"role", store::RoleName(*role)}};
            auto u = st->FindUser(user, &e);
            return (*cb)(JsonResponse(201, u ? UserJson(*u) : Json{{"name", user}}));
          }
          if (!present) return (*cb)(Error(404, "no user '" + Echo(user) + "'"));
          ctx->entry.old_value = Json{{"role", store::RoleName(present->role)}, {"disabled", present->disabled}};
          Json after = Json::object();
          if (role) after["role"] = store::RoleName(*role);
          if (has_disabled) after["disabled"] = disabled;
          if (has_password) after["password"] = "(changed)";
          ctx->entry.new_value = after;
          // Never leave the plant without an enabled admin.
          const bool demoted = (role && *role != store::Role::kAdmin) || (has_disabled && disabled);
          if (present->role == store::Role::kAdmin && !present->disabled && demoted) {
            int admins = 0;
            for (const auto& u : st->Users(&e)) admins += u.role == store::Role::kAdmin && !u.disabled;
            if (admins <= 1)
              return (*cb)(Error(409, "user '" + Echo(user) + "' is the last enabled admin; add another admin first"));
          }
          if (has_password && !st->SetPassword(user, new_password, &e, keep))
            return (*cb)(Error(400, e, "new_password"));
          if (role && !st->SetRole(user, *role, &e)) return (*cb)(Error(400, e, "role"));
          if (has_disabled && !st->SetDisabled(user, disabled, &e)) return (*cb)(Error(400, e, "disabled"));
          // Its sessions read the new role, or end.
          auth->ForgetUser(user, has_password ? keep : std::string());
          auto u = st->FindUser(user, &e);
          return (*cb)(JsonResponse(200, u ? UserJson(*u) : Json{{"name", user}}));
        });
      });
}

void Api::Keys(const HttpRequest& req, const AuthResult& /*a*/, const std::string& id,
               const std::shared_ptr<AuditContext>& ctx, Done done) {
  auto cb = NoStoreAnswer(std::move(done));
  if (!auth_) return (*cb)(Error(404, kNoStore));
  store::Store* st = options_.store;
  Auth* auth = auth_.get();
  auto on_worker = [auth, cb](std::function<HttpResponse()> job) { OnWorker(*auth, cb, std::move(job)); };
  if (req.method == "GET" || req.method == "HEAD") {
    return on_worker([st] {
      std::string error;
      auto keys = st->ApiKeys(&error);
      if (!error.empty()) return Error(500, "cannot read the API keys: " + error);
      Json arr = Json::array();
      for (const auto& k : keys) arr.push_back(KeyJson(k));
      return JsonResponse(200, Json{{"keys", arr}});
    });
  }
  HttpResponse err;
  JsonBody b;
  if (!b.Parse(req, options_.body_limit, &err)) return (*cb)(err);
  if (req.method == "DELETE") {
    if (!b.Only({}, &err)) return (*cb)(err);
    return on_worker([st, auth, id] {
      std::string e;
      const auto keys = st->ApiKeys(&e);
      auto it = std::find_if(keys.begin(), keys.end(), [&](const store::ApiKey& k) { return k.id == id; });
      if (it == keys.end()) return Error(404, "no API key '" + Echo(id) + "'");
      if (!st->RevokeApiKey(id, &e)) return Error(500, "cannot revoke API key '" + Echo(id) + "': " + e);
      auth->ForgetKey(id);
      store::ApiKey k = *it;
      k.revoked = true;
      return JsonResponse(200, KeyJson(k));
    });
  }
  std::string name, role_s;
  if (!b.Only({"name", "role"}, &err) || !b.String("name", &name, &err) || !b.String("role", &role_s, &err))
    return (*cb)(err);
  if (name.empty()) return (*cb)(Error(400, "field 'name' is required (what system uses the key)", "name"));
  auto role = store::ParseRole(role_s);
  if (!role)
    return (*cb)(Error(400, "field 'role': expected viewer, operator, engineer or admin, got \"" + Echo(role_s) + "\"", "role"));
  ctx->entry.target = name;
  on_worker([st, ctx, name, role] {
    std::string e, secret;
    auto k = st->CreateApiKey(name, *role, &secret, &e);
    if (!k) return Error(400, "cannot create the API key: " + e);
    ctx->entry.target = k->id;
    ctx->entry.new_value = KeyJson(*k);
    Json j = KeyJson(*k);
    j["key"] = secret;  // shown once
    HttpResponse r = JsonResponse(201, j);
    r.headers.push_back({"Location", "/api/v1/keys/" + k->id});
    return r;
  });
}

std::string Api::SnapshotMessage(const host::Snapshot& s, std::optional<std::uint64_t> since) const {
  Json j;
  j["type"] = "snapshot";
  j["seq"] = s.seq;
  j["event_seq"] = s.event_seq;
  j["time"] = s.time;
  j["scan"] = s.scan;
  j["published_ns"] = s.published_ns;
  j["tags"] = TagsObject(*host_, s, nullptr);
  Json runs = Json::array();
  for (const auto& r : s.runs) runs.push_back(*r);
  j["runs"] = runs;
  j["alarms"] = *s.alarms;
  std::uint64_t last = 0;
  const std::uint64_t from = since ? *since : (s.event_seq > 100 ? s.event_seq - 100 : 0);
  auto ev = host_->EventsSince(from, 10000, "", &last);
  Json a = Json::array();
  for (auto& e : ev)
    if (e["seq"].get<std::uint64_t>() <= s.event_seq) a.push_back(std::move(e));
  j["events"] = a;
  j["current_grade"] = s.current_grade;
  j["plant_error"] = s.plant_error.empty() ? Json(nullptr) : Json(s.plant_error);
  j["loop"] = LoopStats(s, *host_);
  return Dump(j);
}

std::string Api::UpdateMessage(const host::Snapshot& prev, const host::Snapshot& s) const {
  Json j;
  j["type"] = "update";
  j["seq"] = s.seq;
  j["event_seq"] = s.event_seq;
  j["time"] = s.time;
  j["scan"] = s.scan;
  j["published_ns"] = s.published_ns;
  j["tags"] = TagsObject(*host_, s, &prev);
  Json runs = Json::array();
  for (std::size_t i = 0; i < s.runs.size(); ++i)
    if (i >= prev.runs.size() || prev.runs[i] != s.runs[i]) runs.push_back(*s.runs[i]);
  j["runs"] = runs;
  if (prev.alarms != s.alarms) j["alarms"] = *s.alarms;
  Json a = Json::array();
  if (s.event_seq > prev.event_seq) {
    std::uint64_t last = 0;
    for (auto& e : host_->EventsSince(prev.event_seq, 10000, "", &last))
      if (e["seq"].get<std::uint64_t>() <= s.event_seq) a.push_back(std::move(e));
  }
  j["events"] = a;
  if (prev.current_grade != s.current_grade) j["current_grade"] = s.current_grade;
  if (prev.plant_error != s.plant_error) j["plant_error"] = s.plant_error;
  j["loop"] = LoopStats(s, *host_);
  return Dump(j);
}

}  // namespace gradeflow::web

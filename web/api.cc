// The REST API's request pipeline (docs/api.md, docs/security.md): rate limits, credentials,
// CSRF, fail-closed records, the audit trail, static files, and dispatch through the route
// table (web/routes.h). The live plant's handlers are in web/api_routes.cc, the records' in
// web/records_api.cc.

#include "web/api.h"
#include "web/http_util.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "store/utf8.h"
#include "web/records_api.h"
#include "web/views_json.h"

namespace gradeflow::web {

namespace {

using host::Reply;
using host::Request;

/// A reply as an HTTP answer: the result as it is; a refusal as the API's error body, which
/// begins with its status.
HttpResponse FromReply(const Reply& rep) {
  const int status = HttpStatus(rep.outcome);
  if (rep.ok()) return JsonResponse(status, ResultJson(rep));
  return JsonResponse(status, RefusalJson(status, rep.refusal));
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


/// The audit trail's action of a role-matrix action.
std::string AuditAction(const std::string& perm) {
  if (perm.rfind("command", 0) == 0) return "command";
  if (perm.rfind("alarm.", 0) == 0) return "alarm";
  if (perm == "tag.takeover") return "tag.write";
  if (perm == "loop.takeover") return "loop.write";
  if (perm == "session.logout") return "logout";
  if (perm == "session.login") return "login";
  return perm;
}

/// The route of a request's path (split and decoded) and method; nullptr when its path does
/// not decode or no route has it (*allowed: the methods of the routes of its path).
const Route* RouteOf(const std::string& method, const std::string& raw_path, std::map<std::string, std::string>* params,
                     std::vector<std::string>* allowed, bool* bad_encoding) {
  bool ok = true;
  std::vector<std::string> seg;
  for (auto& s : Split(raw_path)) {
    seg.push_back(Decode(s, &ok));
    if (!ok) break;
  }
  *bad_encoding = !ok;
  if (!ok) return nullptr;
  return MatchRoute(Api::Routes(), method, seg, params, allowed);
}

}  // namespace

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
    std::map<std::string, std::string> params;
    std::vector<std::string> allowed;
    bool bad = false;
    const Route* route = is_api ? RouteOf(req.method, path, &params, &allowed, &bad) : nullptr;
    const bool open_route = route && route->access == Access::kAnyone;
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

void Api::Submit(Request r, Done done, std::function<void(const Reply&, HttpResponse*)> shape) {
  auto cb = std::make_shared<Done>(std::move(done));
  r.done = [cb, shape = std::move(shape)](Reply rep) {
    Guarded("the control loop's reply", *cb, [&] {
      HttpResponse resp = FromReply(rep);
      if (shape) shape(rep, &resp);
      resp.headers.push_back({"Cache-Control", "no-store"});
      (*cb)(std::move(resp));
    });
  };
  if (!host_->Submit(std::move(r))) {
    HttpResponse resp = Error(503, "the control loop's command queue is full; retry shortly");
    resp.headers.push_back({"Retry-After", "1"});
    resp.headers.push_back({"Cache-Control", "no-store"});
    (*cb)(std::move(resp));
  }
}

void Api::Dispatch(const HttpRequest& req, const AuthResult& who, Done done) {
  const Principal& principal = who.principal;
  const bool write = IsWrite(req.method);
  const std::string raw_path = req.target.substr(0, req.target.find('?'));
  auto no_store = [](HttpResponse r) {
    r.headers.push_back({"Cache-Control", "no-store"});
    return r;
  };
  if (raw_path.rfind("/api/", 0) != 0 && raw_path != "/api") {
    if (req.method != "GET" && req.method != "HEAD") {
      HttpResponse r = Error(405, "method " + req.method + " is not allowed on " + Echo(raw_path));
      r.headers.push_back({"Allow", "GET, HEAD"});
      return done(std::move(r));
    }
    return done(Static(req));
  }
  // The route.
  std::map<std::string, std::string> params;
  std::vector<std::string> allowed;
  bool bad_encoding = false;
  const Route* route = RouteOf(req.method, raw_path, &params, &allowed, &bad_encoding);
  if (route && route->records) {  // the records routes audit what they do themselves
    RecordsContext rc;
    rc.store = options_.store;
    rc.recorder = options_.recorder;
    rc.host = host_;
    rc.auth = auth_.get();
    return CallRecords(*route, std::move(params), req, principal, rc, std::move(done));
  }
  // The audit entry of a state-changing request, written before its answer is sent.
  auto audit = std::make_shared<RouteAudit>();
  if (auth_) {
    audit->record = write;
    audit->entry.user = principal.user;
    audit->entry.role = principal.via.empty() ? "" : store::RoleName(principal.role);
    audit->entry.client = req.client;
    audit->entry.action = "request";
    audit->entry.target = req.method + " " + raw_path;
    audit->entry.what = BodyForAudit(req);
    done = [this, audit, inner = std::move(done)](HttpResponse r) mutable {
      if (!audit->record) return inner(std::move(r));
      Audit(audit->entry, std::move(r), std::move(inner));
    };
  }
  if (bad_encoding) return done(no_store(Error(400, "bad percent-encoding or invalid UTF-8 in the path")));
  if (!route) {
    if (allowed.empty()) return done(no_store(Error(404, "no such resource: " + Echo(raw_path))));
    std::string a;
    for (const auto& m : allowed) a += (a.empty() ? "" : ", ") + m;
    HttpResponse r = Error(405, "method " + req.method + " is not allowed on " + Echo(raw_path) + " (allowed: " + a + ")");
    r.headers.push_back({"Allow", a});
    return done(no_store(std::move(r)));
  }
  RouteCall call{*route, req, who, std::move(params), Query{}, std::move(done)};
  call.api = this;
  call.audit = audit;
  HttpResponse err;
  if (!call.query.Parse(req.target, route->query, &err)) return call.Answer(std::move(err));
  // What the audit trail calls it, and what it acts on.
  audit->entry.action = AuditAction(route->permission);
  if (call.params.count("name")) audit->entry.target = call.params["name"];
  if (call.params.count("id")) audit->entry.target = call.params["id"];
  // The role matrix (web/auth.cc), from the route's permission.
  if (route->access == Access::kRole && !RouteAllowed(*route, principal, &err)) {
    audit->record = auth_ != nullptr;  // refusals of identified users are audited, reads too
    return call.Answer(std::move(err));
  }
  route->handler(call);
}

}  // namespace gradeflow::web

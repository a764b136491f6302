// The live plant's routes (docs/api.md): the route table's first part (web/routes.h), their
// handlers, and the JSON of tags, loops, runs and snapshots, including the WebSocket messages.
// The request pipeline before a handler (rate limit, credentials, CSRF, fail-closed, audit,
// the match) is in web/api.cc; the records routes are in web/records_api.cc.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "engine/command.h"
#include "web/api.h"
#include "web/http_util.h"
#include "web/records_api.h"
#include "web/views_json.h"

namespace gradeflow::web {

namespace {

using host::Reply;
using host::Request;
using Done = std::function<void(HttpResponse)>;

Json Bound(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

/// A run as the push carries it: without its predicted tables (the forecast alone is a few
/// hundred points, and a running run changes at every publication), with their number; a
/// client reads them with GET /runs/{id}/trend when the number changes.
Json PushRunJson(const host::RunView& run) {
  Json j = RunJson(run);
  j.erase("predicted");
  j["predicted_tables"] = run.predicted ? run.predicted->size() : 0;
  return j;
}

/// The answer of a users or keys route: `Cache-Control: no-store` on every answer.
std::shared_ptr<Done> NoStoreAnswer(Done done) {
  return std::make_shared<Done>([inner = std::move(done)](HttpResponse r) mutable {
    r.headers.push_back({"Cache-Control", "no-store"});
    inner(std::move(r));
  });
}

/// Runs `job` on the access control's workers and answers its result; 503 at once when their
/// queue is full.
void OnWorker(Auth& auth, const std::shared_ptr<Done>& cb, std::function<HttpResponse()> job) {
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

/// With field I/O, the device and the client's counts (docs/io.md); null for a simulated plant.
Json FieldJson(const host::Snapshot& s) {
  const host::Snapshot::Field& f = s.field;
  if (f.device.empty()) return nullptr;
  return Json{{"device", f.device}, {"connected", f.connected}, {"connects", f.connects},
              {"polls", f.polls}, {"failed_polls", f.failed_polls}, {"writes", f.writes},
              {"refused_writes", f.refused_writes},
              {"last_error", f.last_error.empty() ? Json(nullptr) : Json(f.last_error)}};
}

Json LoopJson(const host::Host& h, const host::Snapshot& s, std::size_t k) {
  const auto& l = h.dcs().loops[k];
  // (With field I/O a loop may lack ff and alarm: 0 and nobody.)
  auto val = [&](const std::string& f) {
    const auto i = h.FindTag(l.name + "." + f);
    return i ? s.tags[*i].value : 0.0;
  };
  auto own = [&](const std::string& f) {
    const auto i = h.FindTag(l.name + "." + f);
    return i ? s.tags[*i].owner : std::string();
  };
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

/// A controller block (the MPC) as the faceplate shows it: its description and its tags' values.
Json BlockJson(const host::Host& h, const host::Snapshot& s, std::size_t k) {
  const host::BlockView& b = h.block_views()[k];
  auto val = [&](const std::string& t) {
    const auto i = h.FindTag(b.name + "." + t);
    return i ? s.tags[*i].value : 0.0;
  };
  auto own = [&](const std::string& t) {
    const auto i = h.FindTag(b.name + "." + t);
    return i ? s.tags[*i].owner : std::string();
  };
  Json j;
  j["name"] = b.name;
  j["type"] = b.type;
  j["description"] = b.description;
  j["controller"] = b.controller;
  j["control_mode"] = b.mode;
  j["sample"] = b.sample;
  j["hp"] = b.hp;
  j["hu"] = b.hu;
  j["mode"] = val("mode") != 0 ? "auto" : "manual";
  Json outs = Json::array();
  for (const auto& z : b.controlled) {
    const auto i = h.FindTag(z);
    outs.push_back({{"name", z},
                    {"unit", i ? h.tag_info()[*i].unit : ""},
                    {"sp", val(z + "_sp")},
                    {"pv", val(z + "_pv")},
                    {"pred", val(z + "_pred")},
                    {"sp_tag", b.name + "." + z + "_sp"},
                    {"sp_owner", own(z + "_sp")}});
  }
  j["controlled"] = outs;
  Json ins = Json::array();
  for (const auto& u : b.inputs) {
    const auto i = h.FindTag(b.name + "." + u + "_out");
    ins.push_back({{"name", u},
                   {"unit", i ? h.tag_info()[*i].unit : ""},
                   {"out", val(u + "_out")},
                   {"min", i && h.tag_info()[*i].min ? Json(*h.tag_info()[*i].min) : Json(nullptr)},
                   {"max", i && h.tag_info()[*i].max ? Json(*h.tag_info()[*i].max) : Json(nullptr)},
                   {"out_tag", b.name + "." + u + "_out"}});
  }
  j["inputs"] = ins;
  j["iterations"] = val("iterations");
  j["solve_us"] = val("solve_us");
  j["active"] = val("active");
  j["status"] = val("status");
  static constexpr const char* kFallback[] = {"none", "softened", "held"};
  const auto fb = static_cast<std::size_t>(std::clamp(val("fallback"), 0.0, 2.0));
  j["fallback"] = kFallback[fb];
  j["alarm"] = val("alarm") != 0;
  j["stable"] = b.stable;
  j["largest_pole"] = b.largest_pole;
  return j;
}

/// The block's unconstrained loop on its design model (docs/mpc.md, MPCfrsp): |S_ii| and |T_ii|
/// in dB per measured output over the frequencies, S(1), the sensitivity peak.
Json BlockBodeJson(const host::BlockView& b) {
  Json j;
  j["name"] = b.name;
  j["measured"] = b.measured;
  j["w"] = b.w;
  Json s = Json::object(), t = Json::object();
  for (std::size_t i = 0; i < b.measured.size() && i < b.s_db.size(); ++i) {
    s[b.measured[i]] = b.s_db[i];
    t[b.measured[i]] = b.t_db[i];
  }
  j["S_db"] = s;
  j["T_db"] = t;
  j["static_sensitivity"] = b.s0;
  j["sensitivity_peak"] = {{"db", b.sensitivity_peak_db}, {"w", b.sensitivity_peak_w}};
  j["stable"] = b.stable;
  j["largest_pole"] = b.largest_pole;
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

const host::RunView* FindRunView(const host::Snapshot& s, const std::string& id) {
  for (const auto& r : s.runs)
    if (r->id == id) return r.get();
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

std::string Trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string SetCookie(const std::string& value, bool secure, bool clear) {
  std::string c = std::string(Auth::kCookie) + "=" + value + "; Path=/; HttpOnly; SameSite=Strict";
  if (clear) c += "; Max-Age=0";
  if (secure) c += "; Secure";
  return c;
}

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

/// The events of `run` ("": all) after `since`, at most `limit` (1..1000).
void AnswerEvents(RouteCall& c, const host::Host& h, const std::string& run) {
  std::uint64_t since = 0, limit = 1000;
  HttpResponse err;
  if (!c.query.Unsigned("since", &since, &err) || !c.query.Unsigned("limit", &limit, &err)) return c.Answer(err);
  limit = std::clamp<std::uint64_t>(limit, 1, 1000);
  std::uint64_t last = 0;
  Json a = Json::array();
  for (auto& e : h.EventsSince(since, limit, run, &last)) a.push_back(std::move(e));
  c.Answer(JsonResponse(200, Json{{"events", a}, {"last", last}}));
}

/// Trend samples between since and until, columnar (docs/api.md): {"t": [...], "series":
/// {tag: [...]}} with every tag in table order.
Json TrendJson(const host::Host& h, double since, double until) {
  host::TrendWindow w = h.Trend(since, until);
  Json series = Json::object();
  for (std::size_t i = 0; i < w.series.size(); ++i) series[h.tag_info()[i].name] = std::move(w.series[i]);
  Json j;
  j["t"] = std::move(w.t);
  j["series"] = std::move(series);
  return j;
}

}  // namespace

/// The handlers of the live plant's routes. A friend of Api: they reach the host, the options
/// and the access control through `*call.api`.
struct ApiRoutes {
  static Api& A(RouteCall& c) { return *c.api; }
  static host::Host& H(RouteCall& c) { return *c.api->host_; }

  /// The user acting: with access control, the one identified (a body's `user` is ignored).
  static void Acting(RouteCall& c, std::string* user) {
    if (A(c).auth_) *user = c.principal().user;
  }
  /// The writer of a tag write: the body's `takeover`, `user` and `reason`, the acting user
  /// (Acting), passed on to a delayed second write (`next`, e.g. a manual output written once
  /// the loop or block released it). @returns false when refused (and answered).
  static bool ReadWriter(RouteCall& c, const JsonBody& b, Request* r) {
    HttpResponse err;
    if (!b.Bool("takeover", &r->takeover, &err) || !b.String("user", &r->user, &err) ||
        !b.String("reason", &r->reason, &err)) {
      c.Answer(err);
      return false;
    }
    Acting(c, &r->user);
    if (r->next) {
      r->next->user = r->user;
      r->next->reason = r->reason;
      r->next->takeover = r->takeover;
    }
    return true;
  }
  /// A required reason (with access control): @returns false when refused (and answered).
  static bool ReasonOk(RouteCall& c, const char* action, const std::string& reason) {
    const Permission& p = PermissionFor(action);
    if (!A(c).auth_ || !p.reason || !Trimmed(reason).empty()) return true;
    c.Answer(Api::Error(400, std::string("field 'reason' is required: ") + p.words + " needs a reason", "reason"));
    return false;
  }
  static bool ParseBody(RouteCall& c, JsonBody* b, std::initializer_list<const char*> allowed) {
    HttpResponse err;
    if (b->Parse(c.request, A(c).options_.body_limit, &err) && b->Only(allowed, &err)) return true;
    c.Answer(std::move(err));
    return false;
  }

  // ---- the plant ----

  static void Index(RouteCall& c) {
    Json j;
    j["name"] = "gradeflow";
    j["api"] = "v1";
    Json rs = Json::array();
    for (const auto& r : Api::Routes()) rs.push_back(r.method + " " + r.pattern);
    j["routes"] = rs;
    c.Answer(JsonResponse(200, j));
  }
  static void OpenApiDocument(RouteCall& c) { c.Answer(JsonResponse(200, OpenApi())); }
  static void Plant(RouteCall& c) {
    const host::Host& h = H(c);
    auto snap = h.snapshot();
    Json j = PlantJson(h.plant_view());
    j["time"] = snap->time;
    j["scan"] = snap->scan;
    j["current_grade"] = GradeJson(snap->current_grade);
    j["plant_error"] = snap->plant_error.empty() ? Json(nullptr) : Json(snap->plant_error);
    j["loop"] = LoopStats(*snap, h);
    j["field"] = FieldJson(*snap);
    c.Answer(JsonResponse(200, j));
  }
  static void FullSnapshot(RouteCall& c) {
    HttpResponse r;
    r.body = A(c).SnapshotMessage(*H(c).snapshot(), std::nullopt);
    c.Answer(std::move(r));
  }
  static void ResetStats(RouteCall& c) {
    JsonBody b;
    if (!ParseBody(c, &b, {})) return;
    Request r;
    r.op = Request::Op::kResetStats;
    A(c).Submit(std::move(r), std::move(c.done));
  }
  static void Grades(RouteCall& c) {
    c.Answer(JsonResponse(200, Json{{"grades", GradesJson(H(c).grade_views())}, {"current", GradeJson(H(c).snapshot()->current_grade)}}));
  }

  // ---- tags and loops ----

  static void Tags(RouteCall& c) {
    const host::Host& h = H(c);
    auto snap = h.snapshot();
    Json a = Json::array();
    for (std::size_t i = 0; i < snap->tags.size(); ++i) a.push_back(TagJson(h, *snap, i));
    c.Answer(JsonResponse(200, Json{{"time", snap->time}, {"tags", a}}));
  }
  static void Tag(RouteCall& c) {
    const host::Host& h = H(c);
    auto i = h.FindTag(c.param("name"));
    if (!i) return c.Answer(Api::Error(404, "no tag '" + Echo(c.param("name")) + "'"));
    c.Answer(JsonResponse(200, TagJson(h, *h.snapshot(), *i)));
  }
  static void WriteTag(RouteCall& c) {
    host::Host& h = H(c);
    auto i = h.FindTag(c.param("name"));
    if (!i) return c.Answer(Api::Error(404, "no tag '" + Echo(c.param("name")) + "'"));
    JsonBody b;
    if (!ParseBody(c, &b, {"value", "takeover", "user", "reason"})) return;
    HttpResponse err;
    Request r;
    r.op = Request::Op::kWriteTags;
    double v = 0;
    if (!b.Has("value")) return c.Answer(Api::Error(400, "field 'value' is required", "value"));
    if (b.json()["value"].is_boolean()) {
      v = b.json()["value"].get<bool>() ? 1 : 0;
    } else if (!b.Number("value", &v, &err)) {
      return c.Answer(err);
    }
    if (!ReadWriter(c, b, &r)) return;
    store::AuditEntry& audit = c.audit->entry;
    audit.target = h.tag_info()[*i].name;
    audit.old_value = h.snapshot()->tags[*i].value;
    audit.new_value = v;
    audit.reason = r.reason;
    if (r.takeover && !ReasonOk(c, "tag.takeover", r.reason)) return;
    r.writes.push_back({h.tag_info()[*i].name, v});
    const std::size_t idx = *i;
    host::Host* hp = &h;
    A(c).Submit(std::move(r), std::move(c.done), [hp, idx](const Reply& rep, HttpResponse* resp) {
      if (rep.ok()) resp->body = Dump(TagJson(*hp, *hp->snapshot(), idx));
    });
  }
  static std::optional<std::size_t> FindLoop(const host::Host& h, const std::string& name) {
    for (std::size_t i = 0; i < h.dcs().loops.size(); ++i)
      if (h.dcs().loops[i].name == name) return i;
    return std::nullopt;
  }
  static void Loops(RouteCall& c) {
    const host::Host& h = H(c);
    auto snap = h.snapshot();
    Json a = Json::array();
    for (std::size_t k = 0; k < h.dcs().loops.size(); ++k) a.push_back(LoopJson(h, *snap, k));
    c.Answer(JsonResponse(200, Json{{"time", snap->time}, {"loops", a}}));
  }
  static void Loop(RouteCall& c) {
    const host::Host& h = H(c);
    auto k = FindLoop(h, c.param("name"));
    if (!k) return c.Answer(Api::Error(404, "no loop '" + Echo(c.param("name")) + "'"));
    c.Answer(JsonResponse(200, LoopJson(h, *h.snapshot(), *k)));
  }
  static void WriteLoop(RouteCall& c) {
    host::Host& h = H(c);
    auto k = FindLoop(h, c.param("name"));
    if (!k) return c.Answer(Api::Error(404, "no loop '" + Echo(c.param("name")) + "'"));
    JsonBody b;
    if (!ParseBody(c, &b, {"mode", "sp", "ff", "out", "takeover", "user", "reason"})) return;
    HttpResponse err;
    Request r;
    r.op = Request::Op::kWriteTags;
    const std::string& L = h.dcs().loops[*k].name;
    std::string mode;
    if (!b.String("mode", &mode, &err)) return c.Answer(err);
    if (b.Has("mode") && mode != "auto" && mode != "manual")
      return c.Answer(Api::Error(400, "field 'mode': expected \"auto\" or \"manual\", got \"" + Echo(mode) + "\"", "mode"));
    double out = 0;
    for (const char* f : {"sp", "ff", "out"}) {
      double v = 0;
      if (!b.Number(f, &v, &err)) return c.Answer(err);
      if (!b.Has(f)) continue;
      const auto fi = h.FindTag(L + "." + f);
      if (!fi) return c.Answer(Api::Error(400, "field '" + std::string(f) + "': loop " + L + " has no " + f + " on this plant's device", f));
      const auto& info = h.tag_info()[*fi];
      if ((info.min && v < *info.min) || (info.max && v > *info.max))
        return c.Answer(Api::Error(400, "field '" + std::string(f) + "': " + Json(v).dump() + " is outside the limits of " + info.name, f));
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
    if (r.writes.empty()) return c.Answer(Api::Error(400, "nothing to write: give mode, sp, ff or out"));
    if (!ReadWriter(c, b, &r)) return;
    {
      auto snap = h.snapshot();
      Json before = Json::object(), after = Json::object();
      for (const char* f : {"mode", "sp", "ff", "out"}) {
        if (!b.Has(f)) continue;
        const double present = snap->tags[*h.FindTag(L + "." + f)].value;
        if (std::string(f) == "mode") before[f] = present != 0 ? "auto" : "manual";
        else before[f] = present;
        after[f] = b.json()[f];
      }
      c.audit->entry.old_value = before;
      c.audit->entry.new_value = after;
      c.audit->entry.reason = r.reason;
    }
    if (r.takeover && !ReasonOk(c, "loop.takeover", r.reason)) return;
    const std::size_t loop = *k;
    host::Host* hp = &h;
    A(c).Submit(std::move(r), std::move(c.done), [hp, loop](const Reply& rep, HttpResponse* resp) {
      if (rep.ok()) resp->body = Dump(LoopJson(*hp, *hp->snapshot(), loop));
    });
  }

  // ---- controller blocks (the MPC) ----

  static std::optional<std::size_t> FindBlock(const host::Host& h, const std::string& name) {
    for (std::size_t i = 0; i < h.block_views().size(); ++i)
      if (h.block_views()[i].name == name) return i;
    return std::nullopt;
  }
  static void Blocks(RouteCall& c) {
    const host::Host& h = H(c);
    auto snap = h.snapshot();
    Json a = Json::array();
    for (std::size_t k = 0; k < h.block_views().size(); ++k) a.push_back(BlockJson(h, *snap, k));
    c.Answer(JsonResponse(200, Json{{"time", snap->time}, {"blocks", a}}));
  }
  static void Block(RouteCall& c) {
    const host::Host& h = H(c);
    auto k = FindBlock(h, c.param("name"));
    if (!k) return c.Answer(Api::Error(404, "no controller block '" + Echo(c.param("name")) + "'"));
    c.Answer(JsonResponse(200, BlockJson(h, *h.snapshot(), *k)));
  }
  static void BlockBode(RouteCall& c) {
    const host::Host& h = H(c);
    auto k = FindBlock(h, c.param("name"));
    if (!k) return c.Answer(Api::Error(404, "no controller block '" + Echo(c.param("name")) + "'"));
    c.Answer(JsonResponse(200, BlockBodeJson(h.block_views()[*k])));
  }
  /// PUT /api/v1/blocks/{name}: {"mode": "auto"|"manual", "sp": {"y1": 7.1}, "out": {"u1": 2.5}}
  /// — the block's tags written as one request, checked like every tag write (limits, a chart's
  /// ownership unless taken over, the output locked in auto), audited with before and after.
  static void WriteBlock(RouteCall& c) {
    host::Host& h = H(c);
    auto k = FindBlock(h, c.param("name"));
    if (!k) return c.Answer(Api::Error(404, "no controller block '" + Echo(c.param("name")) + "'"));
    const host::BlockView& bv = h.block_views()[*k];
    JsonBody b;
    if (!ParseBody(c, &b, {"mode", "sp", "out", "takeover", "user", "reason"})) return;
    HttpResponse err;
    Request r;
    r.op = Request::Op::kWriteTags;
    const std::string& B = bv.name;
    std::string mode;
    if (!b.String("mode", &mode, &err)) return c.Answer(err);
    if (b.Has("mode") && mode != "auto" && mode != "manual")
      return c.Answer(Api::Error(400, "field 'mode': expected \"auto\" or \"manual\", got \"" + Echo(mode) + "\"", "mode"));
    // sp: by controlled output; out: by input. Each value a finite number within its tag's limits.
    std::vector<std::pair<std::string, double>> sp, out;
    auto read = [&](const char* field, const std::vector<std::string>& names, const char* suffix,
                    std::vector<std::pair<std::string, double>>* into) -> bool {
      if (!b.Has(field)) return true;
      const Json& o = b.json()[field];
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      if (!o.is_object() || o.empty()) {
        c.Answer(Api::Error(400, "field '" + std::string(field) + "': expected an object by name (" + list + ")", field));
        return false;
      }
      for (auto it = o.begin(); it != o.end(); ++it) {
        const std::string where = std::string(field) + "." + it.key();
        if (std::find(names.begin(), names.end(), it.key()) == names.end()) {
          c.Answer(Api::Error(400, "field '" + Echo(where) + "': " + B + " has no such " +
                                       (std::string(field) == "sp" ? "controlled output" : "input") + " (" + list + ")", field));
          return false;
        }
        if (!it->is_number() || !std::isfinite(it->get<double>())) {
          c.Answer(Api::Error(400, "field '" + Echo(where) + "': expected a finite number", field));
          return false;
        }
        const double v = it->get<double>();
        const std::string tag = B + "." + it.key() + suffix;
        const auto& info = h.tag_info()[*h.FindTag(tag)];
        if ((info.min && v < *info.min) || (info.max && v > *info.max)) {
          c.Answer(Api::Error(400, "field '" + Echo(where) + "': " + Json(v).dump() + " is outside the limits of " + tag, field));
          return false;
        }
        into->emplace_back(tag, v);
      }
      return true;
    };
    if (!read("sp", bv.controlled, "_sp", &sp) || !read("out", bv.inputs, "_out", &out)) return;
    for (const auto& w : sp) r.writes.push_back({w.first, w.second});
    if (b.Has("mode")) r.writes.push_back({B + ".mode", mode == "auto" ? 1.0 : 0.0});
    if (!out.empty()) {
      if (b.Has("mode") && mode == "manual") {
        // The block releases its outputs at its next sample in manual: write them then.
        auto second = std::make_shared<Request>();
        second->op = Request::Op::kWriteTags;
        for (const auto& w : out) second->writes.push_back({w.first, w.second});
        second->wait_unlock = 2 * bv.sample;
        r.next = second;
      } else {
        for (const auto& w : out) r.writes.insert(r.writes.begin(), {w.first, w.second});
        // Switched to manual but not yet sampled since: the outputs are released at the next
        // sample, so the write waits for it (in auto it is refused at once).
        if (h.snapshot()->tags[*h.FindTag(B + ".mode")].value == 0) r.wait_unlock = 2 * bv.sample;
      }
    }
    if (r.writes.empty() && !r.next) return c.Answer(Api::Error(400, "nothing to write: give mode, sp or out"));
    if (!ReadWriter(c, b, &r)) return;
    {
      auto snap = h.snapshot();
      Json before = Json::object(), after = Json::object();
      if (b.Has("mode")) {
        before["mode"] = snap->tags[*h.FindTag(B + ".mode")].value != 0 ? "auto" : "manual";
        after["mode"] = mode;
      }
      for (const auto* list : {&sp, &out})
        for (const auto& [tag, v] : *list) {
          before[tag] = snap->tags[*h.FindTag(tag)].value;
          after[tag] = v;
        }
      c.audit->entry.old_value = before;
      c.audit->entry.new_value = after;
      c.audit->entry.reason = r.reason;
    }
    if (r.takeover && !ReasonOk(c, "loop.takeover", r.reason)) return;
    const std::size_t block = *k;
    host::Host* hp = &h;
    A(c).Submit(std::move(r), std::move(c.done), [hp, block](const Reply& rep, HttpResponse* resp) {
      if (rep.ok()) resp->body = Dump(BlockJson(*hp, *hp->snapshot(), block));
    });
  }

  // ---- the library ----

  static const host::LibraryChart* FindChart(RouteCall& c) {
    const host::LibraryChart* chart = H(c).library().Find(c.param("id"));
    if (!chart) c.Answer(Api::Error(404, "no chart '" + Echo(c.param("id")) + "' in the library"));
    return chart;
  }
  static void Library(RouteCall& c) {
    Json a = Json::array();
    for (const auto& chart : H(c).library().charts()) a.push_back(chart.info);
    c.Answer(JsonResponse(200, Json{{"charts", a}}));
  }
  static void LibraryChart(RouteCall& c) {
    if (const auto* chart = FindChart(c)) c.Answer(JsonResponse(200, chart->info));
  }
  static void LibraryXml(RouteCall& c) {
    const auto* chart = FindChart(c);
    if (!chart) return;
    HttpResponse r;
    r.content_type = "application/xml";
    r.body = chart->xml;
    c.Answer(std::move(r));
  }
  static void LibraryDrawing(RouteCall& c) {
    const auto* chart = FindChart(c);
    if (!chart) return;
    HttpResponse d;
    d.body = chart->drawing;
    c.Answer(std::move(d));
  }

  // ---- runs ----

  static void Runs(RouteCall& c) {
    auto snap = H(c).snapshot();
    Json a = Json::array();
    for (const auto& r : snap->runs) a.push_back(RunJson(*r));
    c.Answer(JsonResponse(200, Json{{"runs", a}}));
  }
  static void StartRun(RouteCall& c) {
    JsonBody b;
    if (!ParseBody(c, &b, {"chart", "mode", "start", "user", "reason"})) return;
    HttpResponse err;
    Request r;
    r.op = Request::Op::kStartRun;
    if (!b.Has("chart")) return c.Answer(Api::Error(400, "field 'chart' is required (a library id)", "chart"));
    std::string mode = "auto";
    if (!b.String("chart", &r.chart, &err) || !b.String("mode", &mode, &err) || !b.Bool("start", &r.start, &err) ||
        !b.String("user", &r.user, &err) || !b.String("reason", &r.reason, &err))
      return c.Answer(err);
    Acting(c, &r.user);
    c.audit->entry.target = r.chart;
    c.audit->entry.reason = r.reason;
    auto m = charts::ParseMode(mode);
    if (!m) return c.Answer(Api::Error(400, "field 'mode': expected auto, semi or manual, got \"" + Echo(mode) + "\"", "mode"));
    r.mode = *m;
    if (!H(c).library().Find(r.chart))
      return c.Answer(Api::Error(404, "field 'chart': no chart '" + r.chart + "' in the library", "chart"));
    A(c).Submit(std::move(r), std::move(c.done), [](const Reply& rep, HttpResponse* resp) {
      if (rep.outcome == host::Outcome::kCreated && rep.run) resp->headers.push_back({"Location", "/api/v1/runs/" + rep.run->id});
    });
  }
  /// The run of the path's {id} in the snapshot; answers 404 when there is none.
  static const host::RunView* FindRun(RouteCall& c, const host::Snapshot& snap) {
    const host::RunView* run = FindRunView(snap, c.param("id"));
    if (!run) c.Answer(Api::Error(404, "no run '" + Echo(c.param("id")) + "'"));
    return run;
  }
  static void Run(RouteCall& c) {
    auto snap = H(c).snapshot();
    if (const host::RunView* run = FindRun(c, *snap)) c.Answer(JsonResponse(200, RunJson(*run)));
  }
  static void Command(RouteCall& c) {
    Api& api = A(c);
    const host::Host& h = H(c);
    auto snap = h.snapshot();
    if (!FindRun(c, *snap)) return;
    HttpResponse err;
    JsonBody b;
    if (!b.Parse(c.request, api.options_.body_limit, &err)) return c.Answer(err);
    if (b.Has("t"))
      return c.Answer(Api::Error(400, "field 't': script times are not accepted here; commands apply at once", "t"));
    // `password` is the electronic signature, not part of the command.
    std::string password;
    const bool signed_ = b.Has("password");
    if (!b.String("password", &password, &err)) return c.Answer(err);
    Json plain = b.json();
    plain.erase("password");
    std::string why;
    auto cmd = engine::ParseCommand(signed_ ? plain.dump() : c.request.body, &why);
    if (!cmd) {
      std::string field;
      // The engine's message names the field in quotes: 'mode' or "bogus".
      if (auto q = why.find_first_of("'\""); q != std::string::npos)
        if (auto e = why.find(why[q], q + 1); e != std::string::npos) field = why.substr(q + 1, e - q - 1);
      return c.Answer(Api::Error(400, why, field));
    }
    Acting(c, &cmd->user);
    std::string action = std::string("command.") + engine::CommandName(cmd->kind);
    if (cmd->kind == engine::CommandKind::kSet && cmd->takeover) action = "tag.takeover";
    store::AuditEntry& audit = c.audit->entry;
    audit.target = c.param("id");
    audit.what = Json::parse(engine::CommandToJson(*cmd), nullptr, false);
    audit.reason = cmd->reason;
    if (cmd->kind == engine::CommandKind::kSet) {
      if (auto ti = h.FindTag(cmd->tag)) audit.old_value = snap->tags[*ti].value;
      audit.new_value = cmd->value;
    }
    // Access::kHandler: the command's own action decides.
    const Permission& p = PermissionFor(action);
    const Principal& who = c.principal();
    if (!Allowed(p, who)) return c.Answer(Api::Error(403, RoleRefusal(p, who)));
    if (!ReasonOk(c, action.c_str(), cmd->reason)) return;
    Request r;
    r.op = Request::Op::kCommand;
    r.run = c.param("id");
    r.command = *cmd;
    if (!api.auth_ || !p.signature) return api.Submit(std::move(r), std::move(c.done));
    if (who.via != "session")
      return c.Answer(Api::Error(403, std::string(p.words) + " needs an electronic signature (a user's password); "
                                                             "an API key cannot sign"));
    if (!signed_)
      return c.Answer(Api::Error(400, std::string("field 'password' is required: ") + p.words +
                                          " needs your password again (electronic signature)",
                                 "password"));
    auto cb = std::make_shared<Done>(std::move(c.done));
    auto rq = std::make_shared<Request>(std::move(r));
    Api* ap = &api;
    api.auth_->CheckSignature(who.user, password, c.request.client,
                              [ap, cb, rq](int status, std::string error, double retry) {
                                Guarded("the signed command", *cb, [&] {
                                  if (status == 200) return ap->Submit(std::move(*rq), *cb);
                                  HttpResponse resp = Api::Error(status, error, status == 403 ? "password" : "");
                                  if (retry > 0) resp.headers.push_back({"Retry-After", std::to_string(static_cast<long>(retry))});
                                  resp.headers.push_back({"Cache-Control", "no-store"});
                                  (*cb)(std::move(resp));
                                });
                              });
  }
  static void Preview(RouteCall& c) {
    Api& api = A(c);
    auto snap = H(c).snapshot();
    if (!FindRun(c, *snap)) return;
    std::string why;
    auto cmd = engine::ParseCommand(c.request.body, &why);
    if (!cmd) return c.Answer(Api::Error(400, why));
    if (cmd->at) return c.Answer(Api::Error(400, "field 't': script times are not accepted here", "t"));
    Acting(c, &cmd->user);
    Request r;
    r.op = Request::Op::kPreview;
    r.run = c.param("id");
    r.command = *cmd;
    api.Submit(std::move(r), std::move(c.done));
  }
  static void RunEvents(RouteCall& c) {
    auto snap = H(c).snapshot();
    if (!FindRun(c, *snap)) return;
    AnswerEvents(c, H(c), c.param("id"));
  }
  static void RunTrend(RouteCall& c) {
    auto snap = H(c).snapshot();
    const host::RunView* run = FindRun(c, *snap);
    if (!run) return;
    double since = run->started;
    double until = run->ended ? *run->ended : snap->time;
    HttpResponse err;
    if (!c.query.Number("since", &since, &err) || !c.query.Number("until", &until, &err)) return c.Answer(err);
    Json j = TrendJson(H(c), std::max(since, run->started), until);
    j["start"] = run->started;
    j["end"] = run->ended ? Json(*run->ended) : Json(nullptr);
    j["predicted"] = PredictedJson(run->predicted);
    c.Answer(JsonResponse(200, j));
  }
  static void Events(RouteCall& c) { AnswerEvents(c, H(c), ""); }
  static void Trend(RouteCall& c) {
    double since = 0, until = H(c).snapshot()->time;
    HttpResponse err;
    if (!c.query.Number("since", &since, &err) || !c.query.Number("until", &until, &err)) return c.Answer(err);
    c.Answer(JsonResponse(200, TrendJson(H(c), since, until)));
  }

  // ---- alarms ----

  static void Alarms(RouteCall& c) { c.Answer(JsonResponse(200, Json{{"alarms", AlarmsJson(*H(c).snapshot()->alarms)}})); }
  /// POST /api/v1/alarms/{id}/<action>: the action is the pattern's last segment.
  static void AlarmAction(RouteCall& c) {
    std::uint64_t id = 0;
    const std::string& s = c.param("id");
    auto rr = std::from_chars(s.data(), s.data() + s.size(), id);
    if (s.empty() || rr.ec != std::errc() || rr.ptr != s.data() + s.size())
      return c.Answer(Api::Error(400, "alarm id '" + Echo(s) + "': expected a positive integer"));
    Request r;
    r.op = Request::Op::kAlarm;
    r.alarm = static_cast<std::int64_t>(id);
    r.action = c.route.pattern.substr(c.route.pattern.rfind('/') + 1);
    const bool shelve = r.action == "shelve";
    JsonBody b;
    HttpResponse err;
    if (!b.Parse(c.request, A(c).options_.body_limit, &err)) return c.Answer(err);
    if (shelve ? !b.Only({"duration", "user", "reason"}, &err) : !b.Only({"user", "reason"}, &err))
      return c.Answer(err);
    if (!b.String("user", &r.user, &err) || !b.String("reason", &r.reason, &err) ||
        !b.Number("duration", &r.duration, &err))
      return c.Answer(err);
    if (shelve && !(r.duration > 0))
      return c.Answer(Api::Error(400, "field 'duration': expected a positive number of seconds", "duration"));
    Acting(c, &r.user);
    c.audit->entry.reason = r.reason;
    Json w = b.json();
    w.erase("user");
    w["action"] = r.action;
    c.audit->entry.what = w;
    if (!ReasonOk(c, ("alarm." + r.action).c_str(), r.reason)) return;
    A(c).Submit(std::move(r), std::move(c.done));
  }
  static void WebSocket(RouteCall& c) {
    c.Answer(Api::Error(426, "this route is a WebSocket: send an upgrade request"));
  }

  // ---- sessions, users, API keys ----

  static void Session(RouteCall& c) {
    Api& api = A(c);
    const Principal& p = c.principal();
    Json j;
    j["access_control"] = api.auth_ != nullptr;
    j["user"] = p.user;
    j["role"] = store::RoleName(p.role);
    j["via"] = p.via;
    if (p.via == "session") {
      j["csrf"] = c.auth.csrf;
      j["expires"] = c.auth.expires;
      j["idle_timeout"] = api.auth_->options().idle_timeout;
    }
    j["permissions"] = PermissionsJson(p);
    c.Answer(JsonResponse(200, j));
  }
  static void Logout(RouteCall& c) {
    Api& api = A(c);
    c.audit->entry.target = "";
    if (!api.auth_) return c.Answer(Api::Error(404, kNoStore));
    JsonBody b;
    if (!ParseBody(c, &b, {})) return;
    const Principal& p = c.principal();
    if (p.via != "session")
      return c.Answer(Api::Error(400, "there is no session to end: this request is authenticated by an API key"));
    auto cb = NoStoreAnswer(std::move(c.done));
    const std::string user = p.user;
    const bool secure = c.request.secure;
    api.auth_->Logout(c.auth.session_token, [cb, user, secure](std::string error) {
      Guarded("the logout", *cb, [&] {
        // The session is refused here either way; the cookie is cleared either way.
        HttpResponse r = error.empty()
                             ? JsonResponse(200, Json{{"status", "logged out"}, {"user", user}})
                             : Api::Error(500, "logged out of this server, but the store could not delete the session "
                                               "(another server on it may still accept it until it expires): " + error);
        r.headers.push_back({"Set-Cookie", SetCookie("", secure, true)});
        (*cb)(std::move(r));
      });
    });
  }
  static void Login(RouteCall& c) {
    Api& api = A(c);
    auto ctx = c.audit;
    ctx->entry.target = "";
    if (!api.auth_) return c.Answer(Api::Error(404, kNoStore));
    ctx->record = true;
    ctx->entry.user.clear();
    ctx->entry.role.clear();
    JsonBody b;
    HttpResponse err;
    std::string user, password;
    if (!b.Parse(c.request, api.options_.body_limit, &err) || !b.Only({"user", "password"}, &err) ||
        !b.String("user", &user, &err) || !b.String("password", &password, &err))
      return c.Answer(err);
    ctx->entry.target = user;
    ctx->entry.what = Json{{"user", user}};
    if (user.empty()) return c.Answer(Api::Error(400, "field 'user' is required", "user"));
    if (!b.Has("password")) return c.Answer(Api::Error(400, "field 'password' is required", "password"));
    auto cb = std::make_shared<Done>(std::move(c.done));
    const bool secure = c.request.secure;
    api.auth_->Login(user, password, c.request.client, [cb, ctx, secure](LoginResult lr) {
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
          r = Api::Error(lr.status, lr.error);
          if (lr.retry_after > 0) r.headers.push_back({"Retry-After", std::to_string(static_cast<long>(lr.retry_after))});
          if (lr.status == 503) r.headers.push_back({"Retry-After", "1"});
        }
        r.headers.push_back({"Cache-Control", "no-store"});
        (*cb)(std::move(r));
      });
    });
  }

  /// The answer of a users or keys route (no-store); nullptr, answered 404, when access control
  /// is off (there are no users or keys).
  static std::shared_ptr<Done> AccountsAnswer(RouteCall& c) {
    auto cb = NoStoreAnswer(std::move(c.done));
    if (A(c).auth_) return cb;
    (*cb)(Api::Error(404, kNoStore));
    return nullptr;
  }

  static void ListUsers(RouteCall& c) {
    Api& api = A(c);
    auto cb = AccountsAnswer(c);
    if (!cb) return;
    store::Store* st = api.options_.store;
    OnWorker(*api.auth_, cb, [st] {
      std::string error;
      auto users = st->Users(&error);
      if (!error.empty()) return Api::Error(500, "cannot read the users: " + error);
      Json arr = Json::array();
      for (const auto& u : users) arr.push_back(UserJson(u));
      return JsonResponse(200, Json{{"users", arr}});
    });
  }
  /// POST /api/v1/users (add) and PUT /api/v1/users/{name} (change): signed with the admin's
  /// password.
  static void ChangeUser(RouteCall& c) {
    Api& api = A(c);
    auto cb = AccountsAnswer(c);
    if (!cb) return;
    const Principal& p = c.principal();
    const std::string name = c.param("name");
    store::Store* st = api.options_.store;
    Auth* auth = api.auth_.get();
    auto ctx = c.audit;
    HttpResponse err;
    JsonBody b;
    const bool add = c.route.method == "POST";
    std::string user = name, role_s, new_password, password;
    bool disabled = false;
    if (!b.Parse(c.request, api.options_.body_limit, &err)) return (*cb)(err);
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
        return (*cb)(Api::Error(400, "field 'role': expected viewer, operator, engineer or admin, got \"" + Echo(role_s) + "\"", "role"));
    }
    if (add) {
      if (user.empty()) return (*cb)(Api::Error(400, "field 'name' is required", "name"));
      if (!role) return (*cb)(Api::Error(400, "field 'role' is required", "role"));
      if (!b.Has("new_password"))
        return (*cb)(Api::Error(400, "field 'new_password' is required (the new user's password)", "new_password"));
    } else if (!b.Has("role") && !b.Has("disabled") && !b.Has("new_password")) {
      return (*cb)(Api::Error(400, "nothing to change: give role, disabled or new_password"));
    }
    const Permission& perm = PermissionFor(c.route.permission);
    if (p.via != "session")
      return (*cb)(Api::Error(403, std::string(perm.words) + " needs an electronic signature (a user's password); an API key cannot sign"));
    if (!b.Has("password"))
      return (*cb)(Api::Error(400, std::string("field 'password' is required: ") + perm.words +
                                       " needs your password again (electronic signature)",
                              "password"));
    auth->CheckSignature(
        p.user, password, c.request.client,
        [cb, ctx, st, auth, add, user, role, disabled, has_disabled = b.Has("disabled"),
         has_password = b.Has("new_password"), new_password,
         // A password change ends the user's sessions, but for the one that made the change.
         keep = p.user == name ? c.auth.session_token : std::string()](int status, std::string error, double retry) {
          Guarded("the user change", *cb, [&] {
            if (status != 200) {
              HttpResponse r = Api::Error(status, error, status == 403 ? "password" : "");
              if (retry > 0) r.headers.push_back({"Retry-After", std::to_string(static_cast<long>(retry))});
              return (*cb)(std::move(r));
            }
            // On a worker thread now (the password was checked there).
            std::string e;
            auto present = st->FindUser(user, &e);
            if (add) {
              if (present) return (*cb)(Api::Error(409, "user '" + Echo(user) + "' exists already"));
              if (!st->AddUser(user, *role, new_password, &e)) return (*cb)(Api::Error(400, e));
              ctx->entry.new_value = Json{{"role", store::RoleName(*role)}};
              auto u = st->FindUser(user, &e);
              return (*cb)(JsonResponse(201, u ? UserJson(*u) : Json{{"name", user}}));
            }
            if (!present) return (*cb)(Api::Error(404, "no user '" + Echo(user) + "'"));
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
                return (*cb)(Api::Error(409, "user '" + Echo(user) + "' is the last enabled admin; add another admin first"));
            }
            if (has_password && !st->SetPassword(user, new_password, &e, keep))
              return (*cb)(Api::Error(400, e, "new_password"));
            if (role && !st->SetRole(user, *role, &e)) return (*cb)(Api::Error(400, e, "role"));
            if (has_disabled && !st->SetDisabled(user, disabled, &e)) return (*cb)(Api::Error(400, e, "disabled"));
            // Its sessions read the new role, or end.
            auth->ForgetUser(user, has_password ? keep : std::string());
            auto u = st->FindUser(user, &e);
            return (*cb)(JsonResponse(200, u ? UserJson(*u) : Json{{"name", user}}));
          });
        });
  }

  static void ListKeys(RouteCall& c) {
    Api& api = A(c);
    auto cb = AccountsAnswer(c);
    if (!cb) return;
    store::Store* st = api.options_.store;
    OnWorker(*api.auth_, cb, [st] {
      std::string error;
      auto keys = st->ApiKeys(&error);
      if (!error.empty()) return Api::Error(500, "cannot read the API keys: " + error);
      Json arr = Json::array();
      for (const auto& k : keys) arr.push_back(KeyJson(k));
      return JsonResponse(200, Json{{"keys", arr}});
    });
  }
  static void RevokeKey(RouteCall& c) {
    Api& api = A(c);
    auto cb = AccountsAnswer(c);
    if (!cb) return;
    HttpResponse err;
    JsonBody b;
    if (!b.Parse(c.request, api.options_.body_limit, &err) || !b.Only({}, &err)) return (*cb)(err);
    store::Store* st = api.options_.store;
    Auth* auth = api.auth_.get();
    OnWorker(*auth, cb, [st, auth, id = c.param("id")] {
      std::string e;
      const auto keys = st->ApiKeys(&e);
      auto it = std::find_if(keys.begin(), keys.end(), [&](const store::ApiKey& k) { return k.id == id; });
      if (it == keys.end()) return Api::Error(404, "no API key '" + Echo(id) + "'");
      if (!st->RevokeApiKey(id, &e)) return Api::Error(500, "cannot revoke API key '" + Echo(id) + "': " + e);
      auth->ForgetKey(id);
      store::ApiKey k = *it;
      k.revoked = true;
      return JsonResponse(200, KeyJson(k));
    });
  }
  static void AddKey(RouteCall& c) {
    Api& api = A(c);
    auto cb = AccountsAnswer(c);
    if (!cb) return;
    HttpResponse err;
    JsonBody b;
    std::string name, role_s;
    if (!b.Parse(c.request, api.options_.body_limit, &err) || !b.Only({"name", "role"}, &err) ||
        !b.String("name", &name, &err) || !b.String("role", &role_s, &err))
      return (*cb)(err);
    if (name.empty()) return (*cb)(Api::Error(400, "field 'name' is required (what system uses the key)", "name"));
    auto role = store::ParseRole(role_s);
    if (!role)
      return (*cb)(Api::Error(400, "field 'role': expected viewer, operator, engineer or admin, got \"" + Echo(role_s) + "\"", "role"));
    auto ctx = c.audit;
    ctx->entry.target = name;
    store::Store* st = api.options_.store;
    OnWorker(*api.auth_, cb, [st, ctx, name, role] {
      std::string e, secret;
      auto k = st->CreateApiKey(name, *role, &secret, &e);
      if (!k) return Api::Error(400, "cannot create the API key: " + e);
      ctx->entry.target = k->id;
      ctx->entry.new_value = KeyJson(*k);
      Json j = KeyJson(*k);
      j["key"] = secret;  // shown once
      HttpResponse r = JsonResponse(201, j);
      r.headers.push_back({"Location", "/api/v1/keys/" + k->id});
      return r;
    });
  }

  static std::vector<Route> Table();
};

// ---- the table ----------------------------------------------------------------------------

std::vector<Route> ApiRoutes::Table() {
  using namespace schema;
  const Json errors = Ref("Error");
  const Json audit_user = T("string");
  const std::vector<QueryParam> events_query = {{"since", T("integer")}, {"limit", T("integer")}};
  const std::vector<QueryParam> trend_query = {{"since", T("number")}, {"until", T("number")}};
  // Each lambda below is a RouteHandler: a plain function (no captures).
  return {
      {.method = "GET", .pattern = "/api/v1", .summary = "The API's index: its routes",
       .responses = {{200, Resp("index", T("object"))}}, .handler = [](RouteCall& c) { Index(c); }},
      {.method = "GET", .pattern = "/api/v1/openapi.json", .summary = "This description", .access = Access::kAnyone,
       .responses = {{200, Resp("OpenAPI 3 document", T("object"))}},
       .handler = [](RouteCall& c) { OpenApiDocument(c); }},
      {.method = "GET", .pattern = "/api/v1/plant", .summary = "The plant, its DCS and the control loop's timing",
       .responses = {{200, Resp("plant", Ref("Plant"))}}, .handler = [](RouteCall& c) { Plant(c); }},
      {.method = "GET", .pattern = "/api/v1/snapshot", .summary = "The full state, as the first WebSocket message",
       .responses = {{200, Resp("snapshot", Ref("Snapshot"))}}, .handler = [](RouteCall& c) { FullSnapshot(c); }},
      {.method = "POST", .pattern = "/api/v1/stats/reset", .summary = "Resets the control loop's lateness statistics",
       .permission = "stats.reset", .body = Obj({}), .responses = {{200, Resp("reset", T("object"))}},
       .handler = [](RouteCall& c) { ResetStats(c); }},
      {.method = "GET", .pattern = "/api/v1/tags", .summary = "Every tag with its value",
       .responses = {{200, Resp("tags", Obj({{"time", T("number")}, {"tags", Array(Ref("Tag"))}}))}},
       .handler = [](RouteCall& c) { Tags(c); }},
      {.method = "GET", .pattern = "/api/v1/tags/{name}", .summary = "One tag",
       .responses = {{200, Resp("tag", Ref("Tag"))}, {404, Resp("unknown tag", errors)}},
       .handler = [](RouteCall& c) { Tag(c); }},
      {.method = "PUT", .pattern = "/api/v1/tags/{name}",
       .summary = "Writes a tag (within its limits, honouring chart ownership)", .permission = "tag.write",
       .body = Obj({{"value", Json{{"oneOf", Json::array({T("number"), T("boolean")})}}}, {"takeover", T("boolean")},
                    {"user", audit_user}, {"reason", T("string")}},
                   {"value"}),
       .responses = {{200, Resp("written", Ref("Tag"))}, {400, Resp("bad value", errors)},
                     {403, Resp("read-only tag", errors)}, {404, Resp("unknown tag", errors)},
                     {409, Resp("owned by a running chart", errors)}},
       .handler = [](RouteCall& c) { WriteTag(c); }},
      {.method = "GET", .pattern = "/api/v1/loops", .summary = "The DCS loops",
       .responses = {{200, Resp("loops", Obj({{"time", T("number")}, {"loops", Array(Ref("Loop"))}}))}},
       .handler = [](RouteCall& c) { Loops(c); }},
      {.method = "GET", .pattern = "/api/v1/loops/{name}", .summary = "One DCS loop",
       .responses = {{200, Resp("loop", Ref("Loop"))}, {404, Resp("unknown loop", errors)}},
       .handler = [](RouteCall& c) { Loop(c); }},
      {.method = "PUT", .pattern = "/api/v1/loops/{name}",
       .summary = "Sets a loop's mode, setpoint, feedforward or manual output", .permission = "loop.write",
       .body = Obj({{"mode", Enum({"auto", "manual"})}, {"sp", T("number")}, {"ff", T("number")}, {"out", T("number")},
                    {"takeover", T("boolean")}, {"user", audit_user}, {"reason", T("string")}}),
       .responses = {{200, Resp("written", Ref("Loop"))}, {400, Resp("bad value", errors)},
                     {403, Resp("locked tag", errors)}, {404, Resp("unknown loop", errors)},
                     {409, Resp("owned by a running chart", errors)}},
       .handler = [](RouteCall& c) { WriteLoop(c); }},
      {.method = "GET", .pattern = "/api/v1/blocks", .summary = "The DCS's controller blocks (MPC)",
       .responses = {{200, Resp("blocks", Obj({{"time", T("number")}, {"blocks", Array(T("object"))}}))}},
       .handler = [](RouteCall& c) { Blocks(c); }},
      {.method = "GET", .pattern = "/api/v1/blocks/{name}", .summary = "One controller block",
       .responses = {{200, Resp("block", T("object"))}, {404, Resp("unknown block", errors)}},
       .handler = [](RouteCall& c) { Block(c); }},
      {.method = "GET", .pattern = "/api/v1/blocks/{name}/bode",
       .summary = "A block's unconstrained loop on its design model: |S| and |T| (dB) over frequency",
       .responses = {{200, Resp("frequency response", T("object"))}, {404, Resp("unknown block", errors)}},
       .handler = [](RouteCall& c) { BlockBode(c); }},
      {.method = "PUT", .pattern = "/api/v1/blocks/{name}",
       .summary = "Sets a controller block's mode, set points (by controlled output) or manual outputs (by input)",
       .permission = "loop.write",
       .body = Obj({{"mode", Enum({"auto", "manual"})}, {"sp", T("object")}, {"out", T("object")},
                    {"takeover", T("boolean")}, {"user", audit_user}, {"reason", T("string")}}),
       .responses = {{200, Resp("written", T("object"))}, {400, Resp("bad value", errors)},
                     {403, Resp("locked tag", errors)}, {404, Resp("unknown block", errors)},
                     {409, Resp("owned by a running chart", errors)}},
       .handler = [](RouteCall& c) { WriteBlock(c); }},
      {.method = "GET", .pattern = "/api/v1/grades", .summary = "The plant's grades (stationary points)",
       .responses = {{200, Resp("grades", Obj({{"grades", Array(T("object"))}, {"current", Nullable("string")}}))}},
       .handler = [](RouteCall& c) { Grades(c); }},
      {.method = "GET", .pattern = "/api/v1/library", .summary = "The grade-change library",
       .responses = {{200, Resp("charts", Obj({{"charts", Array(Ref("ChartInfo"))}}))}},
       .handler = [](RouteCall& c) { Library(c); }},
      {.method = "GET", .pattern = "/api/v1/library/{id}", .summary = "One chart's metadata",
       .responses = {{200, Resp("chart", Ref("ChartInfo"))}, {404, Resp("unknown chart", errors)}},
       .handler = [](RouteCall& c) { LibraryChart(c); }},
      {.method = "GET", .pattern = "/api/v1/library/{id}/xml", .summary = "One chart's XML",
       .responses = {{200, Resp("chart XML", T("string"), "application/xml")}, {404, Resp("unknown chart", errors)}},
       .handler = [](RouteCall& c) { LibraryXml(c); }},
      {.method = "GET", .pattern = "/api/v1/library/{id}/drawing", .summary = "One chart's drawing data",
       .responses = {{200, Resp("drawing (docs/operator-ui.md)", T("object"))}, {404, Resp("unknown chart", errors)}},
       .handler = [](RouteCall& c) { LibraryDrawing(c); }},
      {.method = "GET", .pattern = "/api/v1/runs", .summary = "Every run, oldest first",
       .responses = {{200, Resp("runs", Obj({{"runs", Array(Ref("Run"))}}))}}, .handler = [](RouteCall& c) { Runs(c); }},
      {.method = "POST", .pattern = "/api/v1/runs",
       .summary = "Starts a chart of the library (one grade change per plant unit at a time)",
       .permission = "run.start",
       .body = Obj({{"chart", T("string")}, {"mode", Enum({"auto", "semi", "manual"})}, {"start", T("boolean")},
                    {"user", audit_user}, {"reason", T("string")}},
                   {"chart"}),
       .responses = {{201, Resp("created", Ref("Run"))}, {400, Resp("bad body", errors)},
                     {404, Resp("unknown chart", errors)},
                     {409, Resp("a grade change is running, or the plant is not at the chart's from-grade "
                                "(from_grade, current_grade)",
                                errors)}},
       .handler = [](RouteCall& c) { StartRun(c); }},
      {.method = "GET", .pattern = "/api/v1/runs/{id}", .summary = "A run's state with the commands valid now",
       .responses = {{200, Resp("run", Ref("Run"))}, {404, Resp("unknown run", errors)}},
       .handler = [](RouteCall& c) { Run(c); }},
      {.method = "POST", .pattern = "/api/v1/runs/{id}/commands", .summary = "An operator command (docs/commands.md)",
       .permission = "command", .access = Access::kHandler, .body = Ref("Command"),
       .responses = {{200, Resp("accepted", Obj({{"status", Enum({"accepted"})}, {"run", Ref("Run")}}))},
                     {400, Resp("malformed command", errors)}, {404, Resp("unknown run", errors)},
                     {409, Resp("not valid now: the state and the valid commands", Ref("Refusal"))}},
       .handler = [](RouteCall& c) { Command(c); }},
      {.method = "POST", .pattern = "/api/v1/runs/{id}/preview",
       .summary = "What-if of a manual action (fire or step): the plant model forecast with it and without it",
       .permission = "run.preview", .body = Ref("Command"),
       .responses = {{200, Resp("the forecasts", Ref("WhatIf"))},
                     {400, Resp("not a fire or step command", errors)}, {404, Resp("unknown run", errors)},
                     {409, Resp("the action would be refused now, or a what-if is being computed", errors)}},
       .handler = [](RouteCall& c) { Preview(c); }},
      {.method = "GET", .pattern = "/api/v1/runs/{id}/events", .summary = "A run's events after a sequence number",
       .query = events_query,
       .responses = {{200, Resp("events", Ref("Events"))}, {404, Resp("unknown run", errors)}},
       .handler = [](RouteCall& c) { RunEvents(c); }},
      {.method = "GET", .pattern = "/api/v1/runs/{id}/trend",
       .summary = "A run's trend (columnar) and predicted trajectories", .query = trend_query,
       .responses = {{200, Resp("trend", Ref("Trend"))}, {404, Resp("unknown run", errors)}},
       .handler = [](RouteCall& c) { RunTrend(c); }},
      {.method = "GET", .pattern = "/api/v1/events", .summary = "Every event after a sequence number",
       .query = events_query, .responses = {{200, Resp("events", Ref("Events"))}},
       .handler = [](RouteCall& c) { Events(c); }},
      {.method = "GET", .pattern = "/api/v1/trend", .summary = "The plant's trend (columnar)", .query = trend_query,
       .responses = {{200, Resp("trend", Ref("Trend"))}}, .handler = [](RouteCall& c) { Trend(c); }},
      {.method = "GET", .pattern = "/api/v1/alarms", .summary = "The alarm list (ISA-18.2 states)",
       .responses = {{200, Resp("alarms", Obj({{"alarms", Array(Ref("Alarm"))}}))}},
       .handler = [](RouteCall& c) { Alarms(c); }},
      {.method = "POST", .pattern = "/api/v1/alarms/{id}/acknowledge", .summary = "Acknowledges an alarm",
       .permission = "alarm.acknowledge", .body = Obj({{"user", audit_user}, {"reason", T("string")}}),
       .body_required = false,
       .responses = {{200, Resp("acknowledged", Ref("Alarm"))}, {404, Resp("unknown alarm", errors)},
                     {409, Resp("not valid in its state", errors)}},
       .handler = [](RouteCall& c) { AlarmAction(c); }},
      {.method = "POST", .pattern = "/api/v1/alarms/{id}/shelve", .summary = "Shelves an alarm for a while",
       .permission = "alarm.shelve",
       .body = Obj({{"duration", T("number")}, {"user", audit_user}, {"reason", T("string")}}),
       .body_required = false,
       .responses = {{200, Resp("shelved", Ref("Alarm"))}, {404, Resp("unknown alarm", errors)},
                     {409, Resp("already shelved", errors)}},
       .handler = [](RouteCall& c) { AlarmAction(c); }},
      {.method = "POST", .pattern = "/api/v1/alarms/{id}/unshelve", .summary = "Returns a shelved alarm to the list",
       .permission = "alarm.unshelve", .body = Obj({{"user", audit_user}, {"reason", T("string")}}),
       .body_required = false,
       .responses = {{200, Resp("unshelved", Ref("Alarm"))}, {404, Resp("unknown alarm", errors)},
                     {409, Resp("not shelved", errors)}},
       .handler = [](RouteCall& c) { AlarmAction(c); }},
      {.method = "GET", .pattern = "/api/v1/ws", .summary = "WebSocket push: a snapshot, then updates with a monotonic seq",
       .query = {{"since", T("integer")}},
       .responses = {{101, Resp("switching protocols")}, {401, Resp("no or bad credentials", errors)},
                     {403, Resp("cross-origin handshake", errors)}, {426, Resp("not an upgrade request", errors)}},
       .handler = [](RouteCall& c) { WebSocket(c); }},
      {.method = "GET", .pattern = "/api/v1/session",
       .summary = "Who is asking: user, role, CSRF token, what the role may do",
       .responses = {{200, Resp("the caller", Ref("Session"))}}, .handler = [](RouteCall& c) { Session(c); }},
      {.method = "POST", .pattern = "/api/v1/session", .summary = "Logs in: sets the session cookie",
       .permission = "session.login", .access = Access::kAnyone,
       .body = Obj({{"user", T("string")}, {"password", T("string")}}, {"user", "password"}),
       .responses = {{200, Resp("logged in", Ref("Login"))}, {401, Resp("wrong user name or password", errors)},
                     {429, Resp("too many failed logins: Retry-After", errors)}},
       .handler = [](RouteCall& c) { Login(c); }},
      {.method = "DELETE", .pattern = "/api/v1/session", .summary = "Logs out: ends the session",
       .permission = "session.logout", .responses = {{200, Resp("logged out", T("object"))}},
       .handler = [](RouteCall& c) { Logout(c); }},
      {.method = "GET", .pattern = "/api/v1/users", .summary = "Users and their roles (admin)", .permission = "user.list",
       .responses = {{200, Resp("users", Obj({{"users", Array(Ref("User"))}}))}},
       .handler = [](RouteCall& c) { ListUsers(c); }},
      {.method = "POST", .pattern = "/api/v1/users", .summary = "Adds a user (admin; the admin's password re-entered)",
       .permission = "user.add",
       .body = Obj({{"name", T("string")}, {"role", Ref("Role")}, {"new_password", T("string")}, {"password", T("string")}},
                   {"name", "role", "new_password", "password"}),
       .responses = {{201, Resp("added", Ref("User"))}, {403, Resp("not admin, or wrong password", errors)},
                     {409, Resp("exists already", errors)}},
       .handler = [](RouteCall& c) { ChangeUser(c); }},
      {.method = "PUT", .pattern = "/api/v1/users/{name}",
       .summary = "Changes a user's role, state or password (admin; the admin's password re-entered)",
       .permission = "user.change",
       .body = Obj({{"role", Ref("Role")}, {"disabled", T("boolean")}, {"new_password", T("string")},
                    {"password", T("string")}},
                   {"password"}),
       .responses = {{200, Resp("changed", Ref("User"))}, {403, Resp("not admin, or wrong password", errors)},
                     {404, Resp("no such user", errors)}, {409, Resp("the last enabled admin", errors)}},
       .handler = [](RouteCall& c) { ChangeUser(c); }},
      {.method = "GET", .pattern = "/api/v1/keys", .summary = "API keys (admin)", .permission = "key.list",
       .responses = {{200, Resp("keys", Obj({{"keys", Array(Ref("ApiKey"))}}))}},
       .handler = [](RouteCall& c) { ListKeys(c); }},
      {.method = "POST", .pattern = "/api/v1/keys", .summary = "Creates an API key (admin); the key is shown once",
       .permission = "key.add", .body = Obj({{"name", T("string")}, {"role", Ref("Role")}}, {"name", "role"}),
       .responses = {{201, Resp("created", Ref("ApiKey"))}, {403, Resp("not admin", errors)}},
       .handler = [](RouteCall& c) { AddKey(c); }},
      {.method = "DELETE", .pattern = "/api/v1/keys/{id}", .summary = "Revokes an API key (admin)",
       .permission = "key.revoke",
       .responses = {{200, Resp("revoked", Ref("ApiKey"))}, {404, Resp("no such key", errors)}},
       .handler = [](RouteCall& c) { RevokeKey(c); }},
  };
}

const std::vector<Route>& Api::Routes() {
  static const std::vector<Route> routes = [] {
    std::vector<Route> all = ApiRoutes::Table();
    for (const auto& r : RecordRoutes()) all.push_back(r);
    return all;
  }();
  return routes;
}

// ---- WebSocket messages -------------------------------------------------------------------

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
  for (const auto& r : s.runs) runs.push_back(PushRunJson(*r));
  j["runs"] = runs;
  j["alarms"] = AlarmsJson(*s.alarms);
  std::uint64_t last = 0;
  const std::uint64_t from = since ? *since : (s.event_seq > 100 ? s.event_seq - 100 : 0);
  auto ev = host_->EventsSince(from, 10000, "", &last);
  Json a = Json::array();
  for (auto& e : ev)
    if (e["seq"].get<std::uint64_t>() <= s.event_seq) a.push_back(std::move(e));
  j["events"] = a;
  j["current_grade"] = GradeJson(s.current_grade);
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
    if (i >= prev.runs.size() || prev.runs[i] != s.runs[i]) runs.push_back(PushRunJson(*s.runs[i]));
  j["runs"] = runs;
  if (prev.alarms != s.alarms) j["alarms"] = AlarmsJson(*s.alarms);
  Json a = Json::array();
  if (s.event_seq > prev.event_seq) {
    std::uint64_t last = 0;
    for (auto& e : host_->EventsSince(prev.event_seq, 10000, "", &last))
      if (e["seq"].get<std::uint64_t>() <= s.event_seq) a.push_back(std::move(e));
  }
  j["events"] = a;
  if (prev.current_grade != s.current_grade) j["current_grade"] = GradeJson(s.current_grade);
  if (prev.plant_error != s.plant_error) j["plant_error"] = s.plant_error;
  j["loop"] = LoopStats(s, *host_);
  return Dump(j);
}

}  // namespace gradeflow::web

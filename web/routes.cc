#include "web/routes.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>

#include "web/api.h"
#include "web/http_util.h"

namespace gradeflow::web {

// ---- the query ----------------------------------------------------------------------------

bool Query::Parse(const std::string& target, const std::vector<QueryParam>& accepted, HttpResponse* err) {
  const auto qm = target.find('?');
  if (qm == std::string::npos) return true;
  std::string_view qs(target);
  qs.remove_prefix(qm + 1);
  while (!qs.empty()) {
    const auto amp = qs.find('&');
    const std::string_view kv = qs.substr(0, amp);
    const auto eq = kv.find('=');
    bool ok = true;
    const std::string k = Decode(kv.substr(0, eq), &ok);
    const std::string v = eq == std::string_view::npos ? "" : Decode(kv.substr(eq + 1), &ok);
    if (!ok) {
      *err = Api::Error(400, "bad percent-encoding or invalid UTF-8 in the query");
      return false;
    }
    if (!k.empty()) {
      const bool known = std::any_of(accepted.begin(), accepted.end(), [&](const QueryParam& p) { return p.name == k; });
      if (!known) {
        std::string list;
        for (const auto& a : accepted) list += (list.empty() ? "" : ", ") + a.name;
        *err = Api::Error(400, "unknown query parameter '" + Echo(k) + "' (accepted: " + (list.empty() ? "none" : list) + ")", k);
        return false;
      }
      values_[k] = v;
    }
    if (amp == std::string_view::npos) break;
    qs.remove_prefix(amp + 1);
  }
  return true;
}

std::string Query::String(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? "" : it->second;
}

bool Query::Unsigned(const std::string& name, std::uint64_t* out, HttpResponse* err) const {
  auto it = values_.find(name);
  if (it == values_.end()) return true;
  const std::string& s = it->second;
  std::uint64_t v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    *err = Api::Error(400, "query parameter '" + Echo(name) + "': expected a non-negative integer, got '" + Echo(s) + "'", name);
    return false;
  }
  *out = v;
  return true;
}

bool Query::Integer(const std::string& name, std::int64_t min, std::int64_t* out, HttpResponse* err) const {
  auto it = values_.find(name);
  if (it == values_.end()) return true;
  const std::string& s = it->second;
  std::int64_t v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || v < min) {
    *err = Api::Error(400, "query parameter '" + name + "': expected an integer of at least " + std::to_string(min) +
                               ", got '" + Echo(s) + "'",
                      name);
    return false;
  }
  *out = v;
  return true;
}

bool Query::Number(const std::string& name, double* out, HttpResponse* err) const {
  std::optional<double> v;
  if (!Number(name, &v, err)) return false;
  if (v) *out = *v;
  return true;
}

bool Query::Number(const std::string& name, std::optional<double>* out, HttpResponse* err) const {
  auto it = values_.find(name);
  if (it == values_.end()) return true;
  const std::string& s = it->second;
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
    *err = Api::Error(400, "query parameter '" + Echo(name) + "': expected a number, got '" + Echo(s) + "'", name);
    return false;
  }
  *out = v;
  return true;
}

bool Query::Limit(std::size_t def, std::size_t cap, std::size_t* out, HttpResponse* err) const {
  std::int64_t v = static_cast<std::int64_t>(def);
  if (!Integer("limit", 1, &v, err)) return false;
  *out = std::min<std::size_t>(static_cast<std::size_t>(v), cap);
  return true;
}

bool Query::OneOf(const std::string& name, std::initializer_list<const char*> allowed, std::string* out,
                  HttpResponse* err) const {
  auto it = values_.find(name);
  if (it == values_.end()) return true;
  std::string list;
  for (const char* a : allowed) {
    if (it->second == a) {
      *out = it->second;
      return true;
    }
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  *err = Api::Error(400, "query parameter '" + name + "': expected one of " + list + ", got '" + Echo(it->second) + "'", name);
  return false;
}

// ---- calls and matching -------------------------------------------------------------------

void RouteCall::Answer(HttpResponse r) {
  r.headers.push_back({"Cache-Control", "no-store"});
  done(std::move(r));
}

const Route* MatchRoute(const std::vector<Route>& routes, const std::string& method,
                        const std::vector<std::string>& segments, std::map<std::string, std::string>* params,
                        std::vector<std::string>* allowed) {
  const Route* best = nullptr;
  std::size_t best_params = 0;
  for (const auto& r : routes) {
    const auto ps = Split(r.pattern);
    if (ps.size() != segments.size()) continue;
    std::map<std::string, std::string> p;
    bool match = true;
    for (std::size_t i = 0; i < ps.size() && match; ++i) {
      if (ps[i].front() == '{') p[ps[i].substr(1, ps[i].size() - 2)] = segments[i];
      else match = ps[i] == segments[i];
    }
    if (!match) continue;
    if (r.method == method || (method == "HEAD" && r.method == "GET")) {
      // A literal segment beats a parameter: /library/approvals before /library/{id}.
      if (!best || p.size() < best_params) {
        best = &r;
        best_params = p.size();
        *params = std::move(p);
      }
    } else if (std::find(allowed->begin(), allowed->end(), r.method) == allowed->end()) {
      allowed->push_back(r.method);
    }
  }
  return best;
}

bool RouteAllowed(const Route& route, const Principal& who, HttpResponse* err) {
  const Permission& p = PermissionFor(route.permission);
  if (Allowed(p, who)) return true;
  *err = Api::Error(403, RoleRefusal(p, who));
  return false;
}

// ---- OpenAPI helpers ----------------------------------------------------------------------

namespace schema {

Json Ref(const std::string& name) { return Json{{"$ref", "#/components/schemas/" + name}}; }
Json T(const char* type) { return Json{{"type", type}}; }
Json Nullable(const char* type) { return Json{{"type", type}, {"nullable", true}}; }
Json Enum(std::vector<std::string> values) { return Json{{"type", "string"}, {"enum", values}}; }
Json Array(const Json& items) { return Json{{"type", "array"}, {"items", items}}; }

Json Obj(std::initializer_list<std::pair<const char*, Json>> props, std::vector<std::string> required, bool closed) {
  Json p = Json::object();
  for (const auto& [k, v] : props) p[k] = v;
  Json j{{"type", "object"}, {"properties", p}};
  if (!required.empty()) j["required"] = required;
  if (closed) j["additionalProperties"] = false;
  return j;
}

Json Resp(const std::string& description, const Json& body, const char* type) {
  Json r{{"description", description}};
  if (!body.is_null()) r["content"] = {{type, {{"schema", body}}}};
  return r;
}

}  // namespace schema

}  // namespace gradeflow::web

// The OpenAPI 3 description of the REST API (docs/api.md), derived from the route table
// (web/routes.h): each route's path and method, summary, parameters, body and answers. The
// schemas the routes refer to are written here. tests/web checks that its paths and methods are
// exactly the routes the server serves and that every route answers.

#include <string>
#include <vector>

#include "web/api.h"
#include "web/routes.h"

namespace gradeflow::web {

namespace {

using namespace schema;

/// The path item of one route of the table.
Json Operation(const Route& route) {
  const Json errors = Ref("Error");
  Json o;
  o["summary"] = route.summary;
  o["operationId"] = route.method + " " + route.pattern;
  Json params = Json::array();
  for (std::size_t i = route.pattern.find('{'); i != std::string::npos; i = route.pattern.find('{', i + 1)) {
    const std::string name = route.pattern.substr(i + 1, route.pattern.find('}', i) - i - 1);
    params.push_back({{"name", name}, {"in", "path"}, {"required", true}, {"schema", T("string")}});
  }
  for (const auto& qp : route.query)
    params.push_back({{"name", qp.name}, {"in", "query"}, {"required", false}, {"schema", qp.schema}});
  if (!params.empty()) o["parameters"] = params;
  if (!route.body.is_null())
    o["requestBody"] = {{"required", route.body_required}, {"content", {{"application/json", {{"schema", route.body}}}}}};
  Json rs = Json::object();
  for (const auto& [code, r] : route.responses) rs[std::to_string(code)] = r;
  rs["429"] = Resp("rate limit", errors);
  if (!route.body.is_null()) {
    rs["413"] = Resp("body too large", errors);
    rs["415"] = Resp("not JSON", errors);
    if (!rs.contains("503")) rs["503"] = Resp("command queue full", errors);
    if (!rs.contains("400")) rs["400"] = Resp("bad body", errors);
  }
  // Access control (docs/security.md): every operation but those open to anyone (logging in,
  // this description) needs a session cookie or an API key.
  rs["401"] = Resp("no or bad credentials (with access control on)", errors);
  if (!rs.contains("403")) rs["403"] = Resp("the role may not do this, or a CSRF token is missing", errors);
  o["responses"] = rs;
  if (route.access == Access::kAnyone) o["security"] = Json::array();
  return o;
}

}  // namespace

const Json& OpenApi() {
  static const Json doc = [] {
    Json paths = Json::object();
    for (const auto& route : Api::Routes()) {
      std::string m = route.method;
      for (auto& c : m) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      paths[route.pattern][m] = Operation(route);
    }
    Json schemas;
    schemas["Role"] = Enum({"viewer", "operator", "engineer", "admin"});
    schemas["Session"] = Obj({{"access_control", T("boolean")}, {"user", T("string")}, {"role", Ref("Role")},
                              {"via", Enum({"session", "api-key", "open"})}, {"csrf", T("string")},
                              {"expires", T("number")}, {"idle_timeout", T("number")}, {"permissions", T("object")}},
                             {"access_control", "user", "role", "via"}, false);
    schemas["Login"] = Obj({{"user", T("string")}, {"role", Ref("Role")}, {"csrf", T("string")}, {"expires", T("number")}},
                           {"user", "role", "csrf", "expires"}, false);
    schemas["User"] = Obj({{"name", T("string")}, {"role", Ref("Role")}, {"created", T("number")}, {"disabled", T("boolean")}},
                          {"name", "role"}, false);
    schemas["ApiKey"] = Obj({{"id", T("string")}, {"name", T("string")}, {"role", Ref("Role")}, {"created", T("number")},
                             {"revoked", T("boolean")}, {"key", T("string")}}, {"id", "name", "role"}, false);
    schemas["Error"] = Obj({{"status", T("integer")}, {"error", T("string")}, {"field", T("string")}},
                           {"status", "error"}, false);
    schemas["Refusal"] = Obj({{"status", T("integer")}, {"error", T("string")}, {"run_state", T("string")},
                              {"valid_commands", Array(T("string"))}, {"needs_confirmation", T("boolean")},
                              {"preview", Array(T("object"))}},
                             {"status", "error", "run_state", "valid_commands"}, false);
    schemas["Tag"] = Obj({{"name", T("string")}, {"type", Enum({"real", "int", "bool"})}, {"unit", T("string")},
                          {"description", T("string")}, {"min", Nullable("number")}, {"max", Nullable("number")},
                          {"value", T("number")}, {"timestamp", T("number")},
                          {"quality", Enum({"good", "bad", "stale"})}, {"writer", T("string")},
                          {"owner", T("string")}, {"writable", T("boolean")}, {"role", T("string")}},
                         {"name", "value", "quality"}, false);
    schemas["Loop"] = Obj({{"name", T("string")}, {"mode", Enum({"auto", "manual"})}, {"sp", T("number")},
                           {"pv", T("number")}, {"ff", T("number")}, {"out", T("number")}, {"alarm", T("boolean")}},
                          {"name", "mode", "sp", "pv", "out"}, false);
    schemas["Plant"] = Obj({{"plant", T("string")}, {"config", T("string")}, {"dcs", T("string")},
                            {"time", T("number")}, {"loop", T("object")}}, {"plant"}, false);
    schemas["ChartInfo"] = Obj({{"id", T("string")}, {"name", T("string")}, {"file", T("string")},
                                {"from", Nullable("string")}, {"to", Nullable("string")},
                                {"parameterization", Nullable("string")}, {"cost", Nullable("number")},
                                {"horizon", Nullable("number")}, {"made", Nullable("string")},
                                {"metadata", T("object")}}, {"id", "name"}, false);
    schemas["Run"] = Obj({{"id", T("string")}, {"chart", T("string")}, {"name", T("string")},
                          {"run_state", Enum({"idle", "running", "held", "complete", "stopped", "aborted"})},
                          {"mode", Enum({"auto", "semi", "manual"})}, {"started", T("number")},
                          {"ended", Nullable("number")}, {"change_started", Nullable("number")},
                          {"held", T("number")}, {"waited", T("number")},
                          {"active_steps", Array(T("object"))},
                          {"requests", Array(T("object"))}, {"alarms", Array(T("object"))},
                          {"suggestions", Array(T("object"))}, {"valid_commands", Array(T("string"))},
                          {"predicted", Array(T("object"))},
                          {"waiting_on", Array(Obj({{"transition", T("string")}, {"value", T("boolean")},
                                                    {"parts", Array(Obj({{"source", T("string")},
                                                                         {"value", Nullable("boolean")}},
                                                                        {"source", "value"}, false))}},
                                                   {"transition", "value", "parts"}, false))},
                          {"breakpoints", Obj({{"steps", Array(T("string"))}, {"transitions", Array(T("string"))}},
                                              {"steps", "transitions"}, false)},
                          {"paused", Nullable("object")},
                          {"advance", T("integer")},
                          {"last_scan", Nullable("object")}},
                         {"id", "chart", "run_state", "mode", "valid_commands"}, false);
    schemas["Command"] = Obj(
        {{"cmd", Enum({"start", "hold", "resume", "stop", "abort", "reset", "acknowledge", "fire", "step", "mode", "set", "break", "advance"})},
         {"request", T("integer")}, {"alarm", T("integer")}, {"transition", T("string")}, {"step", T("string")},
         {"on", T("boolean")}, {"mode", Enum({"auto", "semi", "manual"})}, {"macro", T("string")},
         {"clear", T("boolean")}, {"confirm", T("boolean")}, {"tag", T("string")}, {"value", T("number")},
         {"takeover", T("boolean")}, {"scans", T("integer")}, {"user", T("string")}, {"reason", T("string")}},
        {"cmd"});
    schemas["WhatIf"] = Obj({{"with", Array(T("object"))}, {"without", Array(T("object"))}, {"end", T("number")},
                             {"ms", T("number")}},
                            {"with", "without"}, false);
    schemas["Events"] = Obj({{"events", Array(T("object"))}, {"last", T("integer")}}, {"events", "last"});
    schemas["Trend"] = Obj({{"t", Array(T("number"))}, {"series", T("object")}, {"start", Nullable("number")},
                            {"end", Nullable("number")}, {"predicted", Array(T("object"))}}, {"t", "series"}, false);
    schemas["Alarm"] = Obj({{"id", T("integer")},
                            {"kind", Enum({"supervision", "overflow", "bad-quality", "deviation", "loop"})},
                            {"source", T("string")}, {"priority", T("string")}, {"message", T("string")},
                            {"state", Enum({"unack", "ack", "rtn-unack", "shelved", "normal"})},
                            {"active", T("boolean")}, {"raised", T("number")}},
                           {"id", "kind", "state"}, false);
    schemas["Snapshot"] = Obj({{"type", Enum({"snapshot", "update"})}, {"seq", T("integer")},
                               {"event_seq", T("integer")}, {"time", T("number")}, {"tags", T("object")},
                               {"runs", Array(Ref("Run"))}, {"alarms", Array(Ref("Alarm"))},
                               {"events", Array(T("object"))}},
                              {"type", "seq"}, false);
    Json d;
    d["openapi"] = "3.0.3";
    d["info"] = {{"title", "gradeflow REST API"},
                 {"version", "1"},
                 {"description", "Supervise and drive grade changes: plant and DCS tags, loops, the "
                                 "grade-change library, runs with their commands, events and trends, "
                                 "alarms. See docs/api.md."}};
    d["paths"] = paths;
    d["components"] = {{"schemas", schemas},
                       {"securitySchemes",
                        {{"session", {{"type", "apiKey"}, {"in", "cookie"}, {"name", "gradeflow_session"}}},
                         {"apiKey", {{"type", "http"}, {"scheme", "bearer"}}}}}};
    d["security"] = Json::array({Json{{"session", Json::array()}}, Json{{"apiKey", Json::array()}}});
    return d;
  }();
  return doc;
}

}  // namespace gradeflow::web

// The OpenAPI 3 description of the REST API (docs/api.md). tests/web checks that its paths
// and methods are exactly the routes the server serves (Api::Routes()).

#include <string>
#include <vector>

#include "web/api.h"
#include "web/records_api.h"

namespace gradeflow::web {

namespace {

Json Ref(const std::string& name) { return Json{{"$ref", "#/components/schemas/" + name}}; }

Json Content(const Json& schema) { return Json{{"application/json", {{"schema", schema}}}}; }

Json Resp(const std::string& description, const Json& schema = nullptr) {
  Json r{{"description", description}};
  if (!schema.is_null()) r["content"] = Content(schema);
  return r;
}

Json Obj(std::initializer_list<std::pair<const char*, Json>> props,
         std::vector<std::string> required = {}, bool closed = true) {
  Json p = Json::object();
  for (const auto& [k, v] : props) p[k] = v;
  Json j{{"type", "object"}, {"properties", p}};
  if (!required.empty()) j["required"] = required;
  if (closed) j["additionalProperties"] = false;
  return j;
}

Json T(const char* type) { return Json{{"type", type}}; }
Json Nullable(const char* type) { return Json{{"type", type}, {"nullable", true}}; }
Json Enum(std::vector<std::string> values) { return Json{{"type", "string"}, {"enum", values}}; }
Json Array(const Json& items) { return Json{{"type", "array"}, {"items", items}}; }

struct Op {
  std::string method, path, summary;
  Json body = nullptr;        // request body schema
  std::vector<std::pair<int, Json>> responses;
  std::vector<std::string> query;  // query parameters
};

}  // namespace

const Json& OpenApi() {
  static const Json doc = [] {
    Json errors = Ref("Error");
    const Json audit_user = T("string");
    std::vector<Op> ops = {
        {"GET", "/api/v1", "The API's index: its routes", nullptr, {{200, Resp("index", T("object"))}}, {}},
        {"GET", "/api/v1/openapi.json", "This description", nullptr, {{200, Resp("OpenAPI 3 document", T("object"))}}, {}},
        {"GET", "/api/v1/plant", "The plant, its DCS and the control loop's timing", nullptr,
         {{200, Resp("plant", Ref("Plant"))}}, {}},
        {"GET", "/api/v1/snapshot", "The full state, as the first WebSocket message", nullptr,
         {{200, Resp("snapshot", Ref("Snapshot"))}}, {}},
        {"POST", "/api/v1/stats/reset", "Resets the control loop's lateness statistics", Obj({}),
         {{200, Resp("reset", T("object"))}}, {}},
        {"GET", "/api/v1/tags", "Every tag with its value", nullptr,
         {{200, Resp("tags", Obj({{"time", T("number")}, {"tags", Array(Ref("Tag"))}}))}}, {}},
        {"GET", "/api/v1/tags/{name}", "One tag", nullptr, {{200, Resp("tag", Ref("Tag"))}, {404, Resp("unknown tag", errors)}}, {}},
        {"PUT", "/api/v1/tags/{name}", "Writes a tag (within its limits, honouring chart ownership)",
         Obj({{"value", Json{{"oneOf", Json::array({T("number"), T("boolean")})}}}, {"takeover", T("boolean")},
              {"user", audit_user}, {"reason", T("string")}}, {"value"}),
         {{200, Resp("written", Ref("Tag"))}, {400, Resp("bad value", errors)}, {403, Resp("read-only tag", errors)},
          {404, Resp("unknown tag", errors)}, {409, Resp("owned by a running chart", errors)}}, {}},
        {"GET", "/api/v1/loops", "The DCS loops", nullptr,
         {{200, Resp("loops", Obj({{"time", T("number")}, {"loops", Array(Ref("Loop"))}}))}}, {}},
        {"GET", "/api/v1/loops/{name}", "One DCS loop", nullptr, {{200, Resp("loop", Ref("Loop"))}, {404, Resp("unknown loop", errors)}}, {}},
        {"PUT", "/api/v1/loops/{name}", "Sets a loop's mode, setpoint, feedforward or manual output",
         Obj({{"mode", Enum({"auto", "manual"})}, {"sp", T("number")}, {"ff", T("number")}, {"out", T("number")},
              {"takeover", T("boolean")}, {"user", audit_user}, {"reason", T("string")}}),
         {{200, Resp("written", Ref("Loop"))}, {400, Resp("bad value", errors)}, {403, Resp("locked tag", errors)},
          {404, Resp("unknown loop", errors)}, {409, Resp("owned by a running chart", errors)}}, {}},
        {"GET", "/api/v1/grades", "The plant's grades (stationary points)", nullptr,
         {{200, Resp("grades", Obj({{"grades", Array(T("object"))}, {"current", Nullable("string")}}))}}, {}},
        {"GET", "/api/v1/library", "The grade-change library", nullptr,
         {{200, Resp("charts", Obj({{"charts", Array(Ref("ChartInfo"))}}))}}, {}},
        {"GET", "/api/v1/library/{id}", "One chart's metadata", nullptr,
         {{200, Resp("chart", Ref("ChartInfo"))}, {404, Resp("unknown chart", errors)}}, {}},
        {"GET", "/api/v1/library/{id}/xml", "One chart's XML", nullptr,
         {{200, Json{{"description", "chart XML"}, {"content", {{"application/xml", {{"schema", T("string")}}}}}}},
          {404, Resp("unknown chart", errors)}}, {}},
        {"GET", "/api/v1/library/{id}/drawing", "One chart's drawing data", nullptr,
         {{200, Resp("drawing (docs/operator-ui.md)", T("object"))}, {404, Resp("unknown chart", errors)}}, {}},
        {"GET", "/api/v1/runs", "Every run, oldest first", nullptr,
         {{200, Resp("runs", Obj({{"runs", Array(Ref("Run"))}}))}}, {}},
        {"POST", "/api/v1/runs", "Starts a chart of the library (one grade change per plant unit at a time)",
         Obj({{"chart", T("string")}, {"mode", Enum({"auto", "semi", "manual"})}, {"start", T("boolean")},
              {"user", audit_user}, {"reason", T("string")}}, {"chart"}),
         {{201, Resp("created", Ref("Run"))}, {400, Resp("bad body", errors)}, {404, Resp("unknown chart", errors)},
          {409, Resp("a grade change is running, or the plant is not at the chart's from-grade "
                     "(from_grade, current_grade)", errors)}}, {}},
        {"GET", "/api/v1/runs/{id}", "A run's state with the commands valid now", nullptr,
         {{200, Resp("run", Ref("Run"))}, {404, Resp("unknown run", errors)}}, {}},
        {"POST", "/api/v1/runs/{id}/commands", "An operator command (docs/commands.md)", Ref("Command"),
         {{200, Resp("accepted", Obj({{"status", Enum({"accepted"})}, {"run", Ref("Run")}}))},
          {400, Resp("malformed command", errors)}, {404, Resp("unknown run", errors)},
          {409, Resp("not valid now: the state and the valid commands", Ref("Refusal"))}}, {}},
        {"GET", "/api/v1/runs/{id}/events", "A run's events after a sequence number", nullptr,
         {{200, Resp("events", Ref("Events"))}, {404, Resp("unknown run", errors)}}, {"since", "limit"}},
        {"GET", "/api/v1/runs/{id}/trend", "A run's trend (columnar) and predicted trajectories", nullptr,
         {{200, Resp("trend", Ref("Trend"))}, {404, Resp("unknown run", errors)}}, {"since", "until"}},
        {"GET", "/api/v1/events", "Every event after a sequence number", nullptr,
         {{200, Resp("events", Ref("Events"))}}, {"since", "limit"}},
        {"GET", "/api/v1/trend", "The plant's trend (columnar)", nullptr, {{200, Resp("trend", Ref("Trend"))}}, {"since", "until"}},
        {"GET", "/api/v1/alarms", "The alarm list (ISA-18.2 states)", nullptr,
         {{200, Resp("alarms", Obj({{"alarms", Array(Ref("Alarm"))}}))}}, {}},
        {"POST", "/api/v1/alarms/{id}/acknowledge", "Acknowledges an alarm",
         Obj({{"user", audit_user}, {"reason", T("string")}}),
         {{200, Resp("acknowledged", Ref("Alarm"))}, {404, Resp("unknown alarm", errors)}, {409, Resp("not valid in its state", errors)}}, {}},
        {"POST", "/api/v1/alarms/{id}/shelve", "Shelves an alarm for a while",
         Obj({{"duration", T("number")}, {"user", audit_user}, {"reason", T("string")}}),
         {{200, Resp("shelved", Ref("Alarm"))}, {404, Resp("unknown alarm", errors)}, {409, Resp("already shelved", errors)}}, {}},
        {"POST", "/api/v1/alarms/{id}/unshelve", "Returns a shelved alarm to the list",
         Obj({{"user", audit_user}, {"reason", T("string")}}),
         {{200, Resp("unshelved", Ref("Alarm"))}, {404, Resp("unknown alarm", errors)}, {409, Resp("not shelved", errors)}}, {}},
        {"GET", "/api/v1/ws", "WebSocket push: a snapshot, then updates with a monotonic seq", nullptr,
         {{101, Resp("switching protocols")}, {401, Resp("no or bad credentials", errors)},
          {403, Resp("cross-origin handshake", errors)}, {426, Resp("not an upgrade request", errors)}}, {"since"}},
        {"GET", "/api/v1/session", "Who is asking: user, role, CSRF token, what the role may do", nullptr,
         {{200, Resp("the caller", Ref("Session"))}}, {}},
        {"POST", "/api/v1/session", "Logs in: sets the session cookie",
         Obj({{"user", T("string")}, {"password", T("string")}}, {"user", "password"}),
         {{200, Resp("logged in", Ref("Login"))}, {401, Resp("wrong user name or password", errors)},
          {429, Resp("too many failed logins: Retry-After", errors)}}, {}},
        {"DELETE", "/api/v1/session", "Logs out: ends the session", nullptr,
         {{200, Resp("logged out", T("object"))}}, {}},
        {"GET", "/api/v1/users", "Users and their roles (admin)", nullptr,
         {{200, Resp("users", Obj({{"users", Array(Ref("User"))}}))}}, {}},
        {"POST", "/api/v1/users", "Adds a user (admin; the admin's password re-entered)",
         Obj({{"name", T("string")}, {"role", Ref("Role")}, {"new_password", T("string")}, {"password", T("string")}},
             {"name", "role", "new_password", "password"}),
         {{201, Resp("added", Ref("User"))}, {403, Resp("not admin, or wrong password", errors)},
          {409, Resp("exists already", errors)}}, {}},
        {"PUT", "/api/v1/users/{name}", "Changes a user's role, state or password (admin; the admin's password re-entered)",
         Obj({{"role", Ref("Role")}, {"disabled", T("boolean")}, {"new_password", T("string")}, {"password", T("string")}},
             {"password"}),
         {{200, Resp("changed", Ref("User"))}, {403, Resp("not admin, or wrong password", errors)},
          {404, Resp("no such user", errors)}, {409, Resp("the last enabled admin", errors)}}, {}},
        {"GET", "/api/v1/keys", "API keys (admin)", nullptr,
         {{200, Resp("keys", Obj({{"keys", Array(Ref("ApiKey"))}}))}}, {}},
        {"POST", "/api/v1/keys", "Creates an API key (admin); the key is shown once",
         Obj({{"name", T("string")}, {"role", Ref("Role")}}, {"name", "role"}),
         {{201, Resp("created", Ref("ApiKey"))}, {403, Resp("not admin", errors)}}, {}},
        {"DELETE", "/api/v1/keys/{id}", "Revokes an API key (admin)", nullptr,
         {{200, Resp("revoked", Ref("ApiKey"))}, {404, Resp("no such key", errors)}}, {}},
    };
    Json paths = Json::object();
    for (const auto& op : ops) {
      Json o;
      o["summary"] = op.summary;
      o["operationId"] = op.method + " " + op.path;
      Json params = Json::array();
      for (std::size_t i = op.path.find('{'); i != std::string::npos; i = op.path.find('{', i + 1)) {
        const std::string name = op.path.substr(i + 1, op.path.find('}', i) - i - 1);
        params.push_back({{"name", name}, {"in", "path"}, {"required", true}, {"schema", T("string")}});
      }
      for (const auto& qp : op.query)
        params.push_back({{"name", qp}, {"in", "query"}, {"required", false}, {"schema", T("number")}});
      if (!params.empty()) o["parameters"] = params;
      if (!op.body.is_null()) o["requestBody"] = {{"required", op.method != "POST" || op.path.find("/alarms/") == std::string::npos},
                                                  {"content", Content(op.body)}};
      Json rs = Json::object();
      for (const auto& [code, r] : op.responses) rs[std::to_string(code)] = r;
      rs["429"] = Resp("rate limit", errors);
      if (!op.body.is_null()) {
        rs["413"] = Resp("body too large", errors);
        rs["415"] = Resp("not JSON", errors);
        rs["503"] = Resp("command queue full", errors);
        if (!rs.contains("400")) rs["400"] = Resp("bad body", errors);
      }
      o["responses"] = rs;
      std::string m = op.method;
      for (auto& c : m) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      paths[op.path][m] = o;
    }
    const Json records = RecordsOpenApiPaths();
    for (auto it = records.begin(); it != records.end(); ++it)
      for (auto jt = it->begin(); jt != it->end(); ++jt) paths[it.key()][jt.key()] = *jt;
    // Access control (docs/security.md): every operation but logging in and this description
    // needs a session cookie or an API key.
    const Json unauthorized = Resp("no or bad credentials (with access control on)", errors);
    const Json forbidden = Resp("the role may not do this, or a CSRF token is missing", errors);
    for (auto it = paths.begin(); it != paths.end(); ++it)
      for (auto jt = it->begin(); jt != it->end(); ++jt) {
        Json& op = *jt;
        if (!op.is_object() || !op.contains("responses")) continue;
        op["responses"]["401"] = unauthorized;
        if (!op["responses"].contains("403")) op["responses"]["403"] = forbidden;
        if ((it.key() == "/api/v1/session" && jt.key() == "post") || it.key() == "/api/v1/openapi.json")
          op["security"] = Json::array();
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
                          {"ended", Nullable("number")}, {"active_steps", Array(T("object"))},
                          {"requests", Array(T("object"))}, {"alarms", Array(T("object"))},
                          {"suggestions", Array(T("object"))}, {"valid_commands", Array(T("string"))},
                          {"predicted", Array(T("object"))},
                          {"waiting_on", Array(Obj({{"transition", T("string")}, {"value", T("boolean")},
                                                    {"parts", Array(Obj({{"source", T("string")},
                                                                         {"value", Nullable("boolean")}},
                                                                        {"source", "value"}, false))}},
                                                   {"transition", "value", "parts"}, false))}},
                         {"id", "chart", "run_state", "mode", "valid_commands"}, false);
    schemas["Command"] = Obj(
        {{"cmd", Enum({"start", "hold", "resume", "stop", "abort", "reset", "acknowledge", "fire", "step", "mode", "set"})},
         {"request", T("integer")}, {"alarm", T("integer")}, {"transition", T("string")}, {"step", T("string")},
         {"on", T("boolean")}, {"mode", Enum({"auto", "semi", "manual"})}, {"macro", T("string")},
         {"clear", T("boolean")}, {"confirm", T("boolean")}, {"tag", T("string")}, {"value", T("number")},
         {"takeover", T("boolean")}, {"user", T("string")}, {"reason", T("string")}},
        {"cmd"});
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

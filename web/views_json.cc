#include "web/views_json.h"

#include <cmath>

#include "engine/json.h"
#include "host/predicted_json.h"

namespace gradeflow::web {

using Json = nlohmann::ordered_json;

Json PredictedJson(const host::PredictedTables& tables) { return host::PredictedTablesJson(tables); }

Json RunJson(const host::RunView& run) {
  Json j;
  j["id"] = run.id;
  j["chart"] = run.chart;
  j["name"] = run.name;
  j["started"] = run.started;
  j["ended"] = run.ended ? Json(*run.ended) : Json(nullptr);
  j["change_started"] = run.change_started ? Json(*run.change_started) : Json(nullptr);
  j["held"] = run.held;
  j["waited"] = run.waited;
  Json instance = engine::ViewToJson(run.instance);
  for (auto& [k, v] : instance.items())
    if (k != "chart") j[k] = std::move(v);
  j["valid_commands"] = run.valid_commands;
  j["predicted"] = PredictedJson(run.predicted);
  auto conditions = [](const std::vector<host::WaitingOn>& ws) {
    Json a = Json::array();
    for (const auto& w : ws) {
      Json parts = Json::array();
      for (const auto& p : w.parts)
        parts.push_back({{"source", p.source}, {"value", p.value ? Json(*p.value) : Json(nullptr)}});
      a.push_back({{"transition", w.transition}, {"value", w.value}, {"parts", std::move(parts)}});
    }
    return a;
  };
  j["waiting_on"] = conditions(run.waiting_on);
  if (run.last_scan) {
    const auto& r = *run.last_scan;
    j["last_scan"] = {{"scan", r.scan},
                      {"time", r.time},
                      {"fired", conditions(r.fired)},
                      {"held_back", conditions(r.held_back)},
                      {"activated", r.activated},
                      {"deactivated", r.deactivated},
                      {"breakpoint", r.breakpoint.empty() ? Json(nullptr) : Json(r.breakpoint)}};
  } else {
    j["last_scan"] = nullptr;
  }
  return j;
}

Json AlarmJson(const host::Alarm& a) {
  Json j;
  j["id"] = a.id;
  j["kind"] = a.kind;
  j["source"] = a.source;
  j["priority"] = a.priority;
  j["message"] = a.message;
  j["state"] = a.State();
  j["active"] = a.active;
  j["acknowledged"] = a.acked;
  j["raised"] = a.raised;
  j["cleared"] = a.cleared ? Json(*a.cleared) : Json(nullptr);
  j["shelved_until"] = a.shelved ? Json(a.shelved_until) : Json(nullptr);
  j["run"] = a.run.empty() ? Json(nullptr) : Json(a.run);
  return j;
}

Json AlarmsJson(const std::vector<host::Alarm>& alarms) {
  Json a = Json::array();
  for (const auto& x : alarms) a.push_back(AlarmJson(x));
  return a;
}

namespace {

Json Bound(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Quantities(const std::vector<plants::Quantity>& qs) {
  Json a = Json::array();
  for (const auto& q : qs)
    a.push_back({{"name", q.name}, {"unit", q.unit}, {"description", q.description},
                 {"min", Bound(q.min)}, {"max", Bound(q.max)}});
  return a;
}

Json Named(const host::NamedValues& v) {
  Json o = Json::object();
  for (const auto& [name, x] : v) o[name] = x;
  return o;
}

}  // namespace

Json PlantJson(const host::PlantView& p) {
  Json j;
  j["plant"] = p.plant;
  j["config"] = p.config;
  j["dcs"] = p.dcs;
  j["start_grade"] = p.start_grade;
  j["period"] = p.period;
  j["speed"] = p.speed;
  j["states"] = Quantities(p.states);
  j["inputs"] = Quantities(p.inputs);
  j["outputs"] = Quantities(p.outputs);
  return j;
}

Json GradesJson(const std::vector<host::GradeView>& grades) {
  Json gs = Json::array();
  for (const auto& g : grades) {
    Json gj;
    gj["name"] = g.name;
    gj["description"] = g.description;
    gj["x"] = Named(g.x);
    gj["u"] = Named(g.u);
    gj["y"] = Named(g.y);
    gj["tags"] = g.tags ? Named(*g.tags) : Json(nullptr);
    gs.push_back(std::move(gj));
  }
  return gs;
}

int HttpStatus(host::Outcome o) {
  switch (o) {
    case host::Outcome::kDone: return 200;
    case host::Outcome::kCreated: return 201;
    case host::Outcome::kInvalid: return 400;
    case host::Outcome::kForbidden: return 403;
    case host::Outcome::kNotFound: return 404;
    case host::Outcome::kConflict: return 409;
    case host::Outcome::kUnavailable: return 503;
  }
  return 500;
}

Json GradeJson(const std::string& grade) { return grade.empty() ? Json(nullptr) : Json(grade); }

Json ResultJson(const host::Reply& r) {
  switch (r.op) {
    case host::RequestOp::kStartRun:
      return r.run ? RunJson(*r.run) : Json::object();
    case host::RequestOp::kCommand: {
      Json j;
      j["status"] = "accepted";
      j["run"] = r.run ? RunJson(*r.run) : Json(nullptr);
      return j;
    }
    case host::RequestOp::kWriteTags: {
      Json j;
      j["status"] = "written";
      Json vals = Json::object();
      for (const auto& [name, v] : r.values) vals[name] = v;
      j["values"] = std::move(vals);
      return j;
    }
    case host::RequestOp::kAlarm: {
      if (!r.alarm) return Json::object();
      Json j = AlarmJson(*r.alarm);
      if (r.alarm_normal) j["state"] = "normal";
      return j;
    }
    case host::RequestOp::kResetStats:
      return Json{{"status", "reset"}};
    case host::RequestOp::kPreview: {
      if (!r.what_if) return Json::object();
      auto tables = [](const std::vector<host::PredictedTable>& v) {
        return PredictedJson(std::make_shared<const std::vector<host::PredictedTable>>(v));
      };
      return Json{{"with", tables(r.what_if->with)}, {"without", tables(r.what_if->without)},
                  {"end", r.what_if->end}, {"ms", r.what_if->wall_ms}};
    }
  }
  return Json::object();
}

Json RefusalJson(int status, const host::Refusal& e) {
  Json j;
  j["status"] = status;
  j["error"] = e.error;
  if (!e.field.empty()) j["field"] = e.field;
  if (e.grade) {
    j["from_grade"] = e.grade->from_grade;
    j["current_grade"] = GradeJson(e.grade->current_grade);
  }
  if (!e.chart_hash.empty()) j["chart_hash"] = e.chart_hash;
  if (!e.run.empty()) j["run"] = e.run;
  if (e.run_state) j["run_state"] = engine::RunStateName(*e.run_state);
  if (e.valid_commands) j["valid_commands"] = *e.valid_commands;
  if (e.needs_confirmation) {
    j["needs_confirmation"] = true;
    j["preview"] = engine::SuggestionsToJson(e.preview);
  }
  if (!e.owner.empty()) j["owner"] = e.owner;
  if (e.alarm) j["alarm"] = AlarmJson(*e.alarm);
  return j;
}

}  // namespace gradeflow::web

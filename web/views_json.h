#pragma once
/// @file
/// The live core's views and replies (host/views.h) as the API's JSON (docs/api.md): a run, an
/// alarm, a request's result, a refusal's body.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/views.h"

namespace gradeflow::web {

/// A run: {"id", "chart", "name", "started", "ended", the instance's view (engine/json.h,
/// without its "chart"), "valid_commands", "predicted", "waiting_on"}.
nlohmann::ordered_json RunJson(const host::RunView& run);
/// [{"tag", "step", "points": [[t, v], ...]}].
nlohmann::ordered_json PredictedJson(const host::PredictedTables& tables);
/// {"id", "kind", "source", "priority", "message", "state", "active", "acknowledged", "raised",
///  "cleared", "shelved_until", "run"}.
nlohmann::ordered_json AlarmJson(const host::Alarm& alarm);
nlohmann::ordered_json AlarmsJson(const std::vector<host::Alarm>& alarms);
/// {"plant", "config", "dcs", "start_grade", "period", "speed", "states", "inputs",
///  "outputs"}; a quantity is {"name", "unit", "description", "min", "max"} (null: unbounded).
nlohmann::ordered_json PlantJson(const host::PlantView& plant);
/// [{"name", "description", "x", "u", "y", "tags"}], each of x, u, y, tags {name: value}
/// (tags null when the simulator could not start at the grade).
nlohmann::ordered_json GradesJson(const std::vector<host::GradeView>& grades);
/// A grade's name, or null for "" (between grades).
nlohmann::ordered_json GradeJson(const std::string& grade);
/// The HTTP status of a live-core outcome (docs/api.md, "Conventions"); the SCADA gateway
/// writes the same into its audit entries.
int HttpStatus(host::Outcome o);
/// The body of an accepted request, by what it answers: the run created; {"status":
/// "accepted", "run"}; {"status": "written", "values"}; the alarm after the action;
/// {"status": "reset"}.
nlohmann::ordered_json ResultJson(const host::Reply& reply);
/// The body of a refusal: {"status", "error", "field"?, and the details that apply}.
nlohmann::ordered_json RefusalJson(int status, const host::Refusal& refusal);

}  // namespace gradeflow::web

#pragma once
/// @file
/// The predicted tables of a run (host/views.h) as JSON: the one form the recovery journal
/// (host/journal.h) and the API (web/views_json.h) both write,
/// [{"tag", "step", "points": [[t, v], ...]}].

#include <nlohmann/json.hpp>

#include "host/views.h"

namespace gradeflow::host {

nlohmann::ordered_json PredictedTablesJson(const PredictedTables& tables);

}  // namespace gradeflow::host

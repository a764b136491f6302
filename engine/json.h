#pragma once
/// @file
/// JSON forms of the engine's values: events (the event log), instance states (save/restore),
/// snapshots (what an operator display shows). Schemas in docs/commands.md.

#include <nlohmann/json.hpp>
#include <string>

#include "engine/instance.h"
#include "engine/view.h"

namespace gradeflow::engine {

/// One event as a JSON object: {"t", "scan", "type", ...element names...}.
nlohmann::ordered_json EventToJson(const Instance& instance, const Event& e);

/// The text of a warning event (its `message`), by its WarningKind.
std::string WarningMessage(const Instance& instance, const Event& e);

/// The complete instance state; numbers are printed so that they read back exactly.
nlohmann::json StateToJson(const InstanceState& s);
/// @throws std::invalid_argument naming the field that is missing or malformed.
InstanceState StateFromJson(const nlohmann::json& j);

/// A display view (engine/view.h) for displays and --json summaries: run state, mode, active
/// steps, requests, alarms, suggestions, chart variables.
nlohmann::ordered_json ViewToJson(const InstanceView& view);
/// Suggestions or previews: [{"step", "tag", "value", "present", "distance"}].
nlohmann::ordered_json SuggestionsToJson(const std::vector<SuggestionView>& suggestions);
/// ViewToJson(View(instance)).
nlohmann::ordered_json Snapshot(const Instance& instance);

}  // namespace gradeflow::engine

#pragma once
/// @file
/// What an operator display shows of a chart instance, as plain values: run state, mode,
/// active steps, requests, supervision alarms, suggestions, chart variables. Built from an
/// instance by View(); engine/json.h writes it (ViewToJson), docs/commands.md has its schema.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/instance.h"

namespace gradeflow::engine {

struct ActiveStepView {
  std::string id;
  double since{0};  ///< chart time since it became active (s)
  charts::Mode mode{charts::Mode::kAuto};  ///< its effective mode
  bool operator==(const ActiveStepView&) const = default;
};

/// An acknowledgement request of a transition (semi-automatic mode).
struct RequestView {
  std::int64_t request{0};  ///< its sequence number
  std::string transition;
  double since{0};
  bool acknowledged{false};
  std::string description;
  bool operator==(const RequestView&) const = default;
};

/// A step's supervision alarm (it stayed active longer than its max time).
struct StepAlarmView {
  std::int64_t alarm{0};
  std::string step;
  double raised{0};
  bool blocking{false};
  bool operator==(const StepAlarmView&) const = default;
};

/// What an active element would write (manual mode: a suggestion; a mode change: a preview).
struct SuggestionView {
  std::string step, tag;
  double value{0}, present{0}, distance{0};
  bool operator==(const SuggestionView&) const = default;
};

struct InstanceView {
  std::string chart;  ///< the chart's name
  RunState run_state{RunState::kIdle};
  charts::Mode mode{charts::Mode::kAuto};
  std::int64_t scan{0};
  double time{0}, chart_time{0};
  std::vector<ActiveStepView> active_steps;
  std::vector<std::pair<std::string, charts::Mode>> macro_modes;  ///< macros with a mode of their own
  std::vector<RequestView> requests;
  std::vector<StepAlarmView> alarms;
  std::vector<SuggestionView> suggestions;
  std::vector<std::pair<std::string, double>> variables;  ///< in declaration order
  /// Breakpoints set (step and transition ids, in document order).
  std::vector<std::string> break_steps, break_transitions;
  /// Held by a breakpoint: the transition about to fire, or the step just activated ("" if not),
  /// and the firings it held back.
  std::string paused_transition, paused_step;
  std::vector<std::string> held_back;
  std::int64_t advance{0};  ///< held: scans still to advance
  bool operator==(const InstanceView&) const = default;
};

/// The display view of an instance's present state.
InstanceView View(const Instance& instance);
/// Write previews with their steps named.
std::vector<SuggestionView> NamedPreviews(const Instance& instance,
                                          const std::vector<WritePreview>& previews);

}  // namespace gradeflow::engine

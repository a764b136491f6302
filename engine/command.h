#pragma once
/// @file
/// Operator commands: one schema (docs/commands.md) for the headless script, the REST API and
/// the audit trail. A command is a plain value parsed from, and printed as, one JSON object.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "charts/chart.h"

namespace gradeflow::engine {

enum class CommandKind : std::uint8_t {
  kStart,
  kHold,
  kResume,
  kStop,
  kAbort,
  kReset,
  kAcknowledge,  ///< a request (semi-automatic) or an alarm (supervision)
  kFire,         ///< manual: fire an enabled transition
  kStep,         ///< manual: switch a step on or off
  kMode,         ///< change the mode of the instance or of one macro step
  kSet,          ///< write a tag
  kBreak,        ///< set or clear a breakpoint on a step or a transition
  kAdvance,      ///< held: run the next scan(s), then hold again
};
const char* CommandName(CommandKind k);

struct Command {
  CommandKind kind{CommandKind::kStart};
  std::optional<double> at;          ///< script time (s); absent: at once
  std::optional<std::int64_t> request;  ///< acknowledge: request sequence number
  std::optional<std::int64_t> alarm;    ///< acknowledge: alarm sequence number
  std::string transition;            ///< fire, break
  std::string step;                  ///< step on/off, break
  bool on{true};                     ///< step, break
  charts::Mode mode{charts::Mode::kAuto};  ///< mode
  std::string macro;                 ///< mode: macro step whose mode is set ("" = the instance)
  bool clear{false};                 ///< mode with macro: remove the override instead
  bool confirm{false};               ///< mode: confirm leaving manual mode
  std::string tag;                   ///< set
  double value{0};                   ///< set
  bool takeover{false};              ///< set: take over a tag that a chart owns
  std::int64_t scans{1};             ///< advance: how many scans
  std::string user;                  ///< who (audit)
  std::string reason;                ///< why (audit)
};

/// Parses one command from JSON text. @returns std::nullopt with a message naming the field.
std::optional<Command> ParseCommand(std::string_view json, std::string* error);

/// Prints a command as one JSON object (the same schema ParseCommand reads).
std::string CommandToJson(const Command& c);

}  // namespace gradeflow::engine

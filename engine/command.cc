#include "engine/command.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

namespace gradeflow::engine {

const char* CommandName(CommandKind k) {
  switch (k) {
    case CommandKind::kStart: return "start";
    case CommandKind::kHold: return "hold";
    case CommandKind::kResume: return "resume";
    case CommandKind::kStop: return "stop";
    case CommandKind::kAbort: return "abort";
    case CommandKind::kReset: return "reset";
    case CommandKind::kAcknowledge: return "acknowledge";
    case CommandKind::kFire: return "fire";
    case CommandKind::kStep: return "step";
    case CommandKind::kMode: return "mode";
    case CommandKind::kSet: return "set";
    case CommandKind::kBreak: return "break";
    case CommandKind::kAdvance: return "advance";
  }
  return "?";
}

namespace {

std::optional<CommandKind> KindFromName(std::string_view s) {
  for (int k = 0; k <= static_cast<int>(CommandKind::kAdvance); ++k) {
    auto kind = static_cast<CommandKind>(k);
    if (s == CommandName(kind)) return kind;
  }
  return std::nullopt;
}

}  // namespace

std::optional<Command> ParseCommand(std::string_view text, std::string* error) {
  using nlohmann::json;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    *error = std::string("malformed JSON: ") + e.what();
    return std::nullopt;
  }
  if (!j.is_object()) {
    *error = "a command is a JSON object";
    return std::nullopt;
  }
  if (!j.contains("cmd") || !j["cmd"].is_string()) {
    *error = "field \"cmd\" (string) is required: one of start, hold, resume, stop, abort, reset, "
             "acknowledge, fire, step, mode, set, break, advance";
    return std::nullopt;
  }
  auto kind = KindFromName(j["cmd"].get<std::string>());
  if (!kind) {
    *error = "unknown command \"" + j["cmd"].get<std::string>() +
             "\": one of start, hold, resume, stop, abort, reset, acknowledge, fire, step, mode, set, "
             "break, advance";
    return std::nullopt;
  }
  Command c;
  c.kind = *kind;
  std::set<std::string> allowed{"cmd", "t", "user", "reason"};
  auto str = [&](const char* key, std::string* out, bool required) -> bool {
    allowed.insert(key);
    if (!j.contains(key)) {
      if (required) *error = std::string("field \"") + key + "\" (string) is required for " +
                             CommandName(c.kind);
      return !required;
    }
    if (!j[key].is_string() || j[key].get<std::string>().empty()) {
      *error = std::string("field \"") + key + "\" must be a non-empty string";
      return false;
    }
    *out = j[key].get<std::string>();
    return true;
  };
  auto integer = [&](const char* key, std::optional<std::int64_t>* out) -> bool {
    allowed.insert(key);
    if (!j.contains(key)) return true;
    if (!j[key].is_number_integer() || j[key].get<std::int64_t>() < 1) {
      *error = std::string("field \"") + key + "\" must be a positive integer";
      return false;
    }
    *out = j[key].get<std::int64_t>();
    return true;
  };
  auto boolean = [&](const char* key, bool* out, bool required) -> bool {
    allowed.insert(key);
    if (!j.contains(key)) {
      if (required) *error = std::string("field \"") + key + "\" (true or false) is required";
      return !required;
    }
    if (!j[key].is_boolean()) {
      *error = std::string("field \"") + key + "\" must be true or false";
      return false;
    }
    *out = j[key].get<bool>();
    return true;
  };
  if (j.contains("t")) {
    if (!j["t"].is_number() || !std::isfinite(j["t"].get<double>()) || j["t"].get<double>() < 0) {
      *error = "field \"t\" must be a number of seconds >= 0";
      return std::nullopt;
    }
    c.at = j["t"].get<double>();
  }
  if (!str("user", &c.user, false) || !str("reason", &c.reason, false)) return std::nullopt;
  switch (c.kind) {
    case CommandKind::kAcknowledge:
      if (!integer("request", &c.request) || !integer("alarm", &c.alarm)) return std::nullopt;
      if (c.request.has_value() == c.alarm.has_value()) {
        *error = "acknowledge names exactly one of \"request\" or \"alarm\" (its sequence number)";
        return std::nullopt;
      }
      break;
    case CommandKind::kFire:
      if (!str("transition", &c.transition, true)) return std::nullopt;
      break;
    case CommandKind::kStep:
      if (!str("step", &c.step, true) || !boolean("on", &c.on, true)) return std::nullopt;
      break;
    case CommandKind::kMode: {
      allowed.insert("mode");
      std::string m;
      if (!str("macro", &c.macro, false) || !boolean("confirm", &c.confirm, false) ||
          !boolean("clear", &c.clear, false))
        return std::nullopt;
      if (c.clear) {
        if (c.macro.empty()) {
          *error = "\"clear\" removes the override of a macro step: name it in \"macro\"";
          return std::nullopt;
        }
        break;
      }
      if (!j.contains("mode") || !j["mode"].is_string() ||
          !charts::ParseMode(j["mode"].get<std::string>())) {
        *error = "field \"mode\" must be \"auto\", \"semi\" or \"manual\"";
        return std::nullopt;
      }
      c.mode = *charts::ParseMode(j["mode"].get<std::string>());
      break;
    }
    case CommandKind::kSet:
      if (!str("tag", &c.tag, true) || !boolean("takeover", &c.takeover, false)) return std::nullopt;
      allowed.insert("value");
      if (!j.contains("value") || !(j["value"].is_number() || j["value"].is_boolean())) {
        *error = "field \"value\" (number) is required for set";
        return std::nullopt;
      }
      c.value = j["value"].is_boolean() ? (j["value"].get<bool>() ? 1.0 : 0.0)
                                        : j["value"].get<double>();
      if (!std::isfinite(c.value)) {
        *error = "field \"value\" must be finite";
        return std::nullopt;
      }
      break;
    case CommandKind::kBreak: {
      if (!str("transition", &c.transition, false) || !str("step", &c.step, false) ||
          !boolean("on", &c.on, false))
        return std::nullopt;
      if (c.transition.empty() == c.step.empty()) {
        *error = "break names exactly one of \"transition\" or \"step\"";
        return std::nullopt;
      }
      break;
    }
    case CommandKind::kAdvance: {
      std::optional<std::int64_t> n;
      if (!integer("scans", &n)) return std::nullopt;
      if (n && *n > 100000) {
        *error = "field \"scans\" must be at most 100000";
        return std::nullopt;
      }
      c.scans = n.value_or(1);
      break;
    }
    default:
      break;
  }
  for (const auto& [key, v] : j.items()) {
    (void)v;
    if (!allowed.count(key)) {
      *error = "unknown field \"" + key + "\" for " + CommandName(c.kind);
      return std::nullopt;
    }
  }
  return c;
}

std::string CommandToJson(const Command& c) {
  nlohmann::ordered_json j;
  j["cmd"] = CommandName(c.kind);
  if (c.at) j["t"] = *c.at;
  switch (c.kind) {
    case CommandKind::kAcknowledge:
      if (c.request) j["request"] = *c.request;
      if (c.alarm) j["alarm"] = *c.alarm;
      break;
    case CommandKind::kFire: j["transition"] = c.transition; break;
    case CommandKind::kStep:
      j["step"] = c.step;
      j["on"] = c.on;
      break;
    case CommandKind::kMode:
      if (c.clear) {
        j["clear"] = true;
      } else {
        j["mode"] = charts::ModeName(c.mode);
      }
      if (!c.macro.empty()) j["macro"] = c.macro;
      if (c.confirm) j["confirm"] = true;
      break;
    case CommandKind::kSet:
      j["tag"] = c.tag;
      j["value"] = c.value;
      if (c.takeover) j["takeover"] = true;
      break;
    case CommandKind::kBreak:
      if (!c.transition.empty()) j["transition"] = c.transition;
      if (!c.step.empty()) j["step"] = c.step;
      j["on"] = c.on;
      break;
    case CommandKind::kAdvance:
      if (c.scans != 1) j["scans"] = c.scans;
      break;
    default: break;
  }
  if (!c.user.empty()) j["user"] = c.user;
  if (!c.reason.empty()) j["reason"] = c.reason;
  return j.dump();
}

}  // namespace gradeflow::engine

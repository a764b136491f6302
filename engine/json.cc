#include "engine/json.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace gradeflow::engine {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

// Doubles that JSON cannot hold (NaN, infinities) are written as strings.
json D(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

double ReadD(const json& j, const char* field) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  throw std::invalid_argument(std::string("state field '") + field + "' holds a non-number");
}

json DV(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(D(x));
  return a;
}

const json& Field(const json& j, const char* name) {
  if (!j.is_object() || !j.contains(name))
    throw std::invalid_argument(std::string("state lacks field '") + name + "'");
  return j.at(name);
}

std::vector<double> ReadDV(const json& j, const char* name) {
  const json& a = Field(j, name);
  if (!a.is_array()) throw std::invalid_argument(std::string("state field '") + name + "' is not an array");
  std::vector<double> v;
  v.reserve(a.size());
  for (const auto& x : a) v.push_back(ReadD(x, name));
  return v;
}

template <class T>
std::vector<T> ReadIV(const json& j, const char* name) {
  const json& a = Field(j, name);
  if (!a.is_array()) throw std::invalid_argument(std::string("state field '") + name + "' is not an array");
  std::vector<T> v;
  v.reserve(a.size());
  for (const auto& x : a) {
    if (!x.is_number_integer())
      throw std::invalid_argument(std::string("state field '") + name + "' holds a non-integer");
    v.push_back(static_cast<T>(x.get<std::int64_t>()));
  }
  return v;
}

std::int64_t ReadI(const json& j, const char* name) {
  const json& x = Field(j, name);
  if (!x.is_number_integer())
    throw std::invalid_argument(std::string("state field '") + name + "' is not an integer");
  return x.get<std::int64_t>();
}

bool ReadB(const json& j, const char* name) {
  const json& x = Field(j, name);
  if (!x.is_boolean()) throw std::invalid_argument(std::string("state field '") + name + "' is not a boolean");
  return x.get<bool>();
}

}  // namespace

std::string WarningMessage(const Instance& instance, const Event& e) {
  const auto& c = instance.chart();
  auto step = [&](Index i) { return i == kNone ? std::string("?") : c.step_id(i); };
  auto transition = [&](Index i) { return i == kNone ? std::string("?") : c.transition_id(i); };
  switch (static_cast<WarningKind>(e.code)) {
    case WarningKind::kAlternatives: return "non-exclusive alternatives fired together";
    case WarningKind::kWriteDropped: return e.detail;
    case WarningKind::kTokenMerged:
      return "step '" + step(e.element) + "' was already active when " + transition(e.other) +
             " activated it" +
             (e.seq > 0 ? " (activated by " + transition(static_cast<Index>(e.seq - 1)) +
                              " in the same scan)"
                        : std::string()) +
             ": the tokens merged into one (unsafe chart)";
    case WarningKind::kEmptyMarking:
      return "no step is active" +
             (e.element != kNone ? " (" + step(e.element) + " was switched off last)"
                                 : std::string()) +
             ": the run goes on but cannot evolve until a step is switched on";
    case WarningKind::kFallbackEnd:
      return "the run completed because no active step has an outgoing transition (" +
             step(e.element) +
             "), but the chart marks no final step: mark the end of the sequence with "
             "final=\"true\"";
  }
  return "warning";
}

ordered_json EventToJson(const Instance& instance, const Event& e) {
  const auto& c = instance.chart();
  ordered_json j;
  j["t"] = e.time;
  j["scan"] = e.scan;
  j["type"] = EventTypeName(e.type);
  auto step = [&](Index i) { return i == kNone ? std::string() : c.step_id(i); };
  auto transition = [&](Index i) { return i == kNone ? std::string() : c.transition_id(i); };
  switch (e.type) {
    case EventType::kActivated:
    case EventType::kDeactivated:
    case EventType::kAborted:
      j["step"] = step(e.element);
      break;
    case EventType::kFired:
      j["transition"] = transition(e.element);
      if (e.seq > 0) j["request"] = e.seq;  // the acknowledged request it answers and closes
      break;
    case EventType::kRequest:
      j["transition"] = transition(e.element);
      j["request"] = e.seq;
      j["description"] = instance.Describe(e.element);
      break;
    case EventType::kWithdrawn:
      j["transition"] = transition(e.element);
      j["request"] = e.seq;
      j["reason"] = WithdrawReasonText(static_cast<WithdrawReason>(e.code));
      break;
    case EventType::kAcknowledged:
      j["transition"] = transition(e.element);
      j["request"] = e.seq;
      break;
    case EventType::kAlarm:
      j["step"] = step(e.element);
      j["alarm"] = e.seq;
      j["max_time"] = e.value;
      j["blocking"] = e.code != 0;
      break;
    case EventType::kAlarmAcknowledged:
      j["step"] = step(e.element);
      j["alarm"] = e.seq;
      break;
    case EventType::kCommand:
      j["command"] = json::parse(e.text);
      break;
    case EventType::kRefused:
      j["command"] = json::parse(e.text);
      j["reason"] = e.detail;
      break;
    case EventType::kRunState:
      j["state"] = RunStateName(static_cast<RunState>(e.code));
      break;
    case EventType::kMode:
      j["mode"] = e.code == 255 ? "inherit" : charts::ModeName(static_cast<Mode>(e.code));
      if (e.element != kNone) j["macro"] = step(e.element);
      break;
    case EventType::kWarning:
      j["message"] = WarningMessage(instance, e);
      switch (static_cast<WarningKind>(e.code)) {
        case WarningKind::kAlternatives:
          j["transitions"] = {transition(e.element), transition(e.other)};
          break;
        case WarningKind::kWriteDropped:
          j["tag"] = e.text;
          break;
        case WarningKind::kTokenMerged:
          j["step"] = step(e.element);
          if (e.seq > 0)
            j["transitions"] = {transition(static_cast<Index>(e.seq - 1)), transition(e.other)};
          else
            j["transitions"] = {transition(e.other)};
          break;
        case WarningKind::kEmptyMarking:
        case WarningKind::kFallbackEnd:
          if (e.element != kNone) j["step"] = step(e.element);
          break;
      }
      break;
    case EventType::kLapsed: {
      const auto kind = static_cast<CommandKind>(e.seq);
      j["command"] = CommandName(kind);
      if (kind == CommandKind::kFire) {
        j["transition"] = transition(e.element);
      } else {
        j["step"] = step(e.element);
        j["on"] = e.value != 0;
      }
      std::string reason = LapseReasonText(static_cast<LapseReason>(e.code));
      if (e.other != kNone) {
        reason += ": " + transition(e.other);
        j["by"] = transition(e.other);
      }
      j["reason"] = reason;
      break;
    }
    case EventType::kBreak:
      if (e.code == 0) j["transition"] = transition(e.element);
      if (e.code == 1) j["step"] = step(e.element);
      if (e.code == 2) j["advanced"] = e.seq;
      break;
    case EventType::kError:
      j["message"] = e.text;
      break;
    case EventType::kTakeover:
      j["tag"] = e.text;
      j["message"] = e.detail;
      break;
    case EventType::kQuality:
      j["transition"] = transition(e.element);
      if (e.seq >= 0) j["tag"] = c.tags()[static_cast<std::size_t>(e.seq)].name;
      j["blocked"] = e.code != 0;
      j["message"] = e.code ? "condition true but it reads a tag of bad quality: not fired"
                            : "quality restored";
      break;
  }
  return j;
}

json StateToJson(const InstanceState& s) {
  json j;
  j["format"] = "gradeflow-instance-state-1";
  j["run_state"] = RunStateName(s.run_state);
  j["mode"] = charts::ModeName(s.mode);
  j["macro_mode"] = s.macro_mode;
  j["scan"] = s.scan;
  j["clock"] = D(s.clock);
  j["chart_time"] = D(s.chart_time);
  j["initialise"] = s.initialise;
  j["active"] = s.active;
  j["active_list"] = s.active_list;
  j["activated_at"] = DV(s.activated_at);
  j["slots"] = DV(s.slots);
  j["ramp_start"] = DV(s.ramp_start);
  j["ramp_target"] = DV(s.ramp_target);
  j["ramp_duration"] = DV(s.ramp_duration);
  j["table_cursor"] = s.table_cursor;
  j["element_value"] = DV(s.element_value);
  j["n_count"] = s.n_count;
  j["supervision_from"] = DV(s.supervision_from);
  j["timed_out"] = s.timed_out;
  j["suggestion"] = DV(s.suggestion);
  j["suggested_by"] = s.suggested_by;
  json rq = json::array();
  for (const auto& r : s.requests)
    rq.push_back({{"seq", r.seq}, {"transition", r.transition}, {"since", D(r.since)},
                  {"since_scan", r.since_scan}, {"acknowledged", r.acknowledged}});
  j["requests"] = rq;
  json al = json::array();
  for (const auto& a : s.alarms)
    al.push_back({{"seq", a.seq}, {"step", a.step}, {"raised", D(a.raised)},
                  {"blocking", a.blocking}, {"acknowledged", a.acknowledged}});
  j["alarms"] = al;
  j["next_request"] = s.next_request;
  j["next_alarm"] = s.next_alarm;
  j["forced_fire"] = s.forced_fire;
  json fs = json::array();
  for (const auto& [step, on] : s.forced_step) fs.push_back({step, on});
  j["forced_step"] = fs;
  j["error"] = s.error;
  j["quality_blocked"] = s.quality_blocked;
  // Breakpoints (absent in states written before they existed).
  j["break_step"] = s.break_step;
  j["break_transition"] = s.break_transition;
  j["paused_transition"] = s.paused_transition;
  j["paused_step"] = s.paused_step;
  j["held_back"] = s.held_back;
  j["advance"] = s.advance;
  j["pass_breaks"] = s.pass_breaks;
  // IEC action controls (absent in states of charts without them, and in older states).
  if (!s.actions.empty()) {
    json acs = json::array();
    auto timer = [](const OnDelay& t) { return json{{"on", t.on}, {"from", D(t.from)}}; };
    for (const auto& a : s.actions)
      acs.push_back({{"p", a.p}, {"p1", a.p1}, {"p0", a.p0}, {"s_ff", a.s_ff},
                     {"sd_ff", a.sd_ff}, {"ds_ff", a.ds_ff}, {"sl_ff", a.sl_ff},
                     {"l_tmr", timer(a.l_tmr)}, {"d_tmr", timer(a.d_tmr)},
                     {"sd_tmr", timer(a.sd_tmr)}, {"ds_tmr", timer(a.ds_tmr)},
                     {"sl_tmr", timer(a.sl_tmr)}, {"duration", D(a.duration)}, {"q", a.q},
                     {"a", a.a}, {"holder", a.holder}});
    j["actions"] = acs;
  }
  return j;
}

InstanceState StateFromJson(const json& j) {
  if (!j.is_object() || j.value("format", "") != "gradeflow-instance-state-1")
    throw std::invalid_argument("not a gradeflow instance state (format gradeflow-instance-state-1)");
  InstanceState s;
  auto rs = ParseRunState(Field(j, "run_state").get<std::string>());
  if (!rs) throw std::invalid_argument("state field 'run_state' is not a run state");
  s.run_state = *rs;
  auto m = charts::ParseMode(Field(j, "mode").get<std::string>());
  if (!m) throw std::invalid_argument("state field 'mode' is not a mode");
  s.mode = *m;
  s.macro_mode = ReadIV<std::uint8_t>(j, "macro_mode");
  s.scan = ReadI(j, "scan");
  s.clock = ReadD(Field(j, "clock"), "clock");
  s.chart_time = ReadD(Field(j, "chart_time"), "chart_time");
  s.initialise = ReadB(j, "initialise");
  s.active = ReadIV<std::uint8_t>(j, "active");
  s.active_list = ReadIV<Index>(j, "active_list");
  s.activated_at = ReadDV(j, "activated_at");
  s.slots = ReadDV(j, "slots");
  s.ramp_start = ReadDV(j, "ramp_start");
  s.ramp_target = ReadDV(j, "ramp_target");
  s.ramp_duration = ReadDV(j, "ramp_duration");
  s.table_cursor = ReadIV<std::int32_t>(j, "table_cursor");
  s.element_value = ReadDV(j, "element_value");
  s.n_count = ReadIV<std::int32_t>(j, "n_count");
  s.supervision_from = ReadDV(j, "supervision_from");
  s.timed_out = ReadIV<std::uint8_t>(j, "timed_out");
  s.suggestion = ReadDV(j, "suggestion");
  s.suggested_by = ReadIV<Index>(j, "suggested_by");
  for (const auto& r : Field(j, "requests")) {
    Request q;
    q.seq = ReadI(r, "seq");
    q.transition = static_cast<Index>(ReadI(r, "transition"));
    q.since = ReadD(Field(r, "since"), "since");
    q.since_scan = ReadI(r, "since_scan");
    q.acknowledged = ReadB(r, "acknowledged");
    s.requests.push_back(q);
  }
  for (const auto& a : Field(j, "alarms")) {
    Alarm al;
    al.seq = ReadI(a, "seq");
    al.step = static_cast<Index>(ReadI(a, "step"));
    al.raised = ReadD(Field(a, "raised"), "raised");
    al.blocking = ReadB(a, "blocking");
    al.acknowledged = ReadB(a, "acknowledged");
    s.alarms.push_back(al);
  }
  s.next_request = ReadI(j, "next_request");
  s.next_alarm = ReadI(j, "next_alarm");
  s.forced_fire = ReadIV<Index>(j, "forced_fire");
  for (const auto& f : Field(j, "forced_step")) {
    if (!f.is_array() || f.size() != 2 || !f[0].is_number_integer() || !f[1].is_boolean())
      throw std::invalid_argument("state field 'forced_step' is malformed");
    s.forced_step.emplace_back(f[0].get<Index>(), f[1].get<bool>());
  }
  s.error = ReadB(j, "error");
  s.quality_blocked = ReadIV<std::uint8_t>(j, "quality_blocked");
  if (j.contains("break_step")) {
    s.break_step = ReadIV<std::uint8_t>(j, "break_step");
    s.break_transition = ReadIV<std::uint8_t>(j, "break_transition");
    s.paused_transition = static_cast<Index>(ReadI(j, "paused_transition"));
    s.paused_step = static_cast<Index>(ReadI(j, "paused_step"));
    s.held_back = ReadIV<Index>(j, "held_back");
    s.advance = ReadI(j, "advance");
    s.pass_breaks = ReadB(j, "pass_breaks");
  }
  if (j.contains("actions")) {
    const json& acs = j.at("actions");
    if (!acs.is_array()) throw std::invalid_argument("state field 'actions' is not an array");
    auto timer = [](const json& a, const char* name) {
      const json& t = Field(a, name);
      OnDelay d;
      d.on = ReadB(t, "on");
      d.from = ReadD(Field(t, "from"), "from");
      return d;
    };
    for (const auto& a : acs) {
      ActionControl ac;
      ac.p = ReadB(a, "p");
      ac.p1 = ReadB(a, "p1");
      ac.p0 = ReadB(a, "p0");
      ac.s_ff = ReadB(a, "s_ff");
      ac.sd_ff = ReadB(a, "sd_ff");
      ac.ds_ff = ReadB(a, "ds_ff");
      ac.sl_ff = ReadB(a, "sl_ff");
      ac.l_tmr = timer(a, "l_tmr");
      ac.d_tmr = timer(a, "d_tmr");
      ac.sd_tmr = timer(a, "sd_tmr");
      ac.ds_tmr = timer(a, "ds_tmr");
      ac.sl_tmr = timer(a, "sl_tmr");
      ac.duration = ReadD(Field(a, "duration"), "duration");
      ac.q = ReadB(a, "q");
      ac.a = ReadB(a, "a");
      ac.holder = static_cast<Index>(ReadI(a, "holder"));
      s.actions.push_back(ac);
    }
  }
  return s;
}

ordered_json ViewToJson(const InstanceView& v) {
  ordered_json j;
  j["chart"] = v.chart;
  j["run_state"] = RunStateName(v.run_state);
  j["mode"] = charts::ModeName(v.mode);
  j["scan"] = v.scan;
  j["time"] = v.time;
  j["chart_time"] = v.chart_time;
  ordered_json active = ordered_json::array();
  for (const auto& a : v.active_steps) {
    ordered_json st;
    st["id"] = a.id;
    st["since"] = a.since;
    st["mode"] = charts::ModeName(a.mode);
    active.push_back(st);
  }
  j["active_steps"] = active;
  ordered_json macro_modes = ordered_json::object();
  for (const auto& [macro, mode] : v.macro_modes) macro_modes[macro] = charts::ModeName(mode);
  j["macro_modes"] = macro_modes;
  ordered_json rq = ordered_json::array();
  for (const auto& r : v.requests)
    rq.push_back({{"request", r.request},
                  {"transition", r.transition},
                  {"since", r.since},
                  {"acknowledged", r.acknowledged},
                  {"description", r.description}});
  j["requests"] = rq;
  ordered_json al = ordered_json::array();
  for (const auto& a : v.alarms)
    al.push_back({{"alarm", a.alarm}, {"step", a.step}, {"raised", a.raised},
                  {"blocking", a.blocking}});
  j["alarms"] = al;
  j["suggestions"] = SuggestionsToJson(v.suggestions);
  ordered_json vars = ordered_json::object();
  for (const auto& [name, value] : v.variables) vars[name] = D(value);
  j["variables"] = vars;
  j["breakpoints"] = {{"steps", v.break_steps}, {"transitions", v.break_transitions}};
  if (!v.paused_transition.empty() || !v.paused_step.empty()) {
    ordered_json p;
    if (!v.paused_transition.empty()) p["transition"] = v.paused_transition;
    if (!v.paused_step.empty()) p["step"] = v.paused_step;
    p["held_back"] = v.held_back;
    j["paused"] = p;
  } else {
    j["paused"] = nullptr;
  }
  j["advance"] = v.advance;
  return j;
}

ordered_json SuggestionsToJson(const std::vector<SuggestionView>& v) {
  ordered_json a = ordered_json::array();
  for (const auto& p : v)
    a.push_back({{"step", p.step}, {"tag", p.tag}, {"value", p.value}, {"present", p.present},
                 {"distance", p.distance}});
  return a;
}

ordered_json Snapshot(const Instance& in) { return ViewToJson(View(in)); }

}  // namespace gradeflow::engine

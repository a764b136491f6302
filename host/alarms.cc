#include "host/alarms.h"

#include <algorithm>

namespace gradeflow::host {

std::string_view Alarm::State() const {
  if (shelved) return "shelved";
  if (active) return acked ? "ack" : "unack";
  return "rtn-unack";
}

namespace {

/// The event of a change of alarm `a` to `state` at `now`.
AlarmEvent EventOf(const Alarm& a, double now, std::string state) {
  AlarmEvent e;
  e.t = now;
  e.alarm = a.id;
  e.kind = a.kind;
  e.source = a.source;
  e.run = a.run;
  e.state = std::move(state);
  return e;
}

}  // namespace

void AlarmList::BeginEvaluation() {
  for (auto& a : alarms_) a.seen = false;
}

void AlarmList::Raise(const AlarmCondition& c, double now, std::vector<AlarmEvent>* events) {
  for (auto& a : alarms_) {
    if (a.key != c.key) continue;
    a.seen = true;
    if (!a.active) {  // returned to normal, unacknowledged, and active again
      a.active = true;
      a.acked = false;
      a.cleared.reset();
      a.raised = now;
      changed_ = true;
    }
    if (a.message != c.message) a.message = c.message;
    return;
  }
  Alarm a;
  a.id = next_id_++;
  a.key = c.key;
  a.kind = c.kind;
  a.source = c.source;
  a.priority = c.priority;
  a.message = c.message;
  a.run = c.run;
  a.engine_alarm = c.engine_alarm;
  a.raised = now;
  a.seen = true;
  AlarmEvent e = EventOf(a, now, "unack");
  e.message = a.message;
  events->push_back(std::move(e));
  alarms_.push_back(std::move(a));
  changed_ = true;
}

void AlarmList::EndEvaluation(double now, std::vector<AlarmEvent>* events) {
  for (auto it = alarms_.begin(); it != alarms_.end();) {
    Alarm& a = *it;
    if (a.shelved && now >= a.shelved_until) {
      a.shelved = false;
      changed_ = true;
    }
    if (!a.seen && a.active) {
      a.active = false;
      a.cleared = now;
      changed_ = true;
      events->push_back(EventOf(a, now, a.acked ? "normal" : "rtn-unack"));
    }
    if (!a.active && a.acked && !a.shelved) {
      it = alarms_.erase(it);
      changed_ = true;
    } else {
      ++it;
    }
  }
}

AlarmActionResult AlarmList::Act(std::int64_t id, std::string_view action, double duration,
                                 double now, const std::string& user, const std::string& reason) {
  using Outcome = AlarmActionResult::Outcome;
  AlarmActionResult r;
  auto it = std::find_if(alarms_.begin(), alarms_.end(), [&](const Alarm& a) { return a.id == id; });
  if (it == alarms_.end()) {
    r.outcome = Outcome::kNoSuchAlarm;
    return r;
  }
  Alarm& a = *it;
  auto refuse = [&](const char* why) {
    r.outcome = Outcome::kRefused;
    r.why = why;
    r.alarm = a;
    return r;
  };
  if (action == "acknowledge") {
    if (a.acked || a.shelved) return refuse("nothing to acknowledge");
    a.acked = true;
  } else if (action == "shelve") {
    if (a.shelved) return refuse("already shelved");
    a.shelved = true;
    a.shelved_until = now + duration;
  } else if (action == "unshelve") {
    if (!a.shelved) return refuse("not shelved");
    a.shelved = false;
  } else {
    r.outcome = Outcome::kUnknownAction;
    return r;
  }
  // An acknowledged alarm whose condition has cleared is back to normal and leaves the list.
  r.normal = !a.active && a.acked && !a.shelved;
  r.event = EventOf(a, now, r.normal ? std::string("normal") : std::string(a.State()));
  r.event.action = std::string(action);
  r.event.user = user;
  r.event.reason = reason;
  r.alarm = a;
  if (r.normal) alarms_.erase(it);
  changed_ = true;
  return r;
}

void AlarmList::Restore(std::vector<Alarm> alarms, std::int64_t next_id) {
  alarms_ = std::move(alarms);
  next_id_ = next_id;
  changed_ = true;
}

}  // namespace gradeflow::host

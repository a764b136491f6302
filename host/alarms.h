#pragma once
/// @file
/// The host's alarm list (ISA-18.2 states): alarms raised by conditions the loop evaluates
/// each scan (bad quality, overflow, loop deviation, chart supervision, incomplete records),
/// acknowledged, shelved and unshelved by operators, and leaving the list when acknowledged and
/// back to normal. Plain values: no JSON, no HTTP. The loop thread owns the list; the journal
/// copies its alarms.
///
/// One evaluation per scan: BeginEvaluation(), Raise() for every condition that holds,
/// EndEvaluation(). The state changes are returned as AlarmEvent values, in order, for the
/// event log.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gradeflow::host {

/// One alarm of the list.
struct Alarm {
  std::int64_t id{0};
  std::string key;     ///< what the alarm is about, unique among the listed alarms
  std::string kind;    ///< supervision, overflow, bad-quality, deviation, loop, records
  std::string source;  ///< tag, loop, step or "store"
  std::string priority;  ///< high, medium
  std::string message;
  std::string run;             ///< the run it belongs to, "" none
  std::int64_t engine_alarm{0};  ///< kind supervision: the chart instance's alarm seq
  bool active{true};   ///< the condition holds
  bool acked{false};
  bool shelved{false};
  double shelved_until{0};  ///< s of plant time (while shelved)
  double raised{0};         ///< s of plant time, the last time the condition began
  std::optional<double> cleared;  ///< s of plant time, when the condition last ended
  bool seen{false};  ///< scratch of an evaluation: the condition was raised in it

  /// "shelved", "unack", "ack" or "rtn-unack" (returned to normal, unacknowledged).
  std::string_view State() const;
};

/// A condition that holds in this evaluation.
struct AlarmCondition {
  std::string_view key;
  std::string_view kind;
  std::string_view source;
  std::string_view priority;
  std::string_view message;
  std::string_view run;
  std::int64_t engine_alarm{0};
};

/// A change of an alarm's state, for the event log ("alarm-state").
struct AlarmEvent {
  double t{0};
  std::int64_t alarm{0};
  std::string kind, source, run;
  std::string state;    ///< unack (raised), rtn-unack, normal, ack, shelved
  std::string message;  ///< raised: the alarm's message
  std::string action;   ///< an operator's action: acknowledge, shelve, unshelve
  std::string user, reason;
};

/// What an operator's action did.
struct AlarmActionResult {
  enum class Outcome : std::uint8_t {
    kDone,
    kNoSuchAlarm,    ///< no alarm with that id in the list
    kUnknownAction,  ///< not acknowledge, shelve or unshelve
    kRefused,        ///< not possible in the alarm's state (why)
  };
  Outcome outcome{Outcome::kDone};
  std::string why;
  Alarm alarm;          ///< the alarm after the action (kDone), or as it is (kRefused)
  bool normal{false};   ///< kDone: acknowledged and back to normal; it left the list
  AlarmEvent event;     ///< kDone: the change to log
};

class AlarmList {
 public:
  /// Starts an evaluation: every alarm counts as not raised until Raise() names its key.
  void BeginEvaluation();
  /// A condition that holds at `now`. A new key raises a new alarm (unack, with an event); an
  /// alarm that had returned to normal unacknowledged is active again (unack, raised now).
  void Raise(const AlarmCondition& c, double now, std::vector<AlarmEvent>* events);
  /// Ends the evaluation: shelving that expired ends; the alarms whose condition was not raised
  /// clear (an event: rtn-unack, or normal when acknowledged); acknowledged alarms back to
  /// normal and not shelved leave the list.
  void EndEvaluation(double now, std::vector<AlarmEvent>* events);

  /// An operator's action ("acknowledge", "shelve" for `duration` s, "unshelve") on alarm `id`.
  AlarmActionResult Act(std::int64_t id, std::string_view action, double duration, double now,
                        const std::string& user, const std::string& reason);

  /// The listed alarms, oldest first.
  const std::vector<Alarm>& alarms() const { return alarms_; }
  std::int64_t next_id() const { return next_id_; }
  /// Whether the list changed since the last call (and clears the flag).
  bool TakeChanged() {
    const bool c = changed_;
    changed_ = false;
    return c;
  }
  /// Replaces the list (a restored journal); ids continue at `next_id`.
  void Restore(std::vector<Alarm> alarms, std::int64_t next_id);

 private:
  std::vector<Alarm> alarms_;
  std::int64_t next_id_{1};
  bool changed_{true};
};

}  // namespace gradeflow::host

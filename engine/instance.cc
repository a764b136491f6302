#include "engine/instance.h"
#include "base/text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

namespace gradeflow::engine {

using charts::Chart;
using charts::CompiledAction;
using charts::Step;
using charts::StepKind;
using charts::Transition;

const char* RunStateName(RunState s) {
  switch (s) {
    case RunState::kIdle: return "idle";
    case RunState::kRunning: return "running";
    case RunState::kHeld: return "held";
    case RunState::kComplete: return "complete";
    case RunState::kStopped: return "stopped";
    case RunState::kAborted: return "aborted";
  }
  return "?";
}

std::optional<RunState> ParseRunState(std::string_view s) {
  for (int k = 0; k <= static_cast<int>(RunState::kAborted); ++k)
    if (s == RunStateName(static_cast<RunState>(k))) return static_cast<RunState>(k);
  return std::nullopt;
}

const char* EventTypeName(EventType t) {
  switch (t) {
    case EventType::kActivated: return "activation";
    case EventType::kDeactivated: return "deactivation";
    case EventType::kAborted: return "abort";
    case EventType::kFired: return "firing";
    case EventType::kRequest: return "request";
    case EventType::kWithdrawn: return "withdrawal";
    case EventType::kAcknowledged: return "acknowledgement";
    case EventType::kAlarm: return "alarm";
    case EventType::kAlarmAcknowledged: return "alarm-acknowledgement";
    case EventType::kCommand: return "command";
    case EventType::kRefused: return "refusal";
    case EventType::kRunState: return "run-state";
    case EventType::kMode: return "mode";
    case EventType::kWarning: return "warning";
    case EventType::kError: return "error";
    case EventType::kTakeover: return "takeover";
    case EventType::kQuality: return "quality";
    case EventType::kLapsed: return "lapse";
    case EventType::kBreak: return "breakpoint";
  }
  return "?";
}

const char* WithdrawReasonText(WithdrawReason r) {
  switch (r) {
    case WithdrawReason::kConditionFalse: return "the condition is false";
    case WithdrawReason::kNotEnabled: return "the transition is no longer enabled";
    case WithdrawReason::kModeChanged: return "the transition is no longer semi-automatic";
    case WithdrawReason::kStopped: return "the run was stopped";
    case WithdrawReason::kAborted: return "the run was aborted";
    case WithdrawReason::kCompleted: return "the run completed";
  }
  return "?";
}

const char* LapseReasonText(LapseReason r) {
  switch (r) {
    case LapseReason::kPrecedence: return "another firing took precedence";
    case LapseReason::kNotEnabled: return "the transition was no longer enabled";
    case LapseReason::kModeLeft: return "it left manual mode before the next scan";
    case LapseReason::kStopped: return "the run was stopped";
    case LapseReason::kAborted: return "the run was aborted";
    case LapseReason::kAlreadyActive: return "a firing had activated the step in the same scan";
    case LapseReason::kNotActive: return "a firing had deactivated the step in the same scan";
    case LapseReason::kMacroInactive: return "its macro step was no longer active";
  }
  return "?";
}

namespace {

inline std::size_t U(Index i) { return static_cast<std::size_t>(i); }

double Coerce(charts::ValueType t, double v) { return tags::Coerce(t, v); }

constexpr double kTimeEpsilon = 1e-9;

// Chart time and step times have a resolution of one nanosecond: sums and differences of
// times are rounded to it, so that a step activated at 3.8 s reads S.t = 0.5 exactly at 4.3 s.
inline double SnapTime(double t) { return std::round(t * 1e9) / 1e9; }


}  // namespace

Instance::Instance(std::shared_ptr<const Chart> chart, tags::TagTable* table, Options options)
    : chart_(std::move(chart)), table_(table), options_(std::move(options)) {
  if (!chart_) throw std::invalid_argument("Instance: no chart");
  if (!table_) throw std::invalid_argument("Instance: no tag table");
  const Chart& c = *chart_;
  const auto& L = c.layout();
  std::string missing;
  for (const auto& t : c.tags()) {
    auto i = table_->Find(t.name);
    if (!i) {
      missing += (missing.empty() ? "" : ", ") + t.name;
      continue;
    }
    binding_.push_back(*i);
    slot_type_.push_back(table_->info(*i).type);
  }
  if (!missing.empty())
    throw std::invalid_argument("the tag table lacks tags the chart uses: " + missing);
  for (const auto& v : c.def().variables) slot_type_.push_back(v.type);
  initial_slots_.assign(L.size, 0.0);
  for (std::size_t i = 0; i < c.def().variables.size(); ++i)
    initial_slots_[L.variables_begin + i] = c.def().variables[i].initial;

  const std::size_t ns = c.num_steps();
  claimed_.assign(ns, -1);
  claimed_by_.assign(ns, kNone);
  deactivated_.assign(ns, -1);
  aborting_.assign(ns, -1);
  entered_.assign(ns, -1);
  entered_by_.assign(ns, kNone);
  forced_now_.reserve(16);
  dirty_stamp_.assign(L.variables_begin, -1);
  bad_.assign(L.variables_begin, 0);
  dirty_.reserve(L.variables_begin);
  n_stamp_.assign(L.x_begin, -1);
  n_before_.assign(L.x_begin, 0);
  n_toucher_.assign(L.x_begin, kNone);
  n_dirty_.reserve(L.x_begin);
  q_changed_.assign(c.iec_actions().size(), 0);
  scan_image_.reserve(L.size);
  marked_.reserve(c.num_transitions());
  fire_.reserve(c.num_transitions());
  events_.reserve(options_.event_capacity);
  state_.macro_mode.assign(ns, 0);
  state_.break_step.assign(ns, 0);
  state_.break_transition.assign(c.num_transitions(), 0);
  state_.held_back.reserve(c.num_transitions());
  ResetState();
  state_.run_state = RunState::kIdle;
}

Instance::~Instance() { ReleaseTags(); }

void Instance::ReleaseTags() { table_->ReleaseAll(options_.name); }

void Instance::ResetState() {
  const Chart& c = *chart_;
  const std::size_t ns = c.num_steps();
  auto& s = state_;
  s.initialise = false;
  s.chart_time = 0;
  s.active.assign(ns, 0);
  s.active_list.clear();
  s.active_list.reserve(ns);
  s.activated_at.assign(ns, 0.0);
  std::vector<double> slots = initial_slots_;
  // Keep the tag image as the table has it.
  for (std::size_t i = 0; i < binding_.size(); ++i) slots[i] = table_->value(binding_[i]);
  s.slots = std::move(slots);
  s.ramp_start.assign(ns, 0.0);
  s.ramp_target.assign(ns, 0.0);
  s.ramp_duration.assign(ns, 0.0);
  s.table_cursor.assign(ns, 0);
  s.element_value.assign(ns, 0.0);
  s.n_count.assign(c.layout().x_begin, 0);
  s.supervision_from.assign(ns, 0.0);
  s.timed_out.assign(ns, 0);
  s.suggestion.assign(c.layout().variables_begin, 0.0);
  s.suggested_by.assign(c.layout().variables_begin, kNone);
  s.requests.clear();
  s.requests.reserve(c.num_transitions());
  s.alarms.clear();
  s.alarms.reserve(64);
  s.forced_fire.clear();
  s.forced_fire.reserve(16);
  s.forced_step.clear();
  s.forced_step.reserve(16);
  s.error = false;
  s.quality_blocked.assign(c.num_transitions(), 0);
  s.actions.assign(c.iec_actions().size(), ActionControl{});
  s.paused_transition = kNone;
  s.paused_step = kNone;
  s.held_back.clear();
  s.advance = 0;
  s.pass_breaks = false;
}

void Instance::Restore(const InstanceState& st) {
  const Chart& c = *chart_;
  const std::size_t ns = c.num_steps();
  const auto& L = c.layout();
  auto check = [&](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("state does not fit the chart: ") + what);
  };
  check(st.active.size() == ns && st.activated_at.size() == ns && st.ramp_start.size() == ns &&
            st.ramp_target.size() == ns && st.ramp_duration.size() == ns &&
            st.table_cursor.size() == ns && st.element_value.size() == ns &&
            st.supervision_from.size() == ns && st.timed_out.size() == ns &&
            st.macro_mode.size() == ns,
        "per-step arrays");
  check(st.slots.size() == L.size, "slots");
  check(st.quality_blocked.size() == c.num_transitions(), "quality flags");
  check(st.actions.size() == c.iec_actions().size(), "action controls");
  for (const auto& ac : st.actions)
    check(ac.holder == kNone || (ac.holder >= 0 && U(ac.holder) < ns), "action control holders");
  check(st.n_count.size() == L.x_begin, "N counts");
  check(st.suggestion.size() == L.variables_begin && st.suggested_by.size() == L.variables_begin,
        "suggestions");
  for (Index s : st.active_list) check(s >= 0 && U(s) < ns && st.active[U(s)], "active list");
  check(std::is_sorted(st.active_list.begin(), st.active_list.end()), "active list order");
  for (const auto& r : st.requests)
    check(r.transition >= 0 && U(r.transition) < c.num_transitions(), "requests");
  for (const auto& a : st.alarms) check(a.step >= 0 && U(a.step) < ns, "alarms");
  for (Index t : st.forced_fire) check(t >= 0 && U(t) < c.num_transitions(), "forced firings");
  for (const auto& fs : st.forced_step) check(fs.first >= 0 && U(fs.first) < ns, "forced steps");
  for (std::size_t i = 0; i < ns; ++i)
    check(st.table_cursor[i] >= 0 &&
              (c.step(static_cast<Index>(i)).table.empty() ||
               U(st.table_cursor[i]) < c.step(static_cast<Index>(i)).table.size()),
          "table cursors");
  check(st.break_step.empty() || st.break_step.size() == ns, "step breakpoints");
  check(st.break_transition.empty() || st.break_transition.size() == c.num_transitions(),
        "transition breakpoints");
  check(st.paused_step == kNone || (st.paused_step >= 0 && U(st.paused_step) < ns), "paused step");
  check(st.paused_transition == kNone ||
            (st.paused_transition >= 0 && U(st.paused_transition) < c.num_transitions()),
        "paused transition");
  for (Index t : st.held_back) check(t >= 0 && U(t) < c.num_transitions(), "held-back firings");
  check(st.advance >= 0, "scans to advance");
  state_ = st;
  // A state saved before breakpoints existed has none.
  if (state_.break_step.empty()) state_.break_step.assign(ns, 0);
  if (state_.break_transition.empty()) state_.break_transition.assign(c.num_transitions(), 0);
  state_.held_back.reserve(c.num_transitions());
  CountBreakpoints();
  advanced_ = state_.advance;
  state_.active_list.reserve(ns);
  state_.requests.reserve(c.num_transitions());
  for (std::uint32_t slot : dirty_) dirty_stamp_[slot] = -1;
  dirty_.clear();
  for (std::uint32_t n : n_dirty_) n_stamp_[n] = -1;
  n_dirty_.clear();
}

double Instance::Since(Index step) const {
  return SnapTime(state_.chart_time - state_.activated_at[U(step)]);
}

// ---- Modes ------------------------------------------------------------------------------------

Mode Instance::EffectiveModeOfStep(Index step) const {
  for (Index p = chart_->step(step).parent; p != kNone; p = chart_->step(p).parent) {
    if (state_.macro_mode[U(p)]) return static_cast<Mode>(state_.macro_mode[U(p)] - 1);
    if (chart_->step(p).mode) return *chart_->step(p).mode;
  }
  return state_.mode;
}

Mode Instance::EffectiveModeOfTransition(Index transition) const {
  for (Index p = chart_->transition(transition).parent; p != kNone; p = chart_->step(p).parent) {
    if (state_.macro_mode[U(p)]) return static_cast<Mode>(state_.macro_mode[U(p)] - 1);
    if (chart_->step(p).mode) return *chart_->step(p).mode;
  }
  return state_.mode;
}

bool Instance::Enabled(Index ti) const {
  const Transition& t = chart_->transition(ti);
  for (Index s : t.from) {
    if (!state_.active[U(s)]) return false;
    if (!t.exception) {
      const Step& st = chart_->step(s);
      if (st.kind == StepKind::kMacro && !state_.active[U(st.exit)]) return false;
    }
  }
  return true;
}

bool Instance::Blocked(Index step) const {
  for (const auto& a : state_.alarms)
    if (a.step == step && a.blocking && !a.acknowledged) return true;
  return false;
}

Request* Instance::FindRequest(Index transition) {
  for (auto& r : state_.requests)
    if (r.transition == transition) return &r;
  return nullptr;
}

void Instance::Withdraw(std::size_t k, WithdrawReason why) {
  auto& s = state_;
  Emit(EventType::kWithdrawn, s.requests[k].transition, kNone, s.requests[k].seq, 0,
       static_cast<std::uint8_t>(why));
  s.requests.erase(s.requests.begin() + static_cast<std::ptrdiff_t>(k));
}

void Instance::WithdrawAll(WithdrawReason why) {
  while (!state_.requests.empty()) Withdraw(0, why);
}

void Instance::Lapse(CommandKind kind, Index element, LapseReason why, Index other, bool on) {
  Emit(EventType::kLapsed, element, other, static_cast<std::int64_t>(kind), on ? 1 : 0,
       static_cast<std::uint8_t>(why));
}

void Instance::LapseQueued(LapseReason why) {
  auto& s = state_;
  for (Index ti : s.forced_fire) Lapse(CommandKind::kFire, ti, why);
  for (const auto& [step, on] : s.forced_step) Lapse(CommandKind::kStep, step, why, kNone, on);
  s.forced_fire.clear();
  s.forced_step.clear();
}

void Instance::ReportLostFirings() {
  const Chart& c = *chart_;
  for (Index ti : forced_now_) {
    if (std::binary_search(fire_.begin(), fire_.end(), ti)) continue;
    // The winner: a firing that shares a preceding step, or an exception transition of an
    // enclosing macro step (or of the preceding macro step itself).
    const Transition& t = c.transition(ti);
    Index winner = kNone;
    for (Index w : fire_) {
      const Transition& tw = c.transition(w);
      for (Index f : t.from) {
        if (std::find(tw.from.begin(), tw.from.end(), f) != tw.from.end()) winner = w;
        if (tw.exception)
          for (Index p = c.step(f).parent; p != kNone; p = c.step(p).parent)
            if (p == tw.from[0]) winner = w;
      }
      if (winner != kNone) break;
    }
    Lapse(CommandKind::kFire, ti, LapseReason::kPrecedence, winner);
  }
  forced_now_.clear();
}

// ---- Events -----------------------------------------------------------------------------------

void Instance::Emit(EventType type, Index element, Index other, std::int64_t seq, double value,
                    std::uint8_t code) {
  Event& e = events_.emplace_back();
  e.type = type;
  e.scan = state_.scan;
  e.time = event_time_;
  e.element = element;
  e.other = other;
  e.seq = seq;
  e.value = value;
  e.code = code;
}

void Instance::SetRunState(RunState s) {
  state_.run_state = s;
  if (s == RunState::kComplete || s == RunState::kStopped || s == RunState::kAborted ||
      s == RunState::kIdle)
    ReleaseTags();
  Emit(EventType::kRunState, kNone, kNone, 0, 0, static_cast<std::uint8_t>(s));
}

// ---- Writing ----------------------------------------------------------------------------------

void Instance::Assign(expr::Slot slot, double v, Index step) {
  const auto& L = chart_->layout();
  if (slot < L.variables_begin) {
    if (step != kNone && EffectiveModeOfStep(step) == Mode::kManual) {
      state_.suggestion[slot] = v;
      state_.suggested_by[slot] = step;
      return;
    }
    state_.slots[slot] = Coerce(slot_type_[slot], v);
    if (dirty_stamp_[slot] != stamp_) {
      dirty_stamp_[slot] = stamp_;
      dirty_.push_back(slot);
    }
  } else {
    state_.slots[slot] = Coerce(slot_type_[slot], v);
  }
}

void Instance::RunActions(const std::vector<CompiledAction>& actions, Index step) {
  for (const auto& a : actions)
    for (const auto& st : a.statements) Assign(st.target, st.value.Evaluate(state_.slots.data()), step);
}

void Instance::WriteOutputs() {
  for (std::uint32_t slot : dirty_) {
    const std::string& owner = table_->claimant(binding_[slot]);
    // A tag an operator took over is no longer written by the chart.
    if (owner.empty() || owner == options_.name) {
      if (table_->Writable(binding_[slot], options_.name)) {
        table_->Write(binding_[slot], state_.slots[slot], event_time_, options_.name);
      } else if (slot < lock_warned_.size() && !lock_warned_[slot]) {
        // Locked by its source now (a loop output in auto): the write is dropped, once said.
        lock_warned_[slot] = 1;
        Event& e = events_.emplace_back();
        e.type = EventType::kWarning;
        e.code = static_cast<std::uint8_t>(WarningKind::kWriteDropped);
        e.scan = state_.scan;
        e.time = event_time_;
        e.text = chart_->tags()[slot].name;
        e.detail = "write dropped: '" + e.text + "' " + table_->lock_reason(binding_[slot]);
      }
    }
    dirty_stamp_[slot] = -1;
  }
  dirty_.clear();
}

void Instance::UpdateElement(Index si, bool entering) {
  const Step& st = chart_->step(si);
  auto& s = state_;
  const double* slots = s.slots.data();
  switch (st.kind) {
    case StepKind::kStepChange:
      if (entering) {
        s.element_value[U(si)] = st.value.Evaluate(slots);
        Assign(st.tag, s.element_value[U(si)], si);
      }
      break;
    case StepKind::kRamp: {
      if (entering) {
        s.ramp_start[U(si)] = s.slots[st.tag];
        s.ramp_target[U(si)] = st.value.Evaluate(slots);
        s.ramp_duration[U(si)] = st.duration.Evaluate(slots);
        s.element_value[U(si)] = s.ramp_start[U(si)];
        return;  // written by the periodic phase of this scan
      }
      const double tau = Since(si);
      const double d = s.ramp_duration[U(si)];
      double v;
      if (!(d > 0) || tau >= d - kTimeEpsilon)
        v = s.ramp_target[U(si)];
      else
        v = s.ramp_start[U(si)] + (s.ramp_target[U(si)] - s.ramp_start[U(si)]) * (tau / d);
      s.element_value[U(si)] = v;
      Assign(st.tag, v, si);
      break;
    }
    case StepKind::kFunctionTable: {
      if (entering) {
        s.table_cursor[U(si)] = 0;
        return;
      }
      const auto& tab = st.table;
      const double tau = Since(si);
      auto c = static_cast<std::size_t>(s.table_cursor[U(si)]);
      while (c + 1 < tab.size() && tab[c + 1].t <= tau + kTimeEpsilon) ++c;
      s.table_cursor[U(si)] = static_cast<std::int32_t>(c);
      double v;
      if (tau < tab[c].t || c + 1 >= tab.size()) {
        v = tab[c].value;
      } else {
        const double span = tab[c + 1].t - tab[c].t;
        v = span > 0 ? tab[c].value + (tab[c + 1].value - tab[c].value) * ((tau - tab[c].t) / span)
                     : tab[c + 1].value;
      }
      s.element_value[U(si)] = v;
      Assign(st.tag, v, si);
      break;
    }
    case StepKind::kStep:
    case StepKind::kMacro:
      break;
  }
}

void Instance::TouchN(expr::Slot n, Index step) {
  if (n_stamp_[n] == -1) {
    n_stamp_[n] = 0;
    n_before_[n] = state_.n_count[n];
    n_dirty_.push_back(n);
  }
  n_toucher_[n] = step;
}

// ---- Activation -------------------------------------------------------------------------------

void Instance::Activate(Index si) {
  auto& s = state_;
  if (s.active[U(si)]) {
    // Already active: a step holds one token, the arriving one merges with it (unsafe chart).
    if (firing_ != kNone) {
      const bool same_scan = entered_[U(si)] == stamp_;
      Emit(EventType::kWarning, si, firing_,
           same_scan ? 1 + static_cast<std::int64_t>(entered_by_[U(si)]) : 0, 0,
           static_cast<std::uint8_t>(WarningKind::kTokenMerged));
    }
    return;
  }
  if (firing_ != kNone) {
    entered_[U(si)] = stamp_;
    entered_by_[U(si)] = firing_;
  }
  const Step& st = chart_->step(si);
  const auto& L = chart_->layout();
  s.active[U(si)] = 1;
  s.active_list.insert(std::upper_bound(s.active_list.begin(), s.active_list.end(), si), si);
  s.activated_at[U(si)] = s.chart_time;
  s.slots[L.x_begin + U(si)] = 1;
  s.slots[L.t_begin + U(si)] = 0;
  s.slots[L.n_begin + U(si)] += 1;
  s.supervision_from[U(si)] = s.chart_time;
  s.timed_out[U(si)] = 0;
  Emit(EventType::kActivated, si);
  RunActions(st.on_enter, si);
  for (expr::Slot n : st.n_targets) {
    TouchN(n, si);
    ++s.n_count[n];
  }
  UpdateElement(si, true);
  // IEC: a time-related association sets its action's T input when its step is activated.
  for (std::int32_t ai : st.associations) {
    const charts::IecAssociation& as = chart_->associations()[U(ai)];
    if (!charts::IsTimeQualifier(as.qualifier)) continue;
    const double d = as.duration.Evaluate(s.slots.data());
    s.actions[U(as.action)].duration = d > 0 ? d : 0;  // negative or NaN: 0
  }
  if (st.kind == StepKind::kMacro) Activate(st.enter);
}

void Instance::Deactivate(Index si, bool abort) {
  auto& s = state_;
  if (!s.active[U(si)]) return;
  const Step& st = chart_->step(si);
  const auto& L = chart_->layout();
  if (st.kind == StepKind::kMacro) {
    // The first active step after the macro step within its inside is a direct child: a deeper
    // step is active only with its own macro step, which comes before it.
    for (;;) {
      auto it = std::upper_bound(s.active_list.begin(), s.active_list.end(), si);
      if (it == s.active_list.end() || *it >= st.inside_end) break;
      Deactivate(*it, abort);
    }
  }
  // A ramp or function table left in the scan its end is reached writes its final value first
  // (its transition may test the same instant); left earlier, it leaves the tag where it is.
  if (!abort && (st.kind == StepKind::kRamp || st.kind == StepKind::kFunctionTable)) {
    const double tau = Since(si);
    const double end = st.kind == StepKind::kRamp ? s.ramp_duration[U(si)] : st.table.back().t;
    if (tau >= end - kTimeEpsilon) UpdateElement(si, false);
  }
  s.active[U(si)] = 0;
  s.active_list.erase(std::lower_bound(s.active_list.begin(), s.active_list.end(), si));
  s.slots[L.x_begin + U(si)] = 0;
  s.slots[L.t_begin + U(si)] = Since(si);
  deactivated_[U(si)] = stamp_;
  Emit(abort ? EventType::kAborted : EventType::kDeactivated, si);
  RunActions(abort ? st.on_abort : st.on_exit, si);
  for (expr::Slot n : st.n_targets) {
    TouchN(n, si);
    --s.n_count[n];
  }
}

std::int64_t Instance::BadTagRead(const expr::Program& p) const {
  const auto end = chart_->layout().variables_begin;
  for (expr::Slot r : p.reads()) {
    if (r >= end) break;  // reads are sorted; tags come first
    if (bad_[r]) return r;
  }
  return kNone;
}

// ---- Scan phases ------------------------------------------------------------------------------

void Instance::ReadInputs() {
  auto& s = state_;
  any_bad_ = false;
  for (std::size_t i = 0; i < binding_.size(); ++i) {
    s.slots[i] = table_->value(binding_[i]);
    const bool bad = table_->quality(binding_[i]) == tags::Quality::kBad;
    bad_[i] = bad;
    any_bad_ |= bad;
  }
  const auto t_begin = chart_->layout().t_begin;
  for (Index a : s.active_list) s.slots[t_begin + U(a)] = Since(a);
}

void Instance::Supervise() {
  auto& s = state_;
  for (Index a : s.active_list) {
    const Step& st = chart_->step(a);
    if (!st.max_time || s.timed_out[U(a)]) continue;
    if (SnapTime(s.chart_time - s.supervision_from[U(a)]) + kTimeEpsilon >= *st.max_time) {
      s.timed_out[U(a)] = 1;
      Alarm al;
      al.seq = s.next_alarm++;
      al.step = a;
      al.raised = s.clock;
      al.blocking = st.on_timeout == charts::TimeoutAction::kBlock;
      s.alarms.push_back(al);
      Emit(EventType::kAlarm, a, kNone, al.seq, *st.max_time, al.blocking ? 1 : 0);
    }
  }
}

void Instance::Mark() {
  auto& s = state_;
  marked_.clear();
  const double* slots = s.slots.data();
  auto consider = [&](Index ti) {
    const Transition& t = chart_->transition(ti);
    if (!Enabled(ti)) return;
    if (!t.exception)  // a supervision alarm never blocks an exception transition
      for (Index f : t.from)
        if (Blocked(f)) return;
    const Mode mode = EffectiveModeOfTransition(ti);
    if (mode == Mode::kManual) return;
    bool cond = t.condition_constant_true || t.condition.Test(slots);
    if (any_bad_ || s.quality_blocked[U(ti)]) {
      // A condition that reads a tag of bad quality does not fire; say so once.
      const std::int64_t bad = any_bad_ ? BadTagRead(t.condition) : kNone;
      if (cond && bad != kNone) {
        cond = false;
        if (!s.quality_blocked[U(ti)]) {
          s.quality_blocked[U(ti)] = 1;
          Emit(EventType::kQuality, ti, kNone, bad, 0, 1);
        }
      } else if (s.quality_blocked[U(ti)]) {
        s.quality_blocked[U(ti)] = 0;
        Emit(EventType::kQuality, ti, kNone, bad, 0, 0);
      }
    }
    if (mode == Mode::kSemi && t.confirm) {
      Request* r = FindRequest(ti);
      if (cond) {
        if (!r) {
          Request nr;
          nr.seq = s.next_request++;
          nr.transition = ti;
          nr.since = s.clock;
          nr.since_scan = s.scan;
          s.requests.push_back(nr);
          Emit(EventType::kRequest, ti, kNone, nr.seq);
        } else if (r->acknowledged) {
          marked_.push_back(ti);
        }
      } else if (r) {
        Withdraw(static_cast<std::size_t>(r - s.requests.data()), WithdrawReason::kConditionFalse);
      }
      return;
    }
    if (cond) marked_.push_back(ti);
  };
  for (Index a : s.active_list) {
    const Step& st = chart_->step(a);
    for (Index ti : st.exceptions) consider(ti);
    for (Index ti : st.out)
      if (chart_->transition(ti).from[0] == a) consider(ti);
  }
  // Operator firings (manual mode): marked whatever their condition; one that is no longer
  // enabled lapses, and one that loses to another firing lapses after the resolution.
  for (Index ti : s.forced_fire) {
    if (!Enabled(ti)) {
      Lapse(CommandKind::kFire, ti, LapseReason::kNotEnabled);
      continue;
    }
    forced_now_.push_back(ti);
    if (std::find(marked_.begin(), marked_.end(), ti) == marked_.end()) marked_.push_back(ti);
  }
  s.forced_fire.clear();
  std::sort(marked_.begin(), marked_.end());
}

void Instance::Resolve() {
  ++stamp_;
  fire_.clear();
  if (marked_.empty()) return;
  // Exception transitions abort their macro step: nothing inside it, and no ordinary transition
  // from it, fires.
  bool any_exception = false;
  for (Index ti : marked_)
    if (chart_->transition(ti).exception) {
      aborting_[U(chart_->transition(ti).from[0])] = stamp_;
      any_exception = true;
    }
  if (any_exception) {
    auto lost = [&](Index ti) {
      const Transition& t = chart_->transition(ti);
      Index f = t.from[0];
      if (!t.exception && aborting_[U(f)] == stamp_) return true;
      for (Index p = chart_->step(f).parent; p != kNone; p = chart_->step(p).parent)
        if (aborting_[U(p)] == stamp_) return true;
      return false;
    };
    marked_.erase(std::remove_if(marked_.begin(), marked_.end(), lost), marked_.end());
  }
  const auto policy = chart_->options().alternatives;
  if (policy == charts::AlternativePolicy::kPriority) {
    // A total order (ties by document order), so std::sort is deterministic and needs no buffer.
    std::sort(marked_.begin(), marked_.end(), [&](Index a, Index b) {
      const Transition& ta = chart_->transition(a);
      const Transition& tb = chart_->transition(b);
      if (ta.exception != tb.exception) return ta.exception;
      auto pa = ta.has_priority ? ta.priority : INT64_MAX;
      auto pb = tb.has_priority ? tb.priority : INT64_MAX;
      if (pa != pb) return pa < pb;
      return a < b;
    });
  } else if (any_exception) {
    std::sort(marked_.begin(), marked_.end(), [&](Index a, Index b) {
      const bool ea = chart_->transition(a).exception, eb = chart_->transition(b).exception;
      if (ea != eb) return ea;
      return a < b;
    });
  }
  for (Index ti : marked_) {
    const Transition& t = chart_->transition(ti);
    Index conflict = kNone;
    for (Index f : t.from)
      if (claimed_[U(f)] == stamp_) {
        conflict = claimed_by_[U(f)];
        break;
      }
    if (conflict != kNone) {
      if (policy == charts::AlternativePolicy::kFireAll) {
        Emit(EventType::kWarning, conflict, ti);
      } else {
        continue;  // lost to a higher-priority alternative
      }
    }
    for (Index f : t.from) {
      if (claimed_[U(f)] != stamp_) {
        claimed_[U(f)] = stamp_;
        claimed_by_[U(f)] = ti;
      }
    }
    fire_.push_back(ti);
  }
  std::sort(fire_.begin(), fire_.end());
}

void Instance::Fire() {
  auto& s = state_;
  // The firing of a transition with an acknowledged request answers it: the firing event names
  // the request and closes it.
  for (Index ti : fire_) {
    const Request* r = FindRequest(ti);
    Emit(EventType::kFired, ti, kNone, r && r->acknowledged ? r->seq : 0);
  }
  for (Index ti : fire_) {
    const Transition& t = chart_->transition(ti);
    for (Index f : t.from) Deactivate(f, t.exception);
  }
  for (Index ti : fire_) {
    firing_ = ti;
    for (Index to : chart_->transition(ti).to) Activate(to);
  }
  firing_ = kNone;
  for (Index ti : fire_) {
    if (Request* r = FindRequest(ti)) {
      const auto k = static_cast<std::size_t>(r - s.requests.data());
      if (r->acknowledged) s.requests.erase(s.requests.begin() + static_cast<std::ptrdiff_t>(k));
      else Withdraw(k, WithdrawReason::kModeChanged);  // fired otherwise: not answered
    }
  }
}

void Instance::Periodic() {
  auto& s = state_;
  for (std::size_t k = 0; k < s.active_list.size(); ++k) {
    Index a = s.active_list[k];
    const Step& st = chart_->step(a);
    if (!st.periodic.empty()) RunActions(st.periodic, a);
    if (st.kind == StepKind::kRamp || st.kind == StepKind::kFunctionTable) UpdateElement(a, false);
  }
  UpdateN();
  UpdateActions();
}

// ---- IEC 61131-3 action control -----------------------------------------------------------------

namespace {

// TON: true when the input has been true for at least pt seconds of chart time.
bool OnDelayQ(OnDelay& t, bool in, double pt, double now) {
  if (!in) {
    t.on = false;
    return false;
  }
  if (!t.on) {
    t.on = true;
    t.from = now;
  }
  return SnapTime(now - t.from) + kTimeEpsilon >= pt;
}

}  // namespace

void Instance::RunAction(std::size_t i) {
  const charts::IecAction& act = chart_->iec_actions()[i];
  const ActionControl& ac = state_.actions[i];
  if (act.boolean) {
    if (q_changed_[i]) Assign(act.target, ac.q ? 1.0 : 0.0, ac.holder);
    return;
  }
  if (!ac.a) return;
  for (const auto& st : act.body) Assign(st.target, st.value.Evaluate(state_.slots.data()), ac.holder);
}

void Instance::UpdateActions() {
  const auto& acts = chart_->iec_actions();
  if (acts.empty()) return;
  auto& s = state_;
  const auto& assoc = chart_->associations();
  const double now = s.chart_time;
  const std::uint32_t q_begin = chart_->layout().q_begin;
  // First every action control, in the order of Chart::iec_actions(): its inputs are the OR of
  // its active associations (sampled on the situation after this scan's evolution).
  for (std::size_t i = 0; i < acts.size(); ++i) {
    ActionControl& ac = s.actions[i];
    bool n = false, r = false, set = false, l = false, d = false, p = false, p1 = false,
         p0 = false, sd = false, ds = false, sl = false;
    Index holder = kNone;
    for (std::int32_t ai : acts[i].associations) {
      const charts::IecAssociation& as = assoc[U(ai)];
      if (!s.active[U(as.step)]) continue;
      if (holder == kNone) holder = as.step;
      switch (as.qualifier) {
        case charts::Qualifier::kN: n = true; break;
        case charts::Qualifier::kR: r = true; break;
        case charts::Qualifier::kS: set = true; break;
        case charts::Qualifier::kL: l = true; break;
        case charts::Qualifier::kD: d = true; break;
        case charts::Qualifier::kP: p = true; break;
        case charts::Qualifier::kP1: p1 = true; break;
        case charts::Qualifier::kP0: p0 = true; break;
        case charts::Qualifier::kSD: sd = true; break;
        case charts::Qualifier::kDS: ds = true; break;
        case charts::Qualifier::kSL: sl = true; break;
        case charts::Qualifier::kX:
        case charts::Qualifier::kA: break;  // refused by the builder in IEC charts
      }
    }
    if (holder != kNone) ac.holder = holder;
    const double pt = ac.duration;
    const bool p_trig = p && !ac.p;     // R_TRIG
    const bool p1_trig = p1 && !ac.p1;  // R_TRIG
    const bool p0_trig = !p0 && ac.p0;  // F_TRIG: true at the last evaluation, false now
    ac.p = p;
    ac.p1 = p1;
    ac.p0 = p0;
    ac.s_ff = !r && (ac.s_ff || set);
    const bool l_q = OnDelayQ(ac.l_tmr, l, pt, now);
    const bool d_q = OnDelayQ(ac.d_tmr, d, pt, now);
    ac.sd_ff = !r && (ac.sd_ff || sd);
    const bool sd_q = OnDelayQ(ac.sd_tmr, ac.sd_ff, pt, now);
    const bool ds_q = OnDelayQ(ac.ds_tmr, ds, pt, now);
    ac.ds_ff = !r && (ac.ds_ff || ds_q);
    ac.sl_ff = !r && (ac.sl_ff || sl);
    const bool sl_q = OnDelayQ(ac.sl_tmr, ac.sl_ff, pt, now);
    const bool q = !r && (n || p_trig || (l && !l_q) || d_q || sd_q || ac.ds_ff ||
                          (ac.sl_ff && !sl_q) || ac.s_ff);
    const bool q_fall = ac.q && !q;  // the final scan
    q_changed_[i] = ac.q != q;
    ac.q = q;
    ac.a = q || q_fall || p1_trig || p0_trig;
    s.slots[q_begin + i] = q ? 1 : 0;
  }
  // Then the bodies and boolean actions, in the same order; every body sees every Q of this scan.
  for (std::size_t i = 0; i < acts.size(); ++i) RunAction(i);
}

void Instance::AbortActions() {
  const auto& acts = chart_->iec_actions();
  auto& s = state_;
  const std::uint32_t q_begin = chart_->layout().q_begin;
  // Every action is reset: an active one runs its final scan (Q = 0); nothing else runs.
  for (std::size_t i = 0; i < acts.size(); ++i) {
    ActionControl& ac = s.actions[i];
    const Index holder = ac.holder;
    const bool was = ac.q;
    ac = ActionControl{};
    ac.holder = holder;
    ac.a = was;
    q_changed_[i] = was;
    s.slots[q_begin + i] = 0;
  }
  for (std::size_t i = 0; i < acts.size(); ++i) RunAction(i);
  for (auto& ac : s.actions) ac.a = false;
}

void Instance::UpdateN() {
  auto& s = state_;
  // N actions: true while some active step holds the name.
  for (std::uint32_t n : n_dirty_) {
    n_stamp_[n] = -1;
    if ((n_before_[n] > 0) == (s.n_count[n] > 0)) continue;  // held before and after, or neither
    Index holder = kNone;
    // The mode of a holder decides whether a tag is written: find one active holder, if any.
    for (Index a : s.active_list) {
      const auto& nt = chart_->step(a).n_targets;
      if (std::find(nt.begin(), nt.end(), n) != nt.end()) {
        holder = a;
        break;
      }
    }
    // Released by every step: the mode of the step that released it last decides.
    Assign(n, s.n_count[n] > 0 ? 1.0 : 0.0, holder != kNone ? holder : n_toucher_[n]);
  }
  n_dirty_.clear();
}

bool Instance::Completed() const {
  // An empty marking (manual mode: the operator switched off the last step) is not the end.
  if (state_.active_list.empty()) return false;
  const bool finals = chart_->has_final_steps();
  for (Index a : state_.active_list) {
    const Step& st = chart_->step(a);
    if (st.parent != kNone) continue;
    if (finals) {
      // A chart that marks its final steps ends when every active top-level step is final.
      if (!st.final) return false;
    } else if (!st.out.empty() || !st.exceptions.empty()) {
      return false;  // the fallback: no active top-level step has an outgoing transition
    }
    if (st.kind == StepKind::kMacro && !state_.active[U(st.exit)]) return false;
  }
  return true;
}

ScanResult Instance::Scan(double now) noexcept {
  ScanResult r;
  auto& s = state_;
  ++s.scan;
  double dt = now - s.clock;
  if (!(dt > 0)) dt = 0;
  s.clock = now;
  event_time_ = now;
  // Held with scans to advance: this scan runs as if running, and the run stays held.
  const bool advancing = s.run_state == RunState::kHeld && s.advance > 0;
  if (s.run_state != RunState::kRunning && !advancing) return r;
  r.ran = true;
  if (advancing) {
    --s.advance;
    s.paused_transition = kNone;
    s.paused_step = kNone;
    s.held_back.clear();
  }
  // The first scan after a resume or an advance fires past transition breakpoints: the firing a
  // breakpoint held back happens (when its condition is still true).
  const bool check_breaks = !s.pass_breaks && any_break_transition_;
  s.pass_breaks = false;
  bool hit = false;
  const std::size_t events_before = events_.size();
  ++stamp_;
  if (s.initialise) {
    s.initialise = false;
    ReadInputs();
    for (Index i : chart_->initial_steps()) Activate(i);
  } else {
    s.chart_time = SnapTime(s.chart_time + dt);
    ReadInputs();
    // While breakpoints are set or the run advances, keep the image the conditions are
    // evaluated on, so a display can say why what fired fired (scan_image()).
    if (advancing || any_break_transition_ || any_break_step_) {
      scan_image_.assign(s.slots.begin(), s.slots.end());
      traced_scan_ = s.scan;
    }
    Supervise();
    // Requests of transitions that left semi-automatic mode are withdrawn before anything can
    // fire them (in auto they then fire when true; in manual on the operator's command).
    for (std::size_t k = 0; k < s.requests.size();) {
      if (EffectiveModeOfTransition(s.requests[k].transition) != Mode::kSemi)
        Withdraw(k, WithdrawReason::kModeChanged);
      else
        ++k;
    }
    const std::int64_t evolution_begin = stamp_;  // deactivations of this scan's firings: later
    const bool stable = chart_->options().evolution == charts::EvolutionPolicy::kUntilStable;
    int iterations = 0;
    for (;;) {
      Mark();
      Resolve();
      if (check_breaks && !fire_.empty() && HoldAtBreakpoint()) {
        hit = true;
        break;
      }
      if (!forced_now_.empty()) ReportLostFirings();
      if (fire_.empty()) break;
      if (iterations == chart_->options().max_iterations) {
        Event& e = events_.emplace_back();
        e.type = EventType::kError;
        e.scan = s.scan;
        e.time = event_time_;
        e.text = "evolution did not stabilise within " +
                 std::to_string(chart_->options().max_iterations) +
                 " iterations (until-stable): the chart loops on true conditions";
        s.error = true;
        r.error = true;
        break;
      }
      Fire();
      ++iterations;
      r.fired += static_cast<int>(fire_.size());
      if (!stable) break;
    }
    ++stamp_;
    // Operator step switching: a switch that a firing of this scan made moot lapses.
    for (const auto& [step, on] : s.forced_step) {
      const Index parent = chart_->step(step).parent;
      if (on && s.active[U(step)]) {
        Lapse(CommandKind::kStep, step, LapseReason::kAlreadyActive, kNone, on);
      } else if (on && parent != kNone && !s.active[U(parent)]) {
        Lapse(CommandKind::kStep, step, LapseReason::kMacroInactive, kNone, on);
      } else if (!on && (!s.active[U(step)] || deactivated_[U(step)] > evolution_begin)) {
        // Left by a firing of this scan (and possibly entered again): not the step the
        // operator meant to switch off.
        Lapse(CommandKind::kStep, step, LapseReason::kNotActive, kNone, on);
      } else if (on) {
        Activate(step);
      } else {
        Deactivate(step, false);
        switched_off_ = step;
      }
    }
    const bool switched = !s.forced_step.empty();
    s.forced_step.clear();
    if (switched && s.active_list.empty())
      Emit(EventType::kWarning, switched_off_, kNone, 0, 0,
           static_cast<std::uint8_t>(WarningKind::kEmptyMarking));
    // Requests whose transition is no longer enabled go.
    for (std::size_t k = 0; k < s.requests.size();) {
      Index ti = s.requests[k].transition;
      if (!Enabled(ti)) Withdraw(k, WithdrawReason::kNotEnabled);
      else if (EffectiveModeOfTransition(ti) != Mode::kSemi) Withdraw(k, WithdrawReason::kModeChanged);
      else ++k;
    }
  }
  Periodic();
  WriteOutputs();
  for (std::size_t k = events_before; k < events_.size(); ++k) {
    if (events_[k].type == EventType::kActivated) ++r.activated;
    if (events_[k].type == EventType::kDeactivated || events_[k].type == EventType::kAborted)
      ++r.deactivated;
  }
  // A step breakpoint holds the run at the end of the scan that activated its step.
  if (!hit && any_break_step_ && !r.error)
    for (std::size_t k = events_before; k < events_.size(); ++k)
      if (events_[k].type == EventType::kActivated && s.break_step[U(events_[k].element)] &&
          s.active[U(events_[k].element)]) {
        s.paused_step = events_[k].element;
        hit = true;
        Emit(EventType::kBreak, s.paused_step, kNone, 0, 0, 1);
        break;
      }
  if (r.error) {
    SetRunState(RunState::kHeld);
  } else if (Completed()) {
    if (!chart_->has_final_steps()) {
      // The structural fallback: say which step ended the run without being marked final.
      Index end = kNone;
      for (Index a : s.active_list)
        if (chart_->step(a).parent == kNone) {
          end = a;
          break;
        }
      Emit(EventType::kWarning, end, kNone, 0, 0,
           static_cast<std::uint8_t>(WarningKind::kFallbackEnd));
    }
    WithdrawAll(WithdrawReason::kCompleted);
    SetRunState(RunState::kComplete);
    r.completed = true;
  } else if (hit) {
    s.advance = 0;
    if (s.run_state == RunState::kRunning) SetRunState(RunState::kHeld);
  } else if (advancing && s.advance == 0) {
    Emit(EventType::kBreak, kNone, kNone, advanced_, 0, 2);
  }
  if (s.run_state != RunState::kHeld || s.advance == 0) advanced_ = 0;
  return r;
}

bool Instance::HoldAtBreakpoint() {
  auto& s = state_;
  Index at = kNone;
  for (Index ti : fire_)
    if (s.break_transition[U(ti)]) {
      at = ti;
      break;
    }
  if (at == kNone) return false;
  // Nothing of this pass fires. The operator firings marked in it stay queued for the scan
  // after the resume; the rest of the scan runs as a scan without firings.
  s.paused_transition = at;
  s.held_back.assign(fire_.begin(), fire_.end());
  for (Index ti : forced_now_) s.forced_fire.push_back(ti);
  forced_now_.clear();
  fire_.clear();
  Emit(EventType::kBreak, at, kNone, 0, 0, 0);
  return true;
}

// ---- Commands ---------------------------------------------------------------------------------

std::vector<std::string> Instance::ValidCommands() const {
  switch (state_.run_state) {
    case RunState::kIdle: return {"start", "abort", "mode", "set", "break"};
    case RunState::kRunning:
      return {"hold", "stop", "abort", "acknowledge", "fire", "step", "mode", "set", "break"};
    case RunState::kHeld:
      return {"resume", "stop", "abort", "acknowledge", "mode", "set", "break", "advance"};
    case RunState::kComplete:
    case RunState::kStopped:
    case RunState::kAborted: return {"reset", "set", "break"};
  }
  return {};
}

void Instance::AbortAll() {
  ++stamp_;
  while (!state_.active_list.empty()) Deactivate(state_.active_list.front(), true);
  UpdateN();
  AbortActions();
  WithdrawAll(WithdrawReason::kAborted);
  LapseQueued(LapseReason::kAborted);
  WriteOutputs();
}

std::vector<WritePreview> Instance::Suggestions() const {
  std::vector<WritePreview> out;
  const auto& s = state_;
  for (Index a : s.active_list) {
    const Step& st = chart_->step(a);
    if (st.kind == StepKind::kStepChange || st.kind == StepKind::kRamp ||
        st.kind == StepKind::kFunctionTable) {
      WritePreview p;
      p.step = a;
      p.tag = chart_->tags()[st.tag].name;
      p.value = s.element_value[U(a)];
      if (st.kind == StepKind::kRamp) {
        const double tau = Since(a);
        const double d = s.ramp_duration[U(a)];
        p.value = (!(d > 0) || tau >= d - kTimeEpsilon)
                      ? s.ramp_target[U(a)]
                      : s.ramp_start[U(a)] + (s.ramp_target[U(a)] - s.ramp_start[U(a)]) * (tau / d);
      }
      p.present = table_->value(binding_[st.tag]);
      out.push_back(p);
    }
  }
  for (std::size_t slot = 0; slot < s.suggested_by.size(); ++slot) {
    Index by = s.suggested_by[slot];
    if (by == kNone || !s.active[U(by)]) continue;
    const Step& st = chart_->step(by);
    if (st.kind != StepKind::kStep && st.kind != StepKind::kMacro && st.tag == slot) continue;
    WritePreview p;
    p.step = by;
    p.tag = chart_->tags()[slot].name;
    p.value = s.suggestion[slot];
    p.present = table_->value(binding_[slot]);
    out.push_back(p);
  }
  return out;
}

std::string Instance::Describe(Index ti) const {
  const Chart& c = *chart_;
  const double* slots = state_.slots.data();
  const auto& L = c.layout();
  // Tags as people read them: "LC2.ff (u1)", values rounded to the tag's resolution and units.
  auto info = [&](expr::Slot tag) -> const tags::TagInfo& { return table_->info(binding_[tag]); };
  auto say = [&](expr::Slot tag) {
    const auto& i = info(tag);
    return i.alias.empty() ? i.name : i.name + " (" + i.alias + ")";
  };
  auto number = [&](expr::Slot tag, double v) {
    const auto& i = info(tag);
    return FormatResolved(v, ResolutionFor(i.min.value_or(NAN), i.max.value_or(NAN),
                                           i.type != ValueType::kReal));
  };
  auto unit = [&](expr::Slot tag) {
    const auto& u = info(tag).unit;
    return u.empty() ? std::string() : " " + u;
  };
  auto seconds = [](double v) { return FormatResolved(v, std::abs(v) >= 10 ? 1 : 0.1) + " s"; };
  auto is_tag = [&](expr::Slot s) { return s >= L.tags_begin && s < L.variables_begin; };
  // "set LC1.sp 7 → 9 cm, LC1.ff (u2) 2.5 → 3.02 V" for the S actions of a step.
  auto sets = [&](const Step& st, expr::Slot skip, double* skipped) {
    std::string a;
    for (const auto& act : st.on_enter) {
      for (const auto& as : act.statements) {
        const double v = as.value.Evaluate(slots);
        if (as.target == skip && is_tag(skip)) {
          *skipped = v;
          continue;
        }
        if (!is_tag(as.target)) {
          a += (a.empty() ? "" : ", ") + as.target_name + " to " + FormatSignificant(v, 4);
          continue;
        }
        const std::string now = number(as.target, slots[as.target]), then = number(as.target, v);
        a += (a.empty() ? "" : ", ") + say(as.target) + " " +
             (now == then ? "stays at " + then : now + " → " + then) + unit(as.target);
      }
    }
    return a;
  };
  std::function<std::string(Index, int)> describe = [&](Index si, int depth) -> std::string {
    const Step& st = c.step(si);
    const std::string& id = c.step_id(si);
    switch (st.kind) {
      case StepKind::kStepChange: {
        const std::string now = number(st.tag, slots[st.tag]),
                          then = number(st.tag, st.value.Evaluate(slots));
        return now == then ? "keep " + say(st.tag) + " at " + then + unit(st.tag)
                           : "set " + say(st.tag) + " " + now + " → " + then + unit(st.tag);
      }
      case StepKind::kRamp: {
        const double from = slots[st.tag];
        const double target = st.value.Evaluate(slots);
        const std::string d = seconds(st.duration.Evaluate(slots));
        double jump = NAN;
        const std::string others = sets(st, st.tag, &jump);
        std::string w;
        if (!std::isnan(jump)) {
          w = say(st.tag) + " " + number(st.tag, from) + " → " + number(st.tag, jump) + unit(st.tag) +
              " at once, then ramp to " + number(st.tag, target) + unit(st.tag) + " over " + d;
        } else {
          w = "ramp " + say(st.tag) + " " + number(st.tag, from) + " → " + number(st.tag, target) +
              unit(st.tag) + " over " + d;
        }
        return others.empty() ? w : w + "; " + others;
      }
      case StepKind::kFunctionTable: {
        // The ends, and the lowest or highest point when the table passes beyond them.
        const double a = st.table.front().value, b = st.table.back().value;
        double lo = a, hi = a;
        for (const auto& p : st.table) lo = std::min(lo, p.value), hi = std::max(hi, p.value);
        std::string w = say(st.tag) + " follows its table " + number(st.tag, a) + " → " +
                        number(st.tag, b) + unit(st.tag) + " over " + seconds(st.table.back().t);
        std::string via;
        if (number(st.tag, lo) != number(st.tag, std::min(a, b)))
          via = "lowest " + number(st.tag, lo) + unit(st.tag);
        if (number(st.tag, hi) != number(st.tag, std::max(a, b)))
          via += (via.empty() ? "" : ", ") + std::string("highest ") + number(st.tag, hi) + unit(st.tag);
        return via.empty() ? w : w + " (" + via + ")";
      }
      case StepKind::kMacro:
        return "enter " + (c.def().steps[U(si)].label.empty() ? id : c.def().steps[U(si)].label) +
               ": " + describe(st.enter, depth + 1);
      case StepKind::kStep: {
        std::string a;
        const bool iec = c.options().actions == charts::ActionSemantics::kIec;
        if (iec) {
          for (const auto& act : c.def().steps[U(si)].actions) {
            // IEC action blocks: qualifier, action (or inline body) and duration.
            a += (a.empty() ? "" : "; ") + std::string(charts::QualifierName(act.qualifier)) + " " +
                 (act.action.empty() ? act.text : act.action) +
                 (act.duration.empty() ? "" : " (" + act.duration + " s)");
          }
        } else {
          double none = NAN;
          a = sets(st, static_cast<expr::Slot>(-1), &none);
        }
        const std::string& label = c.def().steps[U(si)].label;
        const std::string name = label.empty() ? id : label;
        // A step that does nothing and is left at once (a macro step's enter step): what follows.
        if (a.empty() && depth < 4) {
          std::string next;
          for (Index t : st.out) {
            if (!c.transition(t).condition_constant_true) continue;
            for (Index to : c.transition(t).to)
              next += (next.empty() ? "" : "; ") + describe(to, depth + 1);
          }
          if (!next.empty()) return next;
        }
        if (a.empty()) return "activate " + name;
        return label.empty() && !iec ? a : name + ": " + a;
      }
    }
    return id;
  };
  std::string out;
  for (Index to : c.transition(ti).to) out += (out.empty() ? "" : "; ") + describe(to, 0);
  return out;
}

// ---- Commands ----
//
// Apply checks that the command is valid in the run state, then hands it to the part for its
// kind. Each part checks the command against the chart and the state and either refuses it
// (Refuse: a refusal event, nothing changed) or accepts it (Accept: a command event) and
// carries it out. A mode change that would write values can instead ask for confirmation.

/// One command being applied: what, when, and what came of it.
struct Instance::Applying {
  const Command& cmd;
  double at;         ///< the time the command is applied (event time)
  std::string text;  ///< the command as the event log shows it
  CommandResult res;
};

void Instance::Refuse(Applying& a, std::string why) {
  a.res.status = CommandResult::Status::kRefused;
  a.res.message = std::move(why);
  a.res.valid = ValidCommands();
  Event& e = events_.emplace_back();
  e.type = EventType::kRefused;
  e.scan = state_.scan;
  e.time = a.at;
  e.text = a.text;
  e.detail = a.res.message;
}

void Instance::Accept(Applying& a) {
  a.res.status = CommandResult::Status::kAccepted;
  Event& e = events_.emplace_back();
  e.type = EventType::kCommand;
  e.scan = state_.scan;
  e.time = a.at;
  e.text = a.text;
}

CommandResult Instance::Apply(const Command& cmd, std::optional<double> now) {
  auto& s = state_;
  Applying a{cmd, now ? std::max(*now, s.clock) : s.clock, CommandToJson(cmd), {}};
  event_time_ = a.at;
  const auto valid = ValidCommands();
  if (std::find(valid.begin(), valid.end(), CommandName(cmd.kind)) == valid.end()) {
    Refuse(a, std::string("command '") + CommandName(cmd.kind) + "' is not valid in state '" +
                  RunStateName(s.run_state) + "'; valid: " + JoinNames(valid));
    return std::move(a.res);
  }
  ++stamp_;
  switch (cmd.kind) {
    case CommandKind::kStart: ApplyStart(a); break;
    case CommandKind::kHold:
      Accept(a);
      SetRunState(RunState::kHeld);
      break;
    case CommandKind::kResume:
      Accept(a);
      s.paused_transition = kNone;
      s.paused_step = kNone;
      s.held_back.clear();
      s.advance = 0;
      s.pass_breaks = true;
      SetRunState(RunState::kRunning);
      break;
    case CommandKind::kStop:
      Accept(a);
      WithdrawAll(WithdrawReason::kStopped);
      LapseQueued(LapseReason::kStopped);
      SetRunState(RunState::kStopped);
      break;
    case CommandKind::kAbort:
      Accept(a);
      AbortAll();
      SetRunState(RunState::kAborted);
      break;
    case CommandKind::kReset:
      Accept(a);
      ResetState();
      SetRunState(RunState::kIdle);
      break;
    case CommandKind::kAcknowledge:
      if (cmd.request) AcknowledgeRequest(a);
      else AcknowledgeAlarm(a);
      break;
    case CommandKind::kFire: ApplyFire(a); break;
    case CommandKind::kStep: ApplyStep(a); break;
    case CommandKind::kMode: ApplyMode(a); break;
    case CommandKind::kSet: ApplySet(a); break;
    case CommandKind::kBreak: ApplyBreak(a); break;
    case CommandKind::kAdvance:
      if (s.advance > 0) {
        Refuse(a, "the run is already advancing: " + std::to_string(s.advance) +
                      (s.advance == 1 ? " scan" : " scans") + " to go");
        break;
      }
      Accept(a);
      s.advance = a.cmd.scans;
      advanced_ = a.cmd.scans;
      s.pass_breaks = true;
      break;
  }
  return std::move(a.res);
}

void Instance::ApplyStart(Applying& a) {
  const Chart& c = *chart_;
  // The chart owns the tags it writes while it runs.
  std::string taken;
  for (std::size_t i = 0; i < binding_.size(); ++i) {
    const std::string& owner = table_->claimant(binding_[i]);
    if (c.tags()[i].written && !owner.empty() && owner != options_.name)
      taken += (taken.empty() ? "" : ", ") + c.tags()[i].name + " (" + owner + ")";
  }
  if (!taken.empty()) return Refuse(a, "tags the chart writes are owned by others: " + taken);
  std::string fixed;
  for (std::size_t i = 0; i < binding_.size(); ++i)
    if (c.tags()[i].written && !table_->read_only(binding_[i]).empty())
      fixed += (fixed.empty() ? "" : ", ") + c.tags()[i].name + " " + table_->read_only(binding_[i]);
  if (!fixed.empty()) return Refuse(a, "the chart writes read-only tags: " + fixed);
  lock_warned_.assign(binding_.size(), 0);
  for (std::size_t i = 0; i < binding_.size(); ++i)
    if (c.tags()[i].written) table_->Claim(binding_[i], options_.name);
  Accept(a);
  ResetState();
  state_.initialise = true;
  SetRunState(RunState::kRunning);
}

void Instance::AcknowledgeRequest(Applying& a) {
  const Chart& c = *chart_;
  auto& s = state_;
  Request* r = nullptr;
  for (auto& q : s.requests)
    if (q.seq == *a.cmd.request) r = &q;
  if (!r) {
    std::string pending;
    for (const auto& q : s.requests)
      pending += (pending.empty() ? "" : ", ") + std::to_string(q.seq) + " (" + c.transition_id(q.transition) + ")";
    return Refuse(a, "no pending request " + std::to_string(*a.cmd.request) +
                         (pending.empty() ? "; none is pending" : "; pending: " + pending));
  }
  if (r->acknowledged) return Refuse(a, "request " + std::to_string(r->seq) + " is already acknowledged");
  Accept(a);
  r->acknowledged = true;
  Emit(EventType::kAcknowledged, r->transition, kNone, r->seq);
}

void Instance::AcknowledgeAlarm(Applying& a) {
  const Chart& c = *chart_;
  auto& s = state_;
  auto it = std::find_if(s.alarms.begin(), s.alarms.end(), [&](const Alarm& x) { return x.seq == *a.cmd.alarm; });
  if (it == s.alarms.end()) {
    std::string pending;
    for (const auto& x : s.alarms)
      pending += (pending.empty() ? "" : ", ") + std::to_string(x.seq) + " (" + c.step_id(x.step) + ")";
    return Refuse(a, "no alarm " + std::to_string(*a.cmd.alarm) +
                         (pending.empty() ? "; none is raised" : "; raised: " + pending));
  }
  Accept(a);
  const Index step = it->step;
  const std::int64_t seq = it->seq;
  s.alarms.erase(it);
  // As in S7-GRAPH, the acknowledgement restarts the supervision time, from the moment of the
  // acknowledgement (chart time does not advance while held).
  s.supervision_from[U(step)] =
      s.run_state == RunState::kRunning ? SnapTime(s.chart_time + (a.at - s.clock)) : s.chart_time;
  s.timed_out[U(step)] = 0;
  Emit(EventType::kAlarmAcknowledged, step, kNone, seq);
}

void Instance::ApplyFire(Applying& a) {
  const Chart& c = *chart_;
  auto& s = state_;
  const std::string& name = a.cmd.transition;
  const Index ti = c.FindTransition(name);
  if (ti == kNone) return Refuse(a, "unknown transition '" + name + "'");
  if (EffectiveModeOfTransition(ti) != Mode::kManual)
    return Refuse(a, "transition '" + name + "' is in " + charts::ModeName(EffectiveModeOfTransition(ti)) +
                         " mode; the operator fires transitions in manual mode");
  if (!Enabled(ti)) {
    std::string inactive;
    for (Index f : c.transition(ti).from)
      if (!s.active[U(f)]) inactive += (inactive.empty() ? "" : ", ") + c.step_id(f);
    return Refuse(a, "transition '" + name + "' is not enabled" +
                         (inactive.empty() ? std::string(": the exit step of its macro step is not active")
                                           : ": inactive preceding steps " + inactive));
  }
  if (std::find(s.forced_fire.begin(), s.forced_fire.end(), ti) != s.forced_fire.end())
    return Refuse(a, "transition '" + name + "' is already commanded to fire at the next scan");
  Accept(a);
  s.forced_fire.push_back(ti);
}

void Instance::ApplyStep(Applying& a) {
  const Chart& c = *chart_;
  auto& s = state_;
  const std::string& name = a.cmd.step;
  const bool on = a.cmd.on;
  const Index si = c.FindStep(name);
  if (si == kNone) return Refuse(a, "unknown step '" + name + "'");
  if (EffectiveModeOfStep(si) != Mode::kManual)
    return Refuse(a, "step '" + name + "' is in " + charts::ModeName(EffectiveModeOfStep(si)) +
                         " mode; steps are switched on and off in manual mode");
  if (on && s.active[U(si)]) return Refuse(a, "step '" + name + "' is already active");
  if (!on && !s.active[U(si)]) return Refuse(a, "step '" + name + "' is not active");
  const Index p = c.step(si).parent;
  if (on && p != kNone && !s.active[U(p)])
    return Refuse(a, "step '" + name + "' is inside macro step '" + c.step_id(p) + "', which is not active");
  for (const auto& [queued, queued_on] : s.forced_step)
    if (queued == si)
      return Refuse(a, "step '" + name + "' is already commanded to switch " + (queued_on ? "on" : "off") +
                           " at the next scan");
  Accept(a);
  s.forced_step.emplace_back(si, on);
}

void Instance::ApplyBreak(Applying& a) {
  const Chart& c = *chart_;
  auto& s = state_;
  const std::uint8_t on = a.cmd.on ? 1 : 0;
  if (!a.cmd.transition.empty()) {
    const Index ti = c.FindTransition(a.cmd.transition);
    if (ti == kNone) return Refuse(a, "unknown transition '" + a.cmd.transition + "'");
    Accept(a);
    s.break_transition[U(ti)] = on;
  } else {
    const Index si = c.FindStep(a.cmd.step);
    if (si == kNone) return Refuse(a, "unknown step '" + a.cmd.step + "'");
    Accept(a);
    s.break_step[U(si)] = on;
  }
  CountBreakpoints();
}

void Instance::CountBreakpoints() {
  const auto& s = state_;
  any_break_step_ = std::find(s.break_step.begin(), s.break_step.end(), 1) != s.break_step.end();
  any_break_transition_ =
      std::find(s.break_transition.begin(), s.break_transition.end(), 1) != s.break_transition.end();
}

void Instance::ApplyMode(Applying& a) {
  const Chart& c = *chart_;
  auto& s = state_;
  const Command& cmd = a.cmd;
  Index macro = kNone;
  if (!cmd.macro.empty()) {
    macro = c.FindStep(cmd.macro);
    if (macro == kNone || c.step(macro).kind != StepKind::kMacro)
      return Refuse(a, "'" + cmd.macro + "' is not a macro step");
  }
  auto in_scope = [&](Index step) { return macro == kNone || (step > macro && step < c.step(macro).inside_end); };
  // Modes of the active steps in scope, before and after.
  std::vector<Mode> before;
  for (Index x : s.active_list)
    if (in_scope(x)) before.push_back(EffectiveModeOfStep(x));
  const Mode saved_mode = s.mode;
  const std::vector<std::uint8_t> saved_macro_modes = s.macro_mode;
  if (macro == kNone) s.mode = cmd.mode;
  else s.macro_mode[U(macro)] = cmd.clear ? 0 : static_cast<std::uint8_t>(1 + static_cast<int>(cmd.mode));
  std::vector<Index> resumed;  // active steps in scope that leave manual mode
  std::size_t k = 0;
  for (Index x : s.active_list)
    if (in_scope(x)) {
      if (before[k] == Mode::kManual && EffectiveModeOfStep(x) != Mode::kManual) resumed.push_back(x);
      ++k;
    }
  if (!resumed.empty() && !cmd.confirm) {
    // Show what will be written before it is confirmed.
    s.mode = saved_mode;
    s.macro_mode = saved_macro_modes;
    a.res.status = CommandResult::Status::kNeedsConfirmation;
    for (const auto& p : Suggestions())
      if (std::find(resumed.begin(), resumed.end(), p.step) != resumed.end()) a.res.preview.push_back(p);
    a.res.message = "leaving manual mode writes " + std::to_string(a.res.preview.size()) +
                    " value(s); repeat with \"confirm\": true";
    return;
  }
  Accept(a);
  Emit(EventType::kMode, macro, kNone, 0, 0, static_cast<std::uint8_t>(cmd.clear ? 255 : static_cast<int>(cmd.mode)));
  CancelQueuedOutsideManual();
  WriteResumed(resumed);
}

void Instance::CancelQueuedOutsideManual() {
  // Queued operator firings and step switches that left manual mode are cancelled: the
  // operator's manual actions do not carry over into automatic evolution.
  auto& s = state_;
  for (std::size_t q = 0; q < s.forced_fire.size();) {
    const Index ti = s.forced_fire[q];
    if (EffectiveModeOfTransition(ti) == Mode::kManual) {
      ++q;
      continue;
    }
    Lapse(CommandKind::kFire, ti, LapseReason::kModeLeft);
    s.forced_fire.erase(s.forced_fire.begin() + static_cast<std::ptrdiff_t>(q));
  }
  for (std::size_t q = 0; q < s.forced_step.size();) {
    const auto [step, on] = s.forced_step[q];
    if (EffectiveModeOfStep(step) == Mode::kManual) {
      ++q;
      continue;
    }
    Lapse(CommandKind::kStep, step, LapseReason::kModeLeft, kNone, on);
    s.forced_step.erase(s.forced_step.begin() + static_cast<std::ptrdiff_t>(q));
  }
}

void Instance::WriteResumed(const std::vector<Index>& resumed) {
  const Chart& c = *chart_;
  auto& s = state_;
  auto was_resumed = [&](Index step) { return std::find(resumed.begin(), resumed.end(), step) != resumed.end(); };
  // Active elements leaving manual write their present value now; N actions are asserted.
  for (Index x : resumed) {
    const Step& st = c.step(x);
    if (st.kind == StepKind::kStepChange) Assign(st.tag, s.element_value[U(x)], x);
    for (expr::Slot n : st.n_targets) Assign(n, s.n_count[n] > 0 ? 1.0 : 0.0, x);
  }
  // IEC boolean actions whose mode governs through a resumed step are written now.
  for (std::size_t i = 0; i < c.iec_actions().size(); ++i) {
    const auto& act = c.iec_actions()[i];
    const auto& ac = s.actions[i];
    if (act.boolean && ac.holder != kNone && was_resumed(ac.holder)) Assign(act.target, ac.q ? 1.0 : 0.0, ac.holder);
  }
  for (auto& by : s.suggested_by)
    if (by != kNone && was_resumed(by)) by = kNone;
  WriteOutputs();
}

void Instance::ApplySet(Applying& a) {
  auto& s = state_;
  const Command& cmd = a.cmd;
  auto idx = table_->Find(cmd.tag);
  const std::string writer = cmd.user.empty() ? "operator" : cmd.user;
  const std::string owner_before = idx ? table_->claimant(*idx) : std::string();
  std::string why;
  // CheckedWrite refuses before it changes anything.
  if (table_->CheckedWrite(cmd.tag, cmd.value, a.at, writer, cmd.takeover, &why) != tags::TagTable::WriteStatus::kOk)
    return Refuse(a, why);
  Accept(a);
  if (!owner_before.empty() && owner_before != writer) {
    Event& e = events_.emplace_back();
    e.type = EventType::kTakeover;
    e.scan = s.scan;
    e.time = a.at;
    e.text = cmd.tag;
    e.detail = writer + " took over from " + owner_before;
  }
  for (std::size_t i = 0; i < binding_.size(); ++i)
    if (binding_[i] == *idx) s.slots[i] = table_->value(*idx);
}

}  // namespace gradeflow::engine

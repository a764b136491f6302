#pragma once
/// @file
/// A running chart: the Grafcet interpreter. An Instance executes one immutable charts::Chart
/// against a tags::TagTable. Its whole execution state is one plain value, InstanceState, that
/// can be copied, saved and restored exactly. The semantics are documented in docs/semantics.md.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "charts/chart.h"
#include "engine/command.h"
#include "tags/tag_table.h"

namespace gradeflow::engine {

using charts::Index;
using charts::kNone;
using charts::Mode;

/// Run states, one table for the whole product (docs/semantics.md, "Run states").
enum class RunState : std::uint8_t { kIdle, kRunning, kHeld, kComplete, kStopped, kAborted };
const char* RunStateName(RunState s);
std::optional<RunState> ParseRunState(std::string_view s);

enum class EventType : std::uint8_t {
  kActivated,     ///< step activated (element: step)
  kDeactivated,   ///< step deactivated by a firing (element: step)
  kAborted,       ///< step deactivated by an abort (element: step)
  kFired,         ///< transition fired (element: transition; seq: the acknowledged request
                  ///< this firing answers and closes, or 0)
  kRequest,       ///< semi-automatic: acknowledgement requested (element: transition, seq)
  kWithdrawn,     ///< request ended without firing (element: transition, seq; code: WithdrawReason)
  kAcknowledged,  ///< request acknowledged (element: transition, seq)
  kAlarm,         ///< supervision alarm raised (element: step, seq, value: max time)
  kAlarmAcknowledged,  ///< (element: step, seq)
  kCommand,       ///< an operator command was accepted (text: the command as JSON)
  kRefused,       ///< an operator command was refused (text: command, detail: reason)
  kRunState,      ///< run state changed (code: new RunState)
  kMode,          ///< mode changed (code: new Mode; element: macro step or none)
  kWarning,       ///< code: WarningKind, which says what element, other, seq and text hold
  kError,         ///< runtime error, e.g. evolution did not stabilise (text)
  kTakeover,      ///< an operator took over a tag the chart owned (text: tag, detail: new owner)
  kQuality,       ///< a true condition did not fire: it reads a tag of bad quality
                  ///< (element: transition; text: the tag; code 1 blocked, 0 cleared)
  kLapsed,        ///< an accepted fire or step command ended without taking effect (element:
                  ///< transition or step; seq: CommandKind; code: LapseReason; other: the
                  ///< transition that took precedence; value: 1 step on, 0 step off)
  kBreak,         ///< a breakpoint held the run (element: the transition about to fire, code 0,
                  ///< or the step just activated, code 1), or an advance ended (code 2,
                  ///< seq: the scans advanced)
};
const char* EventTypeName(EventType t);

/// Why a pending request ended without its transition firing (code of a kWithdrawn event).
/// Every request ends with exactly one closing event: a withdrawal, or the firing that answers it.
enum class WithdrawReason : std::uint8_t {
  kConditionFalse,  ///< the condition became false
  kNotEnabled,      ///< the transition is no longer enabled
  kModeChanged,     ///< the transition is no longer in semi-automatic mode
  kStopped,         ///< the run was stopped
  kAborted,         ///< the run was aborted
  kCompleted,       ///< the run completed
};
const char* WithdrawReasonText(WithdrawReason r);

/// Why an accepted `fire` or `step` command did not take effect (code of a kLapsed event).
enum class LapseReason : std::uint8_t {
  kPrecedence,     ///< fire: another firing (other) took precedence over it
  kNotEnabled,     ///< fire: the transition was no longer enabled at the scan
  kModeLeft,       ///< its transition or step left manual mode before the scan
  kStopped,        ///< the run was stopped before the scan
  kAborted,        ///< the run was aborted before the scan
  kAlreadyActive,  ///< step on: a firing of the same scan had activated the step
  kNotActive,      ///< step off: a firing of the same scan had deactivated the step
  kMacroInactive,  ///< step on: its macro step was no longer active
};
const char* LapseReasonText(LapseReason r);

/// What a kWarning event is about (its code).
enum class WarningKind : std::uint8_t {
  kAlternatives,   ///< fire-all: two alternatives fired together (element, other: transitions)
  kWriteDropped,   ///< a write to a locked tag was dropped (text: tag, detail: message)
  kTokenMerged,    ///< a firing (other) activated an already active step (element): one token;
                   ///< seq: 1 + the transition that activated it earlier in the scan, or 0
  kEmptyMarking,   ///< manual: no step is active (element: the step switched off last)
  kFallbackEnd,    ///< the run completed by the structural rule of a chart without final
                   ///< steps (element: an active step without outgoing transitions)
};

/// One entry of the event log. Events made inside a scan carry no text and never allocate.
struct Event {
  EventType type{EventType::kActivated};
  std::int64_t scan{0};
  double time{0};      ///< clock time of the scan (s)
  Index element{kNone};
  Index other{kNone};
  std::int64_t seq{0};
  double value{0};
  std::uint8_t code{0};
  std::string text;
  std::string detail;
};

/// A pending acknowledgement request (semi-automatic mode).
struct Request {
  std::int64_t seq{0};
  Index transition{kNone};
  double since{0};  ///< clock time the request was made
  std::int64_t since_scan{0};
  bool acknowledged{false};
  bool operator==(const Request&) const = default;
};

/// A supervision alarm: a step stayed active longer than its max-time.
struct Alarm {
  std::int64_t seq{0};
  Index step{kNone};
  double raised{0};
  bool blocking{false};
  bool acknowledged{false};
  bool operator==(const Alarm&) const = default;
};

/// An on-delay timer (IEC TON) counting in chart time: `on` while its input is true, `from` the
/// chart time at which the input became true.
struct OnDelay {
  bool on{false};
  double from{0};
  bool operator==(const OnDelay&) const = default;
};

/// IEC charts: the memory of one action control (IEC 61131-3 ACTION_CONTROL, docs/semantics.md
/// "IEC 61131-3 action semantics"), per Chart::iec_actions() entry.
struct ActionControl {
  bool p{false}, p1{false}, p0{false};  ///< inputs P, P1, P0 at the last evaluation (edges)
  bool s_ff{false}, sd_ff{false}, ds_ff{false}, sl_ff{false};  ///< flip-flops (reset dominant)
  OnDelay l_tmr, d_tmr, sd_tmr, ds_tmr, sl_tmr;
  double duration{0};   ///< the T input (s): of the latest activated time-related association
  bool q{false};        ///< Q, the action flag
  bool a{false};        ///< A, the activation: the body ran in the last evaluation
  Index holder{kNone};  ///< step of the first active association (last seen): its mode applies
  bool operator==(const ActionControl&) const = default;
};

/// The complete execution state of an instance: a value. Everything an instance knows is here,
/// so saving and restoring it reproduces the run exactly.
struct InstanceState {
  RunState run_state{RunState::kIdle};
  Mode mode{Mode::kAuto};
  /// Per step (macro steps only are meaningful): 0 none, 1 + Mode: operator override.
  std::vector<std::uint8_t> macro_mode;
  std::int64_t scan{0};        ///< scans executed by this instance
  double clock{0};             ///< clock time of the last scan (s)
  double chart_time{0};        ///< runs only while running (s); step times count in it
  bool initialise{false};      ///< the next scan activates the initial steps
  std::vector<std::uint8_t> active;     ///< per step
  std::vector<Index> active_list;       ///< active steps, sorted
  std::vector<double> activated_at;     ///< chart time of last activation, per step
  std::vector<double> slots;            ///< tag image, variables, step x, t, n
  std::vector<double> ramp_start, ramp_target, ramp_duration;  ///< per step
  std::vector<std::int32_t> table_cursor;  ///< function table: current segment, per step
  std::vector<double> element_value;    ///< last value written or suggested by an element
  std::vector<std::int32_t> n_count;    ///< per tag/variable slot: active N actions holding it
  std::vector<double> supervision_from; ///< chart time supervision counts from, per step
  std::vector<std::uint8_t> timed_out;  ///< per step: alarm raised for this activation
  std::vector<double> suggestion;       ///< manual mode: suggested value per tag slot
  std::vector<Index> suggested_by;      ///< step that made the suggestion, per tag slot
  std::vector<Request> requests;
  std::vector<Alarm> alarms;
  std::int64_t next_request{1};
  std::int64_t next_alarm{1};
  std::vector<Index> forced_fire;                ///< operator firings for the next scan
  std::vector<std::pair<Index, bool>> forced_step;  ///< operator step on/off for the next scan
  bool error{false};                    ///< a runtime error stopped the evolution
  std::vector<std::uint8_t> quality_blocked;  ///< per transition: held back by a bad tag
  std::vector<ActionControl> actions;   ///< IEC charts: per action control (else empty)
  /// Breakpoints (docs/semantics.md "Breakpoints and single scans"), per step and per
  /// transition: 1 set. They are the engineer's, not the run's: a reset keeps them.
  std::vector<std::uint8_t> break_step, break_transition;
  Index paused_transition{kNone};  ///< the breakpoint transition the run is held before
  Index paused_step{kNone};        ///< the breakpoint step the run is held at
  std::vector<Index> held_back;    ///< the firings the breakpoint held back (sorted)
  std::int64_t advance{0};         ///< held: scans still to run before holding again
  bool pass_breaks{false};         ///< the next scan fires past transition breakpoints

  bool operator==(const InstanceState&) const = default;
};

/// What a scan did.
struct ScanResult {
  int fired{0};
  int activated{0};
  int deactivated{0};
  bool ran{false};        ///< the chart evolved (it was running)
  bool completed{false};  ///< the chart completed in this scan
  bool error{false};      ///< a runtime error happened in this scan
};

/// Per active element, what switching from manual to automatic will write.
struct WritePreview {
  Index step{kNone};
  std::string tag;
  double value{0};    ///< the value it will write
  double present{0};  ///< the tag's present value
  double distance() const { return value - present; }
};

/// Outcome of an operator command.
struct CommandResult {
  enum class Status : std::uint8_t { kAccepted, kRefused, kNeedsConfirmation };
  Status status{Status::kRefused};
  std::string message;
  std::vector<std::string> valid;      ///< commands valid in the present state (when refused)
  std::vector<WritePreview> preview;   ///< mode change from manual (when confirmation needed)
  bool accepted() const { return status == Status::kAccepted; }
};

class Instance {
 public:
  struct Options {
    /// Name written as the owner of the tags the chart writes.
    std::string name{"chart"};
    /// Initial capacity of the event buffer (events beyond it allocate).
    std::size_t event_capacity{4096};
  };

  /// Binds the chart to a tag table: every tag of the chart must exist in it.
  /// @throws std::invalid_argument naming the missing tags.
  Instance(std::shared_ptr<const charts::Chart> chart, tags::TagTable* table, Options options);
  /// Releases the tags the instance owns.
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  const charts::Chart& chart() const { return *chart_; }
  const std::shared_ptr<const charts::Chart>& chart_ptr() const { return chart_; }
  const InstanceState& state() const { return state_; }
  const tags::TagTable& table() const { return *table_; }
  const Options& options() const { return options_; }

  /// Executes one scan at clock time `now` (seconds, non-decreasing). Never throws; allocates
  /// only when the event buffer or an operator queue outgrows its capacity.
  ScanResult Scan(double now) noexcept;

  /// Applies an operator command between scans. Effects on the marking happen in the next scan
  /// (fire, step on/off, acknowledgements); run-state changes happen now. `now` is the time the
  /// command is applied (for the event log; default: the time of the last scan).
  CommandResult Apply(const Command& command, std::optional<double> now = std::nullopt);

  /// Replaces the execution state. @throws std::invalid_argument when it does not fit the chart.
  void Restore(const InstanceState& state);

  /// Events since the last ClearEvents().
  const std::vector<Event>& events() const { return events_; }
  void ClearEvents() { events_.clear(); }

  /// The mode that applies to a step or transition (instance mode, overridden by macro steps).
  Mode EffectiveModeOfStep(Index step) const;
  Mode EffectiveModeOfTransition(Index transition) const;

  /// True when every preceding step is active (and, for a macro step, its exit step).
  bool Enabled(Index transition) const;

  /// Text for a request: what the next steps will do ("ramp u1 from 2.89 to 2.62 V over 45 s").
  std::string Describe(Index transition) const;

  /// What each active element suggests now (manual) or writes (otherwise).
  std::vector<WritePreview> Suggestions() const;

  /// Commands valid in the present run state.
  std::vector<std::string> ValidCommands() const;

  /// The tag image and step times of scan traced_scan() as its conditions saw them (after
  /// reading inputs). Kept only for scans that run while a breakpoint is set or the run
  /// advances; traced_scan() is -1 before the first.
  const std::vector<double>& scan_image() const { return scan_image_; }
  std::int64_t traced_scan() const { return traced_scan_; }

 private:
  // Scan phases.
  void ReadInputs();
  void Supervise();
  void Mark();
  void Resolve();
  void Fire();
  void Periodic();
  void WriteOutputs();
  bool Completed() const;

  void Activate(Index s);
  void Deactivate(Index s, bool abort);
  void RunActions(const std::vector<charts::CompiledAction>& actions, Index step);
  void Assign(expr::Slot slot, double v, Index step);
  void UpdateElement(Index s, bool entering);
  void TouchN(expr::Slot n, Index step);
  double Since(Index step) const;  ///< chart time since the step's last activation
  void UpdateN();
  void UpdateActions();   ///< IEC charts: action controls, then bodies and boolean actions
  void AbortActions();    ///< IEC charts, abort: every active action runs its final scan
  void RunAction(std::size_t action);
  void Emit(EventType type, Index element, Index other = kNone, std::int64_t seq = 0,
            double value = 0, std::uint8_t code = 0);
  void SetRunState(RunState s);
  void AbortAll();

  // Commands (Apply): one part per kind; each refuses or accepts (engine/instance.cc).
  struct Applying;
  void Refuse(Applying& a, std::string why);
  void Accept(Applying& a);
  void ApplyStart(Applying& a);
  void AcknowledgeRequest(Applying& a);
  void AcknowledgeAlarm(Applying& a);
  void ApplyFire(Applying& a);
  void ApplyStep(Applying& a);
  void ApplyMode(Applying& a);
  void ApplySet(Applying& a);
  void ApplyBreak(Applying& a);
  /// Caches whether any breakpoint is set (the scan checks them only then).
  void CountBreakpoints();
  /// A transition of fire_ has a breakpoint: holds this pass's firings back and says so.
  bool HoldAtBreakpoint();
  /// After a mode change: queued firings and step switches no longer in manual mode lapse.
  void CancelQueuedOutsideManual();
  /// After a mode change: the active elements that left manual mode write their values now.
  void WriteResumed(const std::vector<Index>& resumed);
  void ReleaseTags();
  /// The first tag of bad quality a condition reads, or kNone.
  std::int64_t BadTagRead(const expr::Program& p) const;
  void ResetState();
  Request* FindRequest(Index transition);
  bool Blocked(Index step) const;
  /// Ends pending request k with a withdrawal event.
  void Withdraw(std::size_t k, WithdrawReason why);
  void WithdrawAll(WithdrawReason why);
  /// Says that an accepted fire (transition) or step (step) command did not take effect.
  void Lapse(CommandKind kind, Index element, LapseReason why, Index other = kNone,
             bool on = true);
  /// Ends every queued operator firing and step switch with a lapse event.
  void LapseQueued(LapseReason why);
  /// After the first resolution of a scan: operator firings that lost, with the winner.
  void ReportLostFirings();

  std::shared_ptr<const charts::Chart> chart_;
  tags::TagTable* table_;
  Options options_;
  InstanceState state_;
  std::vector<Event> events_;

  // Immutable after construction.
  std::vector<std::size_t> binding_;       ///< chart tag -> table index
  std::vector<charts::ValueType> slot_type_;  ///< tags and variables
  std::vector<double> initial_slots_;

  // Scratch, reused every scan (not part of the state).
  std::vector<Index> marked_;
  std::vector<Index> fire_;
  std::vector<Index> forced_now_;           ///< operator firings marked in this scan
  std::vector<std::int64_t> entered_;       ///< per step: stamp of its activation by a firing
  std::vector<Index> entered_by_;           ///< per step: the transition of that activation
  Index firing_{kNone};                     ///< the transition whose steps Fire() activates
  Index switched_off_{kNone};               ///< the step an operator switched off last
  std::vector<std::int64_t> claimed_;       ///< per step: stamp of the claiming pass
  std::vector<std::int64_t> deactivated_;   ///< per step: stamp when deactivated this pass
  std::vector<std::int64_t> aborting_;      ///< per step (macro): stamp of an exception firing
  std::vector<Index> claimed_by_;
  std::vector<std::int64_t> dirty_stamp_;   ///< per tag: stamp when written
  std::vector<std::uint32_t> dirty_;
  std::vector<std::uint8_t> lock_warned_;  ///< per tag: a dropped write was reported this run
  std::vector<std::int64_t> n_stamp_;       ///< per slot: -1, or touched since the last N phase
  std::vector<std::int32_t> n_before_;      ///< per slot: N count before it was touched
  std::vector<Index> n_toucher_;            ///< per slot: step that last changed its N count
  std::vector<std::uint32_t> n_dirty_;
  std::vector<std::uint8_t> bad_;           ///< per tag: bad quality at this scan's read
  std::vector<std::uint8_t> q_changed_;     ///< per IEC action: Q changed in this evaluation
  bool any_bad_{false};
  bool any_break_step_{false}, any_break_transition_{false};
  std::int64_t advanced_{0};  ///< the scans of the advance under way (for its closing event)
  std::vector<double> scan_image_;
  std::int64_t traced_scan_{-1};
  std::int64_t stamp_{0};
  double event_time_{0};  ///< time stamped on events and writes: the scan's or the command's
};

}  // namespace gradeflow::engine

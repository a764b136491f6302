#pragma once
/// @file
/// What the live core publishes of a run, and how it answers a request, as plain values (no
/// JSON, no HTTP): web/ writes them as the API's JSON (docs/api.md) and maps an Outcome to an
/// HTTP status. Immutable once published, so any thread may read them.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/view.h"
#include "host/alarms.h"
#include "plants/plant.h"

namespace gradeflow::host {

/// What the host runs: its plant, configuration, DCS and start grade, the scan, and the
/// nominal model's quantities.
struct PlantView {
  std::string plant, config, dcs, start_grade;
  double period{0};  ///< base scan period (s of plant time)
  double speed{1};   ///< plant seconds per wall-clock second
  std::vector<plants::Quantity> states, inputs, outputs;
};

/// A controller block of the DCS (the MPC, docs/mpc.md "The MPC block"): what it is, the names
/// its tags are made of, and its loop while no constraint is active (on its design model).
struct BlockView {
  std::string name, type, description;
  std::string controller;  ///< the controller file's name
  std::string mode;        ///< its control mode, in words
  double sample{0};        ///< s
  int hp{0}, hu{0};        ///< prediction and control horizons (samples)
  std::vector<std::string> inputs, controlled, measured;
  bool stable{false};
  double largest_pole{0};  ///< the largest closed-loop pole modulus
  std::vector<double> s0;  ///< the static sensitivity S(1), its diagonal (per measured output)
  std::vector<double> w;   ///< frequencies, rad/s
  /// Per measured output i: |S_ii| and |T_ii| in dB at w.
  std::vector<std::vector<double>> s_db, t_db;
  double sensitivity_peak_db{0}, sensitivity_peak_w{0};
};

/// Values by name, in the model's (or the tag table's) order.
using NamedValues = std::vector<std::pair<std::string, double>>;

/// A grade of the nominal model: its stationary point and, when the simulator could start
/// there, every tag's value at it.
struct GradeView {
  std::string name, description;
  NamedValues x, u, y;
  std::optional<NamedValues> tags;
};

/// A function table placed at the clock time its step became active: what the chart will
/// write to `tag`, as (clock time, value) points.
struct PredictedTable {
  std::string tag, step;
  std::vector<std::pair<double, double>> points;
  bool operator==(const PredictedTable&) const = default;
};
/// Copy-on-write: a run's tables are replaced (never changed) when one is added, so equal
/// pointers mean equal contents, and a snapshot or a journal capture shares them at no cost.
using PredictedTables = std::shared_ptr<const std::vector<PredictedTable>>;

/// One part of a transition's condition (its top-level `and`s, as the drawing splits them) and
/// its value on the instance's slots; nullopt when the part could not be evaluated.
struct ConditionPartValue {
  std::string source;
  std::optional<bool> value;
  bool operator==(const ConditionPartValue&) const = default;
};

/// What an enabled transition waits on.
struct WaitingOn {
  std::string transition;
  bool value{false};  ///< the whole condition
  std::vector<ConditionPartValue> parts;
  bool operator==(const WaitingOn&) const = default;
};

/// What one scan of a run stopped by a breakpoint or advancing by single scans did, and why:
/// the transitions it fired with their conditions part by part as that scan saw them (the tag
/// image and step times after it read its inputs), the steps it switched, and, when a transition
/// breakpoint held the run, the firings it held back with the same evaluation.
struct ScanReport {
  std::int64_t scan{0};  ///< the instance's scan number
  double time{0};        ///< plant time of the scan
  std::vector<WaitingOn> fired, held_back;
  std::vector<std::string> activated, deactivated;
  std::string breakpoint;  ///< the step or transition whose breakpoint holds the run, or ""
  bool operator==(const ScanReport&) const = default;
};

/// A run as displays show it.
struct RunView {
  std::string id;
  std::string chart;  ///< library id
  std::string name;   ///< the chart's name
  double started{0};  ///< plant time
  std::optional<double> ended;
  /// Plant time of the run's first firing: the change itself began (Host::Run).
  std::optional<double> change_started;
  double held{0};    ///< seconds held
  double waited{0};  ///< seconds running with a request not yet acknowledged
  engine::InstanceView instance;
  std::vector<std::string> valid_commands;
  PredictedTables predicted;
  std::vector<WaitingOn> waiting_on;
  /// The last scan that ended held after running: an advance, or a breakpoint's scan.
  std::optional<ScanReport> last_scan;
  bool operator==(const RunView&) const = default;
};

/// What a request came to, in the live core's terms (web/ maps it to an HTTP status).
enum class Outcome : std::uint8_t {
  kDone,         ///< applied
  kCreated,      ///< applied: a run was created
  kInvalid,      ///< names what the chart or the plant does not have, or a value out of range
  kForbidden,    ///< nobody may do it now: a read-only or locked tag, a chart without approval
  kNotFound,     ///< no such run, chart, tag or alarm
  kConflict,     ///< not possible in the present state (of the run, the tag, the alarm)
  kUnavailable,  ///< the loop has stopped, or the approvals cannot be read
};

/// The request a reply answers.
enum class RequestOp : std::uint8_t { kStartRun, kCommand, kWriteTags, kAlarm, kResetStats, kPreview };

/// A what-if of a manual action (Host's kPreview), on the plant model from now: `with`, the
/// action taken and the chart then followed (in automatic mode from the scan after it); `without`,
/// nobody acting (the run stays in its modes, in manual mode the chart writes nothing).
struct WhatIf {
  std::vector<PredictedTable> with, without;  ///< per tag, `step` "what-if" / "without"
  double end{0};      ///< plant time the forecasts reach
  double wall_ms{0};  ///< the time both took
};

/// A start whose chart begins at another grade than the one the plant is at.
struct GradeMismatch {
  std::string from_grade;
  std::string current_grade;  ///< empty: between grades
};

/// Why a request was refused, and those details of the state that bear on it.
struct Refusal {
  std::string error;  ///< in words, naming what and where
  std::string field;  ///< the field of the request it concerns, when one
  std::optional<GradeMismatch> grade;
  std::string chart_hash;  ///< a chart without an approval in force
  std::string run;         ///< the unfinished run in the way of a start
  std::optional<engine::RunState> run_state;
  std::optional<std::vector<std::string>> valid_commands;
  bool needs_confirmation{false};  ///< a mode change from manual that writes `preview`
  std::vector<engine::SuggestionView> preview;
  std::string owner;           ///< the claimant of a tag written without takeover
  std::optional<Alarm> alarm;  ///< an alarm in a state the action does not fit
};

/// The answer to a request: its outcome, and the result (kDone, kCreated) or the refusal.
struct Reply {
  Outcome outcome{Outcome::kDone};
  RequestOp op{RequestOp::kCommand};
  Refusal refusal;  ///< when !ok()
  /// kStartRun: the run created; kCommand: the run after the command.
  std::shared_ptr<const RunView> run;
  /// kWriteTags: each tag written, with its value after the write, in the request's order.
  std::vector<std::pair<std::string, double>> values;
  /// kAlarm: the alarm after the action; `alarm_normal`: it left the list (cleared and acked).
  std::optional<Alarm> alarm;
  bool alarm_normal{false};
  /// kPreview: the forecasts.
  std::shared_ptr<const WhatIf> what_if;
  bool ok() const { return outcome == Outcome::kDone || outcome == Outcome::kCreated; }
};

/// A refused reply.
inline Reply Refused(Outcome outcome, std::string error, std::string field = "") {
  Reply r;
  r.outcome = outcome;
  r.refusal.error = std::move(error);
  r.refusal.field = std::move(field);
  return r;
}

}  // namespace gradeflow::host

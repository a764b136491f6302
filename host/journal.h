#pragma once
/// @file
/// The recovery journal (docs/recovery.md): one JSON document, replaced in the store
/// (store::Store::SaveJournal) while a run is unfinished, from which `gradeflow serve` continues
/// after a crash or a kill -9. It holds
///  - "format", "version", "saved" (wall clock, Unix s), "scan", "time" (plant time, s),
///    "period", "plant" (plant, config, dcs, start grade: what the journal fits);
///  - "simulator": the plant simulation (SimulatorStateToJson below): time, integrator state,
///    applied inputs, hold, noise generator, disturbance flags, the DCS (every loop's mode,
///    sp, ff, out, integral and filter states, last execution) and every tag (value, time,
///    quality, writer, owner);
///  - "runs": each unfinished run: id, chart id and content hash, start information, the
///    engine's InstanceState (engine::StateToJson), the predicted trajectory;
///  - "alarms", "next_alarm", "event_seq", "next_run": the host's alarm list and counters.
/// Numbers are written so that they read back exactly; non-finite ones as "inf", "-inf", "nan".

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/instance.h"
#include "host/alarms.h"
#include "host/views.h"
#include "plants/simulator.h"

namespace gradeflow::host {

inline constexpr const char* kJournalFormat = "gradeflow-journal";
inline constexpr int kJournalVersion = 1;

/// What a journal fits: a server on this plant, configuration and DCS (the start grade is
/// written for the reader).
struct JournalPlant {
  std::string plant, config, dcs, start_grade;
  /// With field I/O, the device ("modbus 127.0.0.1:1502"); empty for the simulated plant.
  std::string device;
};

/// One unfinished run.
struct JournalRun {
  std::string id, chart_id, chart_hash;
  std::string mode, user, from, to;
  std::string owner;  ///< its instance's claimant name ("chart:" + id)
  double started{0};       ///< plant time
  double started_wall{0};  ///< Unix s
  PredictedTables predicted;
  engine::InstanceState state;
  std::optional<double> change_started;  ///< plant time of the first firing
  double held{0}, waited{0};             ///< seconds held, and waiting for an acknowledgement
};

/// The journal's contents as plain values: the loop captures them (cheap), the journal writer
/// turns them into the document (JournalToJson), and a restart reads them back
/// (JournalFromJson).
struct Journal {
  double saved{0};  ///< wall clock, Unix s
  JournalPlant plant;
  double period{0};
  std::int64_t scan{0};
  double time{0};
  std::string plant_error;
  plants::SimulatorState sim;  ///< the simulated plant
  /// With field I/O, instead of `sim`: every tag's value, writer and owner. The device has the
  /// values of what it is read for; the values of the points it is only written (which
  /// cannot be read back) are restored from here. The claims of the restored runs are these
  /// owners.
  std::vector<plants::SavedTag> field_tags;
  std::vector<JournalRun> runs;
  std::vector<Alarm> alarms;
  std::int64_t next_alarm{1};
  std::uint64_t event_seq{0};
  std::int64_t next_run{1};
};

/// The journal document. `sim` (a simulator built like the one saved; only its description is
/// read, so any thread may call this) names the quantities; null with field I/O (then
/// "field": the device and the tags' writers and owners, instead of "simulator");
/// `trend_columns` are the tag table's names, written with each run for the reader of its trend.
nlohmann::ordered_json JournalToJson(const Journal& journal, const plants::Simulator* sim,
                                     const std::vector<std::string>& trend_columns);

/// Reads a journal document for a server on `plant` scanning every `period` s, with a
/// simulator built like `sim` (null with field I/O: the journal must be one of a server on the
/// same device). Checked in this order: the format and version; that it fits the
/// server (plant, configuration, DCS, scan period: "it was saved for config 'x', this server
/// runs config 'y'"); then every field, and that the plant's state is one it can be in (finite
/// plant times, states within their bounds), the runs' instance states, the alarms and the
/// counters. Whether the runs' charts are in the library is the caller's to check.
/// @throws std::invalid_argument saying what does not fit, or naming the field
///   ("journal.runs[0].state: ...") that is missing or malformed.
Journal JournalFromJson(const nlohmann::ordered_json& journal, const JournalPlant& plant,
                        double period, const plants::Simulator* sim);

/// The simulation's state, with states, inputs, loops and tags by name.
nlohmann::ordered_json SimulatorStateToJson(const plants::SimulatorState& s,
                                            const plants::Simulator& sim);
/// Reads a state written by SimulatorStateToJson for a simulator built like `sim`.
/// @throws std::invalid_argument naming the field ("journal: simulator.integrator.x.x3: ...")
///   that is missing, malformed, or names a quantity this plant does not have.
plants::SimulatorState SimulatorStateFromJson(const nlohmann::ordered_json& j,
                                              const plants::Simulator& sim);

/// A number that survives JSON: finite as is, otherwise "inf", "-inf" or "nan".
nlohmann::ordered_json JournalNumber(double v);
/// Reads j[key] written by JournalNumber. @throws std::invalid_argument naming `where`.key.
double JournalGetNumber(const nlohmann::ordered_json& j, const char* key, const std::string& where);
/// Reads j[key], a string. @throws std::invalid_argument naming `where`.key.
std::string JournalGetString(const nlohmann::ordered_json& j, const char* key,
                             const std::string& where);
/// Reads j[key], a boolean. @throws std::invalid_argument naming `where`.key.
bool JournalGetBool(const nlohmann::ordered_json& j, const char* key, const std::string& where);
/// Reads j[key], an integer. @throws std::invalid_argument naming `where`.key.
std::int64_t JournalGetInt(const nlohmann::ordered_json& j, const char* key,
                           const std::string& where);

}  // namespace gradeflow::host

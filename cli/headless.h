#pragma once
/// @file
/// Headless runs: a chart in simulated time against a tag table, driven by a script of timed
/// commands, writing an event log and a trend. Used by `gradeflow run` and by the tests.

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "engine/command.h"
#include "engine/instance.h"

namespace gradeflow::cli {

/// Exit codes of `gradeflow run` and `gradeflow validate` (docs/cli.md).
enum ExitCode : int {
  kExitOk = 0,            ///< completed, or reached --until
  kExitInvalidInput = 1,  ///< chart, tag table, script or --set refused
  kExitUsage = 2,         ///< command-line usage error
  kExitRuntimeError = 3,  ///< runtime error (e.g. evolution did not stabilise)
  kExitTimeLimit = 4,     ///< no --until, and the chart did not complete within the limit
  kExitNotCompleted = 5,  ///< no --until, and the chart was stopped or aborted
};

struct HeadlessOptions {
  double period{0.01};                 ///< base scan period (s)
  std::optional<double> until;         ///< run until this time (s)
  double limit{86400};                 ///< without --until: give up after this time (s)
  charts::Mode mode{charts::Mode::kAuto};
  bool start{true};                    ///< send start at t = 0
  std::vector<engine::Command> script; ///< timed commands (Command::at), in time order
  std::optional<double> trend_every;   ///< trend sampling period (s)
};

struct HeadlessResult {
  int exit_code{kExitOk};
  std::string reason;   ///< why the run ended
  double end_time{0};
  std::int64_t base_scans{0};
  std::int64_t events{0};
};

/// Receives what a run produces.
struct HeadlessSinks {
  std::function<void(const engine::Instance&, const engine::Event&)> event;
  /// Called at t = 0, every trend period and at the end.
  std::function<void(double t, const tags::TagTable&)> trend;
};

/// Runs an instance (created idle) to the end. The instance's mode is set first.
HeadlessResult RunHeadless(engine::Instance* instance, const HeadlessOptions& options,
                           const HeadlessSinks& sinks);

/// Reads a script file: one JSON command per line (blank lines and lines starting with # are
/// skipped); "t" defaults to 0. @returns false with messages naming file and line.
bool LoadScript(const std::string& path, std::vector<engine::Command>* out,
                std::vector<std::string>* errors);
bool ParseScript(const std::string& text, const std::string& file,
                 std::vector<engine::Command>* out, std::vector<std::string>* errors);

/// One line of the human-readable trace.
std::string FormatEvent(const engine::Instance& instance, const engine::Event& e);

}  // namespace gradeflow::cli

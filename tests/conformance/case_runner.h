#pragma once
/// @file
/// The conformance case runner: reads a `.case` file (format in tests/conformance/README.md),
/// runs its chart scan by scan in simulated time and compares the event trace and the checks
/// with the expectations written in the case. Expectations are derived by hand from
/// docs/semantics.md, never recorded from the engine.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "charts/chart.h"
#include "engine/command.h"
#include "engine/instance.h"
#include "tags/tag_table.h"

namespace gradeflow::conformance {

/// Directory of the conformance suite (from the compile definition GRADEFLOW_SOURCE_DIR).
std::string SuiteDir();

/// One `check N: ...` line.
struct Check {
  std::int64_t scan{0};
  std::string text;  ///< what follows "check N:"
  int line{0};
};

/// One timed command.
struct TimedCommand {
  double at{0};
  engine::Command command;
  int line{0};
  /// `at T: poke TAG=VALUE`: the tag table is written directly (as the plant would), bypassing
  /// the chart's ownership, to observe whether the chart writes the tag afterwards.
  std::string poke_tag;
};

/// `tags:` entry: name[:type]=value.
struct InitialTag {
  std::string name;
  charts::ValueType type{charts::ValueType::kReal};
  double value{0};
};

struct Case {
  std::string file;
  std::string cites;
  std::string checks_what;
  std::string chart;
  std::vector<std::pair<std::string, std::string>> policy;  ///< key=value overrides
  double period{0.1};
  double until{1.0};
  std::optional<charts::Mode> mode;
  bool start{true};
  std::vector<InitialTag> tags;  ///< initial tag values
  std::vector<TimedCommand> commands;
  std::vector<std::string> expected;  ///< normalised event lines
  std::vector<Check> checks;
};

/// Parses a case. @returns false with messages in *errors.
bool ParseCase(const std::string& path, Case* out, std::vector<std::string>* errors);

/// Loads a chart of the suite, applies policy overrides to its definition and builds it.
/// @returns nullptr with messages in *errors.
std::shared_ptr<const charts::Chart> LoadSuiteChart(
    const std::string& file, const std::vector<std::pair<std::string, std::string>>& policy,
    std::vector<std::string>* errors);

/// Declares every tag of the chart (initial 0), then the given values.
void MakeTags(const charts::Chart& chart, const std::vector<InitialTag>& init,
              tags::TagTable* table);

/// One event in the normalised form of the case files, or "" for event types not compared.
std::string NormaliseEvent(const engine::Instance& in, const engine::Event& e);

struct CaseResult {
  std::vector<std::string> actual;    ///< normalised events
  std::vector<std::string> failures;  ///< failed checks and setup problems
};

/// Runs a case and compares. The trace comparison is left to the caller (actual vs expected).
CaseResult RunCase(const Case& c);

}  // namespace gradeflow::conformance

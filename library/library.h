#pragma once
/// @file
/// The grade-change library of a plant (docs/library.md): a folder with one chart file per
/// ordered grade pair, `<from>-<to>.xml`, and an index, `index.json`, that says for each pair
/// how its chart was made (parameterization, cost, horizon, terminal residual, problem hash,
/// when, plant and configuration, optimizer version).
///
/// This is the reading API used by `gradeflow library list` and by the web server: load and
/// validate an index, find an entry, write an index. Errors name the file and the entry
/// (`library/quadtank/index.json: entries[2] (B-C): "cost" must be a number`); nothing here
/// throws.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "charts/chart.h"

namespace gradeflow::library {

/// The index's file name inside a library folder.
inline constexpr const char* kIndexFile = "index.json";
/// The index format written by this version (`"format": 1`); readers refuse other majors.
inline constexpr int kIndexFormat = 1;

/// One grade change of the library.
struct Entry {
  std::string from;               ///< the old grade, e.g. "A"
  std::string to;                 ///< the new grade, e.g. "B"
  std::string file;               ///< chart file, relative to the folder: "A-B.xml"
  std::string parameterization;   ///< e.g. "pwl-4-free" (docs/library.md)
  std::string status;             ///< the optimizer's status: "converged", "not-converged", ...
  double cost{0};                 ///< the optimal cost
  double horizon{0};              ///< tf [s]
  /// x_i(tf) − xf_i per terminal state (state name, residual), in state order.
  std::vector<std::pair<std::string, double>> terminal_residual;
  double max_residual{0};         ///< max |terminal_residual|
  std::string problem_hash;       ///< the problem's content hash (16 hex digits)
  std::string made;               ///< when the chart was made, ISO 8601 UTC: 2026-12-13T03:00:00Z
  std::string plant;              ///< e.g. "quadtank"
  std::string plant_config;       ///< e.g. "thesis-ch3"
  std::string dcs;                ///< the DCS configuration the chart drives, e.g. "quadtank"
  std::string optimizer_version;  ///< e.g. "gradeflow-optimizer 0.1.0"
  double solve_seconds{0};        ///< wall time of the solve
  /// The chart's start-check tolerance (a fraction of each measured value): with the problem
  /// hash and the DCS, what decides whether a pair must be rebuilt.
  double start_tolerance{0.01};
  bool operator==(const Entry&) const = default;

  /// "A-B": the pair's id, also the chart file's base name.
  std::string id() const { return from + "-" + to; }
};

/// The whole index.
struct Index {
  int format{kIndexFormat};
  std::string plant;         ///< the plant every entry is for
  std::string plant_config;
  std::string dcs;
  std::vector<Entry> entries;  ///< sorted by (from, to)
  bool operator==(const Index&) const = default;

  /// @returns the entry of a pair, or nullptr.
  const Entry* Find(std::string_view from, std::string_view to) const;
};

/// Parses index JSON. `file` names it in errors.
/// @returns false with every problem found in *errors ("FILE: entries[k] (A-B): message").
bool ParseIndex(std::string_view json, const std::string& file, Index* out,
                std::vector<std::string>* errors);

/// Reads `dir`/index.json. A missing index is an error naming the path.
bool LoadIndex(const std::string& dir, Index* out, std::vector<std::string>* errors);

/// The canonical JSON of an index (entries sorted by from, to; fixed key order).
nlohmann::ordered_json IndexToJson(const Index& index);

/// Writes `dir`/index.json atomically (a temporary file renamed over it), creating `dir`.
/// @returns false with a message naming the path.
bool WriteIndex(const std::string& dir, const Index& index, std::string* error);

/// Adds or replaces the entry of its pair and keeps the entries sorted.
void Upsert(Index* index, Entry entry);

/// Checks a library folder against its index: every entry's file exists and loads as a chart
/// (against `catalog` when given) whose <metadata> names the entry's grades; every
/// `<from>-<to>.xml` of the folder has an entry. @returns the problems ("FILE: message");
/// empty when the library is consistent.
std::vector<std::string> ValidateLibrary(const std::string& dir, const Index& index,
                                         const charts::TagCatalog* catalog = nullptr);

/// A table for people: one line per entry (pair, parameterization, cost, horizon, residual,
/// status, made).
std::string ListText(const Index& index);

}  // namespace gradeflow::library

#pragma once
/// @file
/// The charts a live host offers: the grade-change library of a plant (a folder of chart files)
/// plus single chart files, loaded once and checked against the plant's tags. Immutable after
/// loading, so any thread may read it.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "charts/chart.h"

namespace gradeflow::host {

/// One chart the host can run.
struct LibraryChart {
  std::string id;    ///< the file name without .xml, e.g. "A-B"
  std::string file;  ///< the file name, e.g. "A-B.xml"
  std::string xml;   ///< the file's text
  std::string hash;  ///< its content hash (store::ContentHash: hex SHA-256), as approvals use it
  std::shared_ptr<const charts::Chart> chart;
  /// {"id", "name", "file", "from", "to", "steps", "transitions", "parameterization", "cost",
  ///  "horizon", "made", "metadata"}; unknown values are null (docs/api.md, "Library").
  nlohmann::ordered_json info;
  /// The drawing data (charts/layout.h, LayoutToJson), serialized.
  std::string drawing;
  /// Per transition (by index): the parts of its condition as the drawing splits them (its
  /// top-level `and`s), or the whole condition when it is not split. Never empty.
  std::vector<std::vector<std::string>> condition_parts;
};

/// A chart id the server's routes use for something else (GET /api/v1/library/approvals): a
/// chart file `approvals.xml` is not loaded (a warning names it).
inline constexpr const char* kReservedChartId = "approvals";

class LibrarySource {
 public:
  /// Loads every *.xml of `dir` (in name order; a missing folder is a warning) and every file
  /// of `files`, checked against `catalog`. A chart that does not load is left out with a
  /// warning naming the file and its first errors; two charts with one id keep the first; a
  /// chart with the reserved id kReservedChartId is left out with a warning.
  /// When `dir` has an index (library/library.h), its entries supply each chart's grades,
  /// parameterization, cost, horizon, status and when it was made; index problems are
  /// warnings.
  static LibrarySource Load(const std::string& dir, const std::vector<std::string>& files,
                            const charts::TagCatalog& catalog, std::vector<std::string>* warnings);

  const std::vector<LibraryChart>& charts() const { return charts_; }
  /// @returns the chart with this id, or nullptr.
  const LibraryChart* Find(const std::string& id) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::vector<LibraryChart> charts_;
};

}  // namespace gradeflow::host

#pragma once
/// @file
/// How a generated chart was made, in its <metadata>: one writer (ProvenanceXml, used by the
/// chart generator for `gradeflow optimize --output` and `gradeflow library build` alike) and
/// one reader (ReadProvenance, used by the server's library). The elements (docs/library.md,
/// "Provenance"):
///
///   <grades from="A" to="B"/> <generator>…</generator> <problem_hash>…</problem_hash>
///   <status>converged</status> <cost>1.2</cost> <max_terminal_residual>…</max_terminal_residual>
///   <horizon>50</horizon> <plant>quadtank</plant> <plant_config>…</plant_config> <dcs>…</dcs>
///   <parameterization>pwl-4-free</parameterization> <made>2026-12-13T12:11:51Z</made>
///   <problem format="json">…</problem>
///
/// in that order, each only when known. Charts written by hand or by other tools may have other
/// metadata: the reader takes what it recognizes and leaves the rest to MetadataToJson.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace gradeflow::charts {

struct Provenance {
  std::string from_grade, to_grade;
  std::string generator;         ///< e.g. "gradeflow-optimizer 0.1.0"
  std::string problem_hash;      ///< of the optimization problem (library/library.h)
  std::string status;            ///< of the solve, e.g. "converged"
  std::optional<double> cost;
  std::optional<double> max_terminal_residual;
  std::optional<double> horizon;  ///< tf (s)
  std::string plant, plant_config, dcs;
  std::string parameterization;  ///< e.g. "pwl-4-free" (optimizer::ParameterizationName)
  std::string made;              ///< UTC, ISO 8601
  std::string problem_json;      ///< the problem file's JSON
  bool operator==(const Provenance&) const = default;
};

/// The <metadata> elements of a provenance (numbers with 10 significant digits).
std::string ProvenanceXml(const Provenance& provenance);

/// The provenance in a chart's metadata (its inner XML): what ProvenanceXml writes; anything
/// missing, not well formed or of the wrong type is left empty.
Provenance ReadProvenance(const std::string& metadata_xml);

/// The <metadata> inner XML as JSON: each element is a key; its value is its text, or an object
/// of its attributes (and "text"), or an object of its children; repeated elements become
/// arrays. Malformed metadata gives {"text": the raw text}.
nlohmann::ordered_json MetadataToJson(const std::string& metadata_xml);

}  // namespace gradeflow::charts

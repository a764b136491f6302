#pragma once
/// @file
/// What a tag holds and which tags exist: shared by the chart model (charts/, which checks a
/// chart against the tags) and the tag table (tags/, which keeps them), without either
/// depending on the other.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gradeflow {

enum class ValueType : std::uint8_t { kReal, kInt, kBool };
/// "real", "int", "bool".
const char* ValueTypeName(ValueType t);

/// Known tags, for validation against a tag table.
struct TagCatalog {
  struct Entry {
    std::string name;
    ValueType type{ValueType::kReal};
    std::string unit;
    /// Computed by its source (a measurement, an input a loop drives): charts cannot write it.
    bool read_only{false};
    std::string writer{};  ///< why it is read-only, e.g. "is measured by the plant"
    /// The step its value is read to (base/text.h ResolutionFor); 0: unknown.
    double resolution{0};
    /// The plant quantity the tag stands for, when it is not named after it: "u1" for the
    /// feedforward of the loop that drives pump 1. Empty otherwise.
    std::string alias{};
  };
  std::vector<Entry> tags;
  const Entry* Find(std::string_view name) const;

  /// A tag as people read it: "LC2.ff (u1)" with an alias, else its name.
  std::string Say(std::string_view tag) const;
  /// A value of a tag, rounded to its resolution, with its unit: "0.41 V", "9 cm".
  std::string SayValue(std::string_view tag, double v) const;
};

}  // namespace gradeflow

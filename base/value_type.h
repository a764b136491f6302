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
  };
  std::vector<Entry> tags;
  const Entry* Find(std::string_view name) const;
};

}  // namespace gradeflow

#include "base/value_type.h"

#include "base/text.h"

namespace gradeflow {

const char* ValueTypeName(ValueType t) {
  switch (t) {
    case ValueType::kReal: return "real";
    case ValueType::kInt: return "int";
    case ValueType::kBool: return "bool";
  }
  return "?";
}

const TagCatalog::Entry* TagCatalog::Find(std::string_view name) const {
  for (const auto& e : tags)
    if (e.name == name) return &e;
  return nullptr;
}

std::string TagCatalog::Say(std::string_view tag) const {
  const Entry* e = Find(tag);
  if (!e || e->alias.empty()) return std::string(tag);
  return std::string(tag) + " (" + e->alias + ")";
}

std::string TagCatalog::SayValue(std::string_view tag, double v) const {
  const Entry* e = Find(tag);
  if (!e) return FormatSignificant(v, 4);
  return FormatResolved(v, e->resolution) + (e->unit.empty() ? "" : " " + e->unit);
}

}  // namespace gradeflow

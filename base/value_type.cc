#include "base/value_type.h"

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

}  // namespace gradeflow

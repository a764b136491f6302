#include "tags/tag_table.h"

#include "base/text.h"
#include "base/file.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace gradeflow::tags {

const char* QualityName(Quality q) {
  switch (q) {
    case Quality::kGood: return "good";
    case Quality::kStale: return "stale";
    case Quality::kBad: return "bad";
  }
  return "?";
}

double Coerce(ValueType type, double v) {
  switch (type) {
    case ValueType::kReal: return v;
    case ValueType::kInt: return std::isfinite(v) ? std::trunc(v) : 0.0;
    case ValueType::kBool: return (v != 0 && !std::isnan(v)) ? 1.0 : 0.0;
  }
  return v;
}

namespace {
}  // namespace

std::size_t TagTable::Declare(TagInfo info) {
  if (!IsTagName(info.name))
    throw std::invalid_argument("invalid tag name '" + info.name + "'");
  if (index_.count(info.name)) throw std::invalid_argument("duplicate tag '" + info.name + "'");
  std::size_t i = info_.size();
  index_.emplace(info.name, i);
  value_.push_back(Coerce(info.type, info.initial));
  stamp_.push_back(0);
  quality_.push_back(Quality::kGood);
  owner_.emplace_back();
  claimant_.emplace_back();
  lock_.emplace_back();
  read_only_.emplace_back();
  lock_reason_.emplace_back();
  info_.push_back(std::move(info));
  return i;
}

std::optional<std::size_t> TagTable::Find(std::string_view name) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

void TagTable::Write(std::size_t i, double v, double time, std::string_view owner) {
  value_[i] = Coerce(info_[i].type, v);
  stamp_[i] = time;
  if (owner_[i] != owner) owner_[i].assign(owner);
}

void TagTable::Lock(std::size_t i, std::string_view by, std::string_view reason) {
  lock_[i].assign(by);
  lock_reason_[i].assign(reason);
}

void TagTable::Unlock(std::size_t i) {
  lock_[i].clear();
  lock_reason_[i].clear();
}

void TagTable::ReleaseAll(std::string_view owner) {
  for (auto& c : claimant_)
    if (c == owner) c.clear();
}

namespace {
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

TagTable::WriteStatus TagTable::CheckedWrite(std::string_view name, double v, double time,
                                             std::string_view writer, bool takeover,
                                             std::string* message) {
  auto i = Find(name);
  if (!i) {
    *message = "unknown tag '" + std::string(name) + "'";
    return WriteStatus::kUnknownTag;
  }
  const TagInfo& t = info_[*i];
  if (!read_only_[*i].empty()) {
    *message = "tag '" + t.name + "' " + read_only_[*i] + "; it cannot be written";
    return WriteStatus::kReadOnly;
  }
  if (!lock_[*i].empty() && lock_[*i] != writer) {
    *message = "tag '" + t.name + "' " + lock_reason_[*i];
    return WriteStatus::kReadOnly;
  }
  if (!std::isfinite(v)) {
    *message = "value for '" + t.name + "' must be finite";
    return WriteStatus::kNotFinite;
  }
  if ((t.min && v < *t.min) || (t.max && v > *t.max)) {
    *message = "value " + Num(v) + " for '" + t.name + "' is outside [" +
               (t.min ? Num(*t.min) : std::string("-inf")) + ", " +
               (t.max ? Num(*t.max) : std::string("inf")) + "]" +
               (t.unit.empty() ? std::string() : " " + t.unit);
    return WriteStatus::kOutOfBounds;
  }
  if (!claimant_[*i].empty() && claimant_[*i] != writer) {
    if (!takeover) {
      *message = "tag '" + t.name + "' is owned by " + claimant_[*i] +
                 "; take it over to write it (\"takeover\": true)";
      return WriteStatus::kOwned;
    }
    claimant_[*i].assign(writer);
  }
  Write(*i, v, time, writer);
  message->clear();
  return WriteStatus::kOk;
}

TagCatalog TagTable::Catalog() const {
  TagCatalog c;
  for (std::size_t i = 0; i < info_.size(); ++i) {
    const TagInfo& t = info_[i];
    const double res = ResolutionFor(t.min.value_or(NAN), t.max.value_or(NAN),
                                     t.type != ValueType::kReal);
    c.tags.push_back({t.name, t.type, t.unit, !read_only_[i].empty(), read_only_[i], res,
                      t.alias});
  }
  return c;
}

bool ParseTagJson(std::string_view json, const std::string& file, TagTable* table,
                  std::vector<std::string>* errors) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(json);
  } catch (const nlohmann::json::parse_error& e) {
    errors->push_back(file + ": malformed JSON: " + e.what());
    return false;
  }
  if (!doc.is_object() || !doc.contains("tags") || !doc["tags"].is_array()) {
    errors->push_back(file + ": expected an object with a \"tags\" array");
    return false;
  }
  std::size_t before = errors->size();
  const auto& list = doc["tags"];
  for (std::size_t k = 0; k < list.size(); ++k) {
    const auto& t = list[k];
    std::string where = file + ": tags[" + std::to_string(k) + "]";
    if (!t.is_object()) {
      errors->push_back(where + ": expected an object");
      continue;
    }
    for (const auto& [key, val] : t.items()) {
      (void)val;
      if (key != "name" && key != "value" && key != "type" && key != "unit" &&
          key != "description" && key != "min" && key != "max")
        errors->push_back(where + ": unknown field \"" + key + "\"");
    }
    if (!t.contains("name") || !t["name"].is_string()) {
      errors->push_back(where + ": \"name\" must be a string");
      continue;
    }
    TagInfo info;
    info.name = t["name"].get<std::string>();
    where += " (" + info.name + ")";
    auto number = [&](const char* key) -> std::optional<double> {
      if (!t.contains(key)) return std::nullopt;
      const auto& v = t[key];
      if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
      if (!v.is_number()) {
        errors->push_back(where + ": \"" + key + "\" must be a number");
        return std::nullopt;
      }
      return v.get<double>();
    };
    if (t.contains("type")) {
      std::string ty = t["type"].is_string() ? t["type"].get<std::string>() : "";
      if (ty == "real") info.type = ValueType::kReal;
      else if (ty == "int") info.type = ValueType::kInt;
      else if (ty == "bool") info.type = ValueType::kBool;
      else errors->push_back(where + ": \"type\" must be real, int or bool");
    }
    if (t.contains("unit")) {
      if (t["unit"].is_string()) info.unit = t["unit"].get<std::string>();
      else errors->push_back(where + ": \"unit\" must be a string");
    }
    if (t.contains("description") && t["description"].is_string())
      info.description = t["description"].get<std::string>();
    info.initial = number("value").value_or(0);
    info.min = number("min");
    info.max = number("max");
    if (info.min && info.max && *info.min > *info.max)
      errors->push_back(where + ": min is greater than max");
    try {
      table->Declare(std::move(info));
    } catch (const std::invalid_argument& e) {
      errors->push_back(where + ": " + e.what());
    }
  }
  return errors->size() == before;
}

bool LoadTagFile(const std::string& path, TagTable* table, std::vector<std::string>* errors) {
  std::string text;
  if (std::string why; !ReadTextFile(path, &text, &why)) {
    errors->push_back(path + ": " + why);
    return false;
  }
  return ParseTagJson(text, path, table, errors);
}

}  // namespace gradeflow::tags

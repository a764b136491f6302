#include "io/modbus_map.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "base/text.h"
#include "tags/tag_table.h"

namespace gradeflow::io {

namespace {

using nlohmann::json;

constexpr int kMaxRegistersPerRead = 125;  // Modbus: function codes 3 and 4
constexpr int kMaxBitsPerRead = 2000;      // function codes 1 and 2
/// Points of one table and group share a request when they are adjacent (no gap: many PLCs
/// refuse a read that covers an address they do not have).
constexpr int kMergeGapRegisters = 0;
constexpr int kMergeGapBits = 0;

std::string Num(double v) { return FormatSignificant(v, 10); }

/// Reads one object's fields, naming what is wrong with it.
class Fields {
 public:
  Fields(const json& j, std::string where, std::vector<std::string>* errors)
      : j_(j), where_(std::move(where)), errors_(errors) {}
  void Error(const std::string& what) { errors_->push_back(where_ + ": " + what); }
  const std::string& where() const { return where_; }
  bool has(const char* k) const { return j_.is_object() && j_.contains(k); }
  std::string String(const char* k, const std::string& def, bool required = false) {
    if (!has(k)) {
      if (required) Error("\"" + std::string(k) + "\" is missing");
      return def;
    }
    if (!j_.at(k).is_string()) {
      Error("\"" + std::string(k) + "\" must be a string");
      return def;
    }
    return j_.at(k).get<std::string>();
  }
  double Number(const char* k, double def, bool required = false) {
    if (!has(k)) {
      if (required) Error("\"" + std::string(k) + "\" is missing");
      return def;
    }
    if (!j_.at(k).is_number()) {
      Error("\"" + std::string(k) + "\" must be a number");
      return def;
    }
    const double v = j_.at(k).get<double>();
    if (!std::isfinite(v)) {
      Error("\"" + std::string(k) + "\" must be finite");
      return def;
    }
    return v;
  }
  std::optional<double> OptionalNumber(const char* k) {
    if (!has(k)) return std::nullopt;
    return Number(k, 0);
  }
  int Integer(const char* k, int def, int lo, int hi, bool required = false) {
    const double v = Number(k, def, required);
    if (v != std::floor(v) || v < lo || v > hi) {
      Error("\"" + std::string(k) + "\" must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
            " (is " + Num(v) + ")");
      return def;
    }
    return static_cast<int>(v);
  }
  void Unknown(std::initializer_list<const char*> known) {
    if (!j_.is_object()) return;
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (std::none_of(known.begin(), known.end(), [&](const char* k) { return it.key() == k; }))
        Error("unknown field \"" + it.key() + "\"");
    }
  }

 private:
  const json& j_;
  std::string where_;
  std::vector<std::string>* errors_;
};

std::optional<Table> ParseTable(const std::string& s) {
  if (s == "coil") return Table::kCoil;
  if (s == "discrete") return Table::kDiscreteInput;
  if (s == "holding") return Table::kHoldingRegister;
  if (s == "input") return Table::kInputRegister;
  return std::nullopt;
}
std::optional<Encoding> ParseEncoding(const std::string& s) {
  for (Encoding e : {Encoding::kBool, Encoding::kUint16, Encoding::kInt16, Encoding::kUint32, Encoding::kInt32,
                     Encoding::kFloat32})
    if (s == EncodingName(e)) return e;
  return std::nullopt;
}
std::optional<Access> ParseAccess(const std::string& s) {
  for (Access a : {Access::kRead, Access::kWrite, Access::kReadWrite})
    if (s == AccessName(a)) return a;
  return std::nullopt;
}

void ParsePoint(const json& pj, const std::string& where, MapRole role, ModbusMap* map, std::vector<std::string>* errors) {
  Point p;
  std::string tag_where = where;
  if (pj.is_object() && pj.contains("tag") && pj.at("tag").is_string())
    tag_where += " (" + pj.at("tag").get<std::string>() + ")";
  Fields f(pj, tag_where, errors);
  if (!pj.is_object()) {
    f.Error("must be an object");
    return;
  }
  f.Unknown({"tag", "table", "address", "type", "word_order", "scale", "offset", "access", "unit", "description",
             "min", "max"});
  p.where = tag_where;
  p.tag = f.String("tag", "", true);
  if (role == MapRole::kClient && (p.tag.rfind("io.", 0) == 0 || p.tag.rfind("gradeflow.", 0) == 0))
    f.Error("tag " + p.tag + ": the names io.* and gradeflow.* are gradeflow's own (its connection and run state)");
  const std::string table = f.String("table", "", true);
  if (auto t = ParseTable(table)) {
    p.table = *t;
  } else if (!table.empty()) {
    f.Error("unknown table \"" + table + "\" (coil, discrete, holding, input)");
  }
  p.address = f.Integer("address", 0, 0, 65535, true);
  const std::string type = f.String("type", IsBitTable(p.table) ? "bool" : "uint16");
  if (auto e = ParseEncoding(type)) {
    p.encoding = *e;
  } else {
    f.Error("unknown type \"" + type + "\" (bool, uint16, int16, uint32, int32, float32)");
  }
  if (IsBitTable(p.table) != (p.encoding == Encoding::kBool))
    f.Error(IsBitTable(p.table) ? std::string("a ") + TableName(p.table) + " holds one bit: its type is bool"
                                : std::string("a bool is a coil or a discrete input, not a ") + TableName(p.table) +
                                      " register");
  const std::string order = f.String("word_order", "high-first");
  if (order == "high-first") {
    p.order = WordOrder::kHighFirst;
  } else if (order == "low-first") {
    p.order = WordOrder::kLowFirst;
  } else {
    f.Error("unknown word_order \"" + order + "\" (high-first, low-first)");
  }
  p.scale = f.Number("scale", 1);
  if (p.scale == 0) f.Error("\"scale\" must not be 0");
  p.offset = f.Number("offset", 0);
  if (p.encoding == Encoding::kBool && (p.scale != 1 || p.offset != 0)) f.Error("a bool has no scale or offset");
  const std::string access = f.String("access", "read");
  if (auto a = ParseAccess(access)) {
    p.access = *a;
  } else {
    f.Error("unknown access \"" + access + "\" (read, write, read-write)");
  }
  if (Writes(p.access) && !IsWritableTable(p.table))
    f.Error(std::string(p.table == Table::kInputRegister ? "an input register" : "a discrete input") +
            " cannot be written over Modbus: access must be \"read\"");
  if (role == MapRole::kServer && p.access == Access::kWrite) p.access = Access::kReadWrite;
  p.unit = f.String("unit", "");
  p.description = f.String("description", "");
  p.min = f.OptionalNumber("min");
  p.max = f.OptionalNumber("max");
  if (p.min && p.max && *p.min > *p.max) f.Error("\"min\" is above \"max\"");
  if (p.address + Width(p.encoding) - 1 > 65535) f.Error("the value runs past address 65535");
  map->points.push_back(std::move(p));
}

/// Merges a group's read points of each table into requests.
void PlanReads(const ModbusMap& map, Group* g) {
  std::map<Table, std::vector<int>> by_table;
  for (int i : g->points)
    if (Reads(map.points[static_cast<std::size_t>(i)].access)) by_table[map.points[static_cast<std::size_t>(i)].table].push_back(i);
  for (auto& [table, pts] : by_table) {
    std::sort(pts.begin(), pts.end(), [&](int a, int b) {
      return map.points[static_cast<std::size_t>(a)].address < map.points[static_cast<std::size_t>(b)].address;
    });
    const int max_count = IsBitTable(table) ? kMaxBitsPerRead : kMaxRegistersPerRead;
    const int gap = IsBitTable(table) ? kMergeGapBits : kMergeGapRegisters;
    ReadBlock cur;
    for (int i : pts) {
      const Point& p = map.points[static_cast<std::size_t>(i)];
      const int end = p.address + Width(p.encoding);
      if (cur.count > 0 && p.address <= cur.address + cur.count + gap && end - cur.address <= max_count) {
        cur.count = std::max(cur.count, end - cur.address);
        cur.points.push_back(i);
        continue;
      }
      if (cur.count > 0) g->reads.push_back(cur);
      cur = ReadBlock{table, p.address, Width(p.encoding), {i}};
    }
    if (cur.count > 0) g->reads.push_back(cur);
  }
}

}  // namespace

const char* TableName(Table t) {
  switch (t) {
    case Table::kCoil: return "coil";
    case Table::kDiscreteInput: return "discrete";
    case Table::kHoldingRegister: return "holding";
    case Table::kInputRegister: return "input";
  }
  return "?";
}

const char* EncodingName(Encoding e) {
  switch (e) {
    case Encoding::kBool: return "bool";
    case Encoding::kUint16: return "uint16";
    case Encoding::kInt16: return "int16";
    case Encoding::kUint32: return "uint32";
    case Encoding::kInt32: return "int32";
    case Encoding::kFloat32: return "float32";
  }
  return "?";
}

int Width(Encoding e) { return e == Encoding::kUint32 || e == Encoding::kInt32 || e == Encoding::kFloat32 ? 2 : 1; }

const char* AccessName(Access a) {
  switch (a) {
    case Access::kRead: return "read";
    case Access::kWrite: return "write";
    case Access::kReadWrite: return "read-write";
  }
  return "?";
}

bool ParseModbusMap(const nlohmann::json& j, MapRole role, const std::string& file, ModbusMap* out,
                    std::vector<std::string>* errors) {
  const std::size_t errors_before = errors->size();
  ModbusMap map;
  Fields top(j, file, errors);
  if (!j.is_object()) {
    top.Error("a map is a JSON object");
    return false;
  }
  if (role == MapRole::kClient) {
    top.Unknown({"device", "groups", "description"});
    if (!j.contains("device") || !j.at("device").is_object()) {
      top.Error("\"device\" (an object: host, port, unit, timeout_ms) is missing");
    } else {
      Fields d(j.at("device"), file + ": device", errors);
      d.Unknown({"host", "port", "unit", "timeout_ms", "reconnect_ms"});
      map.device.host = d.String("host", "", true);
      map.device.port = d.Integer("port", 502, 1, 65535);
      map.device.unit = d.Integer("unit", 1, 0, 255);
      map.device.timeout = d.Integer("timeout_ms", 500, 1, 60000) / 1000.0;
      if (j.at("device").contains("reconnect_ms")) {
        const json& r = j.at("device").at("reconnect_ms");
        if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number() || r[0].get<double>() <= 0 ||
            r[1].get<double>() < r[0].get<double>() || r[1].get<double>() > 600000) {
          d.Error("\"reconnect_ms\" must be [first, longest] back-off in ms, 0 < first <= longest <= 600000");
        } else {
          map.device.reconnect_min = r[0].get<double>() / 1000.0;
          map.device.reconnect_max = r[1].get<double>() / 1000.0;
        }
      }
    }
    if (!j.contains("groups") || !j.at("groups").is_array() || j.at("groups").empty()) {
      top.Error("\"groups\" (a list of {name, period_ms, points}) is missing or empty");
    } else {
      const json& gs = j.at("groups");
      std::set<std::string> names;
      for (std::size_t gi = 0; gi < gs.size(); ++gi) {
        const std::string gw = file + ": groups[" + std::to_string(gi) + "]";
        Fields g(gs[gi], gw, errors);
        if (!gs[gi].is_object()) {
          g.Error("must be an object");
          continue;
        }
        g.Unknown({"name", "period_ms", "points"});
        Group group;
        group.name = g.String("name", "group" + std::to_string(gi));
        if (!names.insert(group.name).second) g.Error("a second group named \"" + group.name + "\"");
        group.period = g.Integer("period_ms", 1000, 1, 3600000, true) / 1000.0;
        if (!gs[gi].contains("points") || !gs[gi].at("points").is_array() || gs[gi].at("points").empty()) {
          g.Error("\"points\" is missing or empty");
        } else {
          const json& ps = gs[gi].at("points");
          for (std::size_t pi = 0; pi < ps.size(); ++pi) {
            const std::size_t before = map.points.size();
            ParsePoint(ps[pi], gw + ".points[" + std::to_string(pi) + "]", role, &map, errors);
            if (map.points.size() > before) {
              map.points.back().group = static_cast<int>(map.groups.size());
              group.points.push_back(static_cast<int>(before));
            }
          }
        }
        map.groups.push_back(std::move(group));
      }
    }
  } else {
    top.Unknown({"points", "description", "acts_as"});
    if (j.contains("acts_as")) {
      Fields a(j.at("acts_as"), file + ": acts_as", errors);
      if (!j.at("acts_as").is_object()) {
        a.Error("must be an object: {\"user\": NAME, \"role\": ROLE}");
      } else {
        a.Unknown({"user", "role"});
        ActsAs who{a.String("user", "", true), a.String("role", "", true)};
        if (j.at("acts_as").contains("user") && who.user.empty()) a.Error("\"user\" must not be empty");
        map.acts_as = std::move(who);
      }
    }
    if (!j.contains("points") || !j.at("points").is_array() || j.at("points").empty()) {
      top.Error("\"points\" (the tags the server exposes) is missing or empty");
    } else {
      const json& ps = j.at("points");
      for (std::size_t pi = 0; pi < ps.size(); ++pi)
        ParsePoint(ps[pi], file + ": points[" + std::to_string(pi) + "]", role, &map, errors);
    }
  }
  // No register or bit of a table used twice; no tag twice.
  std::map<std::pair<Table, int>, const Point*> used;
  std::map<std::string, const Point*> tags;
  for (const Point& p : map.points) {
    if (p.tag.empty()) continue;
    if (auto [it, fresh] = tags.emplace(p.tag, &p); !fresh)
      errors->push_back(p.where + ": tag " + p.tag + " is mapped already, by " + it->second->where);
    for (int k = 0; k < Width(p.encoding); ++k) {
      if (auto [it, fresh] = used.emplace(std::make_pair(p.table, p.address + k), &p); !fresh) {
        errors->push_back(p.where + ": " + TableName(p.table) + " " + std::to_string(p.address + k) +
                          " is used already, by " + it->second->where);
        break;
      }
    }
  }
  if (errors->size() > errors_before) return false;
  for (Group& g : map.groups) PlanReads(map, &g);
  *out = std::move(map);
  return true;
}

bool LoadModbusMap(const std::string& path, MapRole role, ModbusMap* out, std::vector<std::string>* errors) {
  std::ifstream in(path);
  if (!in) {
    errors->push_back(path + ": cannot read");
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  json j;
  try {
    j = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    errors->push_back(path + ": not JSON: " + e.what());
    return false;
  }
  return ParseModbusMap(j, role, path, out, errors);
}

namespace {

/// The engineering range an encoding can carry with the point's scale and offset.
void EncodableRange(const Point& p, double* lo, double* hi) {
  double rlo = 0, rhi = 1;
  switch (p.encoding) {
    case Encoding::kBool: rlo = 0, rhi = 1; break;
    case Encoding::kUint16: rlo = 0, rhi = 65535; break;
    case Encoding::kInt16: rlo = -32768, rhi = 32767; break;
    case Encoding::kUint32: rlo = 0, rhi = 4294967295.0; break;
    case Encoding::kInt32: rlo = -2147483648.0, rhi = 2147483647.0; break;
    case Encoding::kFloat32:
      rlo = -static_cast<double>(std::numeric_limits<float>::max());
      rhi = static_cast<double>(std::numeric_limits<float>::max());
      break;
  }
  const double a = rlo * p.scale + p.offset, b = rhi * p.scale + p.offset;
  *lo = std::min(a, b);
  *hi = std::max(a, b);
}

}  // namespace

bool DeclareTags(const ModbusMap& map, tags::TagTable* table, std::vector<std::string>* errors) {
  bool ok = true;
  for (const Point& p : map.points) {
    if (table->Find(p.tag)) {
      errors->push_back(p.where + ": tag " + p.tag + " is declared already");
      ok = false;
      continue;
    }
    tags::TagInfo info;
    info.name = p.tag;
    info.type = p.encoding == Encoding::kBool ? ValueType::kBool : ValueType::kReal;
    info.unit = p.unit;
    info.description = p.description.empty() ? std::string(TableName(p.table)) + " " + std::to_string(p.address) + " of the device"
                                             : p.description;
    info.min = p.min;
    info.max = p.max;
    try {
      const std::size_t i = table->Declare(info);
      if (p.access == Access::kRead) table->SetReadOnly(i, "is read from the device");
      table->SetQuality(i, tags::Quality::kBad);  // until the first poll
    } catch (const std::invalid_argument& e) {
      errors->push_back(p.where + ": " + e.what());
      ok = false;
    }
  }
  return ok;
}

bool CheckAgainstTable(const ModbusMap& map, const tags::TagTable& table, std::vector<std::string>* errors) {
  bool ok = true;
  for (const Point& p : map.points) {
    const auto i = table.Find(p.tag);
    if (!i) {
      errors->push_back(p.where + ": the plant has no tag " + p.tag);
      ok = false;
      continue;
    }
    if (Writes(p.access) && !table.read_only(*i).empty()) {
      errors->push_back(p.where + ": tag " + p.tag + " " + table.read_only(*i) +
                        ": it cannot be written over Modbus (access \"read\")");
      ok = false;
    }
    const auto& info = table.info(*i);
    double lo = 0, hi = 0;
    EncodableRange(p, &lo, &hi);
    if ((info.min && *info.min < lo) || (info.max && *info.max > hi)) {
      errors->push_back(p.where + ": tag " + p.tag + "'s range [" + (info.min ? Num(*info.min) : "-inf") + ", " +
                        (info.max ? Num(*info.max) : "inf") + "] does not fit a " + EncodingName(p.encoding) +
                        " with scale " + Num(p.scale) + " and offset " + Num(p.offset) + " ([" + Num(lo) + ", " +
                        Num(hi) + "])");
      ok = false;
    }
  }
  return ok;
}

bool ParseListenAddress(const std::string& text, std::string* address, int* port) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  const std::string p = text.substr(colon + 1);
  int v = -1;
  auto r = std::from_chars(p.data(), p.data() + p.size(), v);
  if (p.empty() || r.ec != std::errc() || r.ptr != p.data() + p.size() || v < 0 || v > 65535) return false;
  *address = text.substr(0, colon);
  *port = v;
  return true;
}

// ---- Encoding ----------------------------------------------------------------------------------

double DecodeRegisters(const Point& p, const std::uint16_t* regs) {
  std::uint32_t u32 = 0;
  if (Width(p.encoding) == 2) {
    const std::uint32_t hi = p.order == WordOrder::kHighFirst ? regs[0] : regs[1];
    const std::uint32_t lo = p.order == WordOrder::kHighFirst ? regs[1] : regs[0];
    u32 = (hi << 16) | lo;
  }
  double raw = 0;
  switch (p.encoding) {
    case Encoding::kBool: raw = regs[0] != 0 ? 1 : 0; break;
    case Encoding::kUint16: raw = regs[0]; break;
    case Encoding::kInt16: raw = static_cast<std::int16_t>(regs[0]); break;
    case Encoding::kUint32: raw = u32; break;
    case Encoding::kInt32: raw = static_cast<std::int32_t>(u32); break;
    case Encoding::kFloat32: raw = std::bit_cast<float>(u32); break;
  }
  return raw * p.scale + p.offset;
}

bool EncodeRegisters(const Point& p, double value, std::uint16_t* regs, std::string* why) {
  if (!std::isfinite(value)) {
    *why = p.tag + ": " + Num(value) + " is not a finite number";
    return false;
  }
  if ((p.min && value < *p.min) || (p.max && value > *p.max)) {
    *why = p.tag + ": " + Num(value) + " is outside [" + (p.min ? Num(*p.min) : "-inf") + ", " +
           (p.max ? Num(*p.max) : "inf") + "]";
    return false;
  }
  double lo = 0, hi = 0;
  EncodableRange(p, &lo, &hi);
  if (value < lo || value > hi) {
    *why = p.tag + ": " + Num(value) + " does not fit a " + EncodingName(p.encoding) + " with scale " + Num(p.scale) +
           " and offset " + Num(p.offset) + " ([" + Num(lo) + ", " + Num(hi) + "])";
    return false;
  }
  const double raw = (value - p.offset) / p.scale;
  std::uint32_t u32 = 0;
  switch (p.encoding) {
    case Encoding::kBool: regs[0] = raw != 0 ? 1 : 0; return true;
    case Encoding::kUint16: regs[0] = static_cast<std::uint16_t>(std::clamp(std::lround(raw), 0L, 65535L)); return true;
    case Encoding::kInt16:
      regs[0] = static_cast<std::uint16_t>(static_cast<std::int16_t>(std::clamp(std::lround(raw), -32768L, 32767L)));
      return true;
    case Encoding::kUint32: u32 = static_cast<std::uint32_t>(std::clamp(std::llround(raw), 0LL, 4294967295LL)); break;
    case Encoding::kInt32:
      u32 = static_cast<std::uint32_t>(
          static_cast<std::int32_t>(std::clamp(std::llround(raw), -2147483648LL, 2147483647LL)));
      break;
    case Encoding::kFloat32: {
      const double fmax = static_cast<double>(std::numeric_limits<float>::max());
      u32 = std::bit_cast<std::uint32_t>(static_cast<float>(std::clamp(raw, -fmax, fmax)));
      break;
    }
  }
  const auto hi16 = static_cast<std::uint16_t>(u32 >> 16), lo16 = static_cast<std::uint16_t>(u32 & 0xffffu);
  regs[0] = p.order == WordOrder::kHighFirst ? hi16 : lo16;
  regs[1] = p.order == WordOrder::kHighFirst ? lo16 : hi16;
  return true;
}

void EncodeSaturated(const Point& p, double value, std::uint16_t* regs) {
  Point q = p;
  q.min.reset();
  q.max.reset();
  double lo = 0, hi = 0;
  EncodableRange(q, &lo, &hi);
  const double v = std::isnan(value) ? std::clamp(q.offset, lo, hi) : std::clamp(value, lo, hi);
  std::string why;
  if (!EncodeRegisters(q, v, regs, &why)) regs[0] = regs[1] = 0;
}

bool EncodeBit(const Point& p, double value, std::uint8_t* bit, std::string* why) {
  if (std::isnan(value)) {
    *why = p.tag + ": not a number";
    return false;
  }
  *bit = value != 0 ? 1 : 0;
  return true;
}

}  // namespace gradeflow::io

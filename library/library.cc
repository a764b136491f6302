#include "library/library.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "base/text.h"
#include "base/file.h"
#include "charts/xml.h"

namespace gradeflow::library {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

/// Reads one entry; problems are appended with `where` as prefix.
class EntryReader {
 public:
  EntryReader(const Json& j, std::string where, std::vector<std::string>* errors)
      : j_(j), where_(std::move(where)), errors_(errors) {}

  void Error(const std::string& m) { errors_->push_back(where_ + ": " + m); }

  bool String(const char* key, std::string* out, bool required) {
    auto it = j_.find(key);
    if (it == j_.end()) {
      if (required) Error(std::string("\"") + key + "\" is missing");
      return false;
    }
    if (!it->is_string()) {
      Error(std::string("\"") + key + "\" must be a string");
      return false;
    }
    *out = it->get<std::string>();
    return true;
  }
  bool Number(const char* key, double* out, bool required) {
    auto it = j_.find(key);
    if (it == j_.end()) {
      if (required) Error(std::string("\"") + key + "\" is missing");
      return false;
    }
    if (!it->is_number()) {
      Error(std::string("\"") + key + "\" must be a number");
      return false;
    }
    *out = it->get<double>();
    return true;
  }
  void Known(std::initializer_list<const char*> keys) {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (it.key().rfind('_', 0) == 0) continue;  // notes
      if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }) == keys.end())
        Error("unknown key \"" + it.key() + "\"");
    }
  }

 private:
  const Json& j_;
  std::string where_;
  std::vector<std::string>* errors_;
};

bool EntryLess(const Entry& a, const Entry& b) {
  return std::tie(a.from, a.to) < std::tie(b.from, b.to);
}

std::string Fixed(double v, const char* fmt) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

}  // namespace

const Entry* Index::Find(std::string_view from, std::string_view to) const {
  for (const auto& e : entries)
    if (e.from == from && e.to == to) return &e;
  return nullptr;
}

bool ParseIndex(std::string_view text, const std::string& file, Index* out,
                std::vector<std::string>* errors) {
  const std::size_t before = errors->size();
  Json j = Json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded()) {
    errors->push_back(file + ": not valid JSON");
    return false;
  }
  if (!j.is_object()) {
    errors->push_back(file + ": the index must be a JSON object");
    return false;
  }
  Index idx;
  EntryReader top(j, file, errors);
  top.Known({"format", "plant", "plant_config", "dcs", "entries"});
  double format = 0;
  if (top.Number("format", &format, true)) {
    if (format != kIndexFormat)
      top.Error("format " + Fixed(format, "%g") + " is not supported (this version reads format " +
                std::to_string(kIndexFormat) + ")");
    idx.format = static_cast<int>(format);
  }
  top.String("plant", &idx.plant, true);
  top.String("plant_config", &idx.plant_config, false);
  top.String("dcs", &idx.dcs, false);
  auto it = j.find("entries");
  if (it == j.end() || !it->is_array()) {
    errors->push_back(file + ": \"entries\" must be an array");
  } else {
    std::set<std::pair<std::string, std::string>> seen;
    for (std::size_t k = 0; k < it->size(); ++k) {
      const Json& ej = (*it)[k];
      std::string where = file + ": entries[" + std::to_string(k) + "]";
      if (!ej.is_object()) {
        errors->push_back(where + ": must be an object");
        continue;
      }
      if (ej.contains("from") && ej.contains("to") && ej["from"].is_string() && ej["to"].is_string())
        where += " (" + ej["from"].get<std::string>() + "-" + ej["to"].get<std::string>() + ")";
      EntryReader r(ej, where, errors);
      r.Known({"from", "to", "file", "parameterization", "status", "cost", "horizon",
               "terminal_residual", "max_residual", "problem_hash", "made", "plant",
               "plant_config", "dcs", "optimizer_version", "solve_seconds", "start_tolerance"});
      Entry e;
      if (r.String("from", &e.from, true) && !IsIdentifier(e.from)) r.Error("\"from\" must be a grade name (an identifier)");
      if (r.String("to", &e.to, true) && !IsIdentifier(e.to)) r.Error("\"to\" must be a grade name (an identifier)");
      if (r.String("file", &e.file, true)) {
        if (e.file.empty() || e.file.find('/') != std::string::npos || e.file.find('\\') != std::string::npos ||
            e.file == "." || e.file == "..")
          r.Error("\"file\" must be a file name inside the library folder, not \"" + e.file + "\"");
      }
      r.String("parameterization", &e.parameterization, true);
      r.String("status", &e.status, true);
      r.Number("cost", &e.cost, true);
      if (r.Number("horizon", &e.horizon, true) && !(e.horizon > 0)) r.Error("\"horizon\" must be > 0");
      r.Number("max_residual", &e.max_residual, false);
      r.String("problem_hash", &e.problem_hash, true);
      r.String("made", &e.made, false);
      r.String("plant", &e.plant, false);
      r.String("plant_config", &e.plant_config, false);
      r.String("dcs", &e.dcs, false);
      r.String("optimizer_version", &e.optimizer_version, false);
      r.Number("solve_seconds", &e.solve_seconds, false);
      if (r.Number("start_tolerance", &e.start_tolerance, false) && !(e.start_tolerance > 0))
        r.Error("\"start_tolerance\" must be > 0");
      if (auto tr = ej.find("terminal_residual"); tr != ej.end()) {
        if (!tr->is_object()) {
          r.Error("\"terminal_residual\" must be an object {state: residual}");
        } else {
          for (auto s = tr->begin(); s != tr->end(); ++s) {
            if (!s.value().is_number()) r.Error("\"terminal_residual\"." + s.key() + " must be a number");
            else e.terminal_residual.emplace_back(s.key(), s.value().get<double>());
          }
        }
      }
      if (!e.from.empty() && !e.to.empty() && !seen.insert({e.from, e.to}).second)
        r.Error("a second entry for " + e.from + "-" + e.to);
      if (!e.from.empty() && e.from == e.to) r.Error("from and to are the same grade");
      idx.entries.push_back(std::move(e));
    }
  }
  if (errors->size() != before) return false;
  std::sort(idx.entries.begin(), idx.entries.end(), EntryLess);
  *out = std::move(idx);
  return true;
}

bool LoadIndex(const std::string& dir, Index* out, std::vector<std::string>* errors) {
  const std::string path = (fs::path(dir) / kIndexFile).string();
  std::string text;
  if (std::string why; !ReadTextFile(path, &text, &why)) {
    errors->push_back(path + ": cannot read the library index: " + why);
    return false;
  }
  return ParseIndex(text, path, out, errors);
}

nlohmann::ordered_json IndexToJson(const Index& index) {
  nlohmann::ordered_json j;
  j["format"] = index.format;
  j["plant"] = index.plant;
  j["plant_config"] = index.plant_config;
  j["dcs"] = index.dcs;
  nlohmann::ordered_json entries = nlohmann::ordered_json::array();
  std::vector<Entry> sorted = index.entries;
  std::sort(sorted.begin(), sorted.end(), EntryLess);
  for (const auto& e : sorted) {
    nlohmann::ordered_json ej;
    ej["from"] = e.from;
    ej["to"] = e.to;
    ej["file"] = e.file;
    ej["parameterization"] = e.parameterization;
    ej["status"] = e.status;
    ej["cost"] = e.cost;
    ej["horizon"] = e.horizon;
    nlohmann::ordered_json tr = nlohmann::ordered_json::object();
    for (const auto& [s, v] : e.terminal_residual) tr[s] = v;
    ej["terminal_residual"] = tr;
    ej["max_residual"] = e.max_residual;
    ej["problem_hash"] = e.problem_hash;
    ej["made"] = e.made;
    ej["plant"] = e.plant;
    ej["plant_config"] = e.plant_config;
    ej["dcs"] = e.dcs;
    ej["optimizer_version"] = e.optimizer_version;
    ej["solve_seconds"] = e.solve_seconds;
    ej["start_tolerance"] = e.start_tolerance;
    entries.push_back(ej);
  }
  j["entries"] = entries;
  return j;
}

bool WriteIndex(const std::string& dir, const Index& index, std::string* error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    *error = dir + ": cannot create the library folder: " + ec.message();
    return false;
  }
  const fs::path path = fs::path(dir) / kIndexFile;
  return WriteFileAtomically(path.string(), IndexToJson(index).dump(2) + "\n", error);
}

void Upsert(Index* index, Entry entry) {
  for (auto& e : index->entries)
    if (e.from == entry.from && e.to == entry.to) {
      e = std::move(entry);
      return;
    }
  index->entries.push_back(std::move(entry));
  std::sort(index->entries.begin(), index->entries.end(), EntryLess);
}

std::vector<std::string> ValidateLibrary(const std::string& dir, const Index& index,
                                         const charts::TagCatalog* catalog) {
  std::vector<std::string> out;
  std::set<std::string> listed;
  for (const auto& e : index.entries) {
    listed.insert(e.file);
    const std::string path = (fs::path(dir) / e.file).string();
    std::vector<charts::Problem> problems;
    charts::ChartBuilder::Options opt;
    opt.catalog = catalog;
    auto chart = charts::LoadChartFile(path, opt, &problems);
    if (!chart) {
      std::string first;
      for (const auto& p : problems)
        if (p.severity == charts::Problem::Severity::kError) {
          first = p.ToString();
          break;
        }
      out.push_back(path + ": entry " + e.id() + ": the chart does not load" +
                    (first.empty() ? std::string() : ": " + first));
      continue;
    }
    const std::string grades = "<grades from=\"" + e.from + "\" to=\"" + e.to + "\"/>";
    if (chart->def().metadata.find(grades) == std::string::npos)
      out.push_back(path + ": entry " + e.id() + ": the chart's <metadata> does not say " + grades);
  }
  std::error_code ec;
  for (const auto& d : fs::directory_iterator(dir, ec)) {
    const std::string name = d.path().filename().string();
    if (d.path().extension() != ".xml") continue;
    const std::string base = d.path().stem().string();
    const auto dash = base.find('-');
    if (dash == std::string::npos || !IsIdentifier(base.substr(0, dash)) || !IsIdentifier(base.substr(dash + 1)))
      continue;  // not a <from>-<to>.xml
    if (!listed.count(name)) out.push_back((fs::path(dir) / name).string() + ": not in the index");
  }
  if (ec) out.push_back(dir + ": cannot list the folder: " + ec.message());
  return out;
}

std::string ListText(const Index& index) {
  std::ostringstream o;
  o << "library of " << index.plant << (index.plant_config.empty() ? "" : " (" + index.plant_config + ")")
    << (index.dcs.empty() ? "" : ", DCS " + index.dcs) << ": " << index.entries.size()
    << (index.entries.size() == 1 ? " grade change\n" : " grade changes\n");
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %-12s %-18s %10s %9s %10s  %-14s %s\n", "change", "file",
                "parameterization", "cost", "horizon", "residual", "status", "made");
  o << line;
  for (const auto& e : index.entries) {
    std::snprintf(line, sizeof line, "%-8s %-12s %-18s %10.6f %8gs %10.2e  %-14s %s\n",
                  e.id().c_str(), e.file.c_str(), e.parameterization.c_str(), e.cost, e.horizon,
                  e.max_residual, e.status.c_str(), e.made.c_str());
    o << line;
  }
  return o.str();
}

}  // namespace gradeflow::library

#include "host/library_source.h"

#include <algorithm>
#include <filesystem>
#include <tinyxml2.h>

#include "charts/layout.h"
#include "charts/text.h"
#include "charts/xml.h"
#include "store/store.h"
#include "library/library.h"

namespace gradeflow::host {

namespace {

using Json = nlohmann::ordered_json;

Json ElementToJson(const tinyxml2::XMLElement* e) {
  const bool has_children = e->FirstChildElement() != nullptr;
  const bool has_attrs = e->FirstAttribute() != nullptr;
  const char* text = e->GetText();
  if (!has_children && !has_attrs) return text ? Json(std::string(text)) : Json(nullptr);
  Json j = Json::object();
  for (const auto* a = e->FirstAttribute(); a; a = a->Next()) j[a->Name()] = a->Value();
  if (text && !has_children) j["text"] = text;
  std::vector<std::string> lists;  // names that occur more than once: arrays
  for (const auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    Json v = ElementToJson(c);
    const std::string name = c->Name();
    if (!j.contains(name)) {
      j[name] = std::move(v);
    } else if (std::find(lists.begin(), lists.end(), name) != lists.end()) {
      j[name].push_back(std::move(v));
    } else {
      Json arr = Json::array();
      arr.push_back(std::move(j[name]));
      arr.push_back(std::move(v));
      j[name] = std::move(arr);
      lists.push_back(name);
    }
  }
  return j;
}

/// A number from a metadata value: a number, or a string that reads as one.
Json NumberOrNull(const Json& v) {
  if (v.is_number()) return v;
  if (v.is_string()) {
    try {
      std::size_t used = 0;
      const std::string s = v.get<std::string>();
      const double d = std::stod(s, &used);
      if (used == s.size()) return d;
    } catch (const std::exception&) {
    }
  }
  if (v.is_object() && v.contains("value")) return NumberOrNull(v["value"]);
  if (v.is_object() && v.contains("text")) return NumberOrNull(v["text"]);
  return nullptr;
}

Json StringOrNull(const Json& v) {
  if (v.is_string()) return v;
  if (v.is_number()) return v.dump();
  if (v.is_object() && v.contains("name")) return StringOrNull(v["name"]);
  if (v.is_object() && v.contains("text")) return StringOrNull(v["text"]);
  return nullptr;
}

const Json* FirstOf(const Json& m, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (m.is_object() && m.contains(k)) return &m[k];
  return nullptr;
}

Json Info(const LibraryChart& c) {
  const Json meta = MetadataToJson(c.chart->def().metadata);
  Json j;
  j["id"] = c.id;
  j["name"] = c.chart->name();
  j["file"] = c.file;
  Json from = nullptr, to = nullptr;
  if (const Json* g = FirstOf(meta, {"grades"}); g && g->is_object()) {
    if (g->contains("from")) from = StringOrNull((*g)["from"]);
    if (g->contains("to")) to = StringOrNull((*g)["to"]);
  }
  if (from.is_null())
    if (const Json* f = FirstOf(meta, {"from", "from_grade"})) from = StringOrNull(*f);
  if (to.is_null())
    if (const Json* t = FirstOf(meta, {"to", "to_grade"})) to = StringOrNull(*t);
  j["from"] = from;
  j["to"] = to;
  j["steps"] = c.chart->num_steps();
  j["transitions"] = c.chart->num_transitions();
  const Json* p = FirstOf(meta, {"parameterization", "parametrization"});
  j["parameterization"] = p ? StringOrNull(*p) : Json(nullptr);
  const Json* cost = FirstOf(meta, {"cost", "objective"});
  j["cost"] = cost ? NumberOrNull(*cost) : Json(nullptr);
  const Json* h = FirstOf(meta, {"horizon", "tf", "duration"});
  j["horizon"] = h ? NumberOrNull(*h) : Json(nullptr);
  const Json* made = FirstOf(meta, {"made", "created", "date", "generated"});
  j["made"] = made ? StringOrNull(*made) : Json(nullptr);
  j["metadata"] = meta;
  return j;
}

}  // namespace

Json MetadataToJson(const std::string& xml) {
  if (xml.empty()) return Json::object();
  tinyxml2::XMLDocument doc;
  const std::string wrapped = "<metadata>" + xml + "</metadata>";
  if (doc.Parse(wrapped.c_str(), wrapped.size()) != tinyxml2::XML_SUCCESS || !doc.RootElement())
    return Json{{"text", xml}};
  Json j = ElementToJson(doc.RootElement());
  if (!j.is_object()) return Json{{"text", xml}};
  return j;
}

LibrarySource LibrarySource::Load(const std::string& dir, const std::vector<std::string>& files,
                                  const charts::TagCatalog& catalog,
                                  std::vector<std::string>* warnings) {
  namespace fs = std::filesystem;
  LibrarySource lib;
  lib.dir_ = dir;
  std::vector<std::string> paths;
  if (!dir.empty()) {
    std::error_code ec;
    if (fs::is_directory(dir, ec)) {
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file() && e.path().extension() == ".xml") paths.push_back(e.path().string());
      std::sort(paths.begin(), paths.end());
      if (paths.empty()) warnings->push_back("library " + dir + ": no chart files (*.xml)");
    } else {
      warnings->push_back("library " + dir + ": no such folder");
    }
  }
  paths.insert(paths.end(), files.begin(), files.end());
  for (const auto& path : paths) {
    LibraryChart c;
    c.file = fs::path(path).filename().string();
    c.id = fs::path(path).stem().string();
    if (c.id == kReservedChartId) {  // GET /api/v1/library/approvals would never reach it
      warnings->push_back(path + ": the chart id '" + c.id +
                          "' is reserved (GET /api/v1/library/approvals lists the approvals); "
                          "not loaded: rename the file");
      continue;
    }
    if (lib.Find(c.id)) {
      warnings->push_back(path + ": a chart with id '" + c.id + "' is loaded already; skipped");
      continue;
    }
    if (std::string why; !ReadTextFile(path, &c.xml, &why)) {
      warnings->push_back(path + ": " + why);
      continue;
    }
    c.hash = store::ContentHash(c.xml);
    std::vector<charts::Problem> problems;
    charts::ChartBuilder::Options opt;
    opt.file = path;
    opt.catalog = &catalog;
    c.chart = charts::LoadChartXml(c.xml, opt, &problems);
    if (!c.chart) {
      std::string first;
      int n = 0;
      for (const auto& p : problems)
        if (p.severity == charts::Problem::Severity::kError && n++ < 3)
          first += (first.empty() ? "" : "; ") + p.ToString();
      warnings->push_back(path + ": not loaded (" + std::to_string(n) + " error(s): " + first + ")");
      continue;
    }
    c.info = Info(c);
    c.drawing = charts::LayoutToJson(charts::LayoutChart(*c.chart, {}, &catalog)).dump();
    lib.charts_.push_back(std::move(c));
  }
  // The library's index says how each chart was made.
  std::error_code ec;
  if (!dir.empty() && fs::exists(fs::path(dir) / library::kIndexFile, ec)) {
    library::Index index;
    std::vector<std::string> errors;
    if (!library::LoadIndex(dir, &index, &errors)) {
      for (auto& e : errors) warnings->push_back(std::move(e));
    } else {
      for (const auto& e : index.entries) {
        LibraryChart* c = nullptr;
        for (auto& x : lib.charts_)
          if (x.file == e.file) c = &x;
        if (!c) {
          warnings->push_back(dir + "/" + library::kIndexFile + ": " + e.id() + ": chart " + e.file + " is not loaded");
          continue;
        }
        Json& j = c->info;
        j["from"] = e.from;
        j["to"] = e.to;
        j["parameterization"] = e.parameterization;
        j["cost"] = e.cost;
        j["horizon"] = e.horizon;
        j["made"] = e.made;
        j["status"] = e.status;
        j["max_residual"] = e.max_residual;
        Json idx = library::IndexToJson(library::Index{library::kIndexFormat, index.plant, index.plant_config,
                                                       index.dcs, {e}})["entries"][0];
        j["index"] = idx;
      }
    }
  }
  return lib;
}

const LibraryChart* LibrarySource::Find(const std::string& id) const {
  for (const auto& c : charts_)
    if (c.id == id) return &c;
  return nullptr;
}

}  // namespace gradeflow::host

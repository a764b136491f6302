#include "host/library_source.h"

#include <algorithm>
#include <filesystem>

#include "charts/layout.h"
#include "charts/provenance.h"
#include "base/text.h"
#include "base/file.h"
#include "charts/xml.h"
#include "store/store.h"
#include "library/library.h"

namespace gradeflow::host {

namespace {

using Json = nlohmann::ordered_json;

Json Info(const LibraryChart& c) {
  const std::string& md = c.chart->def().metadata;
  const charts::Provenance p = charts::ReadProvenance(md);
  auto text = [](const std::string& v) { return v.empty() ? Json(nullptr) : Json(v); };
  auto number = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
  Json j;
  j["id"] = c.id;
  j["name"] = c.chart->name();
  j["file"] = c.file;
  j["from"] = text(p.from_grade);
  j["to"] = text(p.to_grade);
  j["steps"] = c.chart->num_steps();
  j["transitions"] = c.chart->num_transitions();
  j["parameterization"] = text(p.parameterization);
  j["cost"] = number(p.cost);
  j["horizon"] = number(p.horizon);
  j["made"] = text(p.made);
  j["metadata"] = charts::MetadataToJson(md);
  return j;
}

}  // namespace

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
    const charts::ChartLayout layout = charts::LayoutChart(*c.chart, {}, &catalog);
    c.drawing = charts::LayoutToJson(layout).dump();
    c.condition_parts.assign(c.chart->num_transitions(), {});
    for (const auto& level : layout.levels)
      for (const auto& t : level.transitions)
        if (const charts::Index ti = c.chart->FindTransition(t.id); ti != charts::kNone)
          for (const auto& part : t.parts)
            c.condition_parts[static_cast<std::size_t>(ti)].push_back(part.source);
    for (std::size_t ti = 0; ti < c.condition_parts.size(); ++ti)
      if (c.condition_parts[ti].empty())
        c.condition_parts[ti].push_back(c.chart->def().transitions[ti].condition);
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

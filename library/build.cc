#include "library/build.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "charts/sequence.h"
#include "base/text.h"
#include "base/file.h"
#include "charts/xml.h"
#include "optimizer/optimizer.h"
#include "optimizer/sequence.h"
#include "plants/dcs.h"
#include "plants/registry.h"
#include "plants/simulator.h"
#include "tags/tag_table.h"

namespace gradeflow::library {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using OJson = nlohmann::ordered_json;

constexpr const char* kJobKind = "gradeflow-library-job";
constexpr const char* kResultKind = "gradeflow-library-result";

/// The DCS configuration a job drives: given (name or file), else the plant's built-in one,
/// else none.
bool ResolveDcs(const std::string& given, const std::string& plant, plants::DcsConfig* out,
                std::vector<std::string>* errors) {
  if (!given.empty()) return plants::FindDcsConfig(given, out, errors);
  if (plants::BuiltinDcsConfig(plant)) return plants::FindDcsConfig(plant, out, errors);
  *out = {};
  out->name = "none";
  out->plant = plant;
  return true;
}

std::string JoinErrors(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : "; ") + e;
  return s;
}

/// Writes a file atomically (base/file.h), making its folder first.
bool WriteFileAtomic(const fs::path& path, const std::string& text, std::string* error) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  return WriteFileAtomically(path.string(), text, error);
}

/// One entry as index JSON, and back (through ParseIndex, so the same checks apply).
OJson EntryJson(const Entry& e) {
  Index one;
  one.entries = {e};
  return IndexToJson(one)["entries"][0];
}

}  // namespace

bool LoadHorizons(const std::string& path, BuildSpec* spec, std::string* error) {
  std::string text;
  if (std::string why; !ReadTextFile(path, &text, &why)) {
    *error = path + ": " + why;
    return false;
  }
  Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    *error = path + ": expected a JSON object {\"A-B\": 50, ..., \"default\": 70}";
    return false;
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key().rfind('_', 0) == 0) continue;
    if (!it->is_number() || !(it->get<double>() > 0)) {
      *error = path + ": \"" + it.key() + "\" must be a horizon in seconds (a number > 0)";
      return false;
    }
    const double h = it->get<double>();
    if (it.key() == "default") {
      spec->horizon = h;
      continue;
    }
    const auto dash = it.key().find('-');
    const std::string from = it.key().substr(0, dash == std::string::npos ? 0 : dash);
    const std::string to = dash == std::string::npos ? "" : it.key().substr(dash + 1);
    if (!IsIdentifier(from) || !IsIdentifier(to)) {
      *error = path + ": \"" + it.key() + "\" is not a grade pair FROM-TO (e.g. \"A-B\") or \"default\"";
      return false;
    }
    spec->horizons.push_back({{from, to}, h});
  }
  return true;
}

bool PlanJobs(const BuildSpec& spec, std::vector<Job>* jobs, std::string* error) {
  std::unique_ptr<plants::Plant> plant;
  try {
    plant = plants::MakePlant(spec.base.plant, spec.base.config);
  } catch (const std::exception& e) {
    *error = e.what();
    return false;
  }
  std::vector<std::string> known;
  for (const auto& g : plant->grade_specs()) known.push_back(g.name);
  std::vector<std::string> grades = spec.grades.empty() ? known : spec.grades;
  std::set<std::string> seen;
  for (const auto& g : grades) {
    if (std::find(known.begin(), known.end(), g) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      *error = "unknown grade '" + g + "' of plant " + plant->name() + " (" + plant->config() +
               "; grades: " + list + ")";
      return false;
    }
    if (!seen.insert(g).second) {
      *error = "grade '" + g + "' is listed twice";
      return false;
    }
  }
  if (grades.size() < 2) {
    *error = "a library needs at least two grades";
    return false;
  }
  std::vector<std::string> dcs_errors;
  plants::DcsConfig dcs;
  if (!ResolveDcs(spec.dcs, plant->name(), &dcs, &dcs_errors)) {
    *error = JoinErrors(dcs_errors);
    return false;
  }
  for (const auto& [pair, h] : spec.horizons)
    if (!seen.count(pair.first) || !seen.count(pair.second) || pair.first == pair.second) {
      *error = "horizon given for " + pair.first + "-" + pair.second + ", which is not a pair of the grades built";
      return false;
    }
  std::vector<Job> out;
  std::vector<std::string> sorted = grades;
  std::sort(sorted.begin(), sorted.end());
  for (const auto& from : sorted) {
    for (const auto& to : sorted) {
      if (from == to) continue;
      Job job;
      job.problem = spec.base;
      job.problem.config = plant->config();
      job.problem.from = from;
      job.problem.to = to;
      double h = spec.horizon;
      for (const auto& [pair, ph] : spec.horizons)
        if (pair.first == from && pair.second == to) h = ph;
      if (!(h > 0)) {
        *error = "no horizon for " + from + "-" + to + " (give --horizon or an entry in --horizons)";
        return false;
      }
      job.problem.horizon = h;
      optimizer::Problem checked = job.problem;
      std::string why;
      if (!optimizer::ResolveControls(*plant, &checked, &why) ||
          !optimizer::CheckProblem(*plant, checked, &why)) {
        *error = from + "-" + to + ": " + why;
        return false;
      }
      job.hash = optimizer::ProblemHash(job.problem);
      job.dcs = spec.dcs.empty() ? dcs.name : spec.dcs;
      job.start_tolerance = spec.start_tolerance;
      out.push_back(std::move(job));
    }
  }
  *jobs = std::move(out);
  return true;
}

bool RunJob(const Job& job, JobResult* result, std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string id = job.id();
  std::unique_ptr<plants::Plant> plant;
  try {
    plant = plants::MakePlant(job.problem.plant, job.problem.config);
  } catch (const std::exception& e) {
    *error = id + ": " + e.what();
    return false;
  }
  plants::DcsConfig dcs;
  std::vector<std::string> dcs_errors;
  if (!ResolveDcs(job.dcs, plant->name(), &dcs, &dcs_errors)) {
    *error = id + ": " + JoinErrors(dcs_errors);
    return false;
  }
  optimizer::SolveOptions so;
  so.trajectories = true;
  so.sample_period = 1.0;
  optimizer::Solution sol;
  std::string why;
  if (!optimizer::Solve(*plant, job.problem, so, &sol, &why)) {
    *error = id + ": the problem is refused: " + why;
    return false;
  }
  if (sol.status != optimizer::Status::kConverged) {
    *error = id + ": the solve did not converge (" + optimizer::StatusName(sol.status) + ": " +
             sol.message + "); no chart written";
    return false;
  }
  const std::string made = NowUtc();
  optimizer::SolutionChartOptions co;
  co.start_tolerance = job.start_tolerance;
  co.made = made;
  co.file = id + ".xml";
  std::vector<charts::Problem> problems;
  auto chart = optimizer::SolutionToChart(job.problem, sol, *plant, dcs, co, &problems, &why);
  if (!chart) {
    *error = id + ": " + why;
    for (const auto& p : problems) *error += "\n  " + p.ToString();
    return false;
  }
  JobResult r;
  r.chart_xml = charts::WriteChartXml(chart->def());
  Entry& e = r.entry;
  e.from = job.from();
  e.to = job.to();
  e.file = id + ".xml";
  e.parameterization = charts::ReadProvenance(chart->def().metadata).parameterization;  // as the chart says
  e.status = optimizer::StatusName(sol.status);
  e.cost = sol.cost;
  e.horizon = job.problem.horizon;
  for (std::size_t i = 0; i < sol.terminal_states.size() && i < sol.terminal_residual.size(); ++i)
    e.terminal_residual.emplace_back(sol.terminal_states[i], sol.terminal_residual[i]);
  e.max_residual = sol.max_residual;
  e.problem_hash = job.hash;
  e.made = made;
  e.plant = plant->name();
  e.plant_config = plant->config();
  e.dcs = job.dcs;
  e.optimizer_version = optimizer::OptimizerVersion();
  e.start_tolerance = job.start_tolerance;
  e.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *result = std::move(r);
  return true;
}

OJson JobToJson(const Job& job) {
  OJson j;
  j["kind"] = kJobKind;
  j["format"] = kIndexFormat;
  j["pair"] = job.id();
  j["problem_hash"] = job.hash;
  j["dcs"] = job.dcs;
  j["start_tolerance"] = job.start_tolerance;
  j["problem"] = optimizer::ProblemToJson(job.problem);
  return j;
}

bool JobFromJson(const Json& j, const std::string& file, Job* job, std::string* error) {
  if (!j.is_object() || j.value("kind", "") != kJobKind) {
    *error = file + ": not a library job file (\"kind\": \"" + kJobKind + "\")";
    return false;
  }
  for (const char* k : {"problem_hash", "dcs"})
    if (!j.contains(k) || !j[k].is_string()) {
      *error = file + ": \"" + k + "\" must be a string";
      return false;
    }
  if (!j.contains("start_tolerance") || !j["start_tolerance"].is_number()) {
    *error = file + ": \"start_tolerance\" must be a number";
    return false;
  }
  if (!j.contains("problem")) {
    *error = file + ": \"problem\" is missing";
    return false;
  }
  Job out;
  std::string why;
  if (!optimizer::ProblemFromJson(j["problem"], &out.problem, &why)) {
    *error = file + ": problem: " + why;
    return false;
  }
  out.hash = optimizer::ProblemHash(out.problem);
  if (out.hash != j["problem_hash"].get<std::string>()) {
    *error = file + ": the problem's hash is " + out.hash + ", not the job's " +
             j["problem_hash"].get<std::string>() + " (was the file edited?)";
    return false;
  }
  out.dcs = j["dcs"].get<std::string>();
  out.start_tolerance = j["start_tolerance"].get<double>();
  *job = std::move(out);
  return true;
}

bool ReadJobFile(const std::string& path, Job* job, std::string* error) {
  std::string text;
  if (std::string why; !ReadTextFile(path, &text, &why)) {
    *error = path + ": cannot read the job file: " + why;
    return false;
  }
  Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    *error = path + ": not valid JSON";
    return false;
  }
  return JobFromJson(j, path, job, error);
}

std::string ArrayJobPath(const std::string& dir, int task) {
  return (fs::path(dir) / ("job-" + std::to_string(task) + ".json")).string();
}

bool EmitJobs(const std::vector<Job>& jobs, const std::string& dir, std::string* error) {
  OJson list = OJson::array();
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    const std::string path = ArrayJobPath(dir, static_cast<int>(k));
    if (!WriteFileAtomic(path, JobToJson(jobs[k]).dump(2) + "\n", error)) return false;
    list.push_back({{"task", k}, {"file", fs::path(path).filename().string()},
                    {"pair", jobs[k].id()}, {"problem_hash", jobs[k].hash}});
  }
  OJson j;
  j["kind"] = "gradeflow-library-jobs";
  j["count"] = jobs.size();
  j["jobs"] = list;
  return WriteFileAtomic(fs::path(dir) / "jobs.json", j.dump(2) + "\n", error);
}

bool RunJobFile(const std::string& path, std::string* written, std::string* error) {
  Job job;
  if (!ReadJobFile(path, &job, error)) return false;
  JobResult r;
  if (!RunJob(job, &r, error)) return false;
  const fs::path results = fs::path(path).parent_path() / "results";
  const std::string base = job.id() + "." + job.hash;
  if (!WriteFileAtomic(results / (base + ".xml"), r.chart_xml, error)) return false;
  OJson j;
  j["kind"] = kResultKind;
  j["format"] = kIndexFormat;
  j["chart"] = base + ".xml";
  j["entry"] = EntryJson(r.entry);
  if (!WriteFileAtomic(results / (base + ".json"), j.dump(2) + "\n", error)) return false;
  *written = (results / (base + ".json")).string();
  return true;
}

bool MergeResults(const std::string& jobs_dir, const std::string& library_dir,
                  std::vector<std::string>* merged, std::vector<std::string>* errors) {
  const fs::path results = fs::path(jobs_dir) / "results";
  std::error_code ec;
  if (!fs::is_directory(results, ec)) {
    errors->push_back(results.string() + ": no results folder (no job has finished?)");
    return false;
  }
  Index index;
  const bool have_index = fs::exists(fs::path(library_dir) / kIndexFile, ec);
  if (have_index && !LoadIndex(library_dir, &index, errors)) return false;
  // The latest result of each pair.
  std::map<std::pair<std::string, std::string>, std::pair<Entry, fs::path>> latest;
  std::vector<fs::path> files;
  for (const auto& d : fs::directory_iterator(results, ec))
    if (d.path().extension() == ".json") files.push_back(d.path());
  std::sort(files.begin(), files.end());
  const std::size_t before = errors->size();
  for (const auto& f : files) {
    std::string text;
    if (std::string why; !ReadTextFile(f.string(), &text, &why)) {
      errors->push_back(f.string() + ": " + why);
      continue;
    }
    Json j = Json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.value("kind", "") != kResultKind ||
        !j.contains("entry") || !j.contains("chart") || !j["chart"].is_string()) {
      errors->push_back(f.string() + ": not a library job result");
      continue;
    }
    Json wrapped = {{"format", kIndexFormat}, {"plant", "?"}, {"entries", Json::array({j["entry"]})}};
    Index one;
    if (!ParseIndex(wrapped.dump(), f.string(), &one, errors)) continue;
    Entry e = one.entries.front();
    const fs::path chart = results / j["chart"].get<std::string>();
    if (!fs::exists(chart, ec)) {
      errors->push_back(f.string() + ": its chart " + chart.string() + " is missing");
      continue;
    }
    if (have_index && !index.plant.empty() && e.plant != index.plant) {
      errors->push_back(f.string() + ": a result for plant " + e.plant + ", but the library at " +
                        library_dir + " is of plant " + index.plant);
      continue;
    }
    auto key = std::make_pair(e.from, e.to);
    auto it = latest.find(key);
    if (it == latest.end() || it->second.first.made <= e.made) latest[key] = {e, chart};
  }
  if (errors->size() != before) return false;
  for (auto& [key, v] : latest) {
    auto& [e, chart] = v;
    std::string text, error, why;
    if (!ReadTextFile(chart.string(), &text, &why) ||
        !WriteFileAtomic(fs::path(library_dir) / e.file, text, &error)) {
      errors->push_back(error.empty() ? chart.string() + ": " + why : error);
      return false;
    }
    if (index.plant.empty() || index.plant == "?") {
      index.plant = e.plant;
      index.plant_config = e.plant_config;
      index.dcs = e.dcs;
    }
    merged->push_back(e.id());
    Upsert(&index, e);
  }
  std::string error;
  if (!WriteIndex(library_dir, index, &error)) {
    errors->push_back(error);
    return false;
  }
  return true;
}

bool Build(const std::vector<Job>& jobs, const std::string& dir, int threads, bool force,
           BuildReport* report, const std::function<void(const std::string&)>& progress) {
  Index index;
  std::error_code ec;
  if (fs::exists(fs::path(dir) / kIndexFile, ec)) {
    std::vector<std::string> errors;
    if (!LoadIndex(dir, &index, &errors)) {
      // Never overwrite an index that does not read: the user must look at it.
      for (auto& e : errors) {
        if (progress) progress(e);
        report->messages.push_back(e);
      }
      for (const auto& j : jobs) report->failed.push_back(j.id());
      return false;
    }
  }
  if (!jobs.empty() && index.plant.empty()) {
    index.plant = jobs.front().problem.plant;
    index.plant_config = jobs.front().problem.config;
    index.dcs = jobs.front().dcs;
  }
  for (const auto& j : jobs)
    if (j.problem.plant != index.plant) {
      report->messages.push_back((fs::path(dir) / kIndexFile).string() + ": the library is of plant " +
                                 index.plant + ", not " + j.problem.plant);
      if (progress) progress(report->messages.back());
      for (const auto& k : jobs) report->failed.push_back(k.id());
      return false;
    }
  std::vector<const Job*> todo;
  for (const auto& j : jobs) {
    const Entry* e = index.Find(j.from(), j.to());
    const bool fresh = e && e->problem_hash == j.hash && e->dcs == j.dcs &&
                       e->start_tolerance == j.start_tolerance &&
                       fs::exists(fs::path(dir) / e->file, ec);
    if (fresh && !force) {
      report->unchanged.push_back(j.id());
      const std::string line = j.id() + ": unchanged (problem " + j.hash + ")";
      report->messages.push_back(line);
      if (progress) progress(line);
    } else {
      todo.push_back(&j);
    }
  }
  std::mutex mu;
  std::atomic<std::size_t> next{0};
  bool index_ok = true;
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) return;
      const Job& job = *todo[k];
      JobResult r;
      std::string error;
      const bool ok = RunJob(job, &r, &error) &&
                      WriteFileAtomic(fs::path(dir) / r.entry.file, r.chart_xml, &error);
      std::lock_guard<std::mutex> lock(mu);
      std::string line;
      if (ok) {
        const std::string file = r.entry.file;
        char b[160];
        std::snprintf(b, sizeof b, ": cost %.6f, residual %.1e, %.2f s -> ", r.entry.cost,
                      r.entry.max_residual, r.entry.solve_seconds);
        line = job.id() + b + file;
        Upsert(&index, std::move(r.entry));
        std::string werr;
        if (!WriteIndex(dir, index, &werr)) {
          index_ok = false;
          line += " (" + werr + ")";
        }
        report->computed.push_back(job.id());
      } else {
        line = "failed: " + error;
        report->failed.push_back(job.id());
      }
      report->messages.push_back(line);
      if (progress) progress(line);
    }
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(todo.size())));
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (todo.empty() && !fs::exists(fs::path(dir) / kIndexFile, ec)) {
    std::string werr;
    if (!WriteIndex(dir, index, &werr)) {
      report->messages.push_back(werr);
      index_ok = false;
    }
  }
  std::sort(report->computed.begin(), report->computed.end());
  std::sort(report->failed.begin(), report->failed.end());
  return index_ok && report->failed.empty();
}

}  // namespace gradeflow::library

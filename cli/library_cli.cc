#include "cli/library_cli.h"

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "library/build.h"
#include "library/library.h"
#include "optimizer/problem.h"

namespace gradeflow::cli {
namespace {

constexpr int kOk = 0, kInvalid = 1, kUsage = 2;

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, ','))
    if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string DefaultDir(const LibraryArgs& a) {
  return a.dir.empty() ? (std::filesystem::path("library") / a.plant).string() : a.dir;
}

/// The build spec from the options. @returns false with the message.
bool Spec(const CLI::App& build, const LibraryArgs& a, library::BuildSpec* spec, std::string* error) {
  optimizer::Problem base;
  if (!a.problem.empty()) {
    if (!optimizer::LoadProblemFile(a.problem, &base, error)) return false;
    // The template's own pair and horizon are not used: every pair gets its own.
    base.from.clear();
    base.to.clear();
    base.horizon = 0;
  }
  if (build.count("--plant") || a.problem.empty()) base.plant = a.plant;
  if (build.count("--config")) base.config = a.config;
  if (build.count("--control") || build.count("--segments") || build.count("--fixed-times") ||
      build.count("--free-times") || a.problem.empty()) {
    base.default_control.order = a.control == "pwc" ? 0 : 1;
    base.default_control.segments = a.segments;
    base.default_control.times =
        a.fixed_times ? optimizer::Times::kFixed : optimizer::Times::kFree;
    base.controls.clear();
  }
  spec->base = base;
  spec->dcs = a.dcs;
  spec->grades = SplitList(a.grades);
  spec->start_tolerance = a.start_tolerance;
  if (a.horizon) spec->horizon = *a.horizon;
  if (!a.horizons.empty() && !library::LoadHorizons(a.horizons, spec, error)) return false;
  return true;
}

int Build(const CLI::App& build, const LibraryArgs& a, std::ostream& out, std::ostream& err) {
  // One job of a job array, or one job file.
  if (!a.job.empty()) {
    std::string path = a.job;
    if (a.array) {
      const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
      if (!task || !*task) {
        err << "gradeflow library build --array: SLURM_ARRAY_TASK_ID is not set (run it as a "
               "job array task, or give --job FILE without --array)\n";
        return kUsage;
      }
      char* end = nullptr;
      const long k = std::strtol(task, &end, 10);
      if (*end || k < 0) {
        err << "gradeflow library build --array: SLURM_ARRAY_TASK_ID='" << task
            << "' is not a task number\n";
        return kUsage;
      }
      path = library::ArrayJobPath(a.job, static_cast<int>(k));
    }
    std::string written, error;
    if (!library::RunJobFile(path, &written, &error)) {
      err << "gradeflow library build: " << error << "\n";
      return kInvalid;
    }
    out << path << ": done -> " << written << "\n";
    return kOk;
  }
  library::BuildSpec spec;
  std::string error;
  if (!Spec(build, a, &spec, &error)) {
    err << "gradeflow library build: " << error << "\n";
    return kInvalid;
  }
  std::vector<library::Job> jobs;
  if (!library::PlanJobs(spec, &jobs, &error)) {
    err << "gradeflow library build: " << error << "\n";
    return kInvalid;
  }
  if (!a.emit_jobs.empty()) {
    if (!library::EmitJobs(jobs, a.emit_jobs, &error)) {
      err << "gradeflow library build: " << error << "\n";
      return kInvalid;
    }
    out << a.emit_jobs << ": " << jobs.size() << " job files (job-0.json .. job-" << jobs.size() - 1
        << ".json); run them as array tasks 0-" << jobs.size() - 1
        << " with: gradeflow library build --job " << a.emit_jobs
        << " --array; then: gradeflow library merge --jobs " << a.emit_jobs << " --dir "
        << DefaultDir(a) << "\n";
    return kOk;
  }
  library::BuildReport report;
  const std::string dir = DefaultDir(a);
  const bool ok = library::Build(jobs, dir, a.jobs, a.force, &report,
                                 [&](const std::string& line) { err << line << "\n"; });
  out << dir << ": " << report.computed.size() << " computed, " << report.unchanged.size()
      << " unchanged, " << report.failed.size() << " failed\n";
  return ok ? kOk : kInvalid;
}

int Merge(const LibraryArgs& a, std::ostream& out, std::ostream& err) {
  std::vector<std::string> merged, errors;
  const std::string dir = DefaultDir(a);
  const bool ok = library::MergeResults(a.jobs_dir, dir, &merged, &errors);
  for (const auto& e : errors) err << "gradeflow library merge: " << e << "\n";
  if (!ok) return kInvalid;
  out << dir << ": merged " << merged.size() << (merged.size() == 1 ? " result" : " results");
  for (std::size_t i = 0; i < merged.size(); ++i) out << (i ? ", " : " (") << merged[i];
  out << (merged.empty() ? "\n" : ")\n");
  return kOk;
}

int List(const LibraryArgs& a, std::ostream& out, std::ostream& err) {
  const std::string dir = DefaultDir(a);
  library::Index index;
  std::vector<std::string> errors;
  if (!library::LoadIndex(dir, &index, &errors)) {
    for (const auto& e : errors) err << "gradeflow library list: " << e << "\n";
    return kInvalid;
  }
  std::vector<std::string> problems;
  if (a.check) problems = library::ValidateLibrary(dir, index);
  if (a.json) {
    auto j = library::IndexToJson(index);
    if (a.check) j["problems"] = problems;
    out << j.dump(2) << "\n";
  } else {
    out << library::ListText(index);
  }
  for (const auto& p : problems) err << p << "\n";
  return problems.empty() ? kOk : kInvalid;
}

}  // namespace

CLI::App* AddLibraryCommand(CLI::App* app, LibraryArgs* a) {
  auto* lib = app->add_subcommand("library", "Build, merge and list a plant's grade-change library");
  lib->require_subcommand(1);
  auto* build = lib->add_subcommand("build", "Compute every ordered grade pair's chart (idempotent)");
  build->add_option("--plant", a->plant, "Plant")->capture_default_str();
  build->add_option("--config", a->config, "Plant configuration (default: the DCS's)");
  build->add_option("--dcs", a->dcs, "DCS configuration: built-in name or JSON file");
  build->add_option("--grades", a->grades, "Grades, comma separated (default: all)");
  build->add_option("--horizon", a->horizon, "Horizon of every pair without its own (s)")
      ->check(CLI::PositiveNumber);
  build->add_option("--horizons", a->horizons, "Per-pair horizons: JSON {\"A-B\": 50, \"default\": 70}");
  build->add_option("--control", a->control, "Parameterization: pwc (steps) or pwl (ramps)")
      ->check(CLI::IsMember({"pwc", "pwl"}))->capture_default_str();
  build->add_option("--segments", a->segments, "Segments per control")->check(CLI::PositiveNumber)
      ->capture_default_str();
  auto* fr = build->add_flag("--free-times", a->free_times, "Free switching times (default)");
  build->add_flag("--fixed-times", a->fixed_times, "Equal fixed segments")->excludes(fr);
  build->add_option("--problem", a->problem, "Problem JSON: the template of every pair");
  build->add_option("-j,--jobs", a->jobs, "Pairs computed at once")->check(CLI::PositiveNumber)
      ->capture_default_str();
  build->add_option("--dir", a->dir, "Library folder (default: library/<plant>)");
  build->add_flag("--force", a->force, "Recompute every pair, changed or not");
  build->add_option("--start-tolerance", a->start_tolerance,
                    "Start check tolerance, a fraction of each measured value")
      ->check(CLI::PositiveNumber)->capture_default_str();
  auto* emit = build->add_option("--emit-jobs", a->emit_jobs,
                                 "Write one job file per pair into this folder; compute nothing");
  auto* job = build->add_option("--job", a->job, "Run one job file (with --array: a job folder)");
  build->add_flag("--array", a->array, "Take the job from SLURM_ARRAY_TASK_ID")->needs(job);
  emit->excludes(job);
  auto* merge = lib->add_subcommand("merge", "Fold finished job results into the library's index");
  merge->add_option("--jobs", a->jobs_dir, "The job folder (as given to --emit-jobs)")->required();
  merge->add_option("--dir", a->dir, "Library folder (default: library/<plant>)");
  merge->add_option("--plant", a->plant, "Plant (for the default folder)")->capture_default_str();
  auto* list = lib->add_subcommand("list", "Show a library's index");
  list->add_option("--dir", a->dir, "Library folder (default: library/<plant>)");
  list->add_option("--plant", a->plant, "Plant (for the default folder)")->capture_default_str();
  list->add_flag("--json", a->json, "Print the index as JSON");
  list->add_flag("--check", a->check, "Also check every chart against the index (exit 1 on a problem)");
  return lib;
}

int LibraryCommand(const CLI::App& lib, const LibraryArgs& a, std::ostream& out, std::ostream& err) {
  if (const auto* b = lib.get_subcommand("build"); b->parsed()) return Build(*b, a, out, err);
  if (lib.get_subcommand("merge")->parsed()) return Merge(a, out, err);
  if (lib.get_subcommand("list")->parsed()) return List(a, out, err);
  return kUsage;
}

}  // namespace gradeflow::cli

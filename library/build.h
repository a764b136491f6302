#pragma once
/// @file
/// Building a plant's grade-change library (docs/library.md): every ordered pair of grades is
/// one independent job keyed by its optimization problem's content hash. A job solves its
/// problem (optimizer/optimizer.h), turns the solution into a sequence and a chart
/// (optimizer/sequence.h, charts/sequence.h) and produces an index entry. Jobs run in threads
/// (`library build -j N`), or one per process from job files (`--emit-jobs`, `--job`, for a
/// scheduler's job array), whose results `library merge` folds into the index. Building is
/// idempotent: a pair whose problem hash, DCS and start tolerance are those of its index entry,
/// and whose chart file is there, is not recomputed.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "library/library.h"
#include "optimizer/problem.h"
#include "optimizer/sequence.h"

namespace gradeflow::library {

/// What to build.
struct BuildSpec {
  optimizer::Problem base;  ///< every field but from, to, horizon (the plant, cost, control, ...)
  std::string dcs;          ///< DCS configuration: built-in name or JSON file; empty: the plant's
  std::vector<std::string> grades;  ///< empty: every grade of the plant
  /// Horizon of a pair without its own [s]; 0: every pair needs one in `horizons`.
  double horizon{0};
  /// Per-pair horizons: ("A", "B") -> 50.
  std::vector<std::pair<std::pair<std::string, std::string>, double>> horizons;
  /// The start check's tolerance on each measured value, as a fraction of the value.
  double start_tolerance{0.01};
};

/// Reads per-pair horizons: a JSON object {"A-B": 50, "B-C": 100, "default": 70}.
/// @returns false with a message naming the file and key.
bool LoadHorizons(const std::string& path, BuildSpec* spec, std::string* error);

/// One pair's job: everything a process needs to compute it.
struct Job {
  optimizer::Problem problem;  ///< complete: from, to, horizon set
  std::string hash;            ///< optimizer::ProblemHash(problem)
  std::string dcs;             ///< as BuildSpec::dcs
  double start_tolerance{0.01};
  std::string from() const { return problem.from; }
  std::string to() const { return problem.to; }
  std::string id() const { return problem.from + "-" + problem.to; }
};

/// Every ordered pair of the spec's grades, in (from, to) order, checked against the plant.
/// @returns false with a message (unknown plant, grade, a pair without a horizon, a problem the
///   optimizer refuses).
bool PlanJobs(const BuildSpec& spec, std::vector<Job>* jobs, std::string* error);

/// "pwl-4-free", "pwc-2-fixed", ... (optimizer/problem.h).
using optimizer::ParameterizationName;

/// A computed job: the index entry and the chart's XML.
struct JobResult {
  Entry entry;
  std::string chart_xml;
};

/// Solves a job and makes its chart, checked against the plant's and the DCS's tags.
/// @returns false with the reason (the problem refused, a solve that did not converge, a chart
///   that does not build) in *error; a result is produced only for a converged solve.
bool RunJob(const Job& job, JobResult* result, std::string* error);

/// Job files (JSON: the problem, its hash, the DCS, the tolerance).
nlohmann::ordered_json JobToJson(const Job& job);
bool JobFromJson(const nlohmann::json& j, const std::string& file, Job* job, std::string* error);
bool ReadJobFile(const std::string& path, Job* job, std::string* error);

/// Writes `dir`/job-<k>.json for k = 0 .. jobs.size() − 1 (the array task ids) and
/// `dir`/jobs.json (the list). @returns false with a message naming the path.
bool EmitJobs(const std::vector<Job>& jobs, const std::string& dir, std::string* error);

/// Runs one job file and writes its result next to it: `<dir>/results/<from>-<to>.<hash>.json`
/// (the entry) and `.xml` (the chart). @returns false with the reason.
bool RunJobFile(const std::string& path, std::string* written, std::string* error);

/// The job file of an array task: `dir`/job-<task>.json.
std::string ArrayJobPath(const std::string& dir, int task);

/// Folds the results of `jobs_dir`/results into the library at `library_dir`: copies each
/// chart to `<from>-<to>.xml` and adds or replaces its index entry (the latest `made` wins when
/// a pair has several results). Results of another plant than the index's are refused.
/// @returns false with messages naming the files; merged pairs in *merged.
bool MergeResults(const std::string& jobs_dir, const std::string& library_dir,
                  std::vector<std::string>* merged, std::vector<std::string>* errors);

/// What Build did with each pair.
struct BuildReport {
  std::vector<std::string> computed, unchanged, failed;  ///< pair ids
  std::vector<std::string> messages;                     ///< one line per pair, for people
};

/// Computes every pair of `jobs` whose entry in `dir`'s index (if any) is stale, `threads` at a
/// time, writes the charts and the index (after each pair, so an interrupted build keeps what
/// it made). `force` recomputes every pair. `progress` (optional) gets one line per pair.
/// @returns false when a pair failed or the index could not be written (the others are kept).
bool Build(const std::vector<Job>& jobs, const std::string& dir, int threads, bool force,
           BuildReport* report, const std::function<void(const std::string&)>& progress = {});

/// Now, ISO 8601 UTC (2026-12-13T03:00:00Z).
using optimizer::NowUtc;

}  // namespace gradeflow::library

#include "cli/optimize_cli.h"
#include "base/file.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "charts/sequence.h"
#include "charts/xml.h"
#include "optimizer/optimizer.h"
#include "optimizer/problem.h"
#include "optimizer/sequence.h"
#include "optimizer/study.h"
#include "plants/dcs.h"
#include "plants/registry.h"

namespace gradeflow::cli {

void AddOptimizeOptions(CLI::App* app, OptimizeArgs* a) {
  app->add_option("--problem", a->problem, "Problem file (JSON, docs/optimizer.md); options below override it");
  app->add_option("--plant", a->plant, "Plant (default quadtank)");
  app->add_option("--config", a->config, "Plant configuration (default: the plant's first)");
  app->add_option("--from", a->from, "Old grade");
  app->add_option("--to", a->to, "New grade");
  app->add_option("--horizon", a->horizon, "Horizon tf (s)");
  app->add_option("--control", a->control, "Steps (pwc) or ramps (pwl) for every control")
      ->check(CLI::IsMember({"pwc", "pwl"}));
  app->add_option("--segments", a->segments, "Segments per control");
  auto* fr = app->add_flag("--free-times", a->free_times, "Switching times are decision variables (default)");
  app->add_flag("--fixed-times", a->fixed_times, "Equal fixed segments")->excludes(fr);
  app->add_flag("--common-times", a->common_times, "One set of switching times for all controls");
  app->add_flag("--fix-u0", a->u0_fixed, "Fix u(0) to the old grade's input");
  app->add_option("--algorithm", a->algorithm, "NLP algorithm")
      ->check(CLI::IsMember({"slsqp", "auglag", "auglag-lbfgs", "cobyla", "isres"}));
  app->add_option("--multistart", a->multistart, "Random starts after the first")->check(CLI::NonNegativeNumber);
  app->add_option("--seed", a->seed, "Seed of the random starts");
  app->add_option("--max-evaluations", a->max_evaluations, "Most NLP evaluations per start")
      ->check(CLI::PositiveNumber);
  app->add_option("--output", a->output, "Write the grade-change chart (XML)");
  app->add_option("--dcs", a->dcs, "DCS configuration for the chart's tags (default: the plant's built-in)");
  app->add_option("--sample", a->sample_period, "Trajectory sampling period (s)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app->add_flag("--json", a->json, "Print the summary and the solution as JSON");
  app->add_flag("--quiet", a->quiet, "No progress on standard error");
  auto* print = app->add_flag("--print-problem", a->write_problem, "Print the canonical problem (JSON) and its hash, do not solve");
  auto* study = app->add_flag("--study", a->study,
                              "Compare parameterizations against a fine discretization (thesis 3.9, docs/optimizer.md \"Study\")");
  study->excludes(app->get_option("--output"))->excludes(print);
  app->add_option("--study-cases", a->study_cases,
                  "With --study: parameterizations, comma separated (default pwc-2-free,pwl-2-free,pwl-4-fixed,pwl-4-free)")
      ->delimiter(',')->needs(study);
  app->add_option("--study-segments", a->study_segments, "With --study: ramps of the fine discretization (default 40)")
      ->needs(study);
}

namespace {

bool BuildProblem(const OptimizeArgs& a, optimizer::Problem* p, std::string* error) {
  if (!a.problem.empty() && !optimizer::LoadProblemFile(a.problem, p, error)) return false;
  if (!a.plant.empty()) p->plant = a.plant;
  if (!a.config.empty()) p->config = a.config;
  if (!a.from.empty()) p->from = a.from;
  if (!a.to.empty()) p->to = a.to;
  if (a.horizon) p->horizon = *a.horizon;
  auto apply = [&](optimizer::ControlSpec* c) {
    if (a.control == "pwc") c->order = 0;
    if (a.control == "pwl") c->order = 1;
    if (a.segments) c->segments = *a.segments;
    if (a.free_times) c->times = optimizer::Times::kFree;
    if (a.fixed_times) c->times = optimizer::Times::kFixed;
  };
  apply(&p->default_control);
  // A command-line parameterization applies to every control, also those of the file.
  for (auto& c : p->controls) apply(&c);
  if (a.common_times) p->common_times = true;
  if (a.u0_fixed) p->u0_fixed = true;
  if (!a.algorithm.empty()) optimizer::ParseAlgorithm(a.algorithm, &p->algorithm);
  if (a.multistart) p->multistart = *a.multistart;
  if (a.seed) p->seed = *a.seed;
  if (a.max_evaluations) p->max_evaluations = *a.max_evaluations;
  return true;
}

std::string Fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

void PrintSummary(const optimizer::Problem& p, const optimizer::Solution& s, std::ostream& out) {
  out << "grade change " << p.from << " -> " << p.to << " over " << p.horizon << " s: "
      << optimizer::StatusName(s.status) << "\n";
  out << "  " << s.message << "\n";
  out << "  cost " << Fixed(s.cost, 8) << " (start " << Fixed(s.initial_cost, 6) << ")\n";
  out << "  terminal residual";
  for (std::size_t i = 0; i < s.terminal_states.size(); ++i) {
    char b[64];
    std::snprintf(b, sizeof b, " %s %.2e", s.terminal_states[i].c_str(), s.terminal_residual[i]);
    out << b;
  }
  out << "\n  " << s.iterations << " evaluations, " << s.integrations << " integrations ("
      << s.integrator_steps << " steps), " << s.algorithm << "; time " << Fixed(s.timings.total, 4)
      << " s (NLP " << Fixed(s.timings.nlp, 4) << " s, integration " << Fixed(s.timings.integration, 4) << " s)\n";
  if (s.starts.size() > 1)
    for (const auto& r : s.starts)
      out << "  start " << r.index << ": " << optimizer::StatusName(r.status) << ", cost " << Fixed(r.cost, 8)
          << ", residual " << r.max_residual << ", " << r.evaluations << " evaluations\n";
  for (const auto& c : s.controls) {
    out << "  " << c.input << " (" << (c.order == 0 ? "steps" : "ramps") << "):\n";
    for (const auto& g : c.segments) {
      out << "    t " << Fixed(g.start, 4) << " .. " << Fixed(g.start + g.duration, 4) << "  ";
      if (c.order == 0) out << Fixed(g.start_value, 6) << "\n";
      else out << Fixed(g.start_value, 6) << " -> " << Fixed(g.end_value, 6) << "\n";
    }
  }
}

bool WriteChart(const OptimizeArgs& a, const optimizer::Problem& p, const optimizer::Solution& s,
                std::ostream& err) {
  std::unique_ptr<plants::Plant> plant;
  try {
    plant = plants::MakePlant(p.plant, p.config);
  } catch (const std::exception& e) {
    err << "gradeflow optimize: " << e.what() << "\n";
    return false;
  }
  plants::DcsConfig dcs;
  std::vector<std::string> errors;
  const std::string dcs_name = a.dcs.empty() ? p.plant : a.dcs;
  if (!plants::FindDcsConfig(dcs_name, &dcs, &errors)) {
    if (!a.dcs.empty()) {
      for (const auto& e : errors) err << "gradeflow optimize: --dcs: " << e << "\n";
      return false;
    }
    dcs = plants::DcsConfig();  // no loops: the chart drives the inputs themselves
  }
  std::string error;
  std::vector<charts::Problem> problems;
  optimizer::SolutionChartOptions co;
  co.file = a.output;
  auto chart = optimizer::SolutionToChart(p, s, *plant, dcs, co, &problems, &error);
  if (!chart) {
    err << "gradeflow optimize: --output: " << error << (problems.empty() ? "\n" : ":\n");
    for (const auto& pr : problems) err << "  " << pr.ToString() << "\n";
    return false;
  }
  // Atomically: a library reader (a running server) sees the old chart or the new one.
  if (std::string why; !WriteFileAtomically(a.output, charts::WriteChartXml(chart->def()), &why)) {
    err << "gradeflow optimize: " << why << "\n";
    return false;
  }
  return true;
}

/// The exit code of a solve's status.
int ExitCodeOf(optimizer::Status status) {
  switch (status) {
    case optimizer::Status::kConverged: return kOptimizeConverged;
    case optimizer::Status::kInfeasible: return kOptimizeInfeasible;
    default: return kOptimizeNotConverged;
  }
}

/// --study: the parameterizations against the fine discretization, a table or JSON.
int StudyCommand(const OptimizeArgs& a, const optimizer::Problem& p, std::ostream& out, std::ostream& err) {
  optimizer::StudyOptions so;
  if (!a.study_cases.empty()) so.cases = a.study_cases;
  if (a.study_segments) so.fine_segments = *a.study_segments;
  if (!a.quiet && isatty(STDERR_FILENO) == 1)
    so.row_done = [&err](const optimizer::StudyRow& r) {
      err << "study: " << r.parameterization << (r.fine ? " (fine)" : "") << " " << optimizer::StatusName(r.solution.status)
          << ", cost " << Fixed(r.solution.cost, 8) << ", " << Fixed(r.solution.timings.total, 2) << " s\n";
    };
  optimizer::Study study;
  std::string error;
  if (!optimizer::RunStudy(p, so, &study, &error)) {
    err << "gradeflow optimize: " << (a.problem.empty() ? "" : a.problem + ": ") << error << "\n";
    return kOptimizeInvalid;
  }
  if (a.json) {
    out << optimizer::StudyToJson(p, study).dump(2) << "\n";
  } else {
    const auto& fine = study.rows.front();
    out << "study " << p.from << " -> " << p.to << " over " << p.horizon << " s, against the fine discretization "
        << fine.parameterization << " (the continuous optimum's approximation)\n";
    char b[240];
    std::snprintf(b, sizeof b, "  %-16s %-14s %12s %24s %10s %6s %8s\n", "parameterization", "status", "cost",
                  "above the fine", "residual", "evals", "time");
    out << b;
    for (const auto& r : study.rows) {
      std::string above = "(reference)";
      if (!r.fine) {
        char c[64];
        std::snprintf(c, sizeof c, "%+.8f (%.3f %%)", r.suboptimality, 100 * r.relative);
        above = c;
      }
      std::snprintf(b, sizeof b, "  %-16s %-14s %12.8f %24s %10.1e %6d %7.3fs\n", r.parameterization.c_str(),
                    optimizer::StatusName(r.solution.status), r.solution.cost, above.c_str(), r.solution.max_residual,
                    r.solution.iterations, r.solution.timings.total);
      out << b;
    }
  }
  // The worst row decides: infeasible (5) over not converged (4) over converged (0).
  int code = kOptimizeConverged;
  for (const auto& r : study.rows) code = std::max(code, ExitCodeOf(r.solution.status));
  return code;
}

}  // namespace

int OptimizeCommand(const OptimizeArgs& a, std::ostream& out, std::ostream& err) {
  optimizer::Problem p;
  std::string error;
  if (!BuildProblem(a, &p, &error)) {
    err << "gradeflow optimize: " << error << "\n";
    return kOptimizeInvalid;
  }
  if (a.write_problem) {
    nlohmann::ordered_json j;
    j["problem"] = optimizer::ProblemToJson(p);
    j["hash"] = optimizer::ProblemHash(p);
    out << j.dump(2) << "\n";
    return kOptimizeConverged;
  }
  if (a.study) return StudyCommand(a, p, out, err);
  optimizer::SolveOptions so;
  so.sample_period = a.sample_period;
  const bool tty = !a.quiet && isatty(STDERR_FILENO) == 1;
  if (tty) {
    so.progress = [&err](const optimizer::Progress& pr) {
      char b[160];
      std::snprintf(b, sizeof b, "\rstart %d  evaluation %4d  cost %.8f  violation %.2e   ", pr.start, pr.evaluation,
                    pr.cost, pr.violation);
      err << b << std::flush;
      return true;
    };
  }
  if (p.multistart > 0 && !a.quiet) {
    so.start_done = [&err, tty](const optimizer::StartResult& r) {
      char b[200];
      std::snprintf(b, sizeof b, "%sstart %d: %s, cost %.8f, residual %.2e, %d evaluations\n", tty ? "\r" : "", r.index,
                    optimizer::StatusName(r.status), r.cost, r.max_residual, r.evaluations);
      err << b;
    };
  }
  optimizer::Solution s;
  if (!optimizer::Solve(p, so, &s, &error)) {
    if (tty) err << "\n";
    err << "gradeflow optimize: " << (a.problem.empty() ? "" : a.problem + ": ") << error << "\n";
    return kOptimizeInvalid;
  }
  if (tty) err << "\n";
  if (a.json) out << optimizer::SolutionToJson(p, s).dump(2) << "\n";
  else PrintSummary(p, s, out);
  if (!a.output.empty() && !WriteChart(a, p, s, err)) return kOptimizeOutputError;
  return ExitCodeOf(s.status);
}

}  // namespace gradeflow::cli

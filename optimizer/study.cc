#include "optimizer/study.h"

#include <cmath>

namespace gradeflow::optimizer {

namespace {

/// `base` with every control parameterized as `spec` (order, segments, times) and a naive start.
Problem WithParameterization(const Problem& base, const ControlSpec& spec) {
  Problem p = base;
  auto apply = [&](ControlSpec* c) {
    c->order = spec.order;
    c->segments = spec.segments;
    c->times = spec.times;
  };
  apply(&p.default_control);
  for (auto& c : p.controls) apply(&c);
  p.start.clear();
  return p;
}

nlohmann::ordered_json RowToJson(const StudyRow& r) {
  const auto full = SolutionToJson(r.problem, r.solution);
  nlohmann::ordered_json j;
  j["parameterization"] = r.parameterization;
  j["status"] = StatusName(r.solution.status);
  j["cost"] = r.solution.cost;
  if (!r.fine) {
    j["suboptimality"] = r.suboptimality;
    j["relative"] = r.relative;
  }
  j["summary"] = full["summary"];
  j["controls"] = full["solution"]["controls"];
  return j;
}

}  // namespace

bool RunStudy(const Problem& base, const StudyOptions& options, Study* study, std::string* error) {
  *study = Study();
  if (options.fine_segments < 2 || options.fine_segments > 1000) {
    *error = "study: the fine discretization needs 2 to 1000 segments, not " + std::to_string(options.fine_segments);
    return false;
  }
  if (options.cases.empty()) {
    *error = "study: no parameterization to compare";
    return false;
  }
  // Every case is parsed before anything is solved.
  std::vector<Problem> problems;
  ControlSpec fine_spec;
  fine_spec.order = 1;
  fine_spec.segments = options.fine_segments;
  fine_spec.times = Times::kFixed;
  problems.push_back(WithParameterization(base, fine_spec));
  for (const auto& name : options.cases) {
    ControlSpec spec;
    std::string e;
    if (!ParseParameterization(name, &spec, &e)) {
      *error = "study: " + e;
      return false;
    }
    problems.push_back(WithParameterization(base, spec));
  }
  SolveOptions so;
  so.trajectories = false;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    StudyRow row;
    row.fine = i == 0;
    row.problem = problems[i];
    row.parameterization = ParameterizationName(problems[i]);
    std::string e;
    if (!Solve(problems[i], so, &row.solution, &e)) {
      *error = "study: " + row.parameterization + ": " + e;
      *study = Study();
      return false;
    }
    if (!row.fine) {
      const double ref = study->rows.front().solution.cost;
      row.suboptimality = row.solution.cost - ref;
      row.relative = ref != 0 ? row.suboptimality / std::abs(ref) : 0;
    }
    study->rows.push_back(std::move(row));
    if (options.row_done) options.row_done(study->rows.back());
  }
  return true;
}

nlohmann::ordered_json StudyToJson(const Problem& base, const Study& study) {
  nlohmann::ordered_json j;
  j["from"] = base.from;
  j["to"] = base.to;
  j["horizon"] = base.horizon;
  if (!study.rows.empty()) j["fine"] = RowToJson(study.rows.front());
  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (std::size_t i = 1; i < study.rows.size(); ++i) cases.push_back(RowToJson(study.rows[i]));
  j["cases"] = cases;
  return {{"study", j}};
}

}  // namespace gradeflow::optimizer

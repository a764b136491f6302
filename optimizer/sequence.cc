#include "optimizer/sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "mpc/config.h"
#include "mpc/dcs_block.h"
#include "plants/simulator.h"
#include "tags/tag_table.h"

namespace gradeflow::optimizer {

namespace {

/// A controller block of the DCS (the MPC) as the chart sees it: its name, the plant inputs it
/// drives (the chart does not write them) and the outputs whose set points it takes.
struct BlockTargets {
  std::string name;
  std::vector<std::string> inputs, controlled;
};

/// Reads what a chart needs of each block from its controller (docs/mpc.md "The MPC block"):
/// the outputs it controls and the inputs it drives.
bool BlockTargetsOf(const plants::DcsConfig& dcs, const plants::Plant& plant, std::vector<BlockTargets>* out,
                    std::string* error) {
  for (const auto& b : dcs.blocks) {
    BlockTargets t;
    t.name = b.name;
    try {
      const nlohmann::json j = nlohmann::json::parse(b.json);
      const auto c = j.find("controller");
      if (c == j.end() || !c->is_object()) {
        *error = b.where + ": the chart needs the block's controller inline (its \"controlled\" outputs)";
        return false;
      }
      const mpc::MpcConfig cfg = mpc::MpcConfigFromJson(*c, b.where + ": controller");
      t.controlled = cfg.controlled;
      t.inputs = cfg.inputs;  // the plant's, or those its model names
    } catch (const std::exception& e) {
      *error = b.where + ": " + e.what();
      return false;
    }
    for (const auto& u : t.inputs)
      if (plant.FindInput(u) < 0) {
        *error = b.where + ": block " + b.name + " drives '" + u + "', not an input of plant " + plant.name();
        return false;
      }
    out->push_back(std::move(t));
  }
  return true;
}

}  // namespace

bool ToSequence(const Problem& problem, const Solution& s, const plants::Plant& plant,
                const plants::DcsConfig& dcs, charts::Sequence* out, std::string* error,
                double start_tolerance) {
  if (s.controls.empty()) {
    *error = "the solution has no controls (was it solved?)";
    return false;
  }
  charts::Sequence q;
  q.plant = plant.name();
  q.plant_config = plant.config();
  q.from_grade = problem.from;
  q.to_grade = problem.to;
  q.horizon = problem.horizon;
  q.name = plant.name() + ": grade " + problem.from + " to grade " + problem.to;

  const auto& tr = s.trajectories;
  std::vector<BlockTargets> blocks;
  if (!BlockTargetsOf(dcs, plant, &blocks, error)) return false;
  auto driven_by_block = [&](const std::string& input) {
    for (const auto& b : blocks)
      if (std::find(b.inputs.begin(), b.inputs.end(), input) != b.inputs.end()) return true;
    return false;
  };
  for (const auto& c : s.controls) {
    // An input an MPC drives is the MPC's: the chart moves its set points instead (below).
    if (driven_by_block(c.input)) continue;
    const int j = plant.FindInput(c.input);
    if (j < 0) {
      *error = "the solution's control " + c.input + " is not an input of plant " + plant.name();
      return false;
    }
    charts::ControlTrack t;
    t.name = c.input;
    t.unit = plant.inputs()[j].unit;
    t.tag = c.input;
    t.label = c.input + " (" + plant.inputs()[j].description + ")";
    for (const auto& l : dcs.loops)
      if (l.output == c.input) {
        t.tag = l.name + ".ff";
        t.label = c.input + " feedforward of " + l.name;
      }
    for (const auto& g : c.segments)
      t.segments.push_back({g.start, g.duration, g.start_value, c.order == 0 ? g.start_value : g.end_value, c.order});
    q.controls.push_back(std::move(t));
    q.hand_over.values.push_back({q.controls.back().tag, s.u0[j], plant.inputs()[j].unit});
  }
  // What sets the pace of each measured value: a loop's set point, or an MPC's set point of a
  // controlled output; both follow the optimal trajectory.
  struct Target {
    std::string name, pv, sp, mode;
  };
  std::vector<Target> targets;
  for (const auto& l : dcs.loops) targets.push_back({l.name, l.pv, l.name + ".sp", l.name + ".mode"});
  for (const auto& b : blocks)
    for (const auto& z : b.controlled) targets.push_back({b.name, z, b.name + "." + z + "_sp", b.name + ".mode"});
  for (const auto& tg : targets) {
    const int xi = plant.FindState(tg.pv), yi = plant.FindOutput(tg.pv);
    if (xi < 0 && yi < 0) {
      *error = "DCS loop or block " + tg.name + " measures \"" + tg.pv + "\", not a state or output of plant " + plant.name();
      return false;
    }
    const std::string unit = xi >= 0 ? plant.states()[xi].unit : plant.outputs()[yi].unit;
    charts::ReferenceTrack r;
    r.name = tg.pv;
    r.tag = tg.sp;
    r.label = tg.pv + " setpoint of " + tg.name + " (predicted)";
    r.unit = unit;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      const double v = xi >= 0 ? tr.x[i][xi] : tr.y[i][yi];
      if (!r.points.empty() && tr.t[i] <= r.points.back().t) continue;  // a time sampled twice
      r.points.push_back({tr.t[i], v});
    }
    if (r.points.empty()) {
      *error = "the solution has no trajectories (solve with trajectories on)";
      return false;
    }
    Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(s.x0.data(), static_cast<Eigen::Index>(s.x0.size()));
    Eigen::VectorXd xf = Eigen::Map<const Eigen::VectorXd>(s.xf.data(), static_cast<Eigen::Index>(s.xf.size()));
    double from_value = 0, to_value = 0;
    if (xi >= 0) {
      from_value = x0(xi);
      to_value = xf(xi);
    } else {
      Eigen::VectorXd y;
      plant.CalcOutputs(x0, &y);
      from_value = y(yi);
      plant.CalcOutputs(xf, &y);
      to_value = y(yi);
    }
    q.references.push_back(std::move(r));
    q.start_check.values.push_back({tg.pv, from_value, std::max(start_tolerance * std::abs(from_value), 0.01), unit});
    const bool loop = tg.sp == tg.name + ".sp";
    if (std::none_of(q.start_check.modes.begin(), q.start_check.modes.end(),
                     [&](const auto& m) { return m.loop == tg.name; }))
      q.start_check.modes.push_back({tg.name, true});
    q.hand_over.values.push_back({tg.sp, to_value, unit});
    q.abort.hold.push_back(tg.sp);
    if (loop) q.abort.hold.push_back(tg.name + ".ff");
    if (std::none_of(q.abort.set.begin(), q.abort.set.end(), [&](const auto& v) { return v.tag == tg.mode; }))
      q.abort.set.push_back({tg.mode, 1, ""});
  }
  // Every state no loop measures (the quadruple tank's upper tanks) is checked at the start
  // too: the inputs' trajectories were computed from the whole old stationary state. Such a
  // state is often small beside the controlled ones (x3 = 3.2 cm at grade A) while the noise
  // on it is not: its tolerance is the fraction of the largest loop-measured value of the same
  // unit when that is larger (3 % of 12 cm, not of 3.2 cm).
  const std::size_t loop_checks = q.start_check.values.size();
  for (int i = 0; i < plant.num_states(); ++i) {
    const auto& st = plant.states()[i];
    const auto begin = q.start_check.values.begin(), end = begin + static_cast<std::ptrdiff_t>(loop_checks);
    if (std::any_of(begin, end, [&](const auto& v) { return v.tag == st.name; })) continue;
    if (static_cast<std::size_t>(i) >= s.x0.size()) continue;
    const double v = s.x0[static_cast<std::size_t>(i)];
    double scale = std::abs(v);
    for (auto it = begin; it != end; ++it)
      if (it->unit == st.unit) scale = std::max(scale, std::abs(it->value));
    q.start_check.values.push_back({st.name, v, std::max(start_tolerance * scale, 0.01), st.unit});
  }
  for (const auto& c : q.controls)
    if (c.tag == c.name) q.abort.hold.push_back(c.tag);
  charts::Provenance& pv = q.provenance;
  pv.generator = OptimizerVersion();
  pv.problem_hash = s.problem_hash;
  pv.status = StatusName(s.status);
  pv.cost = s.cost;
  pv.max_terminal_residual = s.max_residual;
  pv.horizon = problem.horizon;
  pv.plant = plant.name();
  pv.plant_config = plant.config();
  pv.dcs = dcs.name;
  pv.problem_json = ProblemToJson(problem).dump();
  *out = std::move(q);
  return true;
}

std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::shared_ptr<const charts::Chart> SolutionToChart(const Problem& problem, const Solution& solution,
                                                     const plants::Plant& plant,
                                                     const plants::DcsConfig& dcs,
                                                     const SolutionChartOptions& options,
                                                     std::vector<charts::Problem>* problems,
                                                     std::string* error) {
  charts::Sequence seq;
  if (!ToSequence(problem, solution, plant, dcs, &seq, error, options.start_tolerance)) return nullptr;
  Problem resolved = problem;
  std::string why;
  if (ResolveControls(plant, &resolved, &why)) seq.provenance.parameterization = ParameterizationName(resolved);
  seq.provenance.made = options.made.empty() ? NowUtc() : options.made;
  // Checked against the tags of the plant and its DCS, as the server will load it.
  tags::TagTable table;
  plants::SimulatorOptions sim_options;
  sim_options.integrator = dcs.integrator;
  sim_options.blocks = mpc::MakeDcsBlock;
  std::unique_ptr<plants::Simulator> sim;
  try {
    sim = std::make_unique<plants::Simulator>(plant, dcs, sim_options, &table);
  } catch (const std::invalid_argument& e) {
    *error = std::string("the DCS does not fit the plant: ") + e.what();
    return nullptr;
  }
  const charts::TagCatalog catalog = table.Catalog();
  charts::ChartBuilder::Options opt;
  opt.catalog = &catalog;
  opt.file = options.file;
  auto chart = charts::BuildSequenceChart(seq, opt, problems);
  if (!chart) *error = "the generated chart does not build";
  return chart;
}

}  // namespace gradeflow::optimizer

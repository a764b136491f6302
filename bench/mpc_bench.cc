// The MPC's QP per sample (mpc/qp.h) on the quadruple tank of chapter 4: the thesis-ch4 plant
// linearized at P0 (u = 3, 3 V), h = 3 s, Table 4.2's horizons (H_p 30 from H_w 1, H_u 10,
// blocking 2 on both), Q = diag(4, 1), R = diag(0.01, 0.01), lower-tank levels below 19.8 cm and
// pumps within 0-10 V, state feedback (mode 0). The QPs are those of a closed loop on the
// linear model with a set point step of +6 cm on level 1 at t = 60 s: the active-set solver
// warm-started from the previous sample's solution and active set, cold, and the interior point.
//
//   BUILD/bench/mpc_bench [--benchmark_min_time=0.5]

#include <benchmark/benchmark.h>

#include <stdexcept>
#include <vector>

#include <algorithm>
#include <chrono>

#include "mpc/config.h"
#include "mpc/formulation.h"
#include "mpc/qp.h"
#include "mpc/sim.h"
#include "plants/registry.h"

namespace {

using namespace gradeflow;
using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Scenario {
  mpc::Formulation f;
  std::vector<VectorXd> g, omega;  ///< the QP of each sample
  int active_samples{0};           ///< samples whose solution has an active row
};

const Scenario& TheScenario() {
  static const Scenario s = [] {
    auto plant = plants::MakePlant("quadtank", "thesis-ch4");
    const auto grades = plant->SolveGrades();
    const plants::Grade& p0 = grades.at(0);
    mpc::OutputSelection sel{{0, 1}, {0, 1}, {0, 1}};
    const mpc::DiscreteModel md = mpc::Linearize(*plant, p0, 3.0, sel);
    mpc::Weights w{MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 2)};
    w.Q.diagonal() << 4, 1;
    w.R.diagonal() << 0.01, 0.01;
    mpc::Limits lim;
    lim.u_min = -p0.u;
    lim.u_max = VectorXd::Constant(2, 10.0) - p0.u;
    // The levels (outputs are the lower tanks' levels through the sensor gain): 19.8 cm.
    VectorXd y_at = p0.y;
    lim.z_max = VectorXd::Constant(2, 19.8 * 0.5) - y_at.head(2);
    Scenario sc{mpc::Formulation::Make(md, {1, 30, {2}, 10, {2}}, w, lim), {}, {}, 0};
    mpc::ActiveSetQp qp;
    if (!qp.Setup(sc.f.H())) throw std::runtime_error("H");
    VectorXd x = VectorXd::Zero(md.n()), u = VectorXd::Zero(md.m()), r = VectorXd::Zero(2), g, omega;
    for (int k = 0; k < 400; ++k) {
      if (k == 20) r(0) = 6 * 0.5;  // +6 cm on level 1 (sensor 0.5 V/cm)
      sc.f.Sample(x, u, r, &g, &omega);
      const mpc::QpResult res = qp.Solve(g, sc.f.Omega(), omega);
      if (res.status != mpc::QpStatus::kOptimal)
        throw std::runtime_error("sample " + std::to_string(k) + ": " + mpc::QpStatusName(res.status) + " " + res.message);
      sc.g.push_back(g);
      sc.omega.push_back(omega);
      sc.active_samples += !res.active.empty();
      u += res.x.head(md.m());
      x = md.A * x + md.B * u;
    }
    return sc;
  }();
  return s;
}

/// Solves the scenario's QPs in turn with `solve(k, previous result or nullptr)`; counts the
/// iterations per solve.
template <class Solve>
void Run(benchmark::State& state, Solve&& solve) {
  const Scenario& sc = TheScenario();
  std::size_t k = 0;
  long iterations = 0, solves = 0;
  mpc::QpResult last;
  bool have = false;
  for (auto _ : state) {
    last = solve(sc, k, have && k != 0 ? &last : nullptr);
    have = true;
    iterations += last.iterations;
    ++solves;
    benchmark::DoNotOptimize(last.x.data());
    k = (k + 1) % sc.g.size();
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
  state.counters["samples_with_active_rows"] = sc.active_samples;
}

void BM_ActiveSetWarm(benchmark::State& state) {
  mpc::ActiveSetQp qp;
  qp.Setup(TheScenario().f.H());
  qp.SetConstraints(TheScenario().f.Omega());
  mpc::ActiveSetQp::Start start;
  Run(state, [&](const Scenario& sc, std::size_t k, const mpc::QpResult* previous) {
    if (previous) start = {previous->x, previous->active, previous->factor};
    return qp.Solve(sc.g[k], sc.omega[k], previous ? &start : nullptr);
  });
}
BENCHMARK(BM_ActiveSetWarm);

void BM_ActiveSetCold(benchmark::State& state) {
  mpc::ActiveSetQp qp;
  qp.Setup(TheScenario().f.H());
  qp.SetConstraints(TheScenario().f.Omega());
  Run(state, [&](const Scenario& sc, std::size_t k, const mpc::QpResult*) {
    return qp.Solve(sc.g[k], sc.omega[k]);
  });
}
BENCHMARK(BM_ActiveSetCold);

void BM_InteriorPoint(benchmark::State& state) {
  mpc::InteriorPointQp qp;
  qp.Setup(TheScenario().f.H());
  Run(state, [&](const Scenario& sc, std::size_t k, const mpc::QpResult*) {
    return qp.Solve(sc.g[k], sc.f.Omega(), sc.omega[k]);
  });
}
BENCHMARK(BM_InteriorPoint);

// ---- A whole sample: Controller::Update (observer, QP, output) ------------------------------

/// The measurements of a closed loop of the controller file's controller on its nonlinear
/// plant over the scenario (mpc/sim.h); replayed into a fresh controller, they make it take the
/// same decisions, sample by sample.
struct Replay {
  mpc::MpcConfig cfg;
  std::vector<Eigen::VectorXd> meas, r;
};

Replay MakeReplay(const char* controller, const char* scenario) {
  Replay rp{mpc::LoadMpcConfig(std::string(GRADEFLOW_SOURCE_DIR) + controller), {}, {}};
  const mpc::MpcScenario sc = mpc::LoadMpcScenario(std::string(GRADEFLOW_SOURCE_DIR) + scenario);
  const mpc::MpcSimResult res = mpc::SimulateMpc(rp.cfg, sc, nullptr);
  const bool state = rp.cfg.spec.mode == mpc::ControlMode::kStateFeedback;
  for (const auto& s : res.samples) {
    rp.meas.push_back(state ? Eigen::VectorXd(s.x - rp.cfg.spec.model.x0) : Eigen::VectorXd(s.y - rp.cfg.y_op));
    rp.r.push_back(s.r - rp.cfg.z_op);
  }
  return rp;
}

/// One Update per benchmark iteration, the replay from its start again after its end; the
/// median and worst sample are counters (µs).
void RunSamples(benchmark::State& state, const Replay& rp, mpc::QpSolver solver) {
  mpc::ControllerSpec spec = rp.cfg.spec;
  spec.solver = solver;
  mpc::Controller c = mpc::Controller::Make(spec);
  std::vector<double> us;
  std::size_t k = 0;
  long iterations = 0;
  for (auto _ : state) {
    if (k == rp.meas.size()) {
      c.Reset();
      k = 0;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const mpc::ControlStep& st = c.Update(rp.meas[k], rp.r[k]);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(st.u.data());
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    iterations += st.iterations;
    ++k;
  }
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us.empty() ? 0 : us[us.size() / 2];
  state.counters["worst_us"] = us.empty() ? 0 : us.back();
  state.counters["iterations"] = us.empty() ? 0 : static_cast<double>(iterations) / static_cast<double>(us.size());
}

const Replay& QuadTankReplay() {
  static const Replay rp = MakeReplay("/examples/mpc/quadtank-mpc.json", "/examples/mpc/quadtank-scenario.json");
  return rp;
}
const Replay& HelicopterReplay() {
  static const Replay rp = MakeReplay("/examples/mpc/helicopter-mpc.json", "/examples/mpc/helicopter-scenario.json");
  return rp;
}

void BM_QuadTankSampleActiveSet(benchmark::State& s) { RunSamples(s, QuadTankReplay(), mpc::QpSolver::kActiveSet); }
void BM_QuadTankSampleInteriorPoint(benchmark::State& s) { RunSamples(s, QuadTankReplay(), mpc::QpSolver::kInteriorPoint); }
void BM_HelicopterSampleActiveSet(benchmark::State& s) { RunSamples(s, HelicopterReplay(), mpc::QpSolver::kActiveSet); }
void BM_HelicopterSampleInteriorPoint(benchmark::State& s) { RunSamples(s, HelicopterReplay(), mpc::QpSolver::kInteriorPoint); }
BENCHMARK(BM_QuadTankSampleActiveSet);
BENCHMARK(BM_QuadTankSampleInteriorPoint);
BENCHMARK(BM_HelicopterSampleActiveSet);
BENCHMARK(BM_HelicopterSampleInteriorPoint);

}  // namespace

BENCHMARK_MAIN();

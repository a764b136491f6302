// Benchmark: simulated seconds per wall-clock second of the quadruple tank and its DCS
// (plants/config/quadtank.json) at a 10 ms base scan, with measurement noise, holding grade A
// and during the grade change A -> B (examples/quadtank-a-to-b.xml driving the loops' setpoints
// and feedforwards), each checked against a reference trajectory computed with the same noise
// at rtol = atol = 1e-12. The goal is 10,000 simulated s per wall s during the grade change.
//
//   build/bench/plant_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Counters: sim_s_per_wall_s (the figure), max_dev_cm (largest |x - x_ref| over the run, every
// state, sampled every second), steps_per_sim_s, reinits and jac_evals (CVODE's work in the last
// run).
//
// Arguments: dcs_ms is the loops' execution period (100: quadtank.json; 10: every base scan);
// tol_exp e sets rtol = atol = 10^-e (6: quadtank.json); policy is the integrator's input-change
// policy (-1: quadtank.json's, re-init at every change; 0: u as a parameter, re-init on jumps).
// A final BM_GradeChangeChartOnly times the chart's scans alone.

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "charts/xml.h"
#include "engine/instance.h"
#include "plants/registry.h"
#include "plants/simulator.h"

namespace {

using namespace gradeflow;

constexpr double kScan = 0.01;   // base scan [s]
constexpr double kNoise = 0.05;  // level noise [cm], on every state

struct Scenario {
  double dcs_period{0.1};
  double tol{1e-8};
  int policy{-1};  // -1: the configuration's; 0: u as a parameter; 1: re-init at every change
  bool reference{false};  // the tight-tolerance reference of the same run
  bool chart{false};
};

// One run: plant + DCS (+ the grade-change chart), owning everything.
struct Run {
  std::unique_ptr<plants::Plant> plant = plants::MakePlant("quadtank");
  tags::TagTable table;
  std::unique_ptr<plants::Simulator> sim;
  std::unique_ptr<engine::Instance> chart;

  explicit Run(const Scenario& s) {
    plants::DcsConfig dcs;
    std::vector<std::string> errors;
    if (!plants::FindDcsConfig("quadtank", &dcs, &errors)) throw std::runtime_error(errors.at(0));
    dcs.period = s.dcs_period;
    plants::SimulatorOptions so;
    so.integrator = dcs.integrator;
    so.integrator.rtol = so.integrator.atol = s.reference ? 1e-12 : s.tol;
    if (s.policy >= 0)
      so.integrator.input_change = s.policy == 1 ? plants::IntegratorOptions::InputChange::kReinit
                                                 : plants::IntegratorOptions::InputChange::kReinitOnJump;
    if (s.reference) so.integrator.input_change = plants::IntegratorOptions::InputChange::kReinit;
    for (const auto& q : plant->states()) so.noise.push_back({q.name, kNoise});
    so.seed = 2024;
    sim = std::make_unique<plants::Simulator>(*plant, dcs, so, &table);
    sim->Start(0, plant->SolveGrade(plant->grade_spec("A")));
    if (s.chart) {
      const charts::TagCatalog catalog = table.Catalog();
      charts::ChartBuilder::Options opt;
      opt.catalog = &catalog;
      std::vector<charts::Problem> problems;
      auto c = charts::LoadChartFile(GRADEFLOW_SOURCE_DIR "/examples/quadtank-a-to-b.xml", opt, &problems);
      if (!c) throw std::runtime_error("examples/quadtank-a-to-b.xml does not load");
      chart = std::make_unique<engine::Instance>(c, &table, engine::Instance::Options{});
      engine::Command start;
      start.kind = engine::CommandKind::kStart;
      chart->Apply(start, 0.0);
    }
  }

  // Base scans k0 .. k1-1: chart scan, DCS, plant. Samples x every second into *trace.
  void Scans(std::int64_t k0, std::int64_t k1, std::vector<Eigen::VectorXd>* trace) {
    for (std::int64_t k = k0; k < k1; ++k) {
      const double now = static_cast<double>(k) * kScan;
      if (chart) chart->Scan(now);
      if (chart) chart->ClearEvents();
      sim->Control();
      if (!sim->Advance(static_cast<double>(k + 1) * kScan).ok) throw std::runtime_error("plant failed");
      if (trace != nullptr && (k + 1) % 100 == 0) trace->push_back(sim->state());
    }
  }
};

double MaxDev(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    d = std::max(d, (a[i] - b[i]).lpNorm<Eigen::Infinity>());
  return d;
}

Scenario FromArgs(const benchmark::State& st, bool chart) {
  Scenario s;
  s.dcs_period = static_cast<double>(st.range(0)) / 1000.0;
  s.tol = std::pow(10.0, -static_cast<double>(st.range(1)));
  if (st.range(2) >= 0) s.policy = static_cast<int>(st.range(2));
  s.chart = chart;
  return s;
}

void Report(benchmark::State& st, double sim_seconds, const plants::Simulator& sim, double dev) {
  st.counters["sim_s_per_wall_s"] =
      benchmark::Counter(sim_seconds, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["max_dev_cm"] = dev;
  const auto& s = sim.integrator().stats();
  st.counters["steps_per_sim_s"] = static_cast<double>(s.steps) / (sim.time() > 0 ? sim.time() : 1);
  st.counters["reinits"] = static_cast<double>(s.reinits);
  st.counters["jac_evals"] = static_cast<double>(s.jac_evals);
  st.counters["err_test_fails"] = static_cast<double>(s.error_test_fails);
}

// Holding grade A for 1000 s: the loops reject the noise.
void BM_HoldGrade(benchmark::State& st) {
  const Scenario s = FromArgs(st, false);
  constexpr std::int64_t kScans = 100000;  // 1000 s
  std::unique_ptr<Run> last;
  for (auto _ : st) {
    st.PauseTiming();
    auto r = std::make_unique<Run>(s);
    st.ResumeTiming();
    r->Scans(0, kScans, nullptr);
    benchmark::DoNotOptimize(r->sim->state().data());
    st.PauseTiming();
    last = std::move(r);
    st.ResumeTiming();
  }
  std::vector<Eigen::VectorXd> got, ref;
  Run(s).Scans(0, kScans, &got);
  Scenario rs = s;
  rs.reference = true;
  Run(rs).Scans(0, kScans, &ref);
  Report(st, static_cast<double>(kScans) * kScan, *last->sim, MaxDev(got, ref));
}

// The grade change A -> B: timed from the start of the change (t = 10 s) to the end of its
// tables (t = 60 s), the chart ramping the four loop tags every scan.
void BM_GradeChange(benchmark::State& st) {
  const Scenario s = FromArgs(st, true);
  constexpr std::int64_t kStart = 1000, kEnd = 6001, kAfter = 12000;  // 10 s, 60.01 s, 120 s
  std::unique_ptr<Run> last;
  for (auto _ : st) {
    st.PauseTiming();
    auto r = std::make_unique<Run>(s);
    r->Scans(0, kStart, nullptr);
    st.ResumeTiming();
    r->Scans(kStart, kEnd, nullptr);
    benchmark::DoNotOptimize(r->sim->state().data());
    st.PauseTiming();
    last = std::move(r);
    st.ResumeTiming();
  }
  // Accuracy over the change and the settling after it.
  std::vector<Eigen::VectorXd> got, ref;
  Run(s).Scans(0, kAfter, &got);
  Scenario rs = s;
  rs.reference = true;
  Run(rs).Scans(0, kAfter, &ref);
  Report(st, static_cast<double>(kEnd - kStart) * kScan, *last->sim, MaxDev(got, ref));
}

// For comparison: the chart's scans of the grade change alone (the plant and DCS tags frozen at
// grade A), i.e. the part of BM_GradeChange that is the engine's.
void BM_GradeChangeChartOnly(benchmark::State& st) {
  Scenario s;
  s.chart = true;
  constexpr std::int64_t kStart = 1000, kEnd = 6001;
  for (auto _ : st) {
    st.PauseTiming();
    auto r = std::make_unique<Run>(s);
    for (std::int64_t k = 0; k < kStart; ++k) {
      r->chart->Scan(static_cast<double>(k) * kScan);
      r->chart->ClearEvents();
    }
    st.ResumeTiming();
    for (std::int64_t k = kStart; k < kEnd; ++k) {
      r->chart->Scan(static_cast<double>(k) * kScan);
      r->chart->ClearEvents();
    }
  }
  st.counters["sim_s_per_wall_s"] = benchmark::Counter(
      static_cast<double>(kEnd - kStart) * kScan, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GradeChangeChartOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

// {DCS period [ms], tolerance exponent}: the configuration, the loops at every base scan, and
// looser and tighter tolerances.
void Args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"dcs_ms", "tol_exp", "policy"});
  b->Args({100, 6, -1});  // plants/config/quadtank.json as shipped
  b->Args({10, 6, -1});   // the loops at every base scan
  for (int e : {5, 7, 8}) b->Args({100, e, -1});  // tolerances
  b->Args({250, 6, -1});  // the loops every 250 ms
  b->Args({100, 6, 0});   // u as a parameter (IntegratorOptions::kReinitOnJump)
  b->Args({10, 6, 0});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_HoldGrade)->Apply(Args);
BENCHMARK(BM_GradeChange)->Apply(Args);

}  // namespace

BENCHMARK_MAIN();

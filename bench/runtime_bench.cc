// Benchmarks of the chart loader and the interpreter on generated charts (bench/chart_gen.h):
// load time and heap, scan time (median, 99th percentile, worst), condition evaluations per
// second. Run: build-release/bench/runtime_bench  (see docs/benchmarks.md).

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <random>

#include "bench/chart_gen.h"
#include "charts/xml.h"
#include "engine/instance.h"

namespace {

using namespace gradeflow;

const std::string& ChartXml(int steps) {
  static std::map<int, std::string> cache;
  auto it = cache.find(steps);
  if (it == cache.end()) {
    bench::GeneratedChartOptions o;
    o.steps = steps;
    it = cache.emplace(steps, charts::WriteChartXml(bench::GenerateChart(o))).first;
  }
  return it->second;
}

std::shared_ptr<const charts::Chart> Load(int steps) {
  std::vector<charts::Problem> problems;
  charts::ChartBuilder::Options opt;
  auto chart = charts::LoadChartXml(ChartXml(steps), opt, &problems);
  if (!chart) {
    for (const auto& p : problems) fprintf(stderr, "%s\n", p.ToString().c_str());
    abort();
  }
  return chart;
}

void BM_Load(benchmark::State& state) {
  const int steps = static_cast<int>(state.range(0));
  const std::string& xml = ChartXml(steps);
  std::size_t heap = 0;
  for (auto _ : state) {
    const std::size_t before = mallinfo2().uordblks;
    auto chart = Load(steps);
    heap = mallinfo2().uordblks - before;
    benchmark::DoNotOptimize(chart.get());
    state.PauseTiming();
    chart.reset();
    state.ResumeTiming();
  }
  state.counters["steps"] = steps;
  state.counters["xml_MB"] = static_cast<double>(xml.size()) / 1e6;
  state.counters["chart_heap_MB"] = static_cast<double>(heap) / 1e6;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["peak_rss_MB"] = static_cast<double>(ru.ru_maxrss) / 1e3;
}
BENCHMARK(BM_Load)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(3);

struct Running {
  std::shared_ptr<const charts::Chart> chart;
  tags::TagTable table;
  std::unique_ptr<engine::Instance> instance;
  double t{0};
};

std::unique_ptr<Running> Start(int steps) {
  auto r = std::make_unique<Running>();
  r->chart = Load(steps);
  std::mt19937 rng(7);
  for (const auto& t : r->chart->tags())
    r->table.Declare({t.name, charts::ValueType::kReal, "", "", {}, {}, static_cast<double>(rng() % 100) / 10.0});
  engine::Instance::Options io;
  r->instance = std::make_unique<engine::Instance>(r->chart, &r->table, io);
  engine::Command start;
  start.kind = engine::CommandKind::kStart;
  r->instance->Apply(start);
  for (int k = 0; k < 2000; ++k) {  // warm up: every branch running its loop
    r->instance->Scan(r->t);
    r->t += 0.01;
    r->instance->ClearEvents();
  }
  return r;
}

void BM_Scan(benchmark::State& state) {
  const int steps = static_cast<int>(state.range(0));
  auto r = Start(steps);
  std::vector<double> ns;
  ns.reserve(1 << 20);
  std::int64_t fired = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    auto res = r->instance->Scan(r->t);
    auto t1 = std::chrono::steady_clock::now();
    r->t += 0.01;
    fired += res.fired;
    r->instance->ClearEvents();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }
  std::sort(ns.begin(), ns.end());
  state.counters["median_us"] = ns[ns.size() / 2] / 1e3;
  state.counters["p99_us"] = ns[ns.size() * 99 / 100] / 1e3;
  state.counters["worst_us"] = ns.back() / 1e3;
  state.counters["active_steps"] = static_cast<double>(r->instance->state().active_list.size());
  state.counters["firings_per_scan"] = static_cast<double>(fired) / static_cast<double>(ns.size());
}
BENCHMARK(BM_Scan)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

// Every condition of the chart evaluated on the instance's slots: the realistic mix.
void BM_Conditions(benchmark::State& state) {
  const int steps = static_cast<int>(state.range(0));
  auto r = Start(steps);
  const double* slots = r->instance->state().slots.data();
  const auto& c = *r->chart;
  std::int64_t evals = 0, truths = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < c.num_transitions(); ++i)
      truths += c.transition(static_cast<charts::Index>(i)).condition.Test(slots);
    evals += static_cast<std::int64_t>(c.num_transitions());
  }
  benchmark::DoNotOptimize(truths);
  state.SetItemsProcessed(evals);
}
BENCHMARK(BM_Conditions)->Arg(1000)->Arg(10000);

}  // namespace

BENCHMARK_MAIN();

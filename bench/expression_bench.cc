// Benchmarks of the expression compiler and evaluator, with muparser on the same expressions in
// the same run for comparison.
//
//   BM_Gradeflow_Test / BM_Muparser_Eval      a mix of 8 typical transition conditions
//   BM_Gradeflow_Evaluate                      the same mix, value instead of truth
//   BM_Gradeflow_Single / BM_Muparser_Single   `S12.t >= 30` alone
//   BM_Gradeflow_Compile / BM_Muparser_Compile 1000 conditions compiled (parsed)
//
// items_per_second is condition evaluations (or compilations) per second.

#include <benchmark/benchmark.h>
#include <muParser.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "charts/expression.h"

namespace {

using gradeflow::expr::CompileCondition;
using gradeflow::expr::Diagnostic;
using gradeflow::expr::Program;
using gradeflow::expr::Resolver;
using gradeflow::expr::Slot;
using gradeflow::expr::Symbol;

// Names in the conditions, their slots and values. Attributes `S.a` are named `S_a` for
// muparser.
struct Name {
  const char* name;
  double value;
};
constexpr Name kNames[] = {
    {"S12.t", 31.0}, {"h1", 12.7},     {"S3.t", 4.0},    {"a", 0.0},     {"b", 0.0},
    {"c", 1.5},      {"d", 1.0},       {"level1", 12.4}, {"S1.t", 11.0}, {"S5.x", 1.0},
    {"u1", 2.61},    {"S5.t", 100.0},  {"temp", 175.0},  {"press", 4.2}, {"alarm", 0.0},
    {"count", 2.0},  {"h1_sp", 12.72}, {"S4.t", 12.0},
};
constexpr int kNameCount = static_cast<int>(std::size(kNames));

// A realistic mix of transition conditions: timers, levels against set points, interlocks.
const char* const kConditions[] = {
    "S12.t >= 30",
    "h1 > 12.5 and S3.t > 5",
    "not (a or b) and c < 2*d",
    "abs(h1 - h1_sp) < 0.05 and S4.t > 10",
    "level1 >= 12.5 and S1.t > 10",
    "S5.x and (u1 >= 2.6 or S5.t > 120)",
    "temp > 180 or press > 4.5 or alarm",
    "count >= 3",
};
// The same in muparser syntax (no `not`: `!x` is written `x==0`).
const char* const kMuConditions[] = {
    "S12_t >= 30",
    "h1 > 12.5 && S3_t > 5",
    "((a || b) == 0) && c < 2*d",
    "abs(h1 - h1_sp) < 0.05 && S4_t > 10",
    "level1 >= 12.5 && S1_t > 10",
    "S5_x && (u1 >= 2.6 || S5_t > 120)",
    "temp > 180 || press > 4.5 || alarm",
    "count >= 3",
};
static_assert(std::size(kConditions) == std::size(kMuConditions));

std::string MuName(std::string s) {
  for (char& c : s)
    if (c == '.') c = '_';
  return s;
}

Resolver MakeResolver() {
  Resolver r;
  r.name = [](std::string_view n) -> std::optional<Symbol> {
    for (int i = 0; i < kNameCount; ++i)
      if (n == kNames[i].name) return Symbol{static_cast<Slot>(i), true};
    return std::nullopt;
  };
  r.attribute = [](std::string_view o, std::string_view a) -> std::optional<Symbol> {
    const std::string full = std::string(o) + "." + std::string(a);
    for (int i = 0; i < kNameCount; ++i)
      if (full == kNames[i].name) return Symbol{static_cast<Slot>(i), false};
    return std::nullopt;
  };
  return r;
}

std::vector<double> Slots() {
  std::vector<double> s;
  for (const Name& n : kNames) s.push_back(n.value);
  return s;
}

Program MustCompile(const std::string& text, const Resolver& r) {
  std::vector<Diagnostic> errors;
  auto p = CompileCondition(text, r, &errors);
  if (!p) {
    std::fprintf(stderr, "cannot compile %s: %s\n", text.c_str(),
                 errors.empty() ? "" : errors[0].message.c_str());
    std::abort();
  }
  return *p;
}

std::vector<Program> CompileMix() {
  const Resolver r = MakeResolver();
  std::vector<Program> out;
  for (const char* c : kConditions) out.push_back(MustCompile(c, r));
  return out;
}

/// muparser parsers with every variable defined by pointer once.
std::vector<std::unique_ptr<mu::Parser>> MuMix(std::vector<double>* values,
                                               const char* const* texts, std::size_t count) {
  std::vector<std::unique_ptr<mu::Parser>> out;
  for (std::size_t k = 0; k < count; ++k) {
    auto p = std::make_unique<mu::Parser>();
    for (int i = 0; i < kNameCount; ++i) p->DefineVar(MuName(kNames[i].name), &(*values)[i]);
    p->SetExpr(texts[k]);
    p->Eval();  // parse now, not in the timed loop
    out.push_back(std::move(p));
  }
  return out;
}

void BM_Gradeflow_Test(benchmark::State& state) {
  const std::vector<Program> programs = CompileMix();
  const std::vector<double> slots = Slots();
  int fired = 0;
  for (auto _ : state) {
    for (const Program& p : programs) {
      const bool v = p.Test(slots.data());
      benchmark::DoNotOptimize(v);
      fired += v;
    }
  }
  benchmark::DoNotOptimize(fired);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(programs.size()));
}
BENCHMARK(BM_Gradeflow_Test);

void BM_Gradeflow_Evaluate(benchmark::State& state) {
  const std::vector<Program> programs = CompileMix();
  const std::vector<double> slots = Slots();
  for (auto _ : state) {
    for (const Program& p : programs) {
      const double v = p.Evaluate(slots.data());
      benchmark::DoNotOptimize(v);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(programs.size()));
}
BENCHMARK(BM_Gradeflow_Evaluate);

void BM_Muparser_Eval(benchmark::State& state) {
  std::vector<double> values = Slots();
  auto parsers = MuMix(&values, kMuConditions, std::size(kMuConditions));
  for (auto _ : state) {
    for (auto& p : parsers) {
      const double v = p->Eval();
      benchmark::DoNotOptimize(v);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(parsers.size()));
}
BENCHMARK(BM_Muparser_Eval);

void BM_Gradeflow_Single(benchmark::State& state) {
  const Program p = MustCompile(kConditions[0], MakeResolver());
  const std::vector<double> slots = Slots();
  for (auto _ : state) {
    const bool v = p.Test(slots.data());
    benchmark::DoNotOptimize(v);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Gradeflow_Single);

void BM_Muparser_Single(benchmark::State& state) {
  std::vector<double> values = Slots();
  auto parsers = MuMix(&values, kMuConditions, 1);
  for (auto _ : state) {
    const double v = parsers[0]->Eval();
    benchmark::DoNotOptimize(v);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Muparser_Single);

/// 1000 conditions: the mix with varying constants.
std::vector<std::pair<std::string, std::string>> ThousandConditions() {
  std::vector<std::pair<std::string, std::string>> out;
  for (int i = 0; i < 1000; ++i) {
    const std::size_t k = static_cast<std::size_t>(i) % std::size(kConditions);
    const std::string suffix = " + 0*" + std::to_string(i);  // distinct texts
    std::string ours = kConditions[k], theirs = kMuConditions[k];
    out.emplace_back("(" + ours + ")" + suffix + " > 0.5", "(" + theirs + ")" + suffix + " > 0.5");
  }
  return out;
}

void BM_Gradeflow_Compile(benchmark::State& state) {
  const auto texts = ThousandConditions();
  const Resolver r = MakeResolver();
  for (auto _ : state) {
    for (const auto& t : texts) {
      auto p = CompileCondition(t.first, r, nullptr);
      benchmark::DoNotOptimize(p);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(texts.size()));
}
BENCHMARK(BM_Gradeflow_Compile)->Unit(benchmark::kMillisecond);

void BM_Muparser_Compile(benchmark::State& state) {
  const auto texts = ThousandConditions();
  std::vector<double> values = Slots();
  mu::Parser parser;
  for (int i = 0; i < kNameCount; ++i) parser.DefineVar(MuName(kNames[i].name), &values[i]);
  for (auto _ : state) {
    for (const auto& t : texts) {
      parser.SetExpr(t.second);
      const double v = parser.Eval();  // muparser parses on the first evaluation
      benchmark::DoNotOptimize(v);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(texts.size()));
}
BENCHMARK(BM_Muparser_Compile)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

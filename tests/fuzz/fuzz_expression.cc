// libFuzzer target: the expression compiler (CompileCondition, CompileValue, CompileStatements,
// ScanNames) on arbitrary text, with a resolver that knows a few names and the step attributes
// S1.x, S1.t, S1.n and S2.t. Compiled programs are evaluated on a heap array of exactly the
// resolver's number of slots (ASan catches any read outside it). Invariants, checked with abort:
//   - a failed compile reports at least one diagnostic, each with a column in 1..size+1;
//   - a compiled program reads only known slots, needs at most Program::kMaxStack values, and a
//     constant program evaluates without slots;
//   - Test() is "non-zero and not NaN" of Evaluate(); a condition and a value compile alike and
//     evaluate to the same bits;
//   - statements assign only assignable slots, and their target names resolve to them.
//
// Build: tests/fuzz/CMakeLists.txt (GRADEFLOW_FUZZ=ON); run: tests/fuzz/run_fuzzers.sh.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "charts/expression.h"

namespace {

using namespace gradeflow::expr;

[[noreturn]] void Fail(const char* what, std::string_view text) {
  std::fprintf(stderr, "fuzz_expression: invariant failed: %s\n  in: %.*s\n", what,
               static_cast<int>(text.size()), text.data());
  std::abort();
}

struct Named {
  const char* name;
  Slot slot;
  bool assignable;
};
constexpr Named kNames[] = {{"x", 0, true},     {"y", 1, true},  {"count", 2, true},
                            {"h1", 3, true},    {"go", 4, true}, {"u1", 5, true}};
constexpr Named kAttributes[] = {{"S1.x", 6, false}, {"S1.t", 7, false}, {"S1.n", 8, false},
                                 {"S2.t", 9, false}};
constexpr std::uint32_t kSlots = 10;

const Resolver& TheResolver() {
  static const Resolver r = [] {
    Resolver res;
    res.name = [](std::string_view n) -> std::optional<Symbol> {
      for (const auto& e : kNames)
        if (n == e.name) return Symbol{e.slot, e.assignable};
      return std::nullopt;
    };
    res.attribute = [](std::string_view o, std::string_view a) -> std::optional<Symbol> {
      for (const auto& e : kAttributes) {
        std::string_view full(e.name);
        auto dot = full.find('.');
        if (o == full.substr(0, dot) && a == full.substr(dot + 1)) return Symbol{e.slot, false};
      }
      return std::nullopt;
    };
    return res;
  }();
  return r;
}

bool SameBits(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void CheckDiagnostics(const std::vector<Diagnostic>& diags, std::string_view text) {
  if (diags.empty()) Fail("compile failed without a diagnostic", text);
  for (const auto& d : diags) {
    if (d.column < 1 || static_cast<std::size_t>(d.column) > text.size() + 1)
      Fail("diagnostic column out of range", text);
    if (d.message.empty()) Fail("diagnostic without a message", text);
  }
}

void CheckProgram(const Program& p, std::string_view text) {
  if (p.max_stack() > Program::kMaxStack || p.max_stack() < 0) Fail("max_stack out of range", text);
  if (p.code().empty() || p.code().back().op != Op::kReturn) Fail("code does not end with kReturn", text);
  const auto& reads = p.reads();
  for (std::size_t i = 0; i < reads.size(); ++i) {
    if (reads[i] >= kSlots) Fail("program reads an unknown slot", text);
    if (i > 0 && reads[i] <= reads[i - 1]) Fail("reads not sorted and unique", text);
  }
  if (p.is_constant() != reads.empty()) Fail("is_constant disagrees with reads", text);
}

// Slot values: plain, special and extreme.
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kValues[][kSlots] = {
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 0},
    {1.5, -2, 3, 12.4, 1, 2.89, 1, 30, 2, 45},
    {kNaN, kInf, -kInf, -0.0, 1e308, 5e-324, kNaN, -1, 1e-300, kInf},
};

void Evaluate(const Program& p, std::string_view text) {
  std::unique_ptr<double[]> slots(new double[kSlots]);
  for (const auto& values : kValues) {
    std::memcpy(slots.get(), values, sizeof values);
    double v = p.Evaluate(slots.get());
    bool t = p.Test(slots.get());
    if (t != (v != 0 && !std::isnan(v))) Fail("Test disagrees with Evaluate", text);
    if (p.is_constant() && !SameBits(p.Evaluate(nullptr), v)) Fail("constant depends on slots", text);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  const Resolver& resolver = TheResolver();

  std::vector<Diagnostic> cd, vd;
  auto condition = CompileCondition(text, resolver, &cd);
  auto value = CompileValue(text, resolver, &vd);
  if (condition.has_value() != value.has_value()) Fail("condition and value compile differently", text);
  if (condition) {
    if (!cd.empty()) Fail("diagnostics on success (condition)", text);
    CheckProgram(*condition, text);
    CheckProgram(*value, text);
    Evaluate(*condition, text);
    Evaluate(*value, text);
    std::unique_ptr<double[]> slots(new double[kSlots]);
    for (const auto& values : kValues) {
      std::memcpy(slots.get(), values, sizeof values);
      if (!SameBits(condition->Evaluate(slots.get()), value->Evaluate(slots.get())))
        Fail("condition and value evaluate differently", text);
    }
  } else {
    CheckDiagnostics(cd, text);
    CheckDiagnostics(vd, text);
  }

  std::vector<Diagnostic> sd;
  auto statements = CompileStatements(text, resolver, &sd);
  if (statements) {
    std::unique_ptr<double[]> slots(new double[kSlots]);
    std::memcpy(slots.get(), kValues[1], sizeof kValues[1]);
    for (const auto& a : *statements) {
      CheckProgram(a.value, text);
      auto sym = resolver.name(a.target_name);
      if (!sym || !sym->assignable || sym->slot != a.target) Fail("bad assignment target", text);
      slots[a.target] = a.value.Evaluate(slots.get());
    }
  } else {
    CheckDiagnostics(sd, text);
  }

  for (const auto& u : ScanNames(text)) {
    if (u.name.empty()) Fail("ScanNames: empty name", text);
    if (u.column < 1 || static_cast<std::size_t>(u.column) > text.size()) Fail("ScanNames: column", text);
    if (text.substr(static_cast<std::size_t>(u.column - 1), u.name.size()) != u.name)
      Fail("ScanNames: the name is not at its column", text);
    (void)IsReserved(u.name);
  }
  return 0;
}

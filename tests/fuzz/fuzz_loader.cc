// libFuzzer target: the chart loader (charts::LoadChartXml) on arbitrary bytes, without and with
// a small tag catalog. Besides crashes, leaks and sanitizer reports it checks invariants, and
// aborts when one fails:
//   - a chart is returned exactly when no error is reported;
//   - every problem has a file name and prints;
//   - a loaded chart's compiled programs evaluate on a slot array of exactly the layout's size
//     (ASan catches any read outside it), and every slot has a name;
//   - with GRADEFLOW_FUZZ_ROUNDTRIP=1 in the environment: writing a loaded chart and reading it
//     back gives an equal ChartDef (docs/chart-format.md "Round trip").
//
// Build: tests/fuzz/CMakeLists.txt (GRADEFLOW_FUZZ=ON); run: tests/fuzz/run_fuzzers.sh.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "charts/chart.h"
#include "charts/xml.h"

namespace {

using namespace gradeflow::charts;

[[noreturn]] void Fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_loader: invariant failed: %s\n%s\n", what, detail.c_str());
  std::abort();
}

const TagCatalog& Catalog() {
  static const TagCatalog catalog = [] {
    TagCatalog c;
    c.tags = {{"u1", ValueType::kReal, "V"},     {"u2", ValueType::kReal, "V"},
              {"h1", ValueType::kReal, "cm"},    {"h2", ValueType::kReal, "cm"},
              {"h1_sp", ValueType::kReal, "cm"}, {"h2_sp", ValueType::kReal, "cm"},
              {"go", ValueType::kBool, ""},      {"alarm", ValueType::kBool, ""},
              {"count", ValueType::kInt, ""},    {"lamp_idle", ValueType::kBool, ""}};
    return c;
  }();
  return catalog;
}

bool RoundTripWanted() {
  static const bool wanted = [] {
    const char* v = std::getenv("GRADEFLOW_FUZZ_ROUNDTRIP");
    return v && *v && std::string_view(v) != "0";
  }();
  return wanted;
}

void Exercise(const Chart& chart) {
  const SlotLayout& layout = chart.layout();
  // Heap-allocated and exactly sized: an out-of-range read is an ASan report.
  std::unique_ptr<double[]> slots(new double[layout.size == 0 ? 1 : layout.size]);
  for (std::uint32_t i = 0; i < layout.size; ++i) slots[i] = static_cast<double>(i % 3) - 0.5;
  double sink = 0;
  for (std::uint32_t s = 0; s < layout.size; ++s)
    if (chart.SlotName(s).empty()) Fail("slot without a name", std::to_string(s));
  for (std::size_t i = 0; i < chart.num_transitions(); ++i) {
    const Transition& t = chart.transition(static_cast<Index>(i));
    for (auto s : t.condition.reads())
      if (s >= layout.size) Fail("condition reads outside the layout", chart.transition_id(static_cast<Index>(i)));
    sink += t.condition.Test(slots.get()) ? 1 : 0;
    for (Index f : t.from)
      if (f < 0 || static_cast<std::size_t>(f) >= chart.num_steps()) Fail("bad from index", "");
    for (Index f : t.to)
      if (f < 0 || static_cast<std::size_t>(f) >= chart.num_steps()) Fail("bad to index", "");
  }
  for (std::size_t i = 0; i < chart.num_steps(); ++i) {
    const Step& st = chart.step(static_cast<Index>(i));
    for (const auto* list : {&st.on_enter, &st.on_exit, &st.periodic, &st.on_abort})
      for (const auto& a : *list)
        for (const auto& as : a.statements) {
          if (as.target >= layout.x_begin) Fail("assignment to a step attribute or beyond", as.target_name);
          slots[as.target] = as.value.Evaluate(slots.get());
        }
    for (auto n : st.n_targets)
      if (n >= layout.x_begin) Fail("N action target out of range", std::to_string(n));
    if (st.kind == StepKind::kStepChange || st.kind == StepKind::kRamp) {
      if (st.tag >= layout.variables_begin) Fail("element tag is not a tag", chart.step_id(static_cast<Index>(i)));
      sink += st.value.Evaluate(slots.get());
      if (st.kind == StepKind::kRamp) sink += st.duration.Evaluate(slots.get());
    }
    if (chart.FindStep(chart.step_id(static_cast<Index>(i))) == kNone) Fail("FindStep", "");
  }
  if (chart.initial_steps().empty()) Fail("a loaded chart without an initial step", "");
  // Keep the evaluations.
  volatile double keep = sink;
  (void)keep;
}

void RoundTrip(const Chart& chart) {
  std::string written = WriteChartXml(chart.def());
  std::vector<Problem> problems;
  auto again = ParseChartXml(written, "written.xml", &problems);
  if (!again) {
    std::string s;
    for (const auto& p : problems) s += p.ToString() + "\n";
    Fail("a written chart does not read back", s + written);
  }
  if (!(*again == chart.def())) Fail("round trip changed the chart", written);
  if (WriteChartXml(*again) != written) Fail("writer output is not a fixed point", written);
}

void LoadOnce(std::string_view xml, const TagCatalog* catalog) {
  ChartBuilder::Options opt;
  opt.file = "fuzz.xml";
  opt.catalog = catalog;
  std::vector<Problem> problems;
  std::shared_ptr<const Chart> chart = LoadChartXml(xml, opt, &problems);
  bool error = false;
  for (const auto& p : problems) {
    if (p.file != opt.file) Fail("problem without the file name", p.ToString());
    if (p.message.empty()) Fail("problem without a message", p.ToString());
    (void)p.ToString();
    error |= p.severity == Problem::Severity::kError;
  }
  if (chart && error) Fail("a chart was returned despite errors", "");
  if (!chart && !error) Fail("no chart and no error", "");
  if (chart) {
    Exercise(*chart);
    if (RoundTripWanted()) RoundTrip(*chart);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view xml(reinterpret_cast<const char*>(data), size);
  LoadOnce(xml, nullptr);
  LoadOnce(xml, &Catalog());
  return 0;
}

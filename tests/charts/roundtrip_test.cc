// Round-trip tests of the chart XML reader and writer (charts/xml.h, docs/chart-format.md "Round
// trip"): read -> write -> read gives an equal ChartDef, for every example and conformance chart
// and for charts built in memory; numbers are exact; metadata survives; the written XML
// validates against schema/chart.xsd (with xmllint, when installed).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "charts/chart.h"
#include "charts/xml.h"

namespace gradeflow::charts {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = GRADEFLOW_SOURCE_DIR;

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Listing(const std::vector<Problem>& problems) {
  std::string s;
  for (const auto& p : problems) s += "  " + p.ToString() + "\n";
  return s;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string Num(double v) {
  std::ostringstream ss;
  ss.precision(17);
  ss << v;
  return ss.str();
}
std::string Num(const std::optional<double>& v) { return v ? Num(*v) : std::string("none"); }

// The first differences between two definitions, readable (gtest would print bytes).
std::string Diff(const ChartDef& a, const ChartDef& b) {
  std::ostringstream o;
  if (a.version != b.version) o << "version: " << a.version << " vs " << b.version << "\n";
  if (a.name != b.name) o << "name: '" << a.name << "' vs '" << b.name << "'\n";
  if (!(a.options == b.options)) o << "options differ\n";
  if (a.metadata != b.metadata)
    o << "metadata:\n---\n" << a.metadata << "\n--- vs ---\n" << b.metadata << "\n---\n";
  if (a.variables.size() != b.variables.size()) o << "variable count differs\n";
  for (std::size_t i = 0; i < std::min(a.variables.size(), b.variables.size()); ++i)
    if (!(a.variables[i] == b.variables[i]))
      o << "variable " << i << ": " << a.variables[i].name << "=" << Num(a.variables[i].initial)
        << " vs " << b.variables[i].name << "=" << Num(b.variables[i].initial) << "\n";
  if (a.steps.size() != b.steps.size())
    o << "step count: " << a.steps.size() << " vs " << b.steps.size() << "\n";
  for (std::size_t i = 0; i < std::min(a.steps.size(), b.steps.size()); ++i) {
    const auto &x = a.steps[i], &y = b.steps[i];
    if (x == y) continue;
    o << "step " << i << " (" << x.id << " vs " << y.id << "):";
    if (x.kind != y.kind) o << " kind";
    if (x.initial != y.initial || x.final != y.final || x.enter != y.enter || x.exit != y.exit) o << " placement";
    if (x.label != y.label) o << " label '" << x.label << "' vs '" << y.label << "'";
    if (!(x.layout == y.layout))
      o << " layout " << Num(x.layout.x) << "," << Num(x.layout.y) << " vs " << Num(y.layout.x)
        << "," << Num(y.layout.y);
    if (!(x.actions == y.actions)) {
      o << " actions:";
      for (const auto& ac : x.actions) o << " [" << QualifierName(ac.qualifier) << ":" << ac.text << "]";
      o << " vs";
      for (const auto& ac : y.actions) o << " [" << QualifierName(ac.qualifier) << ":" << ac.text << "]";
    }
    if (x.max_time != y.max_time) o << " max-time " << Num(x.max_time) << " vs " << Num(y.max_time);
    if (x.on_timeout != y.on_timeout) o << " on-timeout";
    if (x.tag != y.tag) o << " tag";
    if (x.value != y.value) o << " value '" << x.value << "' vs '" << y.value << "'";
    if (x.duration != y.duration) o << " duration";
    if (!(x.table == y.table)) o << " table";
    if (x.mode != y.mode) o << " mode";
    if (x.parent != y.parent) o << " parent '" << x.parent << "' vs '" << y.parent << "'";
    o << "\n";
  }
  if (a.transitions.size() != b.transitions.size())
    o << "transition count: " << a.transitions.size() << " vs " << b.transitions.size() << "\n";
  for (std::size_t i = 0; i < std::min(a.transitions.size(), b.transitions.size()); ++i) {
    const auto &x = a.transitions[i], &y = b.transitions[i];
    if (x == y) continue;
    o << "transition " << i << " (" << x.id << " vs " << y.id << "):";
    if (x.from != y.from || x.to != y.to) o << " from/to";
    if (x.condition != y.condition) o << " condition '" << x.condition << "' vs '" << y.condition << "'";
    if (x.priority != y.priority) o << " priority";
    if (x.exception != y.exception || x.confirm != y.confirm) o << " flags";
    if (x.label != y.label) o << " label";
    if (!(x.layout == y.layout)) o << " layout";
    if (x.parent != y.parent) o << " parent";
    o << "\n";
  }
  return o.str();
}

// Parses, or fails the test.
ChartDef Parse(const std::string& xml, const std::string& file) {
  std::vector<Problem> problems;
  auto def = ParseChartXml(xml, file, &problems);
  EXPECT_TRUE(def.has_value()) << file << ":\n" << Listing(problems) << "\n" << xml;
  return def.value_or(ChartDef{});
}

// A temporary directory, removed at the end.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("gradeflow-roundtrip-" + std::to_string(::getpid()) + "-" +
             std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

bool HaveXmllint() { return std::system("command -v xmllint >/dev/null 2>&1") == 0; }

// Validates XML text against schema/chart.xsd; returns xmllint's output on failure.
::testing::AssertionResult ValidatesAgainstSchema(const std::string& xml, const std::string& name) {
  TempDir dir;
  fs::path file = dir.path() / (name + ".xml");
  fs::path out = dir.path() / "xmllint.out";
  {
    std::ofstream f(file, std::ios::binary);
    f << xml;
  }
  std::string cmd = "xmllint --noout --nonet --schema '" + (kSource / "schema/chart.xsd").string() +
                    "' '" + file.string() + "' >'" + out.string() + "' 2>&1";
  int rc = std::system(cmd.c_str());
  if (rc == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << name << ": xmllint exit " << rc << "\n"
                                       << ReadFile(out) << "\n"
                                       << xml;
}

std::vector<fs::path> ChartFiles() {
  std::vector<fs::path> files;
  for (const char* dir : {"examples", "tests/conformance"}) {
    fs::path d = kSource / dir;
    if (!fs::is_directory(d)) continue;
    for (const auto& e : fs::directory_iterator(d))
      if (e.is_regular_file() && e.path().extension() == ".xml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// ---- Files --------------------------------------------------------------------------------------

TEST(RoundTrip, EveryExampleAndConformanceChart) {
  auto files = ChartFiles();
  ASSERT_GE(files.size(), 2u) << "no charts found under " << kSource;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    std::string xml = ReadFile(f);
    ChartDef d1 = Parse(xml, f.string());
    std::string written = WriteChartXml(d1);
    ChartDef d2 = Parse(written, f.string() + " (written)");
    EXPECT_TRUE(d1 == d2) << Diff(d1, d2) << "\nwritten:\n" << written;
    // Writing again gives the same text: the writer's output is a fixed point.
    EXPECT_EQ(WriteChartXml(d2), written);
    // The written chart is a valid chart again (the whole loader, not only the reader).
    std::vector<Problem> problems;
    ChartBuilder::Options opt;
    opt.file = f.filename().string() + " (written)";
    std::vector<Problem> original_problems;
    ChartBuilder::Options oopt;
    oopt.file = f.filename().string();
    auto original = LoadChartXml(xml, oopt, &original_problems);
    auto reloaded = LoadChartXml(written, opt, &problems);
    EXPECT_EQ(original != nullptr, reloaded != nullptr) << Listing(original_problems)
                                                        << Listing(problems);
  }
}

TEST(RoundTrip, ExamplesHaveEveryStepKind) {
  // A guard that the file round trip covers what it should.
  ChartDef d = Parse(ReadFile(kSource / "examples/every-element.xml"), "every-element.xml");
  bool kinds[5] = {};
  for (const auto& s : d.steps) kinds[static_cast<int>(s.kind)] = true;
  for (bool k : kinds) EXPECT_TRUE(k);
  EXPECT_FALSE(d.metadata.empty());
  EXPECT_FALSE(d.variables.empty());
}

TEST(RoundTrip, MetadataTextSurvives) {
  const fs::path f = kSource / "examples/every-element.xml";
  ChartDef d1 = Parse(ReadFile(f), f.string());
  for (const char* fragment :
       {"Provenance is free-form; text, elements and foreign namespaces are kept verbatim.",
        "<generator name=\"hand-written\" version=\"1\"/>",
        "<problem xmlns=\"urn:example:problem\">", "<tank id=\"1\" area=\"28\" unit=\"cm2\"/>",
        "nested <em>arbitrary</em> XML &amp; entities",
        "<p:grades xmlns:p=\"urn:example:grades\" p:from=\"A\" p:to=\"B\"/>",
        "<date>2024-05-01</date>"}) {
    SCOPED_TRACE(fragment);
    EXPECT_NE(d1.metadata.find(fragment), std::string::npos) << d1.metadata;
    std::string written = WriteChartXml(d1);
    EXPECT_NE(written.find(fragment), std::string::npos) << written;
    ChartDef d2 = Parse(written, "written");
    EXPECT_NE(d2.metadata.find(fragment), std::string::npos) << d2.metadata;
  }
}

TEST(RoundTrip, MetadataForms) {
  struct Case {
    const char* name;
    const char* metadata;
  };
  const Case cases[] = {
      {"text only", "just some text"},
      {"element only", "<generator name=\"g\"/>"},
      {"mixed", "a <b>bold</b> c <i x=\"1\">i</i> d"},
      {"entities", "x &lt; y &amp;&amp; z &gt; 1, \"quoted\" 'single'"},
      {"comment", "<!-- a comment -->text"},
      {"cdata", "<![CDATA[raw <stuff> & more]]>"},
      {"no namespace element", "<plain xmlns=\"\"><child/></plain>"},
      {"deep", "<a><b><c><d><e>deep</e></d></c></b></a>"},
      {"unicode", "Grade \xc3\xa9t\xc3\xa9 \xe2\x86\x92 B"},
      {"whitespace", "\n    line one\n    <x/>\n    line two\n  "},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    std::string xml = std::string("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"m\">"
                                  "<metadata>") +
                      c.metadata +
                      "</metadata><step id=\"A\" initial=\"true\"/></chart>";
    ChartDef d1 = Parse(xml, c.name);
    EXPECT_FALSE(d1.metadata.empty());
    std::string written = WriteChartXml(d1);
    ChartDef d2 = Parse(written, c.name);
    EXPECT_TRUE(d1 == d2) << Diff(d1, d2) << "\nwritten:\n" << written;
    ChartDef d3 = Parse(WriteChartXml(d2), c.name);
    EXPECT_TRUE(d2 == d3) << Diff(d2, d3);
  }
}

TEST(RoundTrip, EmptyMetadataIsDropped) {
  ChartDef d = Parse("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"m\">"
                     "<metadata/><step id=\"A\" initial=\"true\"/></chart>",
                     "empty");
  EXPECT_TRUE(d.metadata.empty());
  EXPECT_EQ(WriteChartXml(d).find("metadata"), std::string::npos);
}

// BUG (reported): namespace declarations on <chart> other than the chart namespace are accepted
// (the reader skips xmlns:* attributes) but not written back, so metadata that uses such a prefix
// round-trips into XML with an undeclared prefix (not namespace-well-formed; xmllint refuses it).
TEST(RoundTrip, MetadataPrefixDeclaredOnChart) {
  std::string xml =
      "<chart xmlns=\"urn:gradeflow:chart:1\" xmlns:ex=\"urn:example\" version=\"1.0\" name=\"m\">"
      "<metadata><ex:origin ex:by=\"me\"/></metadata><step id=\"A\" initial=\"true\"/></chart>";
  ChartDef d1 = Parse(xml, "prefix");
  std::string written = WriteChartXml(d1);
  EXPECT_NE(written.find("xmlns:ex=\"urn:example\""), std::string::npos) << written;
  if (HaveXmllint()) {
    EXPECT_TRUE(ValidatesAgainstSchema(written, "prefix"));
  }
}

// ---- Charts built in memory -------------------------------------------------------------------

// A chart with every element kind and attribute, as a program would build it (no lines).
ChartDef MemoryChart() {
  ChartDef d;
  d.name = "built in memory <&> \"quoted\"";
  d.options.alternatives = AlternativePolicy::kLeftToRight;
  d.options.evolution = EvolutionPolicy::kUntilStable;
  d.options.max_iterations = 7;
  d.options.scan_multiple = 3;
  d.metadata = "<generator name=\"test\"/>";
  d.variables = {{"count", ValueType::kInt, 2, {}},
                 {"armed", ValueType::kBool, 1, {}},
                 {"ratio", ValueType::kReal, 0.25, {}},
                 {"zero", ValueType::kReal, 0, {}}};

  StepDef idle;
  idle.id = "Idle";
  idle.initial = true;
  idle.label = "waiting";
  idle.layout = {0.0, 10.5};
  idle.actions = {{Qualifier::kS, "count = count + 1; ratio = ratio * 2;", {}, {}, {}},
                  {Qualifier::kN, "lamp", {}, {}, {}},
                  {Qualifier::kX, "u1 = u1 < 3 ? 1 : 0", {}, {}, {}},
                  {Qualifier::kP, "h = h + 0.01", {}, {}, {}},
                  {Qualifier::kA, "", {}, {}, {}}};
  StepDef change;
  change.id = "Change";
  change.kind = StepKind::kStepChange;
  change.tag = "u2";
  change.value = "u2 + 0.15";
  change.max_time = 30;
  change.on_timeout = TimeoutAction::kBlock;
  StepDef ramp;
  ramp.id = "Ramp";
  ramp.kind = StepKind::kRamp;
  ramp.tag = "u1";
  ramp.value = "2.62";
  ramp.duration = "abs(2.62 - u1) / 0.01";
  StepDef table;
  table.id = "Table";
  table.kind = StepKind::kFunctionTable;
  table.tag = "h1_sp";
  table.table = {{0, 12.4}, {30, 13}, {31, 13.5}, {90, 14.1}};
  table.actions = {{Qualifier::kS, "h2_sp = 12.7", {}, {}, {}}};
  StepDef macro;
  macro.id = "M";
  macro.kind = StepKind::kMacro;
  macro.mode = Mode::kSemi;
  macro.actions = {{Qualifier::kA, "u1 = 0", {}, {}, {}}};
  StepDef m_enter;
  m_enter.id = "M_E";
  m_enter.enter = true;
  m_enter.parent = "M";
  StepDef m_exit;
  m_exit.id = "M_X";
  m_exit.exit = true;
  m_exit.parent = "M";
  StepDef done;
  done.id = "Done";
  d.steps = {idle, change, ramp, table, macro, m_enter, m_exit, done};

  TransitionDef t1;
  t1.id = "T1";
  t1.from = {"Idle"};
  t1.to = {"Change"};
  t1.condition = "go and not alarm";
  t1.label = "start";
  t1.layout = {1.0, std::nullopt};
  TransitionDef t2;
  t2.id = "T2";
  t2.from = {"Change"};
  t2.to = {"Ramp", "Table"};
  t2.confirm = false;
  t2.priority = 4;
  TransitionDef t3;
  t3.id = "T3";
  t3.from = {"Ramp", "Table"};
  t3.to = {"M"};
  t3.condition = "Ramp.t >= 45 && Table.t > 90";
  TransitionDef tm;
  tm.id = "TM";
  tm.from = {"M_E"};
  tm.to = {"M_X"};
  tm.condition = "M_E.t >= 5";
  tm.parent = "M";
  TransitionDef t4;
  t4.id = "T4";
  t4.from = {"M"};
  t4.to = {"Done"};
  TransitionDef tx;
  tx.id = "Tx";
  tx.from = {"M"};
  tx.to = {"Idle"};
  tx.exception = true;
  tx.condition = "alarm";
  TransitionDef t5;
  t5.id = "T5";
  t5.from = {"Done"};
  t5.to = {"Idle"};
  t5.priority = 0;
  // Without lines, the writer puts each level's steps first (a macro step with its inside), then
  // the level's transitions: TM, inside M, is written before the top-level transitions.
  d.transitions = {tm, t1, t2, t3, t4, tx, t5};
  return d;
}

TEST(RoundTrip, ChartBuiltInMemory) {
  ChartDef d = MemoryChart();
  {
    // It is a valid chart.
    std::vector<Problem> problems;
    auto chart = ChartBuilder(d).Build({}, &problems);
    ASSERT_TRUE(chart) << Listing(problems);
  }
  std::string written = WriteChartXml(d);
  ChartDef d2 = Parse(written, "memory");
  EXPECT_TRUE(d == d2) << Diff(d, d2) << "\nwritten:\n" << written;
  for (const auto& s : d2.steps) EXPECT_GT(s.where.line, 0) << s.id;
  if (HaveXmllint()) {
    EXPECT_TRUE(ValidatesAgainstSchema(written, "memory"));
  }
}

// BUG (reported): a chart built in memory has no line numbers, and the writer then puts every
// level's steps before its transitions. A top-level transition listed before a macro step's
// inside transitions in ChartDef::transitions (document order, depth first) is read back after
// them, so the definitions differ. Enable when fixed.
TEST(RoundTrip, ChartBuiltInMemoryKeepsTransitionOrder) {
  ChartDef d = MemoryChart();
  // Document order, depth first: TM (inside M) between T3 and T4.
  std::vector<TransitionDef> ordered;
  for (const char* id : {"T1", "T2", "T3", "TM", "T4", "Tx", "T5"})
    for (const auto& t : d.transitions)
      if (t.id == id) ordered.push_back(t);
  d.transitions = ordered;
  ChartDef d2 = Parse(WriteChartXml(d), "memory");
  EXPECT_TRUE(d == d2) << Diff(d, d2);
}

TEST(RoundTrip, MinimalChartInMemory) {
  ChartDef d;
  d.name = "x";
  StepDef s;
  s.id = "S";
  s.initial = true;
  d.steps = {s};
  ChartDef d2 = Parse(WriteChartXml(d), "minimal");
  EXPECT_TRUE(d == d2) << Diff(d, d2);
}

TEST(RoundTrip, FinalStep) {
  // final="true" (chart format 1.2) is read, written and read back; the written chart is valid.
  ChartDef d;
  d.name = "x";
  d.version = "1.2";
  StepDef s;
  s.id = "S";
  s.initial = true;
  StepDef e;
  e.id = "End";
  e.final = true;
  d.steps = {s, e};
  TransitionDef t;
  t.id = "T";
  t.from = {"S"};
  t.to = {"End"};
  d.transitions = {t};
  const std::string xml = WriteChartXml(d);
  EXPECT_NE(xml.find("<step id=\"End\" final=\"true\""), std::string::npos) << xml;
  ChartDef d2 = Parse(xml, "final");
  EXPECT_TRUE(d == d2) << Diff(d, d2);
  EXPECT_TRUE(d2.steps[1].final);
  EXPECT_FALSE(d2.steps[0].final);
  EXPECT_TRUE(ValidatesAgainstSchema(xml, "final"));
}

TEST(RoundTrip, TextsAreKeptExactly) {
  // Expression texts are not re-formatted: spacing, escapes and CDATA-worthy characters survive.
  ChartDef d = MemoryChart();
  d.transitions[0].condition = "  a<b   &&c>d  ";
  d.transitions[0].label = "tab\there \"q\" 'a' <x> &amp;";
  d.steps[0].actions[0].text = "  x = a < b && c > d ;  y=1;";
  d.steps[0].label = "\xc3\xa9t\xc3\xa9";
  ChartDef d2 = Parse(WriteChartXml(d), "texts");
  EXPECT_TRUE(d == d2) << Diff(d, d2);
}

// BUG (reported): a carriage return in a text (written &#13; in the file, or set in memory) is
// written as a raw CR, which XML end-of-line handling turns into a line feed on reading, so the
// text changes. Labels, expressions, action texts and metadata are affected. Enable when the
// writer escapes CR (as &#13;) and the other characters that need it.
TEST(RoundTrip, CarriageReturnInTexts) {
  ChartDef d1 = Parse(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="cr">
  <step id="S" initial="true" label="a&#13;b">
    <action qualifier="S">u = 1;&#13;v = 2</action>
  </step>
  <transition id="T" from="S" to="S" condition="u &gt; 1&#13;&#10;and v &lt; 2"/>
</chart>)",
                      "cr");
  ASSERT_EQ(d1.steps.size(), 1u);
  EXPECT_EQ(d1.steps[0].label, "a\rb");
  ChartDef d2 = Parse(WriteChartXml(d1), "cr");
  EXPECT_TRUE(d1 == d2) << Diff(d1, d2);
}

// ---- Numbers ----------------------------------------------------------------------------------

TEST(RoundTrip, NumbersAreExact) {
  const double values[] = {0.1,
                           1e-300,
                           2.62,
                           -2.62,
                           1.0 / 3.0,
                           0.30000000000000004,
                           123456789.123456789,
                           1e21,
                           -1e-5,
                           9007199254740993.0,
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::epsilon(),
                           3.0,
                           -0.0};
  ChartDef d;
  d.name = "numbers";
  StepDef ft;
  ft.id = "F";
  ft.initial = true;
  ft.kind = StepKind::kFunctionTable;
  ft.tag = "u";
  double t = 0;
  for (double v : values) {
    ft.table.push_back({t, v});
    t += 0.1;  // 0.1, 0.2, 0.30000000000000004, ...
  }
  ft.max_time = 0.1;
  d.steps.push_back(ft);
  int k = 0;
  for (double v : values) {
    StepDef s;
    s.id = "S" + std::to_string(k);
    s.layout = {v, -v};
    if (v > 0) s.max_time = v;
    d.steps.push_back(s);
    d.variables.push_back({"v" + std::to_string(k), ValueType::kReal, v, {}});
    ++k;
  }
  std::string written = WriteChartXml(d);
  ChartDef d2 = Parse(written, "numbers");
  ASSERT_EQ(d2.steps.size(), d.steps.size());
  ASSERT_EQ(d2.variables.size(), d.variables.size());
  for (std::size_t i = 0; i < ft.table.size(); ++i) {
    EXPECT_TRUE(SameBits(d2.steps[0].table[i].t, ft.table[i].t)) << Num(ft.table[i].t);
    EXPECT_TRUE(SameBits(d2.steps[0].table[i].value, ft.table[i].value)) << Num(ft.table[i].value);
  }
  for (std::size_t i = 0; i < std::size(values); ++i) {
    SCOPED_TRACE(Num(values[i]));
    const StepDef& s = d2.steps[i + 1];
    ASSERT_TRUE(s.layout.x && s.layout.y);
    EXPECT_TRUE(SameBits(*s.layout.x, values[i])) << Num(*s.layout.x);
    EXPECT_TRUE(SameBits(*s.layout.y, -values[i])) << Num(*s.layout.y);
    if (values[i] > 0) {
      ASSERT_TRUE(s.max_time);
      EXPECT_TRUE(SameBits(*s.max_time, values[i]));
    }
    // -0 as an initial value may be written as the default 0 (the number is the same).
    EXPECT_EQ(d2.variables[i].initial, values[i]);
  }
  EXPECT_TRUE(d == d2) << Diff(d, d2);
  if (HaveXmllint()) {
    EXPECT_TRUE(ValidatesAgainstSchema(written, "numbers"));
  }
}

TEST(RoundTrip, NumbersAsWrittenByHand) {
  // Spellings the reader accepts read as the same number after a round trip.
  ChartDef d = Parse(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="n">
  <step id="A" initial="true" x="3.0" y="+2.5e0" max-time="0.10"/>
  <step id="B" x="-0" y=".5"/>
  <step id="C" x="1E3" y="2.62"/>
</chart>)",
                     "hand");
  ASSERT_EQ(d.steps.size(), 3u);
  EXPECT_EQ(*d.steps[0].layout.x, 3.0);
  EXPECT_EQ(*d.steps[0].layout.y, 2.5);
  EXPECT_EQ(*d.steps[0].max_time, 0.1);
  EXPECT_EQ(*d.steps[1].layout.y, 0.5);
  EXPECT_EQ(*d.steps[2].layout.x, 1000.0);
  EXPECT_EQ(*d.steps[2].layout.y, 2.62);
  ChartDef d2 = Parse(WriteChartXml(d), "hand");
  EXPECT_TRUE(d == d2) << Diff(d, d2);
}

TEST(RoundTrip, SubnormalNumbers) {
  ChartDef d;
  d.name = "subnormal";
  StepDef s;
  s.id = "S";
  s.initial = true;
  s.layout = {std::numeric_limits<double>::denorm_min(), 1e-310};
  d.steps = {s};
  std::vector<Problem> problems;
  auto d2 = ParseChartXml(WriteChartXml(d), "subnormal", &problems);
  ASSERT_TRUE(d2) << Listing(problems) << WriteChartXml(d);
  EXPECT_TRUE(d == *d2) << Diff(d, *d2);
}

// ---- Schema -----------------------------------------------------------------------------------

TEST(RoundTrip, WrittenXmlValidatesAgainstSchema) {
  if (!HaveXmllint()) GTEST_SKIP() << "xmllint not installed (apt-get install libxml2-utils)";
  auto files = ChartFiles();
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    ChartDef d = Parse(ReadFile(f), f.string());
    EXPECT_TRUE(ValidatesAgainstSchema(WriteChartXml(d), f.stem().string()));
  }
}

TEST(RoundTrip, SchemaCheckRejectsBadXml) {
  // The check itself works: a chart the schema refuses is reported.
  if (!HaveXmllint()) GTEST_SKIP() << "xmllint not installed";
  EXPECT_FALSE(ValidatesAgainstSchema(
      "<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"x\"><step/></chart>", "bad"));
}

}  // namespace
}  // namespace gradeflow::charts

// Conformance suite: every tests/conformance/*.case file is one parameterised test (named after
// the file), plus the static checks of tests/conformance/invalid/*.xml. Format and rules in
// tests/conformance/README.md; the contract is docs/semantics.md.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "charts/xml.h"
#include "tests/conformance/case_runner.h"

namespace gradeflow::conformance {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> FilesWithExtension(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string TestName(const std::string& path) {
  std::string s = fs::path(path).stem().string();
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

std::string Listing(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += "    " + l + "\n";
  return s.empty() ? "    (none)\n" : s;
}

// A readable difference of two traces: the first line where they part, and both in full.
std::string Difference(const std::vector<std::string>& want, const std::vector<std::string>& got) {
  std::size_t i = 0;
  while (i < want.size() && i < got.size() && want[i] == got[i]) ++i;
  std::ostringstream s;
  s << "event traces differ at entry " << i + 1 << ": expected '"
    << (i < want.size() ? want[i] : "(end)") << "', actual '" << (i < got.size() ? got[i] : "(end)")
    << "'\n  expected:\n"
    << Listing(want) << "  actual:\n"
    << Listing(got);
  return s.str();
}

// ---- .case files ----------------------------------------------------------------------------

class Conformance : public testing::TestWithParam<std::string> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(Conformance);  // HasCases... reports it

TEST_P(Conformance, Case) {
  Case c;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseCase(GetParam(), &c, &errors)) << Listing(errors);
  CaseResult r = RunCase(c);
  SCOPED_TRACE("checks: " + c.checks_what);
  for (const auto& f : r.failures) ADD_FAILURE() << GetParam() << ": " << f;
  if (r.actual != c.expected) ADD_FAILURE() << GetParam() << ": " << Difference(c.expected, r.actual);
}

std::vector<std::string> CaseFiles() { return FilesWithExtension(SuiteDir(), ".case"); }

INSTANTIATE_TEST_SUITE_P(Cases, Conformance, testing::ValuesIn(CaseFiles()),
                         [](const testing::TestParamInfo<std::string>& p) {
                           return TestName(p.param);
                         });

// A suite that checks nothing is a defect; so is a chart no case runs.
TEST(ConformanceSuite, HasCasesAndEveryChartIsUsed) {
  const auto cases = CaseFiles();
  ASSERT_GE(cases.size(), 1u) << "no .case files in " << SuiteDir();
  std::set<std::string> used;
  for (const auto& f : cases) {
    Case c;
    std::vector<std::string> errors;
    if (ParseCase(f, &c, &errors)) used.insert(c.chart);
  }
  used.insert("save_restore.xml");  // save_restore_test.cc
  for (const auto& x : FilesWithExtension(SuiteDir(), ".xml")) {
    const std::string name = fs::path(x).filename().string();
    EXPECT_TRUE(used.count(name)) << name << " is not used by any case";
  }
}

// docs/semantics.md "One hop per scan" vs "transient evolution": the same chart and script under
// the two evolution policies must give different traces (the runner really applies the policy).
TEST(ConformanceSuite, EvolutionPolicyChangesTheTrace) {
  Case one, stable;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseCase(SuiteDir() + "/s04_one_hop.case", &one, &errors)) << Listing(errors);
  ASSERT_TRUE(ParseCase(SuiteDir() + "/s04_until_stable.case", &stable, &errors))
      << Listing(errors);
  ASSERT_EQ(one.chart, stable.chart);
  // Same chart, same script: only the policy differs.
  stable.policy = one.policy;
  stable.policy.emplace_back("evolution", "until-stable");
  one.policy.emplace_back("evolution", "one-hop");
  const auto a = RunCase(one).actual;
  const auto b = RunCase(stable).actual;
  EXPECT_NE(a, b);
  auto count = [](const std::vector<std::string>& v, const std::string& s) {
    return std::count(v.begin(), v.end(), s);
  };
  // One-hop: S2 activated at scan 4; until-stable: at scan 3.
  EXPECT_EQ(count(a, "4 activation S2"), 1);
  EXPECT_EQ(count(b, "3 activation S2"), 1);
}

// The alternatives policy is applied as well.
TEST(ConformanceSuite, AlternativesPolicyChangesTheTrace) {
  Case c;
  std::vector<std::string> errors;
  ASSERT_TRUE(ParseCase(SuiteDir() + "/s03_fire_all.case", &c, &errors)) << Listing(errors);
  std::vector<std::vector<std::string>> traces;
  for (const char* p : {"fire-all", "left-to-right", "priority"}) {
    Case k = c;
    k.policy = {{"alternatives", p}};
    traces.push_back(RunCase(k).actual);
  }
  EXPECT_NE(traces[0], traces[1]);
  EXPECT_NE(traces[0], traces[2]);
  EXPECT_NE(traces[1], traces[2]);
}

// ---- Static checks: tests/conformance/invalid/*.xml -------------------------------------------
// Each file carries a comment "expect-error: TEXT"; loading it must fail with an error whose
// message contains TEXT.

class StaticCheck : public testing::TestWithParam<std::string> {};
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(StaticCheck);  // HasInvalidCharts reports it

TEST_P(StaticCheck, Refused) {
  std::ifstream in(GetParam(), std::ios::binary);
  ASSERT_TRUE(in) << GetParam();
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  auto pos = text.find("expect-error:");
  ASSERT_NE(pos, std::string::npos) << GetParam() << ": no 'expect-error: TEXT' comment";
  auto end = text.find("-->", pos);
  std::string expect = text.substr(pos + 13, end == std::string::npos ? std::string::npos : end - pos - 13);
  expect.erase(0, expect.find_first_not_of(" \t\r\n"));
  expect.erase(expect.find_last_not_of(" \t\r\n") + 1);
  ASSERT_FALSE(expect.empty());
  std::vector<charts::Problem> problems;
  charts::ChartBuilder::Options o;
  auto chart = charts::LoadChartFile(GetParam(), o, &problems);
  std::string all;
  bool found = false;
  for (const auto& p : problems) {
    all += "    " + p.ToString() + "\n";
    if (p.severity == charts::Problem::Severity::kError &&
        p.message.find(expect) != std::string::npos)
      found = true;
  }
  EXPECT_EQ(chart, nullptr) << GetParam() << " loaded, but must be refused (" << expect << ")";
  EXPECT_TRUE(found) << GetParam() << ": no error containing '" << expect << "'; problems:\n"
                     << all;
}

std::vector<std::string> InvalidFiles() {
  return FilesWithExtension(SuiteDir() + "/invalid", ".xml");
}

INSTANTIATE_TEST_SUITE_P(Invalid, StaticCheck, testing::ValuesIn(InvalidFiles()),
                         [](const testing::TestParamInfo<std::string>& p) {
                           return TestName(p.param);
                         });

TEST(ConformanceSuite, HasInvalidCharts) { EXPECT_GE(InvalidFiles().size(), 4u); }

}  // namespace
}  // namespace gradeflow::conformance

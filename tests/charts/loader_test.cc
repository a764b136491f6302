// Malformed-input tests of the chart loader (charts/xml.h, charts/chart.h): one test per class of
// error, each checking the message, the line and the element id of the reported Problem, plus
// robustness (empty input, binary garbage, deep nesting).
//
// Charts are written as raw strings whose first line is the <chart> element, so that the line
// of an element in the string is its line number in the report.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "charts/chart.h"
#include "charts/xml.h"

namespace gradeflow::charts {
namespace {

constexpr const char* kFile = "test.xml";

struct Loaded {
  std::shared_ptr<const Chart> chart;
  std::vector<Problem> problems;

  std::vector<Problem> errors() const {
    std::vector<Problem> out;
    for (const auto& p : problems)
      if (p.severity == Problem::Severity::kError) out.push_back(p);
    return out;
  }
  std::string Listing() const {
    std::string s;
    for (const auto& p : problems) s += "  " + p.ToString() + "\n";
    return s.empty() ? "  (no problems)\n" : s;
  }
};

Loaded Load(std::string_view xml, const TagCatalog* catalog = nullptr) {
  Loaded l;
  ChartBuilder::Options opt;
  opt.file = kFile;
  opt.catalog = catalog;
  l.chart = LoadChartXml(xml, opt, &l.problems);
  return l;
}

// Succeeds when the chart was refused and some error contains `fragment`, with this line and
// this element id.
::testing::AssertionResult HasError(const Loaded& l, std::string_view fragment, int line,
                                    std::string_view element) {
  if (l.chart) return ::testing::AssertionFailure() << "the chart was loaded\n" << l.Listing();
  const Problem* near = nullptr;
  for (const auto& p : l.problems) {
    if (p.severity != Problem::Severity::kError) continue;
    if (p.message.find(fragment) == std::string::npos) continue;
    if (p.line == line && p.element == element && p.file == kFile)
      return ::testing::AssertionSuccess();
    if (!near) near = &p;
  }
  if (near)
    return ::testing::AssertionFailure()
           << "error '" << fragment << "' reported as " << near->ToString() << ", expected "
           << kFile << ":" << line << " [" << element << "]\n"
           << l.Listing();
  return ::testing::AssertionFailure() << "no error containing '" << fragment << "'\n"
                                       << l.Listing();
}

// Number of errors containing `fragment`.
int CountErrors(const Loaded& l, std::string_view fragment) {
  int n = 0;
  for (const auto& p : l.errors()) n += p.message.find(fragment) != std::string::npos;
  return n;
}

// A minimal valid chart: A (initial) -> B -> A.
constexpr const char* kValid = R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="go"/>
  <step id="B"/>
  <transition id="T2" from="B" to="A" condition="B.t &gt; 1"/>
</chart>)";

TEST(Loader, ValidChartLoads) {
  auto l = Load(kValid);
  ASSERT_TRUE(l.chart) << l.Listing();
  EXPECT_TRUE(l.errors().empty());
  EXPECT_EQ(l.chart->num_steps(), 2u);
  EXPECT_EQ(l.chart->num_transitions(), 2u);
}

// ---- XML and format ---------------------------------------------------------------------------

TEST(Loader, MalformedXmlHasLine) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <step id="B" label="unterminated>
  </step>
</chart>)");
  ASSERT_FALSE(l.chart);
  ASSERT_EQ(l.errors().size(), 1u) << l.Listing();
  const Problem p = l.errors()[0];
  EXPECT_NE(p.message.find("malformed XML"), std::string::npos) << p.ToString();
  EXPECT_EQ(p.element, "");
  EXPECT_GE(p.line, 3) << p.ToString();
  EXPECT_LE(p.line, 5) << p.ToString();
}

TEST(Loader, MalformedXmlMismatchedTag) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true">
    <action qualifier="S">x = 1</action>
</chart>)");
  ASSERT_FALSE(l.chart);
  ASSERT_EQ(l.errors().size(), 1u) << l.Listing();
  const Problem p = l.errors()[0];
  EXPECT_NE(p.message.find("malformed XML"), std::string::npos);
  // tinyxml2 reports the element left open.
  EXPECT_EQ(p.line, 2) << p.ToString();
  EXPECT_EQ(p.element, "");
}

// BUG (reported): tinyxml2 accepts a bare '&' and '<' in attribute values, so the loader accepts
// documents that are not well-formed XML (xmllint refuses them). Enable when the reader refuses them.
TEST(Loader, UnescapedAmpersandOrLessThanIsMalformed) {
  for (const char* cond : {"a && b", "a < b"}) {
    SCOPED_TRACE(cond);
    auto l = Load(std::string("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"t\">\n"
                              "  <step id=\"A\" initial=\"true\"/>\n"
                              "  <transition id=\"T\" from=\"A\" to=\"A\" condition=\"") +
                  cond + "\"/>\n</chart>");
    ASSERT_FALSE(l.chart);
    ASSERT_EQ(l.errors().size(), 1u) << l.Listing();
    EXPECT_NE(l.errors()[0].message.find("malformed XML"), std::string::npos);
    EXPECT_EQ(l.errors()[0].line, 3) << l.Listing();
  }
}

TEST(Loader, MalformedXmlBadEntity) {
  auto l = Load("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"t\">\n"
                "  <step id=\"A\" initial=\"true\"/>\n"
                "  <transition id=\"T\" from=\"A\" to=\"A\"\n"
                "    condition=\"a &bogus; b\" x=\"1\" x=\"2\"/>\n"
                "</chart>");
  ASSERT_FALSE(l.chart);
  ASSERT_EQ(l.errors().size(), 1u) << l.Listing();
  EXPECT_NE(l.errors()[0].message.find("malformed XML"), std::string::npos);
  EXPECT_GE(l.errors()[0].line, 3) << l.Listing();
  EXPECT_LE(l.errors()[0].line, 4) << l.Listing();
}

TEST(Loader, WrongRootElement) {
  auto l = Load(R"(<?xml version="1.0"?>
<sfc xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
</sfc>)");
  EXPECT_TRUE(HasError(l, "the root element must be <chart>, not <sfc>", 2, ""));
  EXPECT_EQ(l.errors().size(), 1u) << l.Listing();
}

TEST(Loader, MissingNamespace) {
  auto l = Load(R"(<chart version="1.0" name="t">
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "must declare xmlns=\"urn:gradeflow:chart:1\"", 1, ""));
  EXPECT_EQ(l.errors().size(), 1u) << l.Listing();
}

TEST(Loader, WrongNamespace) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:2" version="1.0" name="t">
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "not \"urn:gradeflow:chart:2\"", 1, ""));
}

TEST(Loader, PrefixedNamespaceIsNotTheChartNamespace) {
  // The chart namespace must be the default namespace: a prefix declaration does not count.
  auto l = Load(R"(<chart xmlns:g="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "must declare xmlns=", 1, ""));
}

TEST(Loader, UnsupportedMajorVersion) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="2.0" name="t">
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "chart format version 2.0 is not supported", 1, ""));
  EXPECT_EQ(l.errors().size(), 1u) << l.Listing();
}

TEST(Loader, MalformedVersions) {
  for (const char* v : {"1", "1.", "1.x", "10.0", "1.0.1", "v1.0", ""}) {
    SCOPED_TRACE(v);
    std::string xml = std::string("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"") + v +
                      "\" name=\"t\">\n  <step id=\"A\" initial=\"true\"/>\n</chart>";
    auto l = Load(xml);
    EXPECT_TRUE(HasError(l, "is not supported", 1, ""));
  }
}

TEST(Loader, NewerMinorVersionReads) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.7" name="t">
  <step id="A" initial="true"/>
</chart>)");
  ASSERT_TRUE(l.chart) << l.Listing();
  EXPECT_EQ(l.chart->def().version, "1.7");
}

TEST(Loader, MissingVersion) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" name="t">
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "no version attribute", 1, ""));
}

TEST(Loader, EmptyName) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="">
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "the chart has no name", 1, ""));
}

TEST(Loader, UnknownElement) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <stage id="B"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "unknown element <stage>", 3, "B"));
}

TEST(Loader, UnknownElementInsideMacroStep) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true" exit="true"/>
    <jump id="J"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "unknown element <jump>", 6, "J"));
}

TEST(Loader, UnexpectedChildElement) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true">
    <point t="0" value="1"/>
  </step>
</chart>)");
  EXPECT_TRUE(HasError(l, "unexpected <point> inside <step>", 3, "A"));
}

TEST(Loader, ElementsInTheWrongPlace) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <variable name="v"/>
  <metadata>late</metadata>
  <functiontable id="F" tag="u">
    <point t="0" value="1"/>
    <action qualifier="S">v = 1</action>
    <point t="1" value="2"/>
  </functiontable>
  <transition id="T" from="A" to="F"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "<variable> must come before chart elements", 3, ""));
  EXPECT_TRUE(HasError(l, "<metadata> must come first", 4, ""));
  EXPECT_TRUE(HasError(l, "<point> elements come before <action>", 8, "F"));
}

TEST(Loader, MacroActionAfterInside) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true" exit="true"/>
    <action qualifier="S">v = 1</action>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "<action> of a macro step comes first", 6, "M"));
}

TEST(Loader, UnknownAttribute) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t" colour="red">
  <step id="A" initial="true" color="blue"/>
  <transition id="T" from="A" to="A" weight="3"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "unknown attribute 'colour' on <chart>", 1, ""));
  EXPECT_TRUE(HasError(l, "unknown attribute 'color' on <step>", 2, "A"));
  EXPECT_TRUE(HasError(l, "unknown attribute 'weight' on <transition>", 3, "T"));
}

TEST(Loader, AttributeOfAnotherStepKind) {
  // `tag` belongs to stepchange/ramp/functiontable, `mode` to macrostep, `duration` to ramp.
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true" tag="u1"/>
  <stepchange id="B" tag="u1" value="1" duration="3"/>
  <transition id="T" from="A" to="B" mode="auto"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "unknown attribute 'tag' on <step>", 2, "A"));
  EXPECT_TRUE(HasError(l, "unknown attribute 'duration' on <stepchange>", 3, "B"));
  EXPECT_TRUE(HasError(l, "unknown attribute 'mode' on <transition>", 4, "T"));
}

TEST(Loader, NamespaceDeclarationsAreNotUnknownAttributes) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" xmlns:ex="urn:example" version="1.0" name="t">
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(l.chart) << l.Listing();
}

TEST(Loader, BadNumber) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true" x="abc" y="1e999"/>
  <step id="B" max-time="0x10"/>
  <transition id="T" from="A" to="B" x="NaN"/>
  <transition id="T2" from="B" to="A" y="1.5.2"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "attribute x=\"abc\" on <step>: expected a number", 2, "A"));
  EXPECT_TRUE(HasError(l, "attribute y=\"1e999\" on <step>: expected a number", 2, "A"));
  EXPECT_TRUE(HasError(l, "attribute max-time=\"0x10\" on <step>: expected a number", 3, "B"));
  EXPECT_TRUE(HasError(l, "attribute x=\"NaN\" on <transition>: expected a number", 4, "T"));
  EXPECT_TRUE(HasError(l, "attribute y=\"1.5.2\" on <transition>: expected a number", 5, "T2"));
}

TEST(Loader, BadPointNumbers) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <functiontable id="F" tag="u" initial="true">
    <point t="zero" value="1"/>
    <point t="1" value="inf"/>
    <point t="2"/>
  </functiontable>
</chart>)");
  EXPECT_TRUE(HasError(l, "attribute t=\"zero\" on <point>: expected a number", 3, "F"));
  EXPECT_TRUE(HasError(l, "attribute value=\"inf\" on <point>: expected a number", 4, "F"));
  EXPECT_TRUE(HasError(l, "<point> needs t and value", 5, "F"));
}

TEST(Loader, BadInteger) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t" max-iterations="2.5" scan-multiple="x">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="A" priority="1.5"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "attribute max-iterations=\"2.5\" on <chart>: expected an integer", 1, ""));
  EXPECT_TRUE(HasError(l, "attribute scan-multiple=\"x\" on <chart>: expected an integer", 1, ""));
  EXPECT_TRUE(HasError(l, "attribute priority=\"1.5\" on <transition>: expected an integer", 3, "T"));
}

TEST(Loader, IntegersOutOfRange) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t" max-iterations="10001" scan-multiple="0">
  <step id="A" initial="true" max-time="-5"/>
  <transition id="T" from="A" to="A" priority="-1"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "max-iterations must be between 1 and 10000", 1, ""));
  EXPECT_TRUE(HasError(l, "scan-multiple must be at least 1", 1, ""));
  EXPECT_TRUE(HasError(l, "max-time must be a positive number", 2, "A"));
  EXPECT_TRUE(HasError(l, "priority must be 0 or more", 3, "T"));
}

TEST(Loader, BadBoolean) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="yes"/>
  <step id="B" initial="1"/>
  <transition id="T" from="A" to="B" confirm="True" exception="0"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "attribute initial=\"yes\" on <step>: expected true or false", 2, "A"));
  EXPECT_TRUE(HasError(l, "attribute initial=\"1\" on <step>: expected true or false", 3, "B"));
  EXPECT_TRUE(HasError(l, "attribute confirm=\"True\" on <transition>: expected true or false", 4, "T"));
  EXPECT_TRUE(HasError(l, "attribute exception=\"0\" on <transition>: expected true or false", 4, "T"));
}

TEST(Loader, BadEnumeration) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t" alternatives="random" evolution="fast">
  <variable name="v" type="float"/>
  <step id="A" initial="true" max-time="5" on-timeout="stop"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M" mode="automatic">
    <step id="E" enter="true" exit="true"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "attribute alternatives=\"random\" on <chart>: expected fire-all, left-to-right or priority", 1, ""));
  EXPECT_TRUE(HasError(l, "attribute evolution=\"fast\" on <chart>: expected one-hop or until-stable", 1, ""));
  EXPECT_TRUE(HasError(l, "attribute type=\"float\" on <variable>: expected real, int or bool", 2, "v"));
  EXPECT_TRUE(HasError(l, "attribute on-timeout=\"stop\" on <step>: expected alarm or block", 3, "A"));
  EXPECT_TRUE(HasError(l, "attribute mode=\"automatic\" on <macrostep>: expected auto, semi or manual", 5, "M"));
}

TEST(Loader, UnknownQualifier) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true">
    <action qualifier="Q">x = 1</action>
    <action>x = 2</action>
  </step>
</chart>)");
  EXPECT_TRUE(HasError(l, "unknown qualifier 'Q'", 3, "A"));
  EXPECT_TRUE(HasError(l, "<action> has no qualifier", 4, "A"));
}

TEST(Loader, IecQualifierRefused) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true">
    <action qualifier="S">x = 1</action>
    <action qualifier="L">x = 2</action>
    <action qualifier="SD">x = 3</action>
  </step>
</chart>)");
  EXPECT_TRUE(HasError(l, "qualifier 'L' is an IEC 61131-3 qualifier, not part of chart format 1.0", 4, "A"));
  EXPECT_TRUE(HasError(l, "qualifier 'SD' is an IEC 61131-3 qualifier", 5, "A"));
  for (const char* q : {"P1", "P0", "R", "D", "DS", "SL"}) {
    SCOPED_TRACE(q);
    std::string xml = std::string("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"t\">\n"
                                  "  <step id=\"A\" initial=\"true\">\n"
                                  "    <action qualifier=\"") + q + "\">x = 1</action>\n"
                      "  </step>\n</chart>";
    EXPECT_TRUE(HasError(Load(xml), "is an IEC 61131-3 qualifier", 3, "A"));
  }
}

TEST(Loader, MissingRequiredAttributes) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step initial="true"/>
  <transition from="A" to="A"/>
  <stepchange id="C" value="1"/>
  <ramp id="R" tag="u"/>
  <variable/>
</chart>)");
  EXPECT_TRUE(HasError(l, "<step> has no id", 2, ""));
  EXPECT_TRUE(HasError(l, "<transition> has no id", 3, ""));
  EXPECT_TRUE(HasError(l, "stepchange has no tag", 4, "C"));
  EXPECT_TRUE(HasError(l, "ramp has no target", 5, "R"));
  EXPECT_TRUE(HasError(l, "ramp has no duration", 5, "R"));
}

// ---- Ids --------------------------------------------------------------------------------------

TEST(Loader, InvalidIds) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <variable name="2x"/>
  <step id="1st" initial="true"/>
  <step id="max"/>
  <transition id="a-b" from="1st" to="max"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "invalid variable name '2x'", 2, "2x"));
  EXPECT_TRUE(HasError(l, "invalid step id '1st'", 3, "1st"));
  EXPECT_TRUE(HasError(l, "'max' is a reserved word", 4, "max"));
  EXPECT_TRUE(HasError(l, "invalid transition id 'a-b'", 5, "a-b"));
}

TEST(Loader, DuplicateStepAndTransitionId) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <step id="B"/>
  <transition id="B" from="A" to="B"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "duplicate id 'B' (first defined on line 3)", 4, "B"));
  EXPECT_EQ(CountErrors(l, "duplicate id"), 1) << l.Listing();
}

TEST(Loader, DuplicateStepIds) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="B"/>
  <step id="B"/>
  <ramp id="A" tag="u" target="1" duration="2"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "duplicate id 'A' (first defined on line 2)", 5, "A"));
}

TEST(Loader, DuplicateIdsAcrossMacroLevels) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true"/>
    <transition id="TM" from="E" to="A"/>
    <macrostep id="N">
      <step id="T" enter="true" exit="true"/>
    </macrostep>
    <step id="A" exit="true"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "duplicate id 'A' (first defined on line 2)", 10, "A"));
  // A step two levels down with the id of a top-level transition.
  EXPECT_EQ(CountErrors(l, "duplicate id 'T'"), 1) << l.Listing();
}

// BUG (reported): ids are claimed steps first, then transitions, not in document order, so when a
// transition comes first the report is inverted ("[B] line 2: first defined on line 3"). The
// same happens across macro levels. Enable when fixed.
TEST(Loader, DuplicateIdTransitionBeforeStep) {
  // The transition comes first in the document: it is the first definition, and the step (line
  // 3) is the duplicate.
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <transition id="B" from="A" to="A"/>
  <step id="B"/>
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "duplicate id 'B' (first defined on line 2)", 3, "B"));
}

TEST(Loader, DuplicateVariable) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <variable name="v"/>
  <variable name="v" type="int"/>
  <step id="A" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "duplicate variable 'v'", 3, "v"));
}

TEST(Loader, DanglingIds) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="Nowhere"/>
  <transition id="T2" from="Ghost A" to="A"/>
  <transition id="T3" from="A" to="T1"/>
  <transition id="T4" from="A A" to="A"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "to names unknown step 'Nowhere'", 3, "T1"));
  EXPECT_TRUE(HasError(l, "from names unknown step 'Ghost'", 4, "T2"));
  EXPECT_TRUE(HasError(l, "to names 'T1', which is a transition, not a step", 5, "T3"));
  EXPECT_TRUE(HasError(l, "step 'A' listed twice in from", 6, "T4"));
}

TEST(Loader, DanglingIdAcrossMacroLevel) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="E"/>
  <macrostep id="M">
    <step id="E" enter="true" exit="true"/>
    <transition id="TM" from="E" to="A"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "to step 'E' is at another macro level than the transition (top level)", 3, "T"));
  EXPECT_TRUE(HasError(l, "to step 'A' is at another macro level than the transition (inside M)", 6, "TM"));
}

// ---- Structure --------------------------------------------------------------------------------

TEST(Loader, TransitionWithoutFrom) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" to="A"/>
  <transition id="T2" from="  " to="A"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "transition has no preceding step (from is empty)", 3, "T1"));
  EXPECT_TRUE(HasError(l, "transition has no preceding step (from is empty)", 4, "T2"));
}

TEST(Loader, TransitionWithoutTo) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A"/>
  <transition id="T2" from="A" to=""/>
</chart>)");
  EXPECT_TRUE(HasError(l, "transition has no succeeding step (to is empty)", 3, "T1"));
  EXPECT_TRUE(HasError(l, "transition has no succeeding step (to is empty)", 4, "T2"));
}

TEST(Loader, UnreachableStep) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B"/>
  <step id="B"/>
  <step id="Island"/>
  <transition id="T2" from="Island" to="A"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "step is unreachable from the initial steps", 5, "Island"));
  EXPECT_EQ(CountErrors(l, "unreachable"), 1) << l.Listing();
}

TEST(Loader, UnreachableStepInsideMacro) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true" exit="true"/>
    <step id="Lost"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "step is unreachable from the enter step of macro step 'M'", 6, "Lost"));
}

TEST(Loader, NoInitialStep) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A"/>
  <transition id="T1" from="A" to="B"/>
  <step id="B"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "the chart has no initial step", 1, ""));
  // Without an initial step, reachability is not reported step by step.
  EXPECT_EQ(CountErrors(l, "unreachable"), 0) << l.Listing();
}

TEST(Loader, InitialStepInsideMacro) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true"/>
    <transition id="TM" from="E" to="X"/>
    <step id="X" exit="true" initial="true"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "initial step inside macro step 'M'", 7, "X"));
}

TEST(Loader, EnterOrExitOutsideMacro) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true" enter="true"/>
  <transition id="T" from="A" to="B"/>
  <step id="B" exit="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "enter step outside any macro step", 2, "A"));
  EXPECT_TRUE(HasError(l, "exit step outside any macro step", 4, "B"));
}

TEST(Loader, MacroWithoutEnterOrExit) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "macro step has no enter step", 4, "M"));
  EXPECT_TRUE(HasError(l, "macro step has no exit step", 4, "M"));
}

TEST(Loader, MacroWithTwoEnterAndTwoExitSteps) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E1" enter="true"/>
    <step id="E2" enter="true"/>
    <transition id="T1" from="E1" to="X1"/>
    <transition id="T2" from="E2" to="X2"/>
    <step id="X1" exit="true"/>
    <step id="X2" exit="true"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "macro step has several enter steps: E1, E2", 4, "M"));
  EXPECT_TRUE(HasError(l, "macro step has several exit steps: X1, X2", 4, "M"));
}

TEST(Loader, EnterStepOfInnerMacroDoesNotCountForOuter) {
  // Only direct children count: the enter/exit step of N does not serve M.
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <macrostep id="N">
      <step id="E" enter="true" exit="true"/>
    </macrostep>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "macro step has no enter step", 4, "M"));
  EXPECT_TRUE(HasError(l, "macro step has no exit step", 4, "M"));
}

TEST(Loader, ExitStepWithOutgoingTransition) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true"/>
    <transition id="T1" from="E" to="X"/>
    <step id="X" exit="true"/>
    <transition id="T2" from="X" to="E"/>
  </macrostep>
</chart>)");
  EXPECT_TRUE(HasError(l, "exit step 'X' cannot have outgoing transitions", 8, "T2"));
}

TEST(Loader, ExceptionTransitionNotFromMacro) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B"/>
  <step id="B"/>
  <transition id="Tx" from="B" to="A" exception="true" condition="alarm"/>
  <transition id="T2" from="B" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true" exit="true"/>
  </macrostep>
  <step id="C"/>
  <transition id="T3" from="M" to="A"/>
  <transition id="Ty" from="M C" to="A" exception="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "an exception transition must come from exactly one macro step", 5, "Tx"));
  EXPECT_TRUE(HasError(l, "an exception transition must come from exactly one macro step", 12, "Ty"));
}

TEST(Loader, FunctionTableWithDecreasingTimes) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <functiontable id="F" tag="u" initial="true">
    <point t="0" value="1"/>
    <point t="30" value="2"/>
    <point t="20" value="3"/>
    <point t="20" value="4"/>
  </functiontable>
</chart>)");
  EXPECT_TRUE(HasError(l, "function table point 3: times must increase", 2, "F"));
  EXPECT_TRUE(HasError(l, "function table points 3 and 4 have the same time t=20", 2, "F"));
  EXPECT_EQ(CountErrors(l, "times must increase"), 2) << l.Listing();
}

TEST(Loader, FunctionTableWithTwoPointsAtTheSameTime) {
  // Which of two values holds at one instant is not for the chart to leave open: refused.
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="F"/>
  <functiontable id="F" tag="u">
    <point t="0" value="1"/>
    <point t="60" value="2"/>
    <point t="60" value="3"/>
  </functiontable>
</chart>)");
  EXPECT_TRUE(HasError(l, "function table points 2 and 3 have the same time t=60", 4, "F"));
  EXPECT_EQ(CountErrors(l, "function table"), 1) << l.Listing();
}

TEST(Loader, RampWithNegativeDuration) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="R"/>
  <ramp id="R" tag="u" target="2" duration="-5"/>
  <transition id="T2" from="R" to="Q"/>
  <ramp id="Q" tag="u" target="1" duration="2 - 3"/>
  <transition id="T3" from="Q" to="Z"/>
  <ramp id="Z" tag="u" target="1" duration="0"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "ramp duration '-5' is negative", 4, "R"));
  EXPECT_TRUE(HasError(l, "ramp duration '2 - 3' is negative", 6, "Q"));
  // Zero is a ramp that writes its target at once; a computed duration is checked at run time.
  EXPECT_EQ(CountErrors(l, "is negative"), 2) << l.Listing();
}

TEST(Loader, RampWithComputedDurationLoads) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <variable name="d" initial="-1"/>
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="R"/>
  <ramp id="R" tag="u" target="2" duration="d"/>
</chart>)");
  EXPECT_TRUE(l.chart) << l.Listing();
}

TEST(Loader, FinalStepRules) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B"/>
  <step id="B" final="true"/>
  <transition id="T2" from="B" to="A"/>
  <transition id="T3" from="A" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true" final="true"/>
    <transition id="TE" from="E" to="X"/>
    <step id="X" exit="true"/>
  </macrostep>
  <transition id="T4" from="M" to="A"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "final step 'B' cannot have outgoing transitions", 5, "T2"));
  EXPECT_TRUE(HasError(l, "final step inside macro step 'M'", 8, "E"));
}

TEST(Loader, FinalStepsWarnAboutOtherDeadEndsAndOldVersions) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="a"/>
  <transition id="T2" from="A" to="C" condition="not a"/>
  <step id="B" final="true"/>
  <step id="C"/>
</chart>)");
  ASSERT_TRUE(l.chart) << l.Listing();
  EXPECT_TRUE(l.chart->has_final_steps());
  EXPECT_TRUE(l.chart->step(l.chart->FindStep("B")).final);
  bool dead_end = false, version = false;
  for (const auto& p : l.problems) {
    dead_end |= p.severity == Problem::Severity::kWarning && p.element == "C" && p.line == 6 &&
                p.message.find("has no outgoing transition and is not final") != std::string::npos;
    version |= p.severity == Problem::Severity::kWarning &&
               p.message.find("feature of chart format 1.2") != std::string::npos;
  }
  EXPECT_TRUE(dead_end) << l.Listing();
  EXPECT_TRUE(version) << l.Listing();
  // Without final steps, no such warnings: the structural rule applies.
  auto plain = Load(kValid);
  ASSERT_TRUE(plain.chart);
  EXPECT_FALSE(plain.chart->has_final_steps());
  EXPECT_TRUE(plain.problems.empty()) << plain.Listing();
}

TEST(Loader, MacroStepWhoseEnterStepIsItsExitStep) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T" from="A" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true" exit="true"/>
  </macrostep>
  <transition id="T2" from="M" to="A"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "step 'E' is both the enter and the exit step of the macro step", 4, "M"));
}

TEST(Loader, FunctionTableNegativeTimeAndNoPoints) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <functiontable id="F" tag="u" initial="true">
    <point t="-1" value="1"/>
  </functiontable>
  <transition id="T" from="F" to="G"/>
  <functiontable id="G" tag="u"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "function table point 1: t must be a finite number >= 0", 2, "F"));
  EXPECT_TRUE(HasError(l, "function table has no points", 6, "G"));
}

TEST(Loader, ElementTagIsAVariable) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <variable name="v"/>
  <stepchange id="C" tag="v" value="1" initial="true"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "'v' is a chart variable; a stepchange drives a tag", 3, "C"));
}

TEST(Loader, UnsafeStructure) {
  // A parallel split closed by an alternative join: C can be activated while active.
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="S0" initial="true"/>
  <transition id="Tsplit" from="S0" to="A B"/>
  <step id="A"/>
  <step id="B"/>
  <transition id="Ta" from="A" to="C"/>
  <transition id="Tb" from="B" to="C"/>
  <step id="C"/>
</chart>)");
  ASSERT_FALSE(l.chart);
  const char* fragment = "unsafe structure: firing this transition can activate step 'C' while it "
                         "is already active";
  EXPECT_EQ(CountErrors(l, fragment), 2) << l.Listing();
  EXPECT_TRUE(HasError(l, fragment, 6, "Ta") || HasError(l, fragment, 7, "Tb"));
  bool ta = false, tb = false;
  for (const auto& p : l.errors()) {
    if (p.message.find(fragment) == std::string::npos) continue;
    ta |= p.element == "Ta" && p.line == 6;
    tb |= p.element == "Tb" && p.line == 7;
  }
  EXPECT_TRUE(ta && tb) << l.Listing();
}

TEST(Loader, UnsafeJumpOutOfParallelBranch) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="S0" initial="true"/>
  <transition id="Tsplit" from="S0" to="A B"/>
  <step id="A"/>
  <step id="B"/>
  <transition id="Tjump" from="A" to="S0"/>
  <transition id="Tjoin" from="A B" to="S0"/>
</chart>)");
  // From {S0, B}: Tsplit activates B again.
  EXPECT_TRUE(HasError(l, "unsafe structure: firing this transition can activate step 'B'", 3,
                       "Tsplit"));
}

TEST(Loader, UnreachableStructure) {
  // An alternative split closed by a parallel join: A and B are never active together.
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="S0" initial="true"/>
  <transition id="Ta" from="S0" to="A" condition="c"/>
  <transition id="Tb" from="S0" to="B" condition="not c"/>
  <step id="A"/>
  <step id="B"/>
  <transition id="Tjoin" from="A B" to="C"/>
  <step id="C"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "unreachable structure: the transition can never be enabled, its steps A, B "
                          "are never active together",
                       7, "Tjoin"));
  EXPECT_EQ(l.errors().size(), 1u) << l.Listing();
}

TEST(Loader, UnsafeStructureInsideMacro) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="S0" initial="true"/>
  <transition id="T" from="S0" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true"/>
    <transition id="Ts" from="E" to="A B"/>
    <step id="A"/>
    <step id="B"/>
    <transition id="Ta" from="A" to="X"/>
    <transition id="Tb" from="B" to="X"/>
    <step id="X" exit="true"/>
  </macrostep>
  <transition id="Tback" from="M" to="S0"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "unsafe structure", 9, "Ta"));
}

// ---- Expressions ------------------------------------------------------------------------------

TEST(Loader, ConditionSyntaxErrorWithColumn) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="h1 &gt;= and go"/>
  <step id="B"/>
  <transition id="T2" from="B" to="A" condition="(h1 + 1"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "condition, column 7: ", 3, "T1"));
  EXPECT_TRUE(HasError(l, "in: h1 >= and go", 3, "T1"));
  EXPECT_TRUE(HasError(l, "condition, column 8: expected ')'", 5, "T2"));
}

TEST(Loader, ValueSyntaxErrors) {
  auto l = Load(R"xml(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <stepchange id="C" tag="u" value="1 +" initial="true"/>
  <transition id="T" from="C" to="R"/>
  <ramp id="R" tag="u" target="2 * * 3" duration="abs()"/>
  <transition id="T2" from="R" to="C" condition="u = 1"/>
</chart>)xml");
  EXPECT_TRUE(HasError(l, "value, column 4: ", 2, "C"));
  EXPECT_TRUE(HasError(l, "target, column 5: ", 4, "R"));
  EXPECT_TRUE(HasError(l, "duration, column 1: abs expects 1 argument", 4, "R"));
  EXPECT_TRUE(HasError(l, "condition, column 3: ", 5, "T2"));
}

TEST(Loader, ActionSyntaxErrorsOnTheActionLine) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true">
    <action qualifier="S">u = 1</action>
    <action qualifier="P">u = u +; v = 2</action>
    <action qualifier="X">u == 1</action>
    <action qualifier="N">a b</action>
  </step>
</chart>)");
  EXPECT_TRUE(HasError(l, "action P, column 8: ", 4, "A"));
  EXPECT_TRUE(HasError(l, "action X, column 3: ", 5, "A"));
  EXPECT_TRUE(HasError(l, "action N must name one boolean tag or variable, not 'a b'", 6, "A"));
}

TEST(Loader, AssignmentToStepAttribute) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true">
    <action qualifier="S">A.t = 0</action>
  </step>
</chart>)");
  ASSERT_FALSE(l.chart);
  ASSERT_FALSE(l.errors().empty());
  EXPECT_EQ(l.errors()[0].line, 3);
  EXPECT_EQ(l.errors()[0].element, "A");
  EXPECT_NE(l.errors()[0].message.find("action S"), std::string::npos) << l.Listing();
}

TEST(Loader, UnknownTagsWithCatalog) {
  TagCatalog catalog;
  catalog.tags = {{"h1", ValueType::kReal, "cm"}, {"u1", ValueType::kReal, "V"},
                  {"go", ValueType::kBool, ""}, {"lamp", ValueType::kBool, ""}};
  constexpr const char* xml = R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true">
    <action qualifier="S">u1 = 1; u9 = 2</action>
    <action qualifier="N">lamp2</action>
  </step>
  <transition id="T1" from="A" to="R" condition="go and h2 &gt; 3"/>
  <ramp id="R" tag="u3" target="h1 + 1" duration="dur"/>
  <transition id="T2" from="R" to="A" condition="R.t &gt; 5"/>
</chart>)";
  auto l = Load(xml, &catalog);
  EXPECT_TRUE(HasError(l, "action S: unknown tag 'u9' (not in the tag table)", 3, "A"));
  EXPECT_TRUE(HasError(l, "action N: unknown tag or variable 'lamp2'", 4, "A"));
  EXPECT_TRUE(HasError(l, "condition: unknown tag 'h2' (not in the tag table)", 6, "T1"));
  EXPECT_TRUE(HasError(l, "ramp: unknown tag 'u3' (not in the tag table)", 7, "R"));
  EXPECT_TRUE(HasError(l, "duration: unknown tag 'dur' (not in the tag table)", 7, "R"));
  EXPECT_EQ(l.errors().size(), 5u) << l.Listing();

  // Without a catalog the same names are implicit tags: no error.
  auto free = Load(xml);
  ASSERT_TRUE(free.chart) << free.Listing();
  std::vector<std::string> names;
  for (const auto& t : free.chart->tags()) names.push_back(t.name);
  for (const char* n : {"u1", "u9", "lamp2", "go", "h2", "u3", "h1", "dur"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST(Loader, VariableWithTagName) {
  TagCatalog catalog;
  catalog.tags = {{"u1", ValueType::kReal, "V"}};
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <variable name="u1"/>
  <step id="A" initial="true"/>
</chart>)",
                &catalog);
  EXPECT_TRUE(HasError(l, "variable 'u1' has the name of a tag of the tag table", 2, "u1"));
}

TEST(Loader, StepIdUsedBare) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="S4" condition="A and go"/>
  <step id="S4">
    <action qualifier="S">u = S4 + 1</action>
  </step>
  <transition id="T2" from="S4" to="A" condition="S4.t &gt; 1"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "condition: 'A' is a step; write A.x for its activity or A.t for its time", 3, "T1"));
  EXPECT_TRUE(HasError(l, "action S: 'S4' is a step; write S4.x", 5, "S4"));
}

TEST(Loader, UnknownStepAttribute) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="A.q &gt; 1"/>
  <step id="B"/>
  <transition id="T2" from="B" to="A" condition="Nope.t &gt; 1"/>
</chart>)");
  EXPECT_TRUE(HasError(l, "condition: step attribute 'A.q' does not exist (use .x, .t or .n)", 3, "T1"));
  EXPECT_TRUE(HasError(l, "condition: 'Nope.t': 'Nope' is not a step", 5, "T2"));
}

// ---- All at once --------------------------------------------------------------------------------

TEST(Loader, ManyErrorsReportedAtOnce) {
  TagCatalog catalog;
  catalog.tags = {{"u1", ValueType::kReal, "V"}, {"go", ValueType::kBool, ""}};
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t" alternatives="any">
  <variable name="v" type="double"/>
  <step id="A" initial="true" colour="red">
    <action qualifier="L">u1 = 1</action>
    <action qualifier="S">u1 = u1 +</action>
  </step>
  <transition id="T1" from="A" to="Nowhere" condition="go"/>
  <transition id="T2" from="A" to="B" condition="A &gt; 1"/>
  <step id="B" max-time="soon"/>
  <transition id="B" from="B" to="A" condition="u7 &gt; 1"/>
  <step id="Island" initial="maybe"/>
  <macrostep id="M">
    <step id="ME"/>
  </macrostep>
  <transition id="Tx" from="B" to="A" exception="true"/>
  <functiontable id="F" tag="u1">
    <point t="5" value="1"/>
    <point t="4" value="2"/>
  </functiontable>
  <wibble/>
</chart>)",
                &catalog);
  ASSERT_FALSE(l.chart);
  struct Expected {
    const char* fragment;
    int line;
    const char* element;
  };
  const Expected expected[] = {
      {"attribute alternatives=\"any\"", 1, ""},
      {"attribute type=\"double\"", 2, "v"},
      {"unknown attribute 'colour' on <step>", 3, "A"},
      {"qualifier 'L' is an IEC 61131-3 qualifier", 4, "A"},
      {"action S, column 10: ", 5, "A"},
      {"to names unknown step 'Nowhere'", 7, "T1"},
      {"condition: 'A' is a step", 8, "T2"},
      {"attribute max-time=\"soon\"", 9, "B"},
      {"duplicate id 'B' (first defined on line 9)", 10, "B"},
      {"condition: unknown tag 'u7' (not in the tag table)", 10, "B"},
      {"attribute initial=\"maybe\"", 11, "Island"},
      {"step is unreachable from the initial steps", 11, "Island"},
      {"macro step has no enter step", 12, "M"},
      {"macro step has no exit step", 12, "M"},
      {"step is unreachable from the initial steps", 12, "M"},
      {"step is unreachable from the enter step of macro step 'M'", 13, "ME"},
      {"an exception transition must come from exactly one macro step", 15, "Tx"},
      {"step is unreachable from the initial steps", 16, "F"},
      {"function table point 2: times must increase", 16, "F"},
      {"unknown element <wibble>", 20, ""},
  };
  for (const auto& e : expected) {
    SCOPED_TRACE(e.fragment);
    EXPECT_TRUE(HasError(l, e.fragment, e.line, e.element));
  }
  // Each listed once; nothing else.
  EXPECT_EQ(l.errors().size(), std::size(expected)) << l.Listing();
}

TEST(Loader, ProblemToString) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="Nowhere"/>
</chart>)");
  ASSERT_EQ(l.errors().size(), 1u) << l.Listing();
  EXPECT_EQ(l.errors()[0].ToString(), "test.xml:3: error: [T1] to names unknown step 'Nowhere'");
}

TEST(Loader, WarningDoesNotRefuse) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="go"/>
  <transition id="T2" from="A" to="C" condition="go"/>
  <step id="B"/>
  <step id="C"/>
</chart>)");
  ASSERT_TRUE(l.chart) << l.Listing();
  ASSERT_EQ(l.problems.size(), 1u) << l.Listing();
  EXPECT_EQ(l.problems[0].severity, Problem::Severity::kWarning);
  EXPECT_EQ(l.problems[0].line, 4);
  EXPECT_EQ(l.problems[0].element, "T2");
  EXPECT_NE(l.problems[0].message.find("non-exclusive alternatives"), std::string::npos);
}

// ---- Robustness ---------------------------------------------------------------------------------

TEST(Loader, EmptyInput) {
  for (std::string_view s : {std::string_view(""), std::string_view("   \n\t ")}) {
    auto l = Load(s);
    EXPECT_FALSE(l.chart);
    ASSERT_EQ(l.errors().size(), 1u) << l.Listing();
    EXPECT_NE(l.errors()[0].message.find("malformed XML"), std::string::npos) << l.Listing();
  }
  // A declaration and a comment, but no element.
  auto l = Load("<?xml version=\"1.0\"?>\n<!-- nothing -->\n");
  EXPECT_FALSE(l.chart);
  ASSERT_EQ(l.errors().size(), 1u) << l.Listing();
  EXPECT_NE(l.errors()[0].message.find("root element"), std::string::npos) << l.Listing();
}

TEST(Loader, EmptyChart) {
  auto l = Load(R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t"/>)");
  EXPECT_TRUE(HasError(l, "the chart has no initial step", 1, ""));
}

TEST(Loader, BinaryGarbage) {
  std::mt19937 rng(12345);
  for (int round = 0; round < 200; ++round) {
    std::string s(static_cast<std::size_t>(rng() % 2000), '\0');
    for (auto& c : s) c = static_cast<char>(rng() & 0xff);
    if (round % 2) s = "<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"t\">" + s;
    auto l = Load(s);
    EXPECT_FALSE(l.chart);
    EXPECT_FALSE(l.errors().empty());
  }
}

TEST(Loader, EmbeddedNulIsNotTheEnd) {
  std::string s = kValid;
  s.insert(s.find("<step id=\"B\""), std::string("\0\0", 2));
  auto l = Load(s);
  // Either refused or loaded, but never read past the buffer (checked under ASan) nor crashing.
  if (l.chart) {
    EXPECT_EQ(l.chart->num_steps(), 2u);
  }
}

TEST(Loader, TruncatedChartsNeverCrash) {
  std::string s = kValid;
  for (std::size_t n = 0; n < s.size(); ++n) {
    auto l = Load(std::string_view(s).substr(0, n));
    EXPECT_FALSE(l.chart) << n;
  }
}

std::string NestedMacroChart(int levels) {
  std::string s = "<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"deep\">\n"
                  "<step id=\"S0\" initial=\"true\"/>\n"
                  "<transition id=\"T0\" from=\"S0\" to=\"M1\"/>\n";
  for (int k = 1; k <= levels; ++k) {
    std::string n = std::to_string(k), next = std::to_string(k + 1);
    s += "<macrostep id=\"M" + n + "\">\n";
    if (k == levels) {
      s += "<step id=\"E" + n + "\" enter=\"true\"/>\n";
      s += "<transition id=\"TE" + n + "\" from=\"E" + n + "\" to=\"X" + n + "\"/>\n";
      s += "<step id=\"X" + n + "\" exit=\"true\"/>\n";
    } else {
      s += "<step id=\"E" + n + "\" enter=\"true\"/>\n";
      s += "<transition id=\"TE" + n + "\" from=\"E" + n + "\" to=\"M" + next +
           "\" condition=\"E" + n + ".t &gt; 1\"/>\n";
    }
  }
  for (int k = levels; k >= 1; --k) {
    std::string n = std::to_string(k), next = std::to_string(k + 1);
    if (k != levels) {
      s += "<transition id=\"TX" + n + "\" from=\"M" + next + "\" to=\"X" + n + "\"/>\n";
      s += "<step id=\"X" + n + "\" exit=\"true\"/>\n";
    }
    s += "</macrostep>\n";
  }
  s += "<transition id=\"Tback\" from=\"M1\" to=\"S0\" condition=\"M1.t &gt; 100\"/>\n</chart>\n";
  return s;
}

TEST(Loader, FiftyLevelsOfMacroSteps) {
  auto l = Load(NestedMacroChart(50));
  ASSERT_TRUE(l.chart) << l.Listing();
  EXPECT_TRUE(l.problems.empty()) << l.Listing();
  // S0 + per level M, E, X.
  EXPECT_EQ(l.chart->num_steps(), 1u + 50u * 3);
  Index inner = l.chart->FindStep("E50");
  ASSERT_NE(inner, kNone);
  EXPECT_EQ(l.chart->step(inner).depth, 50);
  Index m1 = l.chart->FindStep("M1");
  ASSERT_NE(m1, kNone);
  EXPECT_EQ(static_cast<std::size_t>(l.chart->step(m1).inside_end), l.chart->num_steps());
}

// The XML reader takes at most 100 levels of elements, so macro steps nest about 98 deep
// (docs/chart-format.md); deeper charts are refused with a message that says so.
TEST(Loader, MacroNestingBeyondTheXmlDepthLimitIsAClearError) {
  auto l = Load(NestedMacroChart(150));
  ASSERT_FALSE(l.chart);
  ASSERT_EQ(l.errors().size(), 1u) << l.Listing();
  EXPECT_NE(l.errors()[0].message.find("nest too deeply"), std::string::npos) << l.Listing();
  EXPECT_NE(l.errors()[0].message.find("98 levels of macro steps"), std::string::npos);
}

TEST(Loader, NinetyFiveLevelsOfMacroSteps) {
  auto l = Load(NestedMacroChart(95));
  ASSERT_TRUE(l.chart) << l.Listing();
}

TEST(Loader, ExtremeNestingIsRefusedNotCrashing) {
  std::string s = "<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"deep\">";
  constexpr int kDepth = 20000;
  for (int k = 0; k < kDepth; ++k) s += "<macrostep id=\"M" + std::to_string(k) + "\">";
  for (int k = 0; k < kDepth; ++k) s += "</macrostep>";
  s += "</chart>";
  auto l = Load(s);
  EXPECT_FALSE(l.chart);
  EXPECT_FALSE(l.errors().empty());
}

TEST(Loader, LongExpressionNesting) {
  std::string cond(5000, '(');
  cond += "1";
  cond += std::string(5000, ')');
  auto l = Load("<chart xmlns=\"urn:gradeflow:chart:1\" version=\"1.0\" name=\"t\">\n"
                "<step id=\"A\" initial=\"true\"/>\n"
                "<transition id=\"T\" from=\"A\" to=\"A\" condition=\"" + cond + "\"/>\n</chart>");
  EXPECT_TRUE(HasError(l, "condition, column ", 3, "T"));
}

TEST(Loader, MissingFile) {
  std::vector<Problem> problems;
  auto c = LoadChartFile("/nonexistent/dir/chart.xml", {}, &problems);
  EXPECT_FALSE(c);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].file, "/nonexistent/dir/chart.xml");
  EXPECT_EQ(problems[0].message, "no such file or directory");
}

}  // namespace
}  // namespace gradeflow::charts

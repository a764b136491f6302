// The provenance of a generated chart (charts/provenance.h): one writer, one reader.

#include <gtest/gtest.h>

#include <string>

#include "charts/provenance.h"
#include "base/text.h"
#include "base/file.h"
#include "charts/xml.h"

namespace gradeflow::charts {
namespace {

Provenance Full() {
  Provenance p;
  p.from_grade = "A";
  p.to_grade = "B";
  p.generator = "gradeflow-optimizer 0.1.0";
  p.problem_hash = "7a75c6c87c05c0fc";
  p.status = "converged";
  p.cost = 1.214639206;
  p.max_terminal_residual = 9.189756511e-09;
  p.horizon = 50;
  p.plant = "quadtank";
  p.plant_config = "thesis-ch3";
  p.dcs = "quadtank";
  p.parameterization = "pwl-4-free";
  p.made = "2026-12-13T12:11:51Z";
  p.problem_json = R"({"plant":"quadtank","from":"A","to":"B","note":"a < b & c"})";
  return p;
}

TEST(Provenance, WhatIsWrittenIsReadBack) {
  const Provenance p = Full();
  const std::string xml = ProvenanceXml(p);
  EXPECT_EQ(xml.rfind("<grades from=\"A\" to=\"B\"/><generator>", 0), 0u) << xml;
  EXPECT_NE(xml.find("<problem format=\"json\">"), std::string::npos) << xml;
  EXPECT_NE(xml.find("a &lt; b &amp; c"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<cost>1.214639206</cost>"), std::string::npos) << xml;
  EXPECT_EQ(ReadProvenance(xml), p);
}

TEST(Provenance, TheLibrarysChartsReadAsTheirIndexSays) {
  std::string xml;
  ASSERT_TRUE(ReadTextFile(std::string(GRADEFLOW_SOURCE_DIR) + "/library/quadtank/A-B.xml", &xml));
  std::vector<Problem> problems;
  auto chart = LoadChartXml(xml, {}, &problems);
  ASSERT_NE(chart, nullptr);
  const Provenance p = ReadProvenance(chart->def().metadata);
  EXPECT_EQ(p.from_grade, "A");
  EXPECT_EQ(p.to_grade, "B");
  EXPECT_EQ(p.parameterization, "pwl-4-free");
  ASSERT_TRUE(p.horizon);
  EXPECT_EQ(*p.horizon, 50);
  ASSERT_TRUE(p.cost);
  EXPECT_NEAR(*p.cost, 1.2146392, 1e-6);
  EXPECT_EQ(p.plant, "quadtank");
  EXPECT_EQ(p.status, "converged");
  EXPECT_FALSE(p.problem_json.empty());
  // Written again, the record gives the same elements the file has.
  EXPECT_EQ(ReadProvenance(ProvenanceXml(p)), p);
}

TEST(Provenance, OtherMetadataIsNotGuessed) {
  // A hand-written chart's metadata: names the writer does not use are left to MetadataToJson.
  const std::string xml =
      "<generator>by hand</generator><problem>quadruple-tank</problem><tf>50</tf>"
      "<objective>1.2</objective><cost>not a number</cost><grades from=\"A\"/>";
  const Provenance p = ReadProvenance(xml);
  EXPECT_EQ(p.generator, "by hand");
  EXPECT_EQ(p.from_grade, "A");
  EXPECT_EQ(p.to_grade, "");
  EXPECT_FALSE(p.horizon);
  EXPECT_FALSE(p.cost);
  EXPECT_TRUE(p.problem_json.empty());  // not format="json"
  const auto j = MetadataToJson(xml);
  EXPECT_EQ(j["tf"], "50");
  EXPECT_EQ(j["grades"]["from"], "A");
}

TEST(Provenance, MalformedMetadataReadsEmpty) {
  EXPECT_EQ(ReadProvenance("<cost>1</cost><unclosed>"), Provenance{});
  EXPECT_EQ(ReadProvenance(""), Provenance{});
  EXPECT_EQ(MetadataToJson("<unclosed>")["text"], "<unclosed>");
  EXPECT_TRUE(MetadataToJson("").empty());
}

}  // namespace
}  // namespace gradeflow::charts

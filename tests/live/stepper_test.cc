// The live core's scan (live/stepper.h) on its own: the order of its parts, scan multiples,
// and what a failed process leaves.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "charts/xml.h"
#include "live/stepper.h"
#include "tags/tag_table.h"

namespace gradeflow::live {
namespace {

/// Records the order of calls; fails its advance to `fail_at` if set.
class Recorder final : public Process {
 public:
  bool Advance(double t, const char** message) override {
    log.push_back("advance " + std::to_string(t));
    if (t >= fail_at) {
      *message = "integrator failure";
      return false;
    }
    return true;
  }
  void Control() override { log.push_back("control"); }
  std::vector<std::string> log;
  double fail_at{1e300};
};

std::shared_ptr<const charts::Chart> Build(const std::string& body, int multiple = 1) {
  const std::string xml = R"(<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="t" scan-multiple=")" +
                          std::to_string(multiple) + "\">" + body + "</chart>";
  std::vector<charts::Problem> problems;
  auto c = charts::LoadChartXml(xml, {}, &problems);
  EXPECT_NE(c, nullptr) << (problems.empty() ? "" : problems[0].ToString());
  return c;
}

TEST(Stepper, TheProcessMovesBeforeTheChartsAndTheDcsActsAfter) {
  Recorder p;
  Stepper s(0.5, &p, 0);
  tags::TagTable t;
  engine::Instance a(Build(R"(<step id="S0" initial="true"/>)"), &t, {});
  s.AddChart(&a);
  std::vector<std::string> order;
  for (std::int64_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(s.Begin(k));
    p.log.push_back("commands");
    s.ScanCharts([&](engine::Instance& in, engine::RunState) {
      p.log.push_back("chart scan " + std::to_string(in.state().scan));
    });
    s.End();
  }
  // Scan 0 does not move the process (it is there); each later scan moves it to its own time.
  EXPECT_EQ(p.log, (std::vector<std::string>{"commands", "chart scan 1", "control",  //
                                             "advance 0.500000", "commands", "chart scan 2", "control",
                                             "advance 1.000000", "commands", "chart scan 3", "control"}));
  EXPECT_DOUBLE_EQ(s.now(), 1.0);
  EXPECT_EQ(s.scan(), 2);
}

TEST(Stepper, AChartRunsEveryNthBaseScan) {
  Stepper s(0.01, nullptr, 0);
  tags::TagTable t;
  engine::Instance a(Build(R"(<step id="S0" initial="true"/>)", 1), &t, {});
  engine::Instance c(Build(R"(<step id="S0" initial="true"/>)", 3), &t, {});
  s.AddChart(&a);
  s.AddChart(&c);
  for (std::int64_t k = 0; k < 10; ++k) {
    s.Begin(k);
    s.ScanCharts();
    s.End();
  }
  EXPECT_EQ(a.state().scan, 10);
  EXPECT_EQ(c.state().scan, 4);  // base scans 0, 3, 6, 9
  EXPECT_DOUBLE_EQ(c.state().clock, 0.09);
}

TEST(Stepper, AFailedProcessIsLeftAloneAndTheChartsGoOn) {
  Recorder p;
  p.fail_at = 0.02;
  Stepper s(0.01, &p, 0);
  tags::TagTable t;
  engine::Instance a(Build(R"(<step id="S0" initial="true"/>)"), &t, {});
  s.SetChart(&a);
  EXPECT_TRUE(s.Begin(0));
  s.End();
  EXPECT_TRUE(s.Begin(1));
  s.End();
  EXPECT_FALSE(s.Begin(2));
  EXPECT_TRUE(s.process_failed());
  EXPECT_STREQ(s.failure(), "integrator failure");
  s.ScanCharts();
  s.End();
  EXPECT_TRUE(s.Begin(3));  // not moved again: no new failure
  s.ScanCharts();
  s.End();
  EXPECT_EQ(p.log, (std::vector<std::string>{"control", "advance 0.010000", "control", "advance 0.020000"}));
  EXPECT_EQ(a.state().scan, 2);
}

TEST(Stepper, ARebasedStepperDoesNotMoveTheProcessToItsOwnScan) {
  Recorder p;
  Stepper s(0.01, &p, 0);
  s.Rebase(500);
  EXPECT_DOUBLE_EQ(s.now(), 5.0);
  EXPECT_TRUE(s.Begin(500));
  EXPECT_TRUE(p.log.empty());
  EXPECT_TRUE(s.Begin(501));
  EXPECT_EQ(p.log, std::vector<std::string>{"advance 5.010000"});
}

}  // namespace
}  // namespace gradeflow::live

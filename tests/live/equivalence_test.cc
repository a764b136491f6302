// One live core: the same chart and the same commands, driven through the headless runner
// (`gradeflow run`) and through the live host (`gradeflow serve`) on simulated time, give the
// same events and the same tag values, scan by scan.

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "charts/xml.h"
#include "cli/headless.h"
#include "engine/json.h"
#include "host/host.h"
#include "host/plant_setup.h"
#include "live/stepper.h"

namespace gradeflow {
namespace {

using Json = nlohmann::json;

const std::string kLibrary = std::string(GRADEFLOW_SOURCE_DIR) + "/library/quadtank";
constexpr double kPeriod = 0.01;

struct Trace {
  std::vector<Json> events;                 ///< as EventToJson writes them
  std::vector<double> t;                    ///< one sample per base scan
  std::vector<std::vector<double>> values;  ///< [sample][tag]
  std::vector<std::string> tags;
  std::int64_t scans{0};
  int exit_code{0};
  int alarm_states{0};  ///< the live host's alarm-list events
  int forecasts{0};     ///< the live host's forecast events (made on a thread: 0 or 1)
  std::vector<host::Outcome> replies;  ///< the live host's answers to the script's commands, in order
};

/// The command script as engine commands (the headless runner's form).
std::vector<engine::Command> Script(const std::vector<std::string>& lines) {
  std::vector<engine::Command> out;
  std::vector<std::string> errors;
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  EXPECT_TRUE(cli::ParseScript(text, "script", &out, &errors)) << (errors.empty() ? "" : errors[0]);
  return out;
}

std::string ChartFile(const std::string& dir, const std::string& id) { return dir + "/" + id + ".xml"; }

Trace Headless(const std::string& dir, const std::string& id, const std::string& grade, charts::Mode mode,
               const std::vector<engine::Command>& script, std::optional<double> until) {
  Trace tr;
  tags::TagTable table;
  host::PlantSetup plant;
  host::PlantArgs args;
  args.plant = "quadtank";
  args.grade = grade;
  std::vector<std::string> errors;
  EXPECT_TRUE(host::BuildPlant(args, true, &table, &plant, &errors)) << (errors.empty() ? "" : errors[0]);
  charts::TagCatalog catalog = table.Catalog();
  charts::ChartBuilder::Options opt;
  opt.catalog = &catalog;
  std::vector<charts::Problem> problems;
  auto chart = charts::LoadChartFile(ChartFile(dir, id), opt, &problems);
  EXPECT_NE(chart, nullptr) << id;
  if (!chart) return tr;
  engine::Instance::Options io;
  io.name = "chart:r1";
  engine::Instance in(chart, &table, io);
  cli::HeadlessOptions ho;
  ho.period = kPeriod;
  ho.mode = mode;
  ho.until = until;
  ho.limit = 2000;
  ho.script = script;
  ho.trend_every = kPeriod;
  live::SimulatedProcess process(plant.sim.get());
  cli::HeadlessSinks sinks;
  sinks.process = &process;
  sinks.event = [&](const engine::Instance& i, const engine::Event& e) {
    tr.events.push_back(Json(engine::EventToJson(i, e)));
  };
  double last = -1;
  sinks.trend = [&](double t, const tags::TagTable& tt) {
    if (t == last) return;  // the closing sample repeats the last scan's
    last = t;
    tr.t.push_back(t);
    std::vector<double> row(tt.size());
    for (std::size_t i = 0; i < tt.size(); ++i) row[i] = tt.value(i);
    tr.values.push_back(std::move(row));
  };
  for (std::size_t i = 0; i < table.size(); ++i) tr.tags.push_back(table.info(i).name);
  const auto res = cli::RunHeadless(&in, ho, sinks);
  tr.scans = res.base_scans;
  tr.exit_code = res.exit_code;
  return tr;
}

/// The same through the live host: the run is started by a request before scan 0, each
/// script command is submitted before the scan of its time, `scans` base scans in all.
Trace Live(const std::string& dir, const std::string& id, const std::string& grade, charts::Mode mode,
           const std::vector<engine::Command>& script, std::int64_t scans) {
  Trace tr;
  host::HostOptions ho;
  ho.plant.plant = "quadtank";
  ho.plant.grade = grade;
  ho.period = kPeriod;
  ho.trend_every = kPeriod;
  ho.trend_capacity = static_cast<std::size_t>(scans) + 10;
  ho.event_capacity = 1000000;
  std::vector<std::string> errors;
  auto h = host::Host::Create(ho, &errors);
  EXPECT_NE(h, nullptr) << (errors.empty() ? "" : errors[0]);
  if (!h) return tr;
  std::vector<std::string> warnings;
  h->SetLibrary(host::LibrarySource::Load(dir, {}, h->Catalog(), &warnings));
  auto submit = [&](host::Request r) {
    r.done = [&tr](host::Reply reply) { tr.replies.push_back(reply.outcome); };
    EXPECT_TRUE(h->Submit(std::move(r)));
  };
  host::Request start;
  start.op = host::Request::Op::kStartRun;
  start.chart = id;
  start.mode = mode;
  std::optional<host::Outcome> start_status;
  start.done = [&start_status](host::Reply r) { start_status = r.outcome; };
  EXPECT_TRUE(h->Submit(std::move(start)));
  std::size_t next = 0;
  for (std::int64_t k = 0; k < scans; ++k) {
    const double t = static_cast<double>(k) * kPeriod;
    while (next < script.size() && *script[next].at <= t + kPeriod / 2) {
      host::Request r;
      r.op = host::Request::Op::kCommand;
      r.run = "r1";
      r.command = script[next++];
      submit(std::move(r));
    }
    h->RunScans(1);
    if (k == 0) {
      EXPECT_EQ(start_status, host::Outcome::kCreated) << id;
    }
  }
  EXPECT_EQ(tr.replies.size(), next) << "every command is answered";
  std::uint64_t last = 0;
  for (const auto& e : h->EventsSince(0, 10000000, "r1", &last)) {
    Json j(e);
    const std::string type = j.value("type", "");
    // The host's own records: of the request, of its forecast (host/forecast.h) and of its
    // alarm list (ISA-18.2 states), which the headless runner does not keep. Counted, not
    // compared.
    if (type == "run-created") continue;
    if (type == "forecast") {
      ++tr.forecasts;
      continue;
    }
    if (type == "alarm-state") {
      ++tr.alarm_states;
      continue;
    }
    j.erase("seq");
    j.erase("run");
    tr.events.push_back(std::move(j));
  }
  const host::TrendWindow trend = h->Trend(0, 1e9);
  tr.t = trend.t;
  for (const auto& info : h->tag_info()) tr.tags.push_back(info.name);
  EXPECT_EQ(trend.series.size(), tr.tags.size());
  tr.values.assign(tr.t.size(), std::vector<double>(tr.tags.size()));
  for (std::size_t c = 0; c < tr.tags.size() && c < trend.series.size(); ++c) {
    const auto& col = trend.series[c];
    for (std::size_t i = 0; i < tr.t.size(); ++i) tr.values[i][c] = col[i];
  }
  tr.scans = scans;
  return tr;
}

void ExpectSame(const Trace& a, const Trace& b) {
  ASSERT_EQ(a.tags, b.tags);
  ASSERT_EQ(a.t.size(), b.t.size()) << "trend samples";
  for (std::size_t i = 0; i < a.t.size(); ++i) {
    ASSERT_DOUBLE_EQ(a.t[i], b.t[i]) << "sample " << i;
    for (std::size_t c = 0; c < a.tags.size(); ++c)
      ASSERT_EQ(a.values[i][c], b.values[i][c]) << a.tags[c] << " at t = " << a.t[i] << " (scan " << i << ")";
  }
  auto all = [](const std::vector<Json>& v) {
    std::string s;
    for (const auto& e : v) s += e.dump() + "\n";
    return s;
  };
  ASSERT_EQ(a.events.size(), b.events.size()) << "headless:\n" << all(a.events) << "live:\n" << all(b.events);
  // Every command was answered; a refused one (in conflict with the state) is the one the
  // log records as refused.
  std::size_t refusals = 0, refused = 0;
  for (const auto& e : a.events) refusals += e.value("type", "") == "refusal";
  for (host::Outcome outcome : b.replies) {
    EXPECT_TRUE(outcome == host::Outcome::kDone || outcome == host::Outcome::kConflict)
        << static_cast<int>(outcome);
    refused += outcome == host::Outcome::kConflict;
  }
  EXPECT_EQ(refused, refusals);
  for (std::size_t i = 0; i < a.events.size(); ++i)
    ASSERT_EQ(a.events[i], b.events[i]) << "event " << i;
}

std::string From(const std::string& id) { return id.substr(0, id.find('-')); }

/// Runs both ways and compares; returns the headless trace (with the live one's count of
/// alarm-list events).
Trace Both(const std::string& dir, const std::string& id, charts::Mode mode, const std::vector<engine::Command>& script,
           std::optional<double> until = std::nullopt) {
  Trace h = Headless(dir, id, From(id), mode, script, until);
  EXPECT_GT(h.scans, 100) << id;
  const Trace l = Live(dir, id, From(id), mode, script, h.scans);
  SCOPED_TRACE(id + " in " + charts::ModeName(mode));
  ExpectSame(h, l);
  h.alarm_states = l.alarm_states;
  return h;
}

bool Has(const Trace& t, const std::string& type) {
  for (const auto& e : t.events)
    if (e.value("type", "") == type) return true;
  return false;
}

TEST(OneCore, EveryLibraryChartInAutomatic) {
  for (const char* id : {"A-B", "A-C", "B-A", "B-C", "C-A", "C-B"}) {
    const Trace t = Both(kLibrary, id, charts::Mode::kAuto, {});
    EXPECT_EQ(t.exit_code, cli::kExitOk) << id;
    EXPECT_TRUE(Has(t, "firing")) << id;
  }
}

/// Semi-automatic: each request acknowledged 1.5 s after it is made (the times read from a
/// first headless run); a hold and a resume; an operator's takeover of a setpoint the chart
/// drives; an acknowledgement that is refused (no such request).
TEST(OneCore, SemiAutomaticWithHoldsTakeoverAndRefusals) {
  const Trace first = Both(kLibrary, "A-B", charts::Mode::kSemi, {}, 400.0);
  std::vector<std::string> lines = {
      R"({"t": 40, "cmd": "hold"})",
      R"({"t": 55.5, "cmd": "resume"})",
      R"({"t": 90, "cmd": "set", "tag": "LC1.sp", "value": 9.5, "takeover": true})",
      R"({"t": 91, "cmd": "acknowledge", "request": 999})",
  };
  int requests = 0;
  for (const auto& e : first.events)
    if (e["type"] == "request") {
      ++requests;
      lines.push_back(R"({"t": )" + std::to_string(e["t"].get<double>() + 1.5 + (e["t"].get<double>() > 40 ? 15.5 : 0)) +
                      R"(, "cmd": "acknowledge", "request": )" + std::to_string(e["request"].get<int>()) + "}");
    }
  ASSERT_GT(requests, 0);
  const Trace t = Both(kLibrary, "A-B", charts::Mode::kSemi, Script(lines), 800.0);
  EXPECT_TRUE(Has(t, "acknowledgement"));
  EXPECT_TRUE(Has(t, "takeover"));
  EXPECT_TRUE(Has(t, "refusal"));
}

/// Manual: the operator fires the transitions an automatic run fired, at the same times.
TEST(OneCore, ManualFiringsFromAnAutomaticRun) {
  const Trace automatic = Both(kLibrary, "B-C", charts::Mode::kAuto, {});
  std::vector<std::string> lines;
  for (const auto& e : automatic.events)
    if (e["type"] == "firing")
      lines.push_back(R"({"t": )" + std::to_string(e["t"].get<double>()) + R"(, "cmd": "fire", "transition": ")" +
                      e["transition"].get<std::string>() + "\"}");
  ASSERT_FALSE(lines.empty());
  const Trace t = Both(kLibrary, "B-C", charts::Mode::kManual, Script(lines), automatic.t.back() + 5);
  EXPECT_TRUE(Has(t, "firing"));
}

/// A supervision alarm (a step active longer than its limit), acknowledged by the operator.
TEST(OneCore, SupervisionAlarmAndItsAcknowledgement) {
  const auto dir = std::filesystem::temp_directory_path() / ("gradeflow-live-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "A-A.xml") << R"(<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="supervision">
  <metadata><grades from="A" to="A"/><parameterization>none</parameterization><cost>0</cost></metadata>
  <step id="Wait" initial="true" max-time="0.5"/>
  <transition id="up" from="Wait" to="Done" condition="x1 &gt; 100"/>
  <step id="Done"/>
</chart>
)";
  const Trace t = Both(dir.string(), "A-A", charts::Mode::kAuto,
                       Script({R"({"t": 1, "cmd": "acknowledge", "alarm": 1})",
                               R"({"t": 1.5, "cmd": "stop"})"}),
                       2.0);
  EXPECT_TRUE(Has(t, "alarm"));
  EXPECT_TRUE(Has(t, "alarm-acknowledgement"));
  EXPECT_EQ(t.alarm_states, 2);  // the host's alarm list: raised, then acknowledged
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gradeflow

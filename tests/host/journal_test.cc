// The recovery journal's parts alone (host/journal.h, host/journal_writer.h): the document
// written and read back, what it refuses and how it names it, and the writer's order of
// answers. The host's use of them (restore after a restart) is tested in tests/recovery/.

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <future>
#include <mutex>
#include <memory>
#include <string>
#include <vector>

#include "host/journal.h"
#include "host/journal_writer.h"
#include "host/plant_setup.h"

namespace gradeflow::host {
namespace {

using Json = nlohmann::ordered_json;

struct Quadtank {
  tags::TagTable table;
  PlantSetup setup;
  Quadtank() {
    PlantArgs args;
    args.plant = "quadtank";
    args.grade = "A";
    std::vector<std::string> errors;
    EXPECT_TRUE(BuildPlant(args, true, &table, &setup, &errors)) << (errors.empty() ? "" : errors[0]);
  }
  JournalPlant Plant() const {
    return {setup.nominal->name(), setup.nominal->config(), setup.dcs.name, setup.grade.name, ""};
  }
  std::vector<std::string> Columns() const {
    std::vector<std::string> c;
    for (std::size_t i = 0; i < table.size(); ++i) c.push_back(table.info(i).name);
    return c;
  }
};

Journal Sample(const Quadtank& q) {
  Journal j;
  j.saved = 1.7e9 + 0.25;
  j.plant = q.Plant();
  j.period = 0.01;
  j.scan = 1234;
  j.time = 12.34;
  j.sim = q.setup.sim->Save();
  JournalRun r;
  r.id = "r3";
  r.chart_id = "A-B";
  r.chart_hash = std::string(64, 'a');
  r.mode = "semi";
  r.user = "op1";
  r.from = "A";
  r.to = "B";
  r.owner = "chart:r3";
  r.started = 2.5;
  r.started_wall = 1.7e9;
  r.predicted = std::make_shared<const std::vector<PredictedTable>>(
      std::vector<PredictedTable>{{"LC1.sp", "Ramp1", {{2.5, 7.0}, {47.5, 8.25}}}});
  r.state.run_state = engine::RunState::kRunning;
  r.state.mode = charts::Mode::kSemi;
  r.state.scan = 980;
  r.state.clock = 12.34;
  r.state.chart_time = 9.84;
  r.change_started = 4.75;
  r.held = 1.5;
  r.waited = 2.25;
  j.runs.push_back(r);
  Alarm a;
  a.id = 7;
  a.key = "deviation:x1";
  a.kind = "deviation";
  a.source = "x1";
  a.priority = "high";
  a.message = "x1 is 1.20 from the predicted 9.00";
  a.run = "r3";
  a.acked = true;
  a.shelved = true;
  a.shelved_until = 3612.34;
  a.raised = 10.0;
  a.cleared = 11.5;
  j.alarms.push_back(a);
  j.next_alarm = 8;
  j.event_seq = 4242;
  j.next_run = 4;
  return j;
}

std::string Refusal(const Json& doc, const Quadtank& q, double period = 0.01) {
  try {
    JournalFromJson(doc, q.Plant(), period, q.setup.sim.get());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Journal, WhatIsWrittenReadsBackTheSame) {
  Quadtank q;
  const Journal j = Sample(q);
  const Json doc = JournalToJson(j, q.setup.sim.get(), q.Columns());
  EXPECT_EQ(doc["format"], kJournalFormat);
  EXPECT_EQ(doc["runs"][0]["claims"].size(), 0u) << "no tag is claimed in the saved table";
  EXPECT_EQ(doc["runs"][0]["trend_columns"].size(), q.table.size());
  const Journal back = JournalFromJson(doc, q.Plant(), 0.01, q.setup.sim.get());
  EXPECT_EQ(back.saved, j.saved);
  EXPECT_EQ(back.scan, j.scan);
  EXPECT_EQ(back.time, j.time);
  EXPECT_EQ(back.plant.start_grade, "A");
  ASSERT_EQ(back.runs.size(), 1u);
  const JournalRun& r = back.runs[0];
  EXPECT_EQ(r.id, "r3");
  EXPECT_EQ(r.chart_hash, j.runs[0].chart_hash);
  EXPECT_EQ(r.mode, "semi");
  EXPECT_EQ(r.owner, "chart:r3");
  EXPECT_EQ(r.started, 2.5);
  EXPECT_EQ(r.change_started, std::optional<double>(4.75));
  EXPECT_EQ(r.held, 1.5);
  EXPECT_EQ(r.waited, 2.25);
  ASSERT_TRUE(r.predicted);
  EXPECT_EQ(*r.predicted, *j.runs[0].predicted);
  EXPECT_EQ(r.state.run_state, engine::RunState::kRunning);
  EXPECT_EQ(r.state.mode, charts::Mode::kSemi);
  EXPECT_EQ(r.state.scan, 980);
  ASSERT_EQ(back.alarms.size(), 1u);
  EXPECT_EQ(back.alarms[0].key, "deviation:x1");
  EXPECT_TRUE(back.alarms[0].shelved);
  ASSERT_TRUE(back.alarms[0].cleared.has_value());
  EXPECT_EQ(*back.alarms[0].cleared, 11.5);
  EXPECT_EQ(back.next_alarm, 8);
  EXPECT_EQ(back.event_seq, 4242u);
  EXPECT_EQ(back.next_run, 4);
  EXPECT_EQ(JournalToJson(back, q.setup.sim.get(), q.Columns()), doc) << "a second round trip changes nothing";
}

// A journal without the run's time accounting (written before it was kept) reads as none.
TEST(Journal, ARunWithoutTimeAccountingReadsAsNone) {
  Quadtank q;
  Json doc = JournalToJson(Sample(q), q.setup.sim.get(), q.Columns());
  for (const char* k : {"change_started", "held", "waited"}) doc["runs"][0].erase(k);
  const Journal back = JournalFromJson(doc, q.Plant(), 0.01, q.setup.sim.get());
  ASSERT_EQ(back.runs.size(), 1u);
  EXPECT_FALSE(back.runs[0].change_started.has_value());
  EXPECT_EQ(back.runs[0].held, 0.0);
  EXPECT_EQ(back.runs[0].waited, 0.0);
  doc["runs"][0]["held"] = "long";
  EXPECT_NE(Refusal(doc, q).find("held"), std::string::npos) << Refusal(doc, q);
}

TEST(Journal, AJournalOfAnotherServerIsRefusedSayingWhatDiffers) {
  Quadtank q;
  const Json doc = JournalToJson(Sample(q), q.setup.sim.get(), q.Columns());
  Json other = doc;
  other["plant"]["config"] = "thesis-ch4";
  EXPECT_EQ(Refusal(other, q), "it was saved for config 'thesis-ch4', this server runs config '" +
                                   q.Plant().config + "'");
  other = doc;
  other["plant"]["plant"] = "helicopter";
  other["simulator"] = Json::object();  // another plant's state is not read at all
  EXPECT_EQ(Refusal(other, q), "it was saved for plant 'helicopter', this server runs plant 'quadtank'");
  EXPECT_EQ(Refusal(doc, q, 0.02), "it was saved with a base scan period of 0.01 s, this server scans every 0.02 s");
  other = doc;
  other["version"] = 2;
  EXPECT_EQ(Refusal(other, q), "version 2 (this program reads 1)");
  EXPECT_EQ(Refusal(Json::array(), q), "it is not a gradeflow recovery journal");
}

TEST(Journal, WithFieldIOTheTagsOwnersAreKeptNotThePlantAndOnlyTheSameDeviceReadsIt) {
  Quadtank q;
  Journal j = Sample(q);
  j.sim = {};
  j.plant.device = "modbus 127.0.0.1:1502";
  j.field_tags = {{"LC1.sp", 8.25, 0, tags::Quality::kGood, "chart:r3", "chart:r3"},
                  {"x1", 0, 0, tags::Quality::kGood, "", ""}};
  const Json doc = JournalToJson(j, nullptr, q.Columns());
  EXPECT_FALSE(doc.contains("simulator"));
  EXPECT_EQ(doc["plant"]["device"], "modbus 127.0.0.1:1502");
  EXPECT_EQ(doc["field"]["tags"].size(), 2u);
  EXPECT_EQ(doc["runs"][0]["claims"], Json::array({"LC1.sp"}));
  JournalPlant server = j.plant;
  const Journal back = JournalFromJson(doc, server, 0.01, nullptr);
  ASSERT_EQ(back.field_tags.size(), 2u);
  EXPECT_EQ(back.field_tags[0].name, "LC1.sp");
  EXPECT_EQ(back.field_tags[0].claimant, "chart:r3");
  EXPECT_EQ(back.field_tags[0].writer, "chart:r3");
  EXPECT_EQ(back.field_tags[0].value, 8.25);
  EXPECT_EQ(back.field_tags[1].claimant, "");
  ASSERT_EQ(back.runs.size(), 1u);
  EXPECT_EQ(JournalToJson(back, nullptr, q.Columns()), doc) << "a second round trip changes nothing";

  auto refusal = [&](const Json& d, const JournalPlant& p, const plants::Simulator* sim) {
    try {
      JournalFromJson(d, p, 0.01, sim);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  server.device = "modbus 10.0.0.5:502";
  EXPECT_EQ(refusal(doc, server, nullptr),
            "it was saved by a server on the device modbus 127.0.0.1:1502, this server runs on the device "
            "modbus 10.0.0.5:502");
  EXPECT_EQ(refusal(doc, q.Plant(), q.setup.sim.get()),
            "it was saved by a server on the device modbus 127.0.0.1:1502, this server simulates the plant");
  const Json simulated = JournalToJson(Sample(q), q.setup.sim.get(), q.Columns());
  server.device = "modbus 127.0.0.1:1502";
  EXPECT_EQ(refusal(simulated, server, nullptr),
            "it was saved by a server simulating the plant, this server runs on the device modbus 127.0.0.1:1502");
  Json broken = doc;
  broken["field"]["tags"][1].erase("owner");
  EXPECT_EQ(refusal(broken, server, nullptr), "journal: journal.field.tags[1].owner: missing");
}

TEST(Journal, AMalformedFieldIsNamed) {
  Quadtank q;
  const Json doc = JournalToJson(Sample(q), q.setup.sim.get(), q.Columns());
  struct Case {
    std::function<void(Json&)> change;
    std::string says;
  };
  const std::vector<Case> cases = {
      {[](Json& j) { j["runs"][0].erase("chart_hash"); }, "journal: journal.runs[0].chart_hash: missing"},
      {[](Json& j) { j["runs"][0]["predicted"][0]["points"][1] = "later"; },
       "journal: journal.runs[0].predicted[0].points[1]: is not a [time, value] pair of numbers"},
      {[](Json& j) { j["runs"][0].erase("state"); }, "journal: journal.runs[0].state: missing"},
      {[](Json& j) { j["runs"] = Json::object(); }, "journal.runs: is not an array"},
      {[](Json& j) { j["alarms"][0]["acknowledged"] = "yes"; },
       "journal: journal.alarms[0].acknowledged: is not true or false"},
      {[](Json& j) { j["next_run"] = 0; }, "journal: negative counters"},
      {[](Json& j) { j["time"] = -3.0; }, "journal.time: -3 is not a plant time (finite, >= 0)"},
      {[](Json& j) { j["simulator"]["integrator"]["x"]["x1"] = 1e9; },
       "journal.simulator.integrator.x.x1: 1e+09 cm is outside the plant's bounds"},
  };
  for (const auto& c : cases) {
    Json j = doc;
    c.change(j);
    const std::string why = Refusal(j, q);
    EXPECT_EQ(why.rfind(c.says, 0), 0u) << "got: " << why << "\nwanted: " << c.says;
  }
}

TEST(JournalWriter, AnswersFollowTheirJournalInOrderAndANewerCaptureReplacesAnUntakenOne) {
  std::vector<std::string> log;  // the writer's thread only, until Stop()
  JournalWriter w([&log](const JournalWriter::Capture& c) {
    log.push_back(c.clear ? "clear" : "journal@" + std::to_string(c.journal.scan));
  });
  auto answer = [&log](const std::string& name) {
    return JournalWriter::Answer{[&log, name](Reply) { log.push_back(name); }, Reply{}};
  };
  // Handed before the thread runs: the second replaces the first, whose answers go first.
  auto c1 = std::make_unique<JournalWriter::Capture>();
  c1->journal.scan = 1;
  c1->answers.push_back(answer("a1"));
  w.Hand(std::move(c1));
  std::vector<JournalWriter::Answer> later{answer("a2")};
  w.AnswerAfterPending(&later);
  EXPECT_TRUE(later.empty()) << "taken to wait for the pending journal";
  auto c3 = std::make_unique<JournalWriter::Capture>();
  c3->journal.scan = 3;
  c3->answers.push_back(answer("a3"));
  w.Hand(std::move(c3));
  w.Start();
  w.Stop();
  EXPECT_EQ(log, (std::vector<std::string>{"journal@3", "a1", "a2", "a3"}));
  // Nothing pending: answered at once, on the calling thread.
  log.clear();
  std::vector<JournalWriter::Answer> now{answer("b1"), answer("b2")};
  w.AnswerAfterPending(&now);
  EXPECT_EQ(log, (std::vector<std::string>{"b1", "b2"}));
}

TEST(JournalWriter, AnswersOfLaterScansWaitForTheJournalBeingWritten) {
  std::promise<void> entered, release;
  std::shared_future<void> go = release.get_future().share();
  std::mutex m;
  std::vector<std::string> log;
  auto note = [&](const std::string& s) {
    std::lock_guard<std::mutex> lock(m);
    log.push_back(s);
  };
  JournalWriter w([&](const JournalWriter::Capture&) {
    entered.set_value();
    go.wait();
    note("written");
  });
  w.Start();
  auto c = std::make_unique<JournalWriter::Capture>();
  c->answers.push_back({[&](Reply) { note("covered"); }, Reply{}});
  w.Hand(std::move(c));
  entered.get_future().wait();  // the writer holds the capture and is writing it
  std::vector<JournalWriter::Answer> later{{[&](Reply) { note("later"); }, Reply{}}};
  w.AnswerAfterPending(&later);
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_TRUE(log.empty()) << "nothing is answered before its journal is written";
  }
  release.set_value();
  w.Stop();
  EXPECT_EQ(log, (std::vector<std::string>{"written", "covered", "later"}));
}

}  // namespace
}  // namespace gradeflow::host

// Recovery of the live host from the store's journal (host/host.h Recover, host/journal.h): a
// run restored after a restart is held with the same marking, timers, pending requests, mode
// and plant state, its events continue without a gap, and the operator resumes it to the end;
// a journal that does not fit is refused (or discarded, with an audit entry); charts start only
// when approved. Real host: engine, DCS, CVODES plant, SQLite store, recorder thread.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <thread>

#include <sqlite3.h>

#include "engine/json.h"
#include "host/host.h"
#include "store/recorder.h"
#include "store/store.h"

namespace gradeflow::host {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("gradeflow-recovery-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct Records {
  std::unique_ptr<store::Store> store;
  std::unique_ptr<store::Recorder> recorder;
  explicit Records(const fs::path& dir) {
    store::StoreOptions so;
    so.path = (dir / "records.db").string();
    so.key_file = (dir / "records.db.key").string();
    std::string error;
    store = store::Store::Open(so, &error);
    EXPECT_NE(store, nullptr) << error;
    recorder = std::make_unique<store::Recorder>(store.get());
  }
  void Approve(const LibrarySource& lib) {
    for (const auto& c : lib.charts()) {
      store::Approval a;
      a.chart_hash = c.hash;
      a.chart_id = c.id;
      a.user = "eng";
      a.time = store::WallNow();
      a.meaning = "approved for operation";
      std::string error;
      ASSERT_TRUE(store->Approve(a, &error)) << error;
    }
  }
};

/// A host of `plant` in configuration `config` ("" its default) starting at `grade`, with the
/// charts of `library` that fit it.
std::unique_ptr<Host> MakeHostOf(Records& rec, const std::string& plant, const std::string& config,
                                 const std::string& grade, const std::string& library,
                                 double period = 0.01, const std::string& dcs = "") {
  HostOptions ho;
  ho.plant.plant = plant;
  ho.plant.config = config;
  ho.plant.dcs = dcs;
  ho.plant.grade = grade;
  ho.period = period;
  ho.speed = 50;
  ho.store = rec.store.get();
  ho.recorder = rec.recorder.get();
  std::vector<std::string> errors;
  auto h = Host::Create(ho, &errors);
  EXPECT_NE(h, nullptr) << (errors.empty() ? "" : errors.front());
  if (!h) return h;
  std::vector<std::string> warnings;
  h->SetLibrary(LibrarySource::Load(library, {}, h->Catalog(), &warnings));
  return h;
}

/// The quadruple tank in its default configuration at grade A, with the six charts of `library`.
std::unique_ptr<Host> MakeHost(Records& rec, const std::string& library) {
  auto h = MakeHostOf(rec, "quadtank", "", "A", library);
  if (h) {
    EXPECT_EQ(h->library().charts().size(), 6u);
  }
  return h;
}

/// Recovery with --discard-journal: it succeeds, the journal is gone and the discard is audited
/// once. @returns that audit entry (empty when there is not exactly one).
store::AuditEntry RecoverDiscarding(Host& h, Records& rec) {
  const RecoveryReport rep = h.Recover(true);
  EXPECT_TRUE(rep.ok);
  EXPECT_TRUE(rep.discarded);
  std::string error;
  EXPECT_FALSE(rec.store->LoadJournal(&error).has_value());
  store::AuditQuery q;
  q.action = "journal.discard";
  const auto audit = rec.store->Audit(q, &error);
  EXPECT_EQ(audit.size(), 1u) << error;
  return audit.size() == 1 ? audit[0] : store::AuditEntry();
}

Reply Call(Host& h, Request r) {
  auto p = std::make_shared<std::promise<Reply>>();
  auto f = p->get_future();
  r.done = [p](Reply reply) { p->set_value(std::move(reply)); };
  EXPECT_TRUE(h.Submit(std::move(r)));
  EXPECT_EQ(f.wait_for(20s), std::future_status::ready);
  return f.get();
}

Reply Start(Host& h, const std::string& chart) {
  Request r;
  r.op = Request::Op::kStartRun;
  r.chart = chart;
  r.mode = charts::Mode::kSemi;
  r.user = "op1";
  return Call(h, std::move(r));
}

Reply Command(Host& h, const std::string& run, engine::CommandKind kind,
              std::optional<std::int64_t> request = std::nullopt) {
  Request r;
  r.op = Request::Op::kCommand;
  r.run = run;
  r.command.kind = kind;
  r.command.request = request;
  r.command.user = "op1";
  r.user = "op1";
  return Call(h, std::move(r));
}

/// The run's instance view as JSON (engine/json.h), with its start time; null when none.
Json RunOf(const Host& h, const std::string& id) {
  const auto snap = h.snapshot();  // held: the loop thread may publish a newer one meanwhile
  for (const auto& r : snap->runs)
    if (r->id == id) {
      Json j = engine::ViewToJson(r->instance);
      j["started"] = r->started;
      return j;
    }
  return Json();
}

bool WaitFor(const std::function<bool()>& pred, std::chrono::seconds limit = 30s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return pred();
}

std::vector<std::string> ActiveIds(const Json& run) {
  std::vector<std::string> ids;
  for (const auto& a : run["active_steps"]) ids.push_back(a["id"].get<std::string>());
  return ids;
}

bool HasActive(const Json& run, const std::string& id) {
  for (const auto& a : run["active_steps"])
    if (a["id"] == id) return true;
  return false;
}

/// Starts A-B semi-automatically, acknowledges the start, and stops the host once the change
/// (macro step "Change") waits for its next acknowledgement. @returns the run as the host left it.
Json RunUntilTheSecondRequest(Host& h) {
  Reply r = Start(h, "A-B");
  EXPECT_EQ(r.outcome, host::Outcome::kCreated) << r.refusal.error;
  EXPECT_TRUE(WaitFor([&] { return !RunOf(h, "r1")["requests"].empty(); }));
  const Json first = RunOf(h, "r1")["requests"][0];
  EXPECT_EQ(first["transition"], "Start");
  r = Command(h, "r1", engine::CommandKind::kAcknowledge, first["request"].get<std::int64_t>());
  EXPECT_EQ(r.outcome, host::Outcome::kDone) << r.refusal.error;
  EXPECT_TRUE(WaitFor([&] {
    const Json run = RunOf(h, "r1");
    return HasActive(run, "Change") && !run["requests"].empty() &&
           run["requests"][0]["request"] != first["request"];
  })) << RunOf(h, "r1").dump();
  h.Stop();
  return RunOf(h, "r1");
}

/// With the library approved, runs A-B up to its second request and stops the host, so that
/// the store holds the run unfinished in its journal.
void LeaveAJournaledRun(Records& rec) {
  auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
  rec.Approve(h->library());
  h->Start();
  RunUntilTheSecondRequest(*h);
  ASSERT_TRUE(rec.recorder->Flush());
}

TEST(HostRecovery, AChartStartsOnlyWithAnApprovalInForce) {
  const fs::path dir = TempDir("approval");
  Records rec(dir);
  auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
  h->Start();
  const std::string hash = h->library().Find("A-B")->hash;
  ASSERT_EQ(hash.size(), 64u);
  Reply r = Start(*h, "A-B");
  EXPECT_EQ(r.outcome, host::Outcome::kForbidden) << r.refusal.error;
  const std::string e = r.refusal.error;
  EXPECT_NE(e.find("chart 'A-B' (sha256 " + hash.substr(0, 12)), std::string::npos) << e;
  EXPECT_NE(e.find("is not approved; an engineer approves it with `gradeflow approve`"),
            std::string::npos) << e;
  EXPECT_TRUE(h->snapshot()->runs.empty()) << "a refused start creates no run";
  rec.Approve(h->library());
  r = Start(*h, "A-B");
  EXPECT_EQ(r.outcome, host::Outcome::kCreated) << r.refusal.error;
  std::string error;
  ASSERT_TRUE(rec.store->Revoke(hash, "eng", &error)) << error;
  r = Command(*h, "r1", engine::CommandKind::kAbort);
  EXPECT_EQ(r.outcome, host::Outcome::kDone);
  r = Start(*h, "A-B");
  EXPECT_EQ(r.outcome, host::Outcome::kForbidden) << "a revoked approval is not in force: " << r.refusal.error;
  h->Stop();
  fs::remove_all(dir);
}

TEST(HostRecovery, ARestoredRunIsHeldWhereItWasAndCompletesAfterResume) {
  const fs::path dir = TempDir("restore");
  Records rec(dir);
  Json before;
  std::vector<Json> events_before;
  std::vector<double> levels_before;
  {
    auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
    rec.Approve(h->library());
    EXPECT_TRUE(h->Recover(false).ok);
    h->Start();
    before = RunUntilTheSecondRequest(*h);
    std::uint64_t last = 0;
    events_before = h->EventsSince(0, 100000, "r1", &last);
    for (const char* x : {"x1", "x2", "x3", "x4"})
      levels_before.push_back(h->snapshot()->tags[*h->FindTag(x)].value);
    ASSERT_TRUE(rec.recorder->Flush());
  }
  ASSERT_EQ(before["run_state"], "running");
  std::string error;
  ASSERT_TRUE(rec.store->LoadJournal(&error).has_value()) << "an unfinished run leaves a journal";

  auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
  const RecoveryReport rep = h->Recover(false);
  ASSERT_TRUE(rep.ok) << (rep.messages.empty() ? "" : rep.messages.front());
  EXPECT_TRUE(rep.restored);
  h->Start();
  const Json after = RunOf(*h, "r1");
  EXPECT_EQ(after["run_state"], "held");
  EXPECT_EQ(after["mode"], "semi");
  EXPECT_EQ(ActiveIds(after), ActiveIds(before));
  EXPECT_EQ(after["requests"], before["requests"]);
  EXPECT_EQ(after["chart_time"], before["chart_time"]) << "the chart's time stands while held";
  EXPECT_EQ(after["started"], before["started"]);
  EXPECT_GE(after["time"].get<double>(), before["time"].get<double>());
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string x = "x" + std::to_string(i + 1);
    EXPECT_NEAR(h->snapshot()->tags[*h->FindTag(x)].value, levels_before[i], 0.05) << x;
  }
  // The events: those before, unchanged, then the restoration and the hold, numbered on.
  std::uint64_t last = 0;
  const auto events = h->EventsSince(0, 100000, "r1", &last);
  ASSERT_GT(events.size(), events_before.size());
  for (std::size_t i = 0; i < events_before.size(); ++i) EXPECT_EQ(events[i], events_before[i]);
  const Json& restored = events[events_before.size()];
  EXPECT_EQ(restored["type"], "restored");
  EXPECT_EQ(restored["seq"].get<std::uint64_t>(),
            events_before.back()["seq"].get<std::uint64_t>() + 1)
      << "no event lost between the journal and the restart";
  EXPECT_NE(restored["message"].get<std::string>().find("restored after restart"), std::string::npos);
  bool acknowledged = false;
  for (const auto& e : events) acknowledged |= e["type"] == "acknowledgement";
  EXPECT_TRUE(acknowledged) << "the acknowledgement before the restart is in the run's events";
  EXPECT_FALSE(h->Trend(0, 1e9).t.empty());

  // The operator resumes; the change runs to its end, acknowledged step by step.
  Reply r = Command(*h, "r1", engine::CommandKind::kResume);
  ASSERT_EQ(r.outcome, host::Outcome::kDone) << r.refusal.error;
  EXPECT_TRUE(WaitFor([&] {
    const Json run = RunOf(*h, "r1");
    if (run["run_state"] == "complete") return true;
    for (const auto& q : run["requests"])
      if (!q["acknowledged"].get<bool>())
        Command(*h, "r1", engine::CommandKind::kAcknowledge, q["request"].get<std::int64_t>());
    return false;
  }, 60s)) << RunOf(*h, "r1").dump();
  EXPECT_EQ(h->snapshot()->current_grade, "B");
  h->Stop();
  ASSERT_TRUE(rec.recorder->Flush());
  EXPECT_FALSE(rec.store->LoadJournal(&error).has_value()) << "no unfinished run, no journal";
  const auto run = rec.store->FindRun("r1", &error);
  ASSERT_TRUE(run.has_value()) << error;
  EXPECT_EQ(run->final_state, "complete");
  EXPECT_EQ(run->chart_hash, h->library().Find("A-B")->hash);
  // Every event of the run is recorded once, in order.
  const auto recorded = rec.store->Events("r1", 0, 100000, &error);
  std::uint64_t n = 0;
  for (const auto& e : h->EventsSince(0, 100000, "r1", &last)) {
    ASSERT_LT(n, recorded.size());
    EXPECT_EQ(static_cast<std::uint64_t>(recorded[n].seq), e["seq"].get<std::uint64_t>());
    EXPECT_EQ(recorded[n].event, e);
    ++n;
  }
  EXPECT_EQ(n, recorded.size());
  std::vector<std::string> cols;
  std::vector<store::TrendRecord> samples;
  ASSERT_TRUE(rec.store->Trend("r1", 0, 1e9, &cols, &samples, &error)) << error;
  EXPECT_EQ(cols.size(), h->tag_info().size());
  EXPECT_GT(samples.size(), 100u);
  fs::remove_all(dir);
}

// The MPC as the DCS (docs/mpc.md "The MPC block"): the block's estimate, warm start and due
// times are journaled with the plant, so that a run restored after a restart holds where it
// was, and after resume the MPC takes the level to its set point and the chart completes.
TEST(HostRecovery, ARunUnderTheMpcIsRestoredWithTheController) {
  const fs::path dir = TempDir("mpc");
  const fs::path lib = dir / "lib";
  fs::create_directories(lib);
  fs::copy_file(GRADEFLOW_SOURCE_DIR "/examples/mpc/quadtank-mpc-step.xml", lib / "quadtank-mpc-step.xml");
  Records rec(dir);
  Json before;
  double sp_before = 0;
  {
    auto h = MakeHostOf(rec, "quadtank", "thesis-ch4", "P0", lib.string(), 0.01, "quadtank-mpc");
    ASSERT_EQ(h->library().charts().size(), 1u);
    rec.Approve(h->library());
    h->Start();
    Request r;
    r.op = Request::Op::kStartRun;
    r.chart = "quadtank-mpc-step";
    r.mode = charts::Mode::kAuto;
    r.user = "op1";
    const Reply started = Call(*h, std::move(r));
    ASSERT_EQ(started.outcome, host::Outcome::kCreated) << started.refusal.error;
    // Into the ramp of the set point, then a hold (an event: the journal is written).
    ASSERT_TRUE(WaitFor([&] { return RunOf(*h, "r1")["chart_time"].get<double>() > 40; }));
    ASSERT_EQ(Command(*h, "r1", engine::CommandKind::kHold).outcome, host::Outcome::kDone);
    ASSERT_TRUE(WaitFor([&] { return RunOf(*h, "r1")["run_state"] == "held"; }));
    before = RunOf(*h, "r1");
    h->Stop();
    sp_before = h->snapshot()->tags[*h->FindTag("MPC.y1_sp")].value;
    ASSERT_TRUE(rec.recorder->Flush());
  }
  ASSERT_EQ(ActiveIds(before), std::vector<std::string>{"Ramp_y1"});
  std::string error;
  const auto journal = rec.store->LoadJournal(&error);
  ASSERT_TRUE(journal.has_value()) << error;
  EXPECT_NE(journal->dump().find("\"blocks\""), std::string::npos) << "the MPC's state is in the journal";

  auto h = MakeHostOf(rec, "quadtank", "thesis-ch4", "P0", lib.string(), 0.01, "quadtank-mpc");
  const RecoveryReport rep = h->Recover(false);
  ASSERT_TRUE(rep.ok) << (rep.messages.empty() ? "" : rep.messages.front());
  EXPECT_TRUE(rep.restored);
  h->Start();
  const Json after = RunOf(*h, "r1");
  EXPECT_EQ(after["run_state"], "held");
  EXPECT_EQ(ActiveIds(after), ActiveIds(before));
  EXPECT_NEAR(h->snapshot()->tags[*h->FindTag("MPC.y1_sp")].value, sp_before, 1e-9);
  ASSERT_EQ(Command(*h, "r1", engine::CommandKind::kResume).outcome, host::Outcome::kDone);
  EXPECT_TRUE(WaitFor([&] { return RunOf(*h, "r1")["run_state"] == "complete"; }, 60s)) << RunOf(*h, "r1").dump();
  const auto snap = h->snapshot();
  EXPECT_NEAR(snap->tags[*h->FindTag("y1")].value, 7.1222, 0.01);
  EXPECT_EQ(snap->tags[*h->FindTag("MPC.alarm")].value, 0);
  h->Stop();
  ASSERT_TRUE(rec.recorder->Flush());
  fs::remove_all(dir);
}

TEST(HostRecovery, AJournalThatDoesNotFitIsRefusedOrDiscarded) {
  const fs::path dir = TempDir("refuse");
  Records rec(dir);
  LeaveAJournaledRun(rec);
  // The same library, with A-B changed by one comment.
  const fs::path lib = dir / "library";
  fs::copy(GRADEFLOW_SOURCE_DIR "/library/quadtank", lib);
  std::ofstream(lib / "A-B.xml", std::ios::app) << "<!-- edited -->\n";
  std::string error;
  {
    auto h = MakeHost(rec, lib.string());
    const RecoveryReport rep = h->Recover(false);
    EXPECT_FALSE(rep.ok);
    ASSERT_FALSE(rep.messages.empty());
    EXPECT_NE(rep.messages[0].find("run r1: chart 'A-B' has changed since the run started"),
              std::string::npos) << rep.messages[0];
    EXPECT_NE(rep.messages[1].find("--discard-journal"), std::string::npos);
    EXPECT_TRUE(rec.store->LoadJournal(&error).has_value()) << "a refused journal is kept";
    h->Start();
    EXPECT_TRUE(h->snapshot()->runs.empty()) << "nothing was restored";
    h->Stop();
  }
  {
    auto h = MakeHost(rec, lib.string());
    const store::AuditEntry discard = RecoverDiscarding(*h, rec);
    EXPECT_NE(discard.message.find("has changed"), std::string::npos) << discard.message;
    EXPECT_EQ(rec.store->FindRun("r1", &error)->final_state, "aborted");
    // Run ids go on after the recorded ones.
    rec.Approve(h->library());
    h->Start();
    const Reply r = Start(*h, "A-C");
    EXPECT_EQ(r.outcome, host::Outcome::kCreated) << r.refusal.error;
    ASSERT_TRUE(r.run);
    EXPECT_EQ(r.run->id, "r2");
    h->Stop();
  }
  fs::remove_all(dir);
}

// A journal written on the quadruple tank in configuration thesis-ch3 does not fit a server of
// another configuration, another plant, another DCS or another base scan period: it is refused with the
// reason, and neither the store (journal, runs, audit trail) nor the host changes; the server
// it was saved for restores it afterwards; --discard-journal discards it with the reason.
TEST(HostRecovery, AJournalOfAnotherPlantOrConfigurationIsRefused) {
  const fs::path dir = TempDir("plant");
  Records rec(dir);
  const std::string lib = GRADEFLOW_SOURCE_DIR "/library/quadtank";
  {
    auto h = MakeHostOf(rec, "quadtank", "thesis-ch3", "A", lib);
    ASSERT_NE(h, nullptr);
    rec.Approve(h->library());
    h->Start();
    RunUntilTheSecondRequest(*h);
    ASSERT_TRUE(rec.recorder->Flush());
  }
  std::string error;
  const auto journal = rec.store->LoadJournal(&error);
  ASSERT_TRUE(journal.has_value()) << error;
  EXPECT_EQ((*journal)["plant"]["config"], "thesis-ch3");
  const auto audit_count = [&] { return rec.store->Audit(store::AuditQuery{}, &error).size(); };
  const std::size_t entries = audit_count();

  struct Case {
    std::string plant, config, grade;
    double period;
    std::string dcs;
    std::string expected;  ///< in the refusal
  };
  const std::vector<Case> cases = {
      {"quadtank", "thesis-ch4", "P0", 0.01, "",
       "it was saved for config 'thesis-ch3', this server runs config 'thesis-ch4'"},
      {"quadtank", "table-3.1", "A", 0.01, "",
       "it was saved for config 'thesis-ch3', this server runs config 'table-3.1'"},
      {"helicopter", "", "hover", 0.01, "",
       "it was saved for plant 'quadtank', this server runs plant 'helicopter'"},
      {"quadtank", "thesis-ch3", "A", 0.02, "",
       "it was saved with a base scan period of 0.01 s, this server scans every 0.02 s"},
      {"quadtank", "thesis-ch3", "A", 0.01, "quadtank-straight",
       "it was saved for dcs 'quadtank', this server runs dcs 'quadtank-straight'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.plant + " " + c.config + " period " + std::to_string(c.period) + " " + c.dcs);
    auto h = MakeHostOf(rec, c.plant, c.config, c.grade, lib, c.period, c.dcs);
    ASSERT_NE(h, nullptr);
    const RecoveryReport rep = h->Recover(false);
    EXPECT_FALSE(rep.ok);
    EXPECT_FALSE(rep.restored);
    EXPECT_FALSE(rep.discarded);
    ASSERT_EQ(rep.messages.size(), 2u);
    EXPECT_NE(rep.messages[0].find("the recovery journal does not fit this server: " + c.expected),
              std::string::npos) << rep.messages[0];
    EXPECT_NE(rep.messages[1].find("nothing was changed"), std::string::npos) << rep.messages[1];
    EXPECT_NE(rep.messages[1].find("--discard-journal"), std::string::npos) << rep.messages[1];
    // Nothing changed: the journal, the run (unfinished), the audit trail, the host.
    const auto kept = rec.store->LoadJournal(&error);
    ASSERT_TRUE(kept.has_value()) << error;
    EXPECT_EQ(*kept, *journal);
    const auto run = rec.store->FindRun("r1", &error);
    ASSERT_TRUE(run.has_value()) << error;
    EXPECT_EQ(run->final_state, "");
    EXPECT_EQ(run->ended, 0);
    EXPECT_EQ(audit_count(), entries) << "a refusal writes nothing";
    h->Start();
    EXPECT_TRUE(h->snapshot()->runs.empty()) << "nothing was restored";
    h->Stop();
  }
  // The server it was saved for restores it: the refusals left it whole.
  {
    auto h = MakeHostOf(rec, "quadtank", "thesis-ch3", "A", lib);
    ASSERT_NE(h, nullptr);
    const RecoveryReport rep = h->Recover(false);
    ASSERT_TRUE(rep.ok) << (rep.messages.empty() ? "" : rep.messages.front());
    EXPECT_TRUE(rep.restored);
    h->Start();
    EXPECT_EQ(RunOf(*h, "r1")["run_state"], "held");
    h->Stop();
    ASSERT_TRUE(rec.recorder->Flush());
  }
  ASSERT_TRUE(rec.store->LoadJournal(&error).has_value()) << "the held run is journaled again";
  // Another configuration with --discard-journal: discarded, the run aborted, the reason audited.
  {
    auto h = MakeHostOf(rec, "quadtank", "thesis-ch4", "P0", lib);
    ASSERT_NE(h, nullptr);
    const store::AuditEntry discard = RecoverDiscarding(*h, rec);
    EXPECT_NE(discard.message.find("config 'thesis-ch3', this server runs config 'thesis-ch4'"), std::string::npos)
        << discard.message;
    EXPECT_EQ(discard.reason, "--discard-journal");
    EXPECT_EQ(rec.store->FindRun("r1", &error)->final_state, "aborted");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gradeflow::host

namespace gradeflow::host {
namespace {

Reply WriteTag(Host& h, const std::string& tag, double value) {
  Request r;
  r.op = Request::Op::kWriteTags;
  r.writes = {{tag, value}};
  r.user = "op1";
  return Call(h, std::move(r));
}

std::vector<std::uint64_t> Seqs(const std::vector<Json>& events) {
  std::vector<std::uint64_t> s;
  for (const auto& e : events) s.push_back(e.value("seq", std::uint64_t{0}));
  return s;
}

// Event sequence numbers go on over the whole life of the store, and a `since` query answers
// exactly every stored event after it, whatever lies between (server-wide events, other runs,
// restarts with or without an unfinished run).
TEST(HostRecovery, EventsResumeExactlyAcrossRestarts) {
  const fs::path dir = TempDir("resync");
  Records rec(dir);
  std::vector<Json> all;
  std::uint64_t last = 0;
  {
    auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
    rec.Approve(h->library());
    ASSERT_TRUE(h->Recover(false).ok);
    h->Start();
    EXPECT_EQ(WriteTag(*h, "LC1.sp", 7.0).outcome, host::Outcome::kDone);  // a server-wide event
    EXPECT_EQ(Start(*h, "A-B").outcome, host::Outcome::kCreated);
    EXPECT_EQ(Command(*h, "r1", engine::CommandKind::kAbort).outcome, host::Outcome::kDone);
    EXPECT_EQ(WriteTag(*h, "LC1.sp", 7.0).outcome, host::Outcome::kDone);
    h->Stop();
    ASSERT_TRUE(rec.recorder->Flush());
    all = h->EventsSince(0, 100000, "", &last);
    ASSERT_GE(all.size(), 4u);
    ASSERT_EQ(Seqs(all).back(), last);
  }
  {
    // No run unfinished: nothing is restored, yet the sequence and the history go on.
    auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
    ASSERT_TRUE(h->Recover(false).ok);
    std::uint64_t last2 = 0;
    const auto again = h->EventsSince(0, 100000, "", &last2);
    EXPECT_EQ(last2, last) << "the sequence continues from the store";
    EXPECT_EQ(Seqs(again), Seqs(all));
    for (std::uint64_t since = 0; since <= last; ++since) {
      std::vector<std::uint64_t> want;
      for (auto s : Seqs(all))
        if (s > since) want.push_back(s);
      EXPECT_EQ(Seqs(h->EventsSince(since, 100000, "", &last2)), want) << "since=" << since;
    }
    std::vector<std::uint64_t> run_want;
    for (const auto& e : all)
      if (e.value("run", "") == "r1") run_want.push_back(e["seq"].get<std::uint64_t>());
    EXPECT_EQ(Seqs(h->EventsSince(0, 100000, "r1", &last2)), run_want);
    h->Start();
    EXPECT_EQ(WriteTag(*h, "LC1.sp", 7.0).outcome, host::Outcome::kDone);
    const auto fresh = h->EventsSince(last, 100000, "", &last2);
    ASSERT_EQ(fresh.size(), 1u);
    EXPECT_GT(fresh[0]["seq"].get<std::uint64_t>(), last) << "a new event never reuses a seq";
    h->Stop();
  }
  fs::remove_all(dir);
}

/// Runs SQL on the store's database through the raw SQLite API. @returns "" or SQLite's message.
std::string RawSql(const fs::path& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
  char* msg = nullptr;
  std::string out;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) out = msg ? msg : "error";
  sqlite3_free(msg);
  sqlite3_close(db);
  return out;
}

// A journal row that cannot be read stops the start (nothing changed) unless --discard-journal,
// which discards it, ends the unfinished run as aborted and audits it: the server starts.
TEST(HostRecovery, AnUnreadableJournalIsRefusedOrDiscarded) {
  const fs::path dir = TempDir("unreadable");
  {
    Records first(dir);
    LeaveAJournaledRun(first);
  }
  ASSERT_EQ(RawSql(dir / "records.db", "UPDATE journal SET doc = '{\"format\": \"gradeflow-jour'"), "");
  Records rec(dir);
  std::string error;
  {
    auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
    const RecoveryReport rep = h->Recover(false);
    EXPECT_FALSE(rep.ok);
    ASSERT_GE(rep.messages.size(), 2u);
    EXPECT_NE(rep.messages[0].find("cannot read the recovery journal"), std::string::npos) << rep.messages[0];
    EXPECT_NE(rep.messages[1].find("--discard-journal"), std::string::npos) << rep.messages[1];
    EXPECT_EQ(rec.store->FindRun("r1", &error)->ended, 0) << "nothing changed";
  }
  {
    auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
    const store::AuditEntry discard = RecoverDiscarding(*h, rec);
    EXPECT_NE(discard.message.find("cannot read the recovery journal"), std::string::npos) << discard.message;
    EXPECT_NE(discard.target.find("r1"), std::string::npos) << discard.target;
    EXPECT_EQ(rec.store->FindRun("r1", &error)->final_state, "aborted");
    h->Start();
    EXPECT_TRUE(h->snapshot()->runs.empty());
    h->Stop();
  }
  fs::remove_all(dir);
}

// A journal whose plant state the plant cannot be in (a level outside its tank, a time that is
// not a plant time) is refused like one that does not fit, naming the field.
TEST(HostRecovery, AJournalWithAnImpossiblePlantStateIsRefused) {
  const fs::path dir = TempDir("impossible");
  Records rec(dir);
  LeaveAJournaledRun(rec);
  std::string error;
  const auto saved = rec.store->LoadJournal(&error);
  ASSERT_TRUE(saved.has_value()) << error;
  struct Case {
    std::function<void(Json&)> change;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](Json& j) { j["simulator"]["integrator"]["x"]["x1"] = 1e9; },
       "journal.simulator.integrator.x.x1: 1e+09 cm is outside the plant's bounds"},
      {[](Json& j) { j["simulator"]["integrator"]["x"]["x2"] = "nan"; },
       "journal.simulator.integrator.x.x2: nan cm is outside the plant's bounds"},
      {[](Json& j) { j["time"] = -3.0; }, "journal.time: -3 is not a plant time"},
      {[](Json& j) { j["time"] = "inf"; }, "journal.time: inf is not a plant time"},
  };
  for (const auto& c : cases) {
    Json j = *saved;
    c.change(j);
    ASSERT_TRUE(rec.store->SaveJournal(j, &error)) << error;
    auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
    const RecoveryReport rep = h->Recover(false);
    EXPECT_FALSE(rep.ok) << c.expected;
    ASSERT_FALSE(rep.messages.empty());
    EXPECT_NE(rep.messages[0].find(c.expected), std::string::npos) << rep.messages[0];
  }
  ASSERT_TRUE(rec.store->SaveJournal(*saved, &error)) << error;
  auto h = MakeHost(rec, GRADEFLOW_SOURCE_DIR "/library/quadtank");
  EXPECT_TRUE(h->Recover(false).ok) << "the journal as it was saved is restored";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gradeflow::host

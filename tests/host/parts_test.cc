// The live host's parts alone (host/alarms.h, host/event_log.h, host/trend_buffer.h): the
// alarm states of ISA-18.2 as the alarm list keeps them, the event log's numbering, filter,
// capacity and reload, and the trend buffer's windows — each without a plant, a loop or a
// server. The log and the buffer are read while written (ThreadSanitizer runs these in CI).

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "host/alarms.h"
#include "host/event_log.h"
#include "host/trend_buffer.h"

namespace gradeflow::host {
namespace {

using Outcome = AlarmActionResult::Outcome;

/// One evaluation at `now` in which exactly the conditions named in `keys` hold.
std::vector<AlarmEvent> Evaluate(AlarmList& list, double now, const std::vector<std::string>& keys) {
  std::vector<AlarmEvent> events;
  list.BeginEvaluation();
  const std::string source = "x1", run = "r1";
  for (const auto& k : keys) {
    const std::string message = "condition " + k;
    list.Raise(AlarmCondition{k, "overflow", source, "high", message, run, 0}, now, &events);
  }
  list.EndEvaluation(now, &events);
  return events;
}

TEST(AlarmList, ARaisedConditionIsOneUnacknowledgedAlarmUntilItClears) {
  AlarmList list;
  auto ev = Evaluate(list, 1.0, {"overflow:x1"});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].state, "unack");
  EXPECT_EQ(ev[0].message, "condition overflow:x1");
  EXPECT_EQ(ev[0].alarm, 1);
  EXPECT_EQ(ev[0].run, "r1");
  ASSERT_EQ(list.alarms().size(), 1u);
  EXPECT_EQ(list.alarms()[0].State(), "unack");
  EXPECT_DOUBLE_EQ(list.alarms()[0].raised, 1.0);
  EXPECT_TRUE(list.TakeChanged());
  EXPECT_FALSE(list.TakeChanged());

  // Still holding: no new alarm, no event, no change.
  EXPECT_TRUE(Evaluate(list, 2.0, {"overflow:x1"}).empty());
  EXPECT_EQ(list.alarms().size(), 1u);
  EXPECT_FALSE(list.TakeChanged());

  // Cleared unacknowledged: it stays listed, returned to normal.
  ev = Evaluate(list, 3.0, {});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].state, "rtn-unack");
  ASSERT_EQ(list.alarms().size(), 1u);
  EXPECT_EQ(list.alarms()[0].State(), "rtn-unack");
  ASSERT_TRUE(list.alarms()[0].cleared.has_value());
  EXPECT_DOUBLE_EQ(*list.alarms()[0].cleared, 3.0);

  // Acknowledged then: back to normal, and it leaves the list.
  AlarmActionResult r = list.Act(1, "acknowledge", 0, 4.0, "otto", "seen");
  ASSERT_EQ(r.outcome, Outcome::kDone);
  EXPECT_TRUE(r.normal);
  EXPECT_EQ(r.event.state, "normal");
  EXPECT_EQ(r.event.action, "acknowledge");
  EXPECT_EQ(r.event.user, "otto");
  EXPECT_EQ(r.event.reason, "seen");
  EXPECT_TRUE(list.alarms().empty());
  EXPECT_EQ(list.Act(1, "acknowledge", 0, 4.0, "otto", "").outcome, Outcome::kNoSuchAlarm);
}

TEST(AlarmList, AnAcknowledgedAlarmLeavesWhenItsConditionClears) {
  AlarmList list;
  Evaluate(list, 0.0, {"a"});
  AlarmActionResult r = list.Act(1, "acknowledge", 0, 0.5, "otto", "");
  ASSERT_EQ(r.outcome, Outcome::kDone);
  EXPECT_FALSE(r.normal);
  EXPECT_EQ(r.event.state, "ack");
  EXPECT_EQ(list.alarms()[0].State(), "ack");
  // Acknowledging again is refused and changes nothing.
  r = list.Act(1, "acknowledge", 0, 0.6, "otto", "");
  EXPECT_EQ(r.outcome, Outcome::kRefused);
  EXPECT_EQ(r.why, "nothing to acknowledge");
  EXPECT_EQ(r.alarm.State(), "ack");
  auto ev = Evaluate(list, 1.0, {});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].state, "normal");
  EXPECT_TRUE(list.alarms().empty());
}

TEST(AlarmList, AnAlarmBackToNormalUnacknowledgedIsRaisedAgainUnderItsOwnId) {
  AlarmList list;
  Evaluate(list, 0.0, {"a", "b"});
  Evaluate(list, 1.0, {"b"});  // a: rtn-unack
  ASSERT_EQ(list.alarms()[0].State(), "rtn-unack");
  const auto ev = Evaluate(list, 2.0, {"a", "b"});
  EXPECT_TRUE(ev.empty()) << "the same alarm, active again: no new alarm";
  ASSERT_EQ(list.alarms().size(), 2u);
  EXPECT_EQ(list.alarms()[0].id, 1);
  EXPECT_EQ(list.alarms()[0].State(), "unack");
  EXPECT_DOUBLE_EQ(list.alarms()[0].raised, 2.0);
  EXPECT_FALSE(list.alarms()[0].cleared.has_value());
  // A new condition gets the next id, after those given before.
  Evaluate(list, 3.0, {"a", "b", "c"});
  EXPECT_EQ(list.alarms().back().id, 3);
  EXPECT_EQ(list.next_id(), 4);
}

TEST(AlarmList, ShelvingHidesAnAlarmUntilItExpiresOrIsUnshelved) {
  AlarmList list;
  Evaluate(list, 0.0, {"a"});
  AlarmActionResult r = list.Act(1, "shelve", 10, 1.0, "otto", "known");
  ASSERT_EQ(r.outcome, Outcome::kDone);
  EXPECT_EQ(r.alarm.State(), "shelved");
  EXPECT_DOUBLE_EQ(r.alarm.shelved_until, 11.0);
  EXPECT_EQ(list.Act(1, "shelve", 10, 1.5, "otto", "").why, "already shelved");
  EXPECT_EQ(list.Act(1, "acknowledge", 0, 1.5, "otto", "").why, "nothing to acknowledge");
  Evaluate(list, 10.9, {"a"});
  EXPECT_TRUE(list.alarms()[0].shelved);
  Evaluate(list, 11.0, {"a"});
  EXPECT_FALSE(list.alarms()[0].shelved) << "the shelving expired";
  EXPECT_EQ(list.Act(1, "unshelve", 0, 12, "otto", "").why, "not shelved");
  ASSERT_EQ(list.Act(1, "shelve", 5, 12, "otto", "").outcome, Outcome::kDone);
  r = list.Act(1, "unshelve", 0, 13, "otto", "back");
  ASSERT_EQ(r.outcome, Outcome::kDone);
  EXPECT_EQ(r.event.state, "unack");
  EXPECT_EQ(list.Act(1, "silence", 0, 13, "otto", "").outcome, Outcome::kUnknownAction);
}

TEST(AlarmList, AShelvedAlarmThatClearsStaysListedUntilTheShelvingEnds) {
  AlarmList list;
  Evaluate(list, 0.0, {"a"});
  ASSERT_EQ(list.Act(1, "acknowledge", 0, 0.1, "otto", "").outcome, Outcome::kDone);
  ASSERT_EQ(list.Act(1, "shelve", 5, 0.2, "otto", "").outcome, Outcome::kDone);
  Evaluate(list, 1.0, {});
  ASSERT_EQ(list.alarms().size(), 1u) << "acknowledged and clear, but shelved";
  Evaluate(list, 5.2, {});
  EXPECT_TRUE(list.alarms().empty());
}

TEST(AlarmList, RestoreKeepsTheAlarmsAndTheNextId) {
  AlarmList list;
  Evaluate(list, 0.0, {"a", "b"});
  std::vector<Alarm> saved = list.alarms();
  AlarmList restored;
  restored.Restore(saved, list.next_id());
  EXPECT_TRUE(restored.TakeChanged());
  ASSERT_EQ(restored.alarms().size(), 2u);
  EXPECT_EQ(restored.alarms()[1].key, "b");
  EXPECT_TRUE(Evaluate(restored, 1.0, {"a", "b"}).empty()) << "the restored alarms are the same alarms";
  auto ev = Evaluate(restored, 2.0, {"a", "b", "c"});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].alarm, 3);
}

TEST(EventLog, NumbersEventsAndFiltersByRun) {
  EventLog log(100);
  EXPECT_EQ(log.last_seq(), 0u);
  EventLog::Json stored;
  EXPECT_EQ(log.Add("r1", {{"type", "a"}}, &stored), 1u);
  EXPECT_EQ(stored.dump(), R"({"seq":1,"run":"r1","type":"a"})");
  log.Add("", {{"type", "b"}});
  log.Add("r2", {{"type", "c"}});
  log.Add("r1", {{"type", "d"}});
  std::uint64_t last = 0;
  auto all = log.Since(0, 100, "", &last);
  EXPECT_EQ(last, 4u);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[1].dump(), R"({"seq":2,"type":"b"})") << "a server-wide event has no run";
  auto r1 = log.Since(0, 100, "r1", &last);
  ASSERT_EQ(r1.size(), 2u);
  EXPECT_EQ(r1[1]["type"], "d");
  auto after = log.Since(2, 1, "", &last);
  ASSERT_EQ(after.size(), 1u) << "at most limit";
  EXPECT_EQ(after[0]["seq"], 3);
  EXPECT_TRUE(log.Since(4, 100, "", &last).empty());
}

TEST(EventLog, KeepsTheNewestCapacityAndContinuesNumbering) {
  EventLog log(3);
  for (int i = 0; i < 5; ++i) log.Add("r1", {{"i", i}});
  std::uint64_t last = 0;
  auto kept = log.Since(0, 100, "", &last);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept.front()["seq"], 3);
  EXPECT_EQ(last, 5u);
  log.ContinueAfter(100);
  EXPECT_EQ(log.Add("", {{"type", "restart"}}), 101u);
  log.ContinueAfter(50);  // never backwards
  EXPECT_EQ(log.last_seq(), 101u);
}

TEST(EventLog, ReloadOrdersBySeqKeepsTheNewestAndNumbersAfterThem) {
  EventLog log(2);
  log.Add("", {{"type", "old"}});
  std::vector<std::pair<std::string, EventLog::Json>> restored = {
      {"r2", {{"seq", 12}, {"run", "r2"}, {"type", "b"}}},
      {"r1", {{"seq", 7}, {"run", "r1"}, {"type", "a"}}},
      {"r1", {{"seq", 15}, {"run", "r1"}, {"type", "c"}}},
  };
  log.Reload(restored, 9);
  std::uint64_t last = 0;
  auto e = log.Since(0, 100, "", &last);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0]["seq"], 12);
  EXPECT_EQ(e[1]["seq"], 15);
  EXPECT_EQ(last, 15u);
  EXPECT_EQ(log.Add("r1", {{"type", "d"}}), 16u);
  log.Reload({}, 40);
  EXPECT_TRUE(log.Since(0, 100, "", &last).empty());
  EXPECT_EQ(log.Add("", {{"type", "e"}}), 41u);
}

TEST(EventLog, ReadersSeeAGaplessPrefixWhileTheLoopAdds) {
  EventLog log(1000000);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (int i = 0; i < 20000; ++i) log.Add(i % 2 ? "r1" : "", {{"i", i}});
    done = true;
  });
  std::uint64_t seen = 0;
  while (!done.load() || seen < 20000) {
    std::uint64_t last = 0;
    for (const auto& e : log.Since(seen, 500, "", &last)) {
      ASSERT_EQ(e["seq"].get<std::uint64_t>(), seen + 1);
      ++seen;
    }
    ASSERT_LE(seen, last);
  }
  writer.join();
  EXPECT_EQ(seen, 20000u);
}

TEST(TrendBuffer, WindowsAreColumnarInclusiveAndBounded) {
  TrendBuffer b(2, 4);
  for (int k = 0; k < 6; ++k) b.Add({0.5 * k, 10.0 + k, 20.0 + k});
  EXPECT_EQ(b.size(), 4u) << "the newest capacity rows";
  TrendWindow w = b.Between(0, 100);
  ASSERT_EQ(w.t.size(), 4u);
  EXPECT_DOUBLE_EQ(w.t.front(), 1.0);
  ASSERT_EQ(w.series.size(), 2u);
  EXPECT_DOUBLE_EQ(w.series[0][0], 12.0);
  EXPECT_DOUBLE_EQ(w.series[1][3], 25.0);
  w = b.Between(1.5, 2.0);  // both ends inclusive
  ASSERT_EQ(w.t.size(), 2u);
  EXPECT_DOUBLE_EQ(w.t[0], 1.5);
  EXPECT_DOUBLE_EQ(w.t[1], 2.0);
  w = b.Between(5, 6);
  EXPECT_TRUE(w.t.empty());
  EXPECT_EQ(w.series.size(), 2u) << "an empty window still names every tag";
  EXPECT_THROW(b.Add({1.0, 2.0}), std::invalid_argument);
  EXPECT_EQ(b.size(), 4u);
}

TEST(TrendBuffer, AWindowReadWhileTheLoopAddsHasWholeRows) {
  TrendBuffer b(3, 100);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (int k = 0; k < 20000; ++k) b.Add({double(k), double(k), double(k), double(k)});
    done = true;
  });
  while (!done.load()) {
    const TrendWindow w = b.Between(0, 1e9);
    for (const auto& s : w.series) ASSERT_EQ(s.size(), w.t.size());
    for (std::size_t i = 0; i < w.t.size(); ++i) ASSERT_EQ(w.series[2][i], w.t[i]);
  }
  writer.join();
  EXPECT_EQ(b.size(), 100u);
}

}  // namespace
}  // namespace gradeflow::host

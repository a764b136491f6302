// The durable-records store (store/store.h, store/recorder.h): the audit HMAC chain and its
// tamper detection through the raw SQLite API, the key file, triggers, concurrency, the
// Recorder, users, sessions, API keys, approvals, runs, trends, the journal and reopening.

#include <gtest/gtest.h>
#include <sodium.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <atomic>
#include <future>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "store/internal.h"
#include "store/recorder.h"
#include "store/store.h"
#include "store/utf8.h"

namespace gradeflow::store {
namespace {

namespace fs = std::filesystem;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "gradeflow-store-XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    db_ = (dir_ / "records.db").string();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::unique_ptr<Store> Open(const std::string& key = "", bool full = true) {
    StoreOptions o;
    o.path = db_;
    o.key_file = key;
    o.synchronous_full = full;
    std::string error;
    auto s = Store::Open(o, &error);
    EXPECT_TRUE(s) << error;
    return s;
  }

  /// Opens for examination (StoreOptions::inspect), as `audit verify` does.
  std::unique_ptr<Store> Inspect(const std::string& key = "") {
    StoreOptions o;
    o.path = db_;
    o.key_file = key;
    o.inspect = true;
    std::string error;
    auto s = Store::Open(o, &error);
    EXPECT_TRUE(s) << error;
    return s;
  }

  /// The error of an open that must be refused ("" when it opened).
  std::string Refusal(StoreOptions o) {
    if (o.path.empty()) o.path = db_;
    std::string error;
    auto s = Store::Open(o, &error);
    EXPECT_FALSE(s) << "opened, but should have been refused";
    return s ? "" : error;
  }

  static AuditEntry Entry(const std::string& action, int i) {
    AuditEntry e;
    e.user = "alice";
    e.role = "operator";
    e.client = "127.0.0.1";
    e.action = action;
    e.target = "r1";
    e.what = Json{{"command", "hold"}, {"i", i}};
    e.old_value = 1.5;
    e.new_value = Json::array({1, "two", nullptr});
    e.reason = "reason " + std::to_string(i);
    e.result = "accepted";
    e.message = "ok";
    return e;
  }

  void Append(Store* s, int n, const std::string& action = "command") {
    for (int i = 0; i < n; ++i) {
      AuditEntry e = Entry(action, i);
      std::string error;
      ASSERT_TRUE(s->Append(&e, &error)) << error;
    }
  }

  /// Runs SQL on the database through the raw SQLite API, as anyone with file access can.
  /// @returns "" on success, else SQLite's message.
  std::string RawSql(const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
    char* msg = nullptr;
    std::string out;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK)
      out = msg ? msg : "error";
    sqlite3_free(msg);
    sqlite3_close(db);
    return out;
  }

  std::string RawText(const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    std::string out;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0))
      out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    sqlite3_close(db);
    return out;
  }

  fs::path dir_;
  std::string db_;
};

TEST_F(StoreTest, ChainVerifiesAndEntriesRoundTrip) {
  auto s = Open();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->options().key_file, db_ + ".key");
  EXPECT_EQ(s->Verify().message, "0 entries, chain intact");
  Append(s.get(), 5);
  std::vector<AuditEntry> batch = {Entry("tag.write", 10), Entry("login", 11)};
  batch[1].time = 1000.25;
  std::string error;
  ASSERT_TRUE(s->AppendBatch(&batch, &error)) << error;
  EXPECT_EQ(batch[0].seq, 6);
  EXPECT_EQ(batch[1].seq, 7);
  EXPECT_EQ(batch[1].time, 1000.25);
  EXPECT_EQ(batch[0].mac.size(), 64u);
  const VerifyReport r = s->Verify();
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.entries, 7);
  EXPECT_EQ(r.first_bad, 0);
  EXPECT_EQ(r.message, "7 entries, chain intact");

  const auto all = s->Audit({}, &error);
  ASSERT_EQ(all.size(), 7u);
  EXPECT_EQ(all[2].what, (Json{{"command", "hold"}, {"i", 2}}));
  EXPECT_EQ(all[2].new_value, Json::array({1, "two", nullptr}));
  EXPECT_EQ(all[2].old_value, 1.5);
  EXPECT_EQ(all[2].reason, "reason 2");
  EXPECT_EQ(all[6].mac, batch[1].mac);
  AuditQuery q;
  q.action = "tag.write";
  EXPECT_EQ(s->Audit(q, &error).size(), 1u);
  q = {};
  q.until = 2000;
  ASSERT_EQ(s->Audit(q, &error).size(), 1u);
  EXPECT_EQ(s->Audit(q, &error)[0].action, "login");
  q = {};
  q.after_seq = 5;
  q.limit = 1;
  ASSERT_EQ(s->Audit(q, &error).size(), 1u);
  EXPECT_EQ(s->Audit(q, &error)[0].seq, 6);
}

TEST_F(StoreTest, KeyFileCreatedPrivateAndBadKeysRefused) {
  { auto s = Open(); }
  struct stat sb {};
  ASSERT_EQ(stat((db_ + ".key").c_str(), &sb), 0);
  EXPECT_EQ(sb.st_mode & 0777, 0600u);
  EXPECT_EQ(sb.st_size, 32);

  // A key supplied by the site is taken with --init (a new store bound to it), when it is fit.
  StoreOptions o;
  o.path = (dir_ / "other.db").string();
  o.key_file = (dir_ / "open.key").string();
  o.init = true;
  { std::ofstream(o.key_file) << std::string(40, 'k'); }
  chmod(o.key_file.c_str(), 0644);
  std::string error;
  EXPECT_FALSE(Store::Open(o, &error));
  EXPECT_NE(error.find("accessible by group or others (mode 0644)"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(o.path));  // a refused open leaves no database behind
  o.key_file = (dir_ / "short.key").string();
  { std::ofstream(o.key_file) << std::string(16, 'k'); }
  chmod(o.key_file.c_str(), 0600);
  EXPECT_FALSE(Store::Open(o, &error));
  EXPECT_NE(error.find("holds 16 bytes"), std::string::npos) << error;

  // An existing trail whose key file is gone: no new key is made behind the user's back.
  fs::remove(db_ + ".key");
  StoreOptions again;
  again.path = db_;
  EXPECT_FALSE(Store::Open(again, &error));
  EXPECT_NE(error.find("does not exist"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(db_ + ".key"));
}

TEST_F(StoreTest, TriggersRefuseUpdateAndDelete) {
  { auto s = Open(); Append(s.get(), 3); }
  EXPECT_NE(RawSql("UPDATE audit SET reason = 'x' WHERE seq = 2").find("UPDATE refused"),
            std::string::npos);
  EXPECT_NE(RawSql("DELETE FROM audit WHERE seq = 2").find("DELETE refused"), std::string::npos);
  EXPECT_EQ(RawText("SELECT reason FROM audit WHERE seq = 2"), "reason 1");
  auto s = Open();
  EXPECT_TRUE(s->Verify().ok);
}

TEST_F(StoreTest, ChangedRowDetectedWithItsSeq) {
  { auto s = Open(); Append(s.get(), 8); }
  // An attacker with file access drops the trigger and rewrites entry 5.
  ASSERT_EQ(RawSql("DROP TRIGGER audit_no_update; "
                   "UPDATE audit SET new_value = '\"forged\"' WHERE seq = 5"),
            "");
  auto s = Open();
  const VerifyReport r = s->Verify();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.first_bad, 5);
  EXPECT_EQ(r.entries, 8);
  EXPECT_NE(r.message.find("first problem at seq 5"), std::string::npos) << r.message;
}

TEST_F(StoreTest, ChangedMacDetected) {
  { auto s = Open(); Append(s.get(), 4); }
  ASSERT_EQ(RawSql("DROP TRIGGER audit_no_update; UPDATE audit SET time = time + 1 WHERE seq = 3"),
            "");
  auto s = Open();
  EXPECT_EQ(s->Verify().first_bad, 3);
}

TEST_F(StoreTest, DeletedRowsDetected) {
  { auto s = Open(); Append(s.get(), 6); }
  ASSERT_EQ(RawSql("DROP TRIGGER audit_no_delete; DELETE FROM audit WHERE seq = 3"), "");
  {
    auto s = Open();
    const VerifyReport r = s->Verify();
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.first_bad, 4);
    EXPECT_NE(r.message.find("entry 3 is missing"), std::string::npos) << r.message;
  }
  // Removing the newest entries leaves an intact prefix, but the keyed head names them.
  std::error_code ec;
  fs::remove(db_, ec);
  fs::remove(db_ + "-wal", ec);
  fs::remove(db_ + "-shm", ec);
  fs::remove(db_ + ".key", ec);
  { auto s = Open(); Append(s.get(), 6); }
  ASSERT_EQ(RawSql("DROP TRIGGER audit_no_delete; DELETE FROM audit WHERE seq >= 5"), "");
  EXPECT_NE(Refusal({}).find("the audit trail ends at entry 4 but its head names entry 6"),
            std::string::npos);
  auto s = Inspect();
  const VerifyReport r = s->Verify();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.first_bad, 5);
  EXPECT_NE(r.message.find("entries 5..6 are missing at the end"), std::string::npos)
      << r.message;
}

TEST_F(StoreTest, WrongKeyRefusedAtOpen) {
  { auto s = Open(); Append(s.get(), 3); }
  const std::string other = (dir_ / "other.key").string();
  {
    // A valid key file of another database.
    StoreOptions o;
    o.path = (dir_ / "other.db").string();
    o.key_file = other;
    std::string error;
    ASSERT_TRUE(Store::Open(o, &error)) << error;
  }
  StoreOptions o;
  o.key_file = other;
  const std::string refusal = Refusal(o);
  EXPECT_NE(refusal.find("wrong key: the audit key file " + other + " is not the key of database " + db_),
            std::string::npos) << refusal;
  // Examined with it, the chain cannot be checked and nothing can be appended.
  auto s = Inspect(other);
  ASSERT_TRUE(s);
  const VerifyReport r = s->Verify();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("wrong key"), std::string::npos) << r.message;
  AuditEntry e = Entry("command", 9);
  std::string error;
  EXPECT_FALSE(s->Append(&e, &error));
  s.reset();
  EXPECT_TRUE(Open()->Verify().ok);  // the right key still verifies: nothing was written
}

// The key is bound to the store it was made with (an HMAC of the store's random id), so the
// key of a copy of the store, or of a store re-created around it, is not taken for its own.
TEST_F(StoreTest, KeyIsBoundToItsStore) {
  std::string id;
  { auto s = Open(); id = s->id(); Append(s.get(), 2); }
  EXPECT_EQ(id.size(), 32u);
  EXPECT_EQ(RawText("SELECT value FROM meta WHERE name = 'store_id'"), id);
  // The same key on another store made with --init is that store's key now, not this one's.
  const std::string copy = (dir_ / "copy.db").string();
  StoreOptions o;
  o.path = copy;
  o.key_file = db_ + ".key";
  o.init = true;
  std::string error;
  auto other = Store::Open(o, &error);
  ASSERT_TRUE(other) << error;
  EXPECT_NE(other->id(), id);
  other.reset();
  // Moving the other store's binding into this one does not make its key fit.
  const std::string other_id = [&] {
    sqlite3* db = nullptr;
    sqlite3_open(copy.c_str(), &db);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE name = 'store_id'", -1, &st, nullptr);
    std::string v = sqlite3_step(st) == SQLITE_ROW ? reinterpret_cast<const char*>(sqlite3_column_text(st, 0)) : "";
    sqlite3_finalize(st);
    sqlite3_close(db);
    return v;
  }();
  ASSERT_EQ(RawSql("UPDATE meta SET value = '" + other_id + "' WHERE name = 'store_id'"), "");
  EXPECT_NE(Refusal({}).find("wrong key"), std::string::npos);
}

// A store written by a version before the binding (key check without a store id) is given an
// id at its first open, keeping its key and trail.
TEST_F(StoreTest, StoreBeforeTheBindingIsMigrated) {
  { auto s = Open(); Append(s.get(), 2); }
  std::string key;
  {
    std::ifstream in(db_ + ".key", std::ios::binary);
    key.assign(std::istreambuf_iterator<char>(in), {});
  }
  unsigned char mac[crypto_auth_hmacsha256_BYTES];
  const std::string label = "gradeflow audit key check v1";
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, reinterpret_cast<const unsigned char*>(key.data()), key.size());
  crypto_auth_hmacsha256_update(&st, reinterpret_cast<const unsigned char*>(label.data()), label.size());
  crypto_auth_hmacsha256_final(&st, mac);
  const std::string v1 = Hex(std::string_view(reinterpret_cast<const char*>(mac), sizeof mac));
  ASSERT_EQ(RawSql("DELETE FROM meta WHERE name = 'store_id'; UPDATE meta SET value = '" + v1 +
                   "' WHERE name = 'audit_key_check'"),
            "");
  auto s = Open();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->id().size(), 32u);
  EXPECT_TRUE(s->Verify().ok) << s->Verify().message;
  EXPECT_EQ(RawText("SELECT substr(value, 1, 3) FROM meta WHERE name = 'audit_key_check'"), "v2:");
}

// A database deleted, emptied or lost while its key file remains is not taken for a new store:
// the open names both files and the two ways forward; --init starts a new, empty store.
TEST_F(StoreTest, DeletedOrEmptiedStoreRefusedUnlessInit) {
  { auto s = Open(); Append(s.get(), 4); }
  for (const char* suffix : {"-wal", "-shm"}) fs::remove(db_ + suffix);
  fs::rename(db_, db_ + ".moved");
  std::string r = Refusal({});
  EXPECT_NE(r.find("database " + db_ + " does not exist, but its audit key file " + db_ + ".key does"),
            std::string::npos) << r;
  EXPECT_NE(r.find("Restore the database from a backup, or give --init"), std::string::npos) << r;
  EXPECT_FALSE(fs::exists(db_)) << "a refused open creates nothing";
  { std::ofstream(db_, std::ios::trunc); }
  r = Refusal({});
  EXPECT_NE(r.find("database " + db_ + " is empty, but its audit key file"), std::string::npos) << r;
  // Back from the backup: it opens as it was.
  fs::rename(db_ + ".moved", db_);
  EXPECT_TRUE(Open()->Verify().ok);
  // --init: a new, empty store bound to the key.
  fs::remove(db_);
  StoreOptions o;
  o.path = db_;
  o.init = true;
  std::string error;
  auto s = Store::Open(o, &error);
  ASSERT_TRUE(s) << error;
  const VerifyReport v = s->Verify();
  EXPECT_TRUE(v.ok) << v.message;
  EXPECT_EQ(v.entries, 0);
}

// A damaged file (truncated to half) is found by SQLite's quick_check at open, before it is used.
TEST_F(StoreTest, TruncatedStoreRefused) {
  {
    auto s = Open();
    for (int i = 0; i < 40; ++i) {
      AuditEntry e = Entry("command", i);
      e.what = Json{{"padding", std::string(2000, 'p')}, {"i", i}};
      std::string error;
      ASSERT_TRUE(s->Append(&e, &error)) << error;
    }
  }
  ASSERT_FALSE(fs::exists(db_ + "-wal") && fs::file_size(db_ + "-wal") > 0)
      << "the last close checkpoints the WAL into the file";
  const auto size = fs::file_size(db_);
  ASSERT_GT(size, 40000u);
  fs::resize_file(db_, size / 2);
  const std::string r = Refusal({});
  EXPECT_NE(r.find("database " + db_ + " is damaged ("), std::string::npos) << r;
  EXPECT_NE(r.find("restore it from a backup"), std::string::npos) << r;
  // Examined, the damage is reported.
  StoreOptions o;
  o.path = db_;
  o.inspect = true;
  std::string error;
  if (auto s = Store::Open(o, &error)) {
    const VerifyReport v = s->Verify();
    EXPECT_FALSE(v.ok);
    EXPECT_NE(v.message.find("quick_check"), std::string::npos) << v.message;
  } else {
    EXPECT_NE(error.find("damaged"), std::string::npos) << error;
  }
}

// A store that has ever been written proves its head: with every entry and the head removed,
// the open is refused and verify does not report an intact, empty chain.
TEST_F(StoreTest, RemovedTrailAndHeadDetected) {
  { auto s = Open(); Append(s.get(), 5); }
  ASSERT_EQ(RawSql("DROP TRIGGER audit_no_delete; DELETE FROM audit; "
                   "DELETE FROM meta WHERE name = 'audit_head'"),
            "");
  EXPECT_NE(Refusal({}).find("the audit trail's head record is missing"), std::string::npos);
  auto s = Inspect();
  const VerifyReport v = s->Verify();
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("the recorded head of the trail is missing"), std::string::npos) << v.message;
  s.reset();
  // A new store's head exists from its creation on.
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  { auto n = Open(); }
  ASSERT_EQ(RawSql("DELETE FROM meta WHERE name = 'audit_head'"), "");
  EXPECT_FALSE(Inspect()->Verify().ok);
  // The key binding removed: refused as damaged.
  ASSERT_EQ(RawSql("DELETE FROM meta"), "");
  EXPECT_NE(Refusal({}).find("no audit key binding"), std::string::npos);
}

// Events of runs and server-wide events (no run) are stored, numbered as the host numbered
// them, and read back in order after any seq.
TEST_F(StoreTest, EventsAfterSpanRunsAndServerWideEvents) {
  auto s = Open();
  std::string error;
  RunRecord run;
  run.id = "r1";
  ASSERT_TRUE(s->BeginRun(run, {"x1"}, &error)) << error;
  std::vector<EventRecord> ev = {{"", 1, 0, Json{{"seq", 1}}}, {"r1", 2, 0, Json{{"seq", 2}}},
                                 {"", 4, 0, Json{{"seq", 4}}}, {"r1", 7, 0, Json{{"seq", 7}}}};
  ASSERT_TRUE(s->AddEvents(ev, &error)) << error;
  EXPECT_EQ(s->LastEventSeq(&error).value_or(-1), 7);
  auto seqs = [&](std::int64_t after, std::size_t limit) {
    std::vector<std::int64_t> out;
    for (const auto& e : s->EventsAfter(after, limit, &error)) out.push_back(e.seq);
    return out;
  };
  EXPECT_EQ(seqs(0, 100), (std::vector<std::int64_t>{1, 2, 4, 7}));
  EXPECT_EQ(seqs(2, 100), (std::vector<std::int64_t>{4, 7}));
  EXPECT_EQ(seqs(0, 2), (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(s->EventsAfter(3, 1, &error).at(0).run, "");
  EXPECT_TRUE(seqs(7, 100).empty());
}

// On a full disk (here: the database's quota) the recorder says it is not healthy, a record
// after a failed one in its batch is not reported committed, and a batch that commits whole
// makes it healthy again.
TEST_F(StoreTest, RecorderHealthOnAFullDisk) {
  StoreOptions o;
  o.path = db_;
  o.max_bytes = 256 * 1024;
  std::string error;
  auto s = Store::Open(o, &error);
  ASSERT_TRUE(s) << error;
  Recorder rec(s.get());
  EXPECT_TRUE(rec.healthy());
  int failed_at = -1;
  for (int i = 0; i < 400 && failed_at < 0; ++i) {
    AuditEntry e = Entry("command", i);
    e.what = Json{{"padding", std::string(4000, 'p')}};
    std::promise<bool> p;
    auto f = p.get_future();
    ASSERT_TRUE(rec.Push(e, [&](bool ok) { p.set_value(ok); }));
    if (!f.get()) failed_at = i;
  }
  ASSERT_GE(failed_at, 0) << "the quota was never reached";
  EXPECT_FALSE(rec.healthy());
  EXPECT_NE(rec.last_error().find("full"), std::string::npos) << rec.last_error();
  // A big record that fails, then a small one in the same batch: the small one is not
  // reported committed, since what was pushed before it was lost.
  std::promise<bool> small;
  {
    // The writer is held on the store's lock with a first record, so that the next two are
    // queued into one batch.
    std::lock_guard lock(StoreAccess::impl(*s).mutex);
    ASSERT_TRUE(rec.Push(Entry("filler", 0)));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    AuditEntry big = Entry("big", 0);
    big.what = Json{{"padding", std::string(64000, 'p')}};
    ASSERT_TRUE(rec.Push(big));
    AuditEntry tiny = Entry("tiny", 0);
    ASSERT_TRUE(rec.Push(tiny, [&](bool ok) { small.set_value(ok); }));
  }
  EXPECT_FALSE(small.get_future().get());
  EXPECT_FALSE(rec.healthy());
  // Space again: the next batch commits whole and the recorder is healthy.
  {
    std::lock_guard lock(StoreAccess::impl(*s).mutex);
    ASSERT_EQ(sqlite3_exec(StoreAccess::impl(*s).db, "PRAGMA max_page_count=1000000", nullptr, nullptr, nullptr),
              SQLITE_OK);
  }
  std::promise<bool> after;
  ASSERT_TRUE(rec.Push(Entry("after", 0), [&](bool ok) { after.set_value(ok); }));
  EXPECT_TRUE(after.get_future().get());
  EXPECT_TRUE(rec.healthy());
  EXPECT_TRUE(s->Verify().ok) << s->Verify().message;
}
TEST_F(StoreTest, ConcurrentAppendsKeepTheChain) {
  auto a = Open("", false);
  auto b = Open("", false);  // a second connection, as a second process would have
  ASSERT_TRUE(a && b);
  std::atomic<int> failures{0};
  auto work = [&](Store* s, const std::string& action) {
    for (int i = 0; i < 100; ++i) {
      AuditEntry e = Entry(action, i);
      std::string error;
      if (!s->Append(&e, &error)) ++failures;
    }
  };
  std::thread t1(work, a.get(), "one"), t2(work, a.get(), "two"), t3(work, b.get(), "three");
  t1.join();
  t2.join();
  t3.join();
  EXPECT_EQ(failures.load(), 0);
  const VerifyReport r = a->Verify();
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.entries, 300);
  EXPECT_TRUE(b->Verify().ok);
}

TEST_F(StoreTest, RecorderKeepsOrderAndCallsBackAfterCommit) {
  auto s = Open("", false);
  RunRecord run;
  run.id = "r1";
  run.chart_id = "A-B";
  run.chart_hash = "abc";
  std::vector<int> order;
  std::mutex m;
  std::atomic<int> visible_before_callback{0};
  {
    Recorder rec(s.get());
    ASSERT_TRUE(rec.Push(RunBegin{run, {"x1", "u1"}}));
    for (int i = 0; i < 300; ++i) {
      if (i % 3 == 0) {
        EventRecord ev;
        ev.run = "r1";
        ev.seq = i;
        ev.event = Json{{"kind", "step_on"}, {"i", i}};
        ASSERT_TRUE(rec.Push(ev));
      }
      TrendRecord t;
      t.run = "r1";
      t.time = i;
      t.values = {i * 0.5, -i * 1.0};
      ASSERT_TRUE(rec.Push(t));
      ASSERT_TRUE(rec.Push(Entry("command", i), [&, i](bool ok) {
        EXPECT_TRUE(ok);
        // Committed: another connection already sees the entry.
        if (i % 50 == 0 &&
            RawText("SELECT count(*) FROM audit WHERE seq = " + std::to_string(i + 1)) == "1")
          ++visible_before_callback;
        std::lock_guard lock(m);
        order.push_back(i);
      }));
    }
    ASSERT_TRUE(rec.Push(JournalRecord{Json{{"runs", 1}}}));
    EXPECT_TRUE(rec.Flush());
    EXPECT_EQ(rec.written(), 1 + 100 + 300 + 300 + 1);
    EXPECT_EQ(rec.dropped(), 0);
    EXPECT_EQ(rec.failed(), 0);
    ASSERT_TRUE(rec.Push(RunEnd{"r1", 0, "completed"}));
  }  // the destructor writes what is queued
  ASSERT_EQ(order.size(), 300u);
  for (int i = 0; i < 300; ++i) ASSERT_EQ(order[i], i);
  EXPECT_EQ(visible_before_callback.load(), 6);
  std::string error;
  AuditQuery q;
  q.limit = 1000;
  const auto entries = s->Audit(q, &error);
  ASSERT_EQ(entries.size(), 300u);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(entries[i].what["i"], i);
  EXPECT_TRUE(s->Verify().ok);
  EXPECT_EQ(s->Events("r1", 0, 1000, &error).size(), 99u);  // seq 0 is not > 0
  std::vector<std::string> cols;
  std::vector<TrendRecord> samples;
  ASSERT_TRUE(s->Trend("r1", 10, 12, &cols, &samples, &error)) << error;
  EXPECT_EQ(cols, (std::vector<std::string>{"x1", "u1"}));
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[1].values, (std::vector<double>{5.5, -11.0}));
  EXPECT_EQ(s->FindRun("r1", &error)->final_state, "completed");
  EXPECT_EQ(s->LoadJournal(&error)->at("runs"), 1);
}

TEST_F(StoreTest, RecorderDropsWhenFullAndIsolatesAFailedRecord) {
  auto s = Open("", false);
  RecorderOptions o;
  o.capacity = 4;
  o.batch_max = 1;
  std::atomic<int> refused{0};
  {
    Recorder rec(s.get(), o);
    int accepted = 0;
    {
      // Hold the store's lock: the writer blocks on its first record, the queue fills.
      std::lock_guard lock(StoreAccess::impl(*s).mutex);
      for (int i = 0; i < 12; ++i) accepted += rec.Push(Entry("command", i));
    }
    EXPECT_TRUE(rec.Flush());
    EXPECT_GE(rec.dropped(), 7);
    EXPECT_EQ(rec.dropped() + accepted, 12);
    EXPECT_EQ(rec.written(), accepted);

  }
  {
    // An event of an unknown run fails alone; the records queued with it are written.
    Recorder rec(s.get());
    EventRecord bad;
    bad.run = "nope";
    bad.seq = 1;
    {
      std::lock_guard lock(StoreAccess::impl(*s).mutex);
      ASSERT_TRUE(rec.Push(Entry("before", 0)));
      ASSERT_TRUE(rec.Push(bad, [&](bool ok) { refused += !ok; }));
      ASSERT_TRUE(rec.Push(Entry("after", 0)));
      ASSERT_TRUE(rec.Push(Entry("after", 1)));
    }
    EXPECT_FALSE(rec.Flush());
    EXPECT_EQ(rec.failed(), 1);
    EXPECT_NE(rec.last_error().find("no run nope"), std::string::npos) << rec.last_error();
    EXPECT_EQ(rec.written(), 3);
  }
  EXPECT_EQ(refused.load(), 1);
  EXPECT_TRUE(s->Verify().ok);
}

TEST_F(StoreTest, UsersPasswordsAndRoles) {
  auto s = Open();
  std::string error;
  EXPECT_FALSE(s->AddUser("Bad Name", Role::kOperator, "password1", &error));
  EXPECT_NE(error.find("invalid user name"), std::string::npos);
  EXPECT_FALSE(s->AddUser("bob", Role::kOperator, "short", &error));
  EXPECT_NE(error.find("too short"), std::string::npos);
  ASSERT_TRUE(s->AddUser("bob", Role::kOperator, "correct horse", &error)) << error;
  EXPECT_FALSE(s->AddUser("bob", Role::kAdmin, "another one", &error));
  EXPECT_NE(error.find("already exists"), std::string::npos);
  EXPECT_EQ(RawText("SELECT substr(hash, 1, 10) FROM users WHERE name = 'bob'"), "$argon2id$");

  auto u = s->CheckPassword("bob", "correct horse", &error);
  ASSERT_TRUE(u) << error;
  EXPECT_EQ(u->role, Role::kOperator);
  EXPECT_FALSE(s->CheckPassword("bob", "wrong horse", &error));
  EXPECT_NE(error.find("wrong password"), std::string::npos);
  EXPECT_FALSE(s->CheckPassword("nobody", "correct horse", &error));
  EXPECT_NE(error.find("no user nobody"), std::string::npos);

  ASSERT_TRUE(s->SetRole("bob", Role::kEngineer, &error));
  EXPECT_EQ(s->FindUser("bob", &error)->role, Role::kEngineer);
  EXPECT_FALSE(s->SetRole("nobody", Role::kEngineer, &error));
  ASSERT_TRUE(s->SetDisabled("bob", true, &error));
  EXPECT_FALSE(s->CheckPassword("bob", "correct horse", &error));
  EXPECT_NE(error.find("disabled"), std::string::npos);
  EXPECT_FALSE(s->CreateSession("bob", 60, &error));
  ASSERT_TRUE(s->SetDisabled("bob", false, &error));
  EXPECT_EQ(s->Users(&error).size(), 1u);

  EXPECT_EQ(RoleName(Role::kAdmin), std::string("admin"));
  EXPECT_EQ(ParseRole("engineer"), Role::kEngineer);
  EXPECT_FALSE(ParseRole("root"));
}

TEST_F(StoreTest, SessionsExpireAndForgedTokensAreRefused) {
  auto s = Open();
  std::string error;
  // No password is needed for sessions: a row is enough (keeps Argon2 calls few).
  ASSERT_EQ(RawSql("INSERT INTO users(name, role, hash, created) VALUES('eve', 'viewer', 'x', 0)"),
            "");
  auto sess = s->CreateSession("eve", 60, &error);
  ASSERT_TRUE(sess) << error;
  EXPECT_EQ(sess->token.size(), 64u);
  EXPECT_EQ(sess->csrf.size(), 64u);
  EXPECT_NE(sess->token, sess->csrf);
  EXPECT_EQ(RawText("SELECT count(*) FROM sessions WHERE token_hash = '" + sess->token + "'"), "0");
  auto found = s->FindSession(sess->token, &error);
  ASSERT_TRUE(found) << error;
  EXPECT_EQ(found->user, "eve");
  EXPECT_EQ(found->csrf, sess->csrf);
  EXPECT_EQ(found->role, Role::kViewer);

  std::string forged = sess->token;
  forged[0] = forged[0] == 'a' ? 'b' : 'a';
  EXPECT_FALSE(s->FindSession(forged, &error));
  EXPECT_FALSE(s->FindSession("", &error));

  ASSERT_TRUE(s->TouchSession(sess->token, WallNow() - 1, &error));
  EXPECT_FALSE(s->FindSession(sess->token, &error));
  EXPECT_NE(error.find("expired"), std::string::npos);
  ASSERT_TRUE(s->TouchSession(sess->token, WallNow() + 60, &error));
  EXPECT_TRUE(s->FindSession(sess->token, &error));
  ASSERT_TRUE(s->DeleteSession(sess->token, &error));
  EXPECT_FALSE(s->FindSession(sess->token, &error));

  auto brief = s->CreateSession("eve", 0.05, &error);
  ASSERT_TRUE(brief);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_FALSE(s->FindSession(brief->token, &error));
}

TEST_F(StoreTest, PasswordChangeEndsTheUsersSessions) {
  auto s = Open();
  std::string error;
  ASSERT_TRUE(s->AddUser("eve", Role::kOperator, "eve-password-1", &error)) << error;
  ASSERT_EQ(RawSql("INSERT INTO users(name, role, hash, created) VALUES('bob', 'viewer', 'x', 0)"), "");
  auto a = s->CreateSession("eve", 60, &error);
  auto b = s->CreateSession("eve", 60, &error);
  auto c = s->CreateSession("eve", 60, &error);
  auto other = s->CreateSession("bob", 60, &error);
  ASSERT_TRUE(a && b && c && other) << error;
  const auto before = s->AccessRevision(&error);
  // As the API does it for a user's own change: all but the session that made it end.
  ASSERT_TRUE(s->SetPassword("eve", "eve-password-2", &error, a->token)) << error;
  EXPECT_TRUE(s->FindSession(a->token, &error));
  EXPECT_FALSE(s->FindSession(b->token, &error));
  EXPECT_FALSE(s->FindSession(c->token, &error));
  EXPECT_TRUE(s->FindSession(other->token, &error)) << "another user's session";
  EXPECT_GT(*s->AccessRevision(&error), *before) << "servers check their sessions again";
  // As `gradeflow users passwd` does it: every session ends.
  ASSERT_TRUE(s->SetPassword("eve", "eve-password-3", &error)) << error;
  EXPECT_FALSE(s->FindSession(a->token, &error));
  EXPECT_TRUE(s->CheckPassword("eve", "eve-password-3", &error)) << error;
  EXPECT_FALSE(s->SetPassword("nobody", "password-4", &error));
}

TEST_F(StoreTest, DatabaseFilesCreatedPrivate) {
  const mode_t saved = ::umask(022);
  {
    auto s = Open();
    ASSERT_TRUE(s);
    Append(s.get(), 2);
    for (const char* suffix : {"", "-wal", "-shm"}) {
      struct stat sb {};
      ASSERT_EQ(::stat((db_ + suffix).c_str(), &sb), 0) << suffix;
      EXPECT_EQ(sb.st_mode & 0777, 0600u) << "records.db" << suffix;
    }
  }
  ::umask(saved);
}

TEST_F(StoreTest, ApiKeysCheckAndRevoke) {
  auto s = Open();
  std::string error, full;
  auto k = s->CreateApiKey("historian", Role::kOperator, &full, &error);
  ASSERT_TRUE(k) << error;
  EXPECT_EQ(k->id.rfind("k_", 0), 0u);
  EXPECT_EQ(full.rfind(k->id + ".", 0), 0u);
  const std::string secret = full.substr(k->id.size() + 1);
  EXPECT_EQ(RawText("SELECT count(*) FROM api_keys WHERE secret_hash = '" + secret + "'"), "0");
  auto c = s->CheckApiKey(full, &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->name, "historian");
  EXPECT_EQ(c->role, Role::kOperator);
  std::string wrong = full;
  wrong.back() = wrong.back() == '0' ? '1' : '0';
  EXPECT_FALSE(s->CheckApiKey(wrong, &error));
  EXPECT_NE(error.find("wrong secret"), std::string::npos);
  EXPECT_FALSE(s->CheckApiKey("nonsense", &error));
  ASSERT_TRUE(s->RevokeApiKey(k->id, &error));
  EXPECT_FALSE(s->CheckApiKey(full, &error));
  EXPECT_NE(error.find("revoked"), std::string::npos);
  EXPECT_FALSE(s->RevokeApiKey("k_missing", &error));
  ASSERT_EQ(s->ApiKeys(&error).size(), 1u);
  EXPECT_TRUE(s->ApiKeys(&error)[0].revoked);
}

// The access revision moves with every change of a user's role, password or state and every
// key revocation, made on any connection to the database; a refused change leaves it.
TEST_F(StoreTest, AccessRevisionMovesWithEveryAccessChange) {
  auto server = Open();
  auto cli = Open();  // another handle on the same file, as the command line opens it
  std::string error;
  ASSERT_TRUE(cli->AddUser("anna", Role::kOperator, "anna-password", &error)) << error;
  auto rev = [&](Store& s) {
    auto r = s.AccessRevision(&error);
    EXPECT_TRUE(r.has_value()) << error;
    return r.value_or(-1);
  };
  const std::int64_t r0 = rev(*server);
  EXPECT_EQ(rev(*cli), r0);
  ASSERT_TRUE(cli->SetRole("anna", Role::kViewer, &error)) << error;
  EXPECT_EQ(rev(*server), r0 + 1) << "seen by the other handle";
  ASSERT_TRUE(cli->SetPassword("anna", "anna-password-2", &error)) << error;
  EXPECT_EQ(rev(*server), r0 + 2);
  auto session = server->CreateSession("anna", 600, &error);
  ASSERT_TRUE(session.has_value()) << error;
  ASSERT_TRUE(cli->SetDisabled("anna", true, &error)) << error;
  EXPECT_EQ(rev(*server), r0 + 3);
  EXPECT_FALSE(server->FindSession(session->token, &error)) << "disabling ends the sessions";
  ASSERT_TRUE(cli->SetDisabled("anna", false, &error)) << error;
  EXPECT_EQ(rev(*server), r0 + 4);
  EXPECT_FALSE(server->FindSession(session->token, &error)) << "enabling does not bring them back";
  std::string secret;
  auto key = server->CreateApiKey("historian", Role::kOperator, &secret, &error);
  ASSERT_TRUE(key.has_value()) << error;
  EXPECT_EQ(rev(*server), r0 + 4) << "a new key changes nothing known";
  ASSERT_TRUE(cli->RevokeApiKey(key->id, &error)) << error;
  EXPECT_EQ(rev(*server), r0 + 5);
  EXPECT_FALSE(cli->SetRole("nobody", Role::kAdmin, &error));
  EXPECT_FALSE(cli->RevokeApiKey("k_nope", &error));
  EXPECT_EQ(rev(*server), r0 + 5) << "refused changes leave it";
  server.reset();
  EXPECT_EQ(rev(*Open()), r0 + 5) << "kept in the database";
}

TEST_F(StoreTest, ApprovalsAreKeyedByContentHash) {
  auto s = Open();
  const std::string chart = "<chart name=\"A to B\"/>\n";
  const std::string hash = ContentHash(chart);
  // SHA-256 of "abc" (FIPS 180-2 test vector).
  EXPECT_EQ(ContentHash("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::string error;
  Approval a;
  a.chart_hash = hash;
  a.chart_id = "A-B";
  a.user = "carol";
  a.meaning = "approved for operation";
  ASSERT_TRUE(s->Approve(a, &error)) << error;
  auto f = s->FindApproval(hash, &error);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->user, "carol");
  EXPECT_EQ(f->chart_id, "A-B");
  EXPECT_GT(f->time, 0);
  EXPECT_FALSE(s->FindApproval(ContentHash(chart + " "), &error));  // a changed file
  ASSERT_TRUE(s->Revoke(hash, "dave", &error));
  EXPECT_FALSE(s->FindApproval(hash, &error));
  EXPECT_FALSE(s->Revoke(hash, "dave", &error));
  ASSERT_EQ(s->Approvals(&error).size(), 1u);
  EXPECT_TRUE(s->Approvals(&error)[0].revoked);
}

TEST_F(StoreTest, JournalSaveLoadClear) {
  auto s = Open();
  std::string error;
  EXPECT_FALSE(s->LoadJournal(&error));
  ASSERT_TRUE(s->SaveJournal(Json{{"plant", {{"t", 1.25}}}}, &error)) << error;
  ASSERT_TRUE(s->SaveJournal(Json{{"plant", {{"t", 2.5}}}, {"runs", Json::array()}}, &error));
  auto j = s->LoadJournal(&error);
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["plant"]["t"], 2.5);
  EXPECT_EQ(RawText("SELECT count(*) FROM journal"), "1");
  ASSERT_TRUE(s->ClearJournal(&error));
  EXPECT_FALSE(s->LoadJournal(&error));
}

TEST_F(StoreTest, RunsAndQueries) {
  auto s = Open();
  std::string error;
  RunRecord r;
  r.id = "r1";
  r.chart_id = "A-B";
  r.chart_hash = "h1";
  r.from_grade = "A";
  r.to_grade = "B";
  r.mode = "semi";
  r.user = "alice";
  r.started = 100;
  r.plant_started = 12.5;
  ASSERT_TRUE(s->BeginRun(r, {"x1"}, &error)) << error;
  EXPECT_FALSE(s->BeginRun(r, {"x1"}, &error));
  EXPECT_NE(error.find("already recorded"), std::string::npos) << error;
  r.id = "r2";
  r.chart_id = "B-C";
  r.started = 200;
  ASSERT_TRUE(s->BeginRun(r, {}, &error));
  ASSERT_TRUE(s->EndRun("r1", 150, "completed", &error));
  EXPECT_FALSE(s->EndRun("r9", 150, "completed", &error));
  RunQuery q;
  EXPECT_EQ(s->Runs(q, &error).size(), 2u);
  q.chart_id = "B-C";
  ASSERT_EQ(s->Runs(q, &error).size(), 1u);
  q = {};
  q.since = 150;
  ASSERT_EQ(s->Runs(q, &error).size(), 1u);
  EXPECT_EQ(s->Runs(q, &error)[0].id, "r2");
  // Newest first under the limit (the run history's order), or oldest first when asked.
  error.clear();
  r.id = "r3";
  r.started = 300;
  ASSERT_TRUE(s->BeginRun(r, {}, &error)) << error;
  r.id = "r4";  // started in the same second as r3: the one recorded later comes first
  ASSERT_TRUE(s->BeginRun(r, {}, &error)) << error;
  const auto ids = [&](const RunQuery& query) {
    std::vector<std::string> out;
    for (const auto& run : s->Runs(query, &error)) out.push_back(run.id);
    return out;
  };
  q = {};
  EXPECT_EQ(ids(q), (std::vector<std::string>{"r4", "r3", "r2", "r1"}));
  q.limit = 2;
  EXPECT_EQ(ids(q), (std::vector<std::string>{"r4", "r3"})) << "the newest two";
  q.oldest_first = true;
  EXPECT_EQ(ids(q), (std::vector<std::string>{"r1", "r2"})) << "the oldest two";
  q.limit = 10;
  q.until = 250;
  EXPECT_EQ(ids(q), (std::vector<std::string>{"r1", "r2"}));
  q.oldest_first = false;
  EXPECT_EQ(ids(q), (std::vector<std::string>{"r2", "r1"}));
  EXPECT_TRUE(error.empty()) << error;
  auto r1 = s->FindRun("r1", &error);
  ASSERT_TRUE(r1);
  EXPECT_EQ(r1->ended, 150);
  EXPECT_EQ(r1->plant_started, 12.5);
  EXPECT_EQ(r1->mode, "semi");
  EXPECT_FALSE(s->FindRun("r9", &error));
  EXPECT_FALSE(s->AddEvents({EventRecord{"r9", 1, 0, Json::object()}}, &error));
  EXPECT_NE(error.find("no run r9"), std::string::npos) << error;
  EXPECT_FALSE(s->AddTrend({TrendRecord{"r9", 1, {1.0}}}, &error));
}

TEST_F(StoreTest, ReopenKeepsEverything) {
  std::string error, full;
  {
    auto s = Open();
    Append(s.get(), 3);
    ASSERT_EQ(RawSql("INSERT INTO users(name, role, hash, created) VALUES('eve', 'admin', 'x', 0)"),
              "");
    ASSERT_TRUE(s->CreateApiKey("scada", Role::kViewer, &full, &error));
    ASSERT_TRUE(s->SaveJournal(Json{{"k", 1}}, &error));
    ASSERT_TRUE(s->BeginRun(RunRecord{"r1", "A-B", "h", "A", "B", "auto", "eve", 1, 0, "", 0},
                            {"x"}, &error));
    ASSERT_TRUE(s->AddTrend({TrendRecord{"r1", 0.5, {3.25}}}, &error));
    ASSERT_TRUE(s->Approve(Approval{"h", "A-B", "eve", 0, "ok", false}, &error));
  }
  auto s = Open();
  EXPECT_TRUE(s->FindUser("eve", &error));
  EXPECT_TRUE(s->CheckApiKey(full, &error));
  EXPECT_EQ(s->LoadJournal(&error)->at("k"), 1);
  EXPECT_TRUE(s->FindRun("r1", &error));
  EXPECT_TRUE(s->FindApproval("h", &error));
  std::vector<TrendRecord> samples;
  ASSERT_TRUE(s->Trend("r1", 0, 1, nullptr, &samples, &error));
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].values[0], 3.25);
  Append(s.get(), 2);  // the chain continues across the reopen
  const VerifyReport r = s->Verify();
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.entries, 5);
  EXPECT_EQ(RawText("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(RawText("SELECT version FROM schema_version"), "1");
}

TEST(Utf8Test, ChecksAndRepairs) {
  std::size_t bad = 99;
  EXPECT_TRUE(IsUtf8("plain ascii"));
  EXPECT_TRUE(IsUtf8("gr\xC3\xBC\xC3\x9F \xE2\x82\xAC \xF0\x9F\x98\x80"));  // ü ß € 😀
  EXPECT_FALSE(IsUtf8("ab\xFF", &bad));
  EXPECT_EQ(bad, 2u);
  EXPECT_FALSE(IsUtf8("\xC0\xAF", &bad));          // overlong '/'
  EXPECT_EQ(bad, 0u);
  EXPECT_FALSE(IsUtf8("x\xED\xA0\x80", &bad));     // a surrogate (U+D800)
  EXPECT_EQ(bad, 1u);
  EXPECT_FALSE(IsUtf8("\xF4\x90\x80\x80"));         // above U+10FFFF
  EXPECT_FALSE(IsUtf8("\xE2\x82"));                 // cut short
  EXPECT_EQ(ToUtf8("a\xFF" "b"), "a\xEF\xBF\xBD" "b");
  EXPECT_EQ(ToUtf8("\xE2\x82"), "\xEF\xBF\xBD\xEF\xBF\xBD");
  EXPECT_EQ(ToUtf8("gr\xC3\xBC\xC3\x9F"), "gr\xC3\xBC\xC3\x9F");
  // Bounded: cut at a character boundary, with an ellipsis.
  EXPECT_EQ(ToUtf8("abcdef", 4), "abcd\xE2\x80\xA6");
  EXPECT_EQ(ToUtf8("ab\xC3\xBC", 3), "ab\xE2\x80\xA6");
  EXPECT_EQ(ToUtf8("abc", 3), "abc");
  EXPECT_TRUE(IsUtf8(ToUtf8(std::string("\x80\xBF\xF8\xFE\xFF\xC2", 6), 5)));
}

TEST_F(StoreTest, EntriesAreStoredAsValidUtf8) {
  auto s = Open();
  AuditEntry e = Entry("request", 0);
  e.target = "POST /api/v1/\xFF";
  e.user = "\xC3";
  e.message = "bad \xFE byte";
  e.what = Json{{"raw", std::string("\xFF\xFE")}};
  std::string error;
  ASSERT_TRUE(s->Append(&e, &error)) << error;
  EXPECT_EQ(RawText("SELECT target FROM audit WHERE seq = 1"), "POST /api/v1/\xEF\xBF\xBD");
  EXPECT_EQ(RawText("SELECT user FROM audit WHERE seq = 1"), "\xEF\xBF\xBD");
  EXPECT_TRUE(IsUtf8(RawText("SELECT what FROM audit WHERE seq = 1")));
  EXPECT_TRUE(s->Verify().ok) << s->Verify().message;  // the MAC covers what is stored
  auto v = s->Audit({}, &error);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].target, "POST /api/v1/\xEF\xBF\xBD");
  EXPECT_NO_THROW((void)v[0].what.dump());
}

TEST_F(StoreTest, BadBytesWrittenByOthersAreReadSanitized) {
  { auto s = Open(); Append(s.get(), 2); }
  // A row with raw 0xFF bytes, as older versions wrote them (INSERT is not refused by the
  // triggers); its MAC is not right, which Verify reports.
  ASSERT_EQ(RawSql("INSERT INTO audit(seq, time, user, role, client, action, target, what, "
                   "old_value, new_value, reason, result, status, message, mac) VALUES(3, 1e9, "
                   "CAST(X'61FF' AS TEXT), '', '127.0.0.1', 'request', "
                   "CAST(X'504F5354202F6170692F76312FFF' AS TEXT), CAST(X'7B22FF' AS TEXT), "
                   "'null', CAST(X'22FF22' AS TEXT), CAST(X'FF' AS TEXT), 'refused', 401, "
                   "CAST(X'FE' AS TEXT), CAST(X'FF' AS TEXT))"),
            "");
  ASSERT_EQ(RawSql("INSERT INTO runs(id, chart_id, chart_hash, from_grade, to_grade, mode, user, "
                   "started, ended, final_state, plant_started, trend_columns) VALUES('r9', "
                   "CAST(X'63FF' AS TEXT), 'h', 'A', 'B', 'auto', CAST(X'FF' AS TEXT), 1, 0, "
                   "CAST(X'FF' AS TEXT), 1, CAST(X'5B22FF225D' AS TEXT))"),
            "");
  // Appended behind the store's back, the row does not match the keyed head: a normal open
  // refuses the store, examining it (audit verify / export) reads every row.
  EXPECT_NE(Refusal({}).find("does not match its recorded head"), std::string::npos);
  auto s = Inspect();
  std::string error;
  std::vector<AuditEntry> v;
  ASSERT_NO_THROW(v = s->Audit({}, &error));
  EXPECT_EQ(error, "");
  ASSERT_EQ(v.size(), 3u);
  const AuditEntry& bad = v[2];
  EXPECT_EQ(bad.target, "POST /api/v1/\xEF\xBF\xBD");
  EXPECT_EQ(bad.user, "a\xEF\xBF\xBD");
  for (const std::string* f : {&bad.user, &bad.target, &bad.reason, &bad.message, &bad.mac})
    EXPECT_TRUE(IsUtf8(*f)) << *f;
  // what: not JSON (a cut string), kept as text; new_value: a JSON string with a bad byte.
  std::string dumped;
  ASSERT_NO_THROW(dumped = bad.what.dump() + bad.old_value.dump() + bad.new_value.dump());
  EXPECT_TRUE(IsUtf8(dumped)) << dumped;
  const VerifyReport r = s->Verify();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.first_bad, 3);
  // Runs too.
  auto run = s->FindRun("r9", &error);
  ASSERT_TRUE(run) << error;
  EXPECT_EQ(run->chart_id, "c\xEF\xBF\xBD");
  EXPECT_TRUE(IsUtf8(run->user) && IsUtf8(run->final_state));
  std::vector<std::string> columns;
  ASSERT_TRUE(s->Trend("r9", 0, 1e300, &columns, nullptr, &error)) << error;
  for (const auto& c : columns) EXPECT_TRUE(IsUtf8(c));
  for (const auto& x : s->Runs({}, &error)) EXPECT_TRUE(IsUtf8(x.chart_id));
}

}  // namespace
}  // namespace gradeflow::store

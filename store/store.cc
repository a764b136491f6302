// The durable-records store (store/store.h; schema in docs/records.md): the database and its
// schema, the audit trail with its HMAC chain, runs, events, trends, the recovery journal and
// approvals. Users, sessions and API keys are in users.cc.

#include "store/store.h"
#include "base/text.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <utility>

#include "store/internal.h"
#include "store/utf8.h"

namespace gradeflow::store {

static_assert(std::endian::native == std::endian::little,
              "trend samples are stored as little-endian doubles (docs/records.md)");

namespace {

constexpr int kSchemaVersion = 1;
constexpr std::size_t kKeyBytes = 32;
constexpr const char* kKeyCheckLabel = "gradeflow audit key check v1";
constexpr const char* kKeyCheckLabel2 = "gradeflow audit key check v2";

std::string DumpJson(const Json& j) {
  // Never throws: invalid UTF-8 in strings is replaced rather than refused.
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

/// Stored JSON text as JSON; text that is not JSON (rows written by hand or by older versions)
/// as a string, made valid UTF-8. Never throws.
Json ParseJson(const std::string& text) {
  Json j = Json::parse(text, nullptr, false);
  return j.is_discarded() ? Json(ToUtf8(text)) : j;
}

std::string FormatDouble(double v) { return FormatSignificant(v, 17); }

/// HMAC-SHA-256 of the concatenation of parts, keyed with `key` (any length).
std::string Hmac(const std::string& key, std::initializer_list<std::string_view> parts) {
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, reinterpret_cast<const unsigned char*>(key.data()), key.size());
  for (auto p : parts)
    crypto_auth_hmacsha256_update(&st, reinterpret_cast<const unsigned char*>(p.data()), p.size());
  unsigned char mac[crypto_auth_hmacsha256_BYTES];
  crypto_auth_hmacsha256_final(&st, mac);
  sodium_memzero(&st, sizeof st);
  return Hex(std::string_view(reinterpret_cast<const char*>(mac), sizeof mac));
}

/// The stored (text) form of an entry's fields, in the order of the MAC's canonical form.
struct EntryText {
  std::string seq, time, user, role, client, action, target, what, old_value, new_value, reason,
      result, status, message;
};

/// Canonical serialization: every field as "<byte length>:<bytes>", in a fixed order.
std::string Canonical(const EntryText& e) {
  std::string out;
  for (const std::string* f :
       {&e.seq, &e.time, &e.user, &e.role, &e.client, &e.action, &e.target, &e.what,
        &e.old_value, &e.new_value, &e.reason, &e.result, &e.status, &e.message}) {
    out += std::to_string(f->size());
    out += ':';
    out += *f;
  }
  return out;
}

std::string EntryMac(const std::string& key, const std::string& prev_mac, const EntryText& e) {
  return Hmac(key, {prev_mac, Canonical(e)});
}

/// The keyed head tag: proves which entry was the newest when the product last wrote.
std::string HeadTag(const std::string& key, std::int64_t seq, const std::string& mac) {
  const std::string s = std::to_string(seq);
  return s + ":" + Hmac(key, {"head:", s, ":", mac});
}

bool SetMeta(sqlite3* db, const char* name, const std::string& value, std::string* error) {
  Stmt st(db, "INSERT INTO meta(name, value) VALUES(?1, ?2) "
              "ON CONFLICT(name) DO UPDATE SET value = excluded.value");
  if (!st.ok()) return Fail(error, st.Error("meta"));
  st.Bind(1, std::string_view(name)).Bind(2, value);
  return st.Run("meta", error);
}

std::optional<std::string> GetMeta(sqlite3* db, const char* name) {
  Stmt st(db, "SELECT value FROM meta WHERE name = ?1");
  if (!st.ok()) return std::nullopt;
  st.Bind(1, std::string_view(name));
  if (st.Step() != SQLITE_ROW) return std::nullopt;
  return st.Text(0);
}

const char* kSchema = R"SQL(
CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS audit (
  seq INTEGER PRIMARY KEY,
  time REAL NOT NULL,
  user TEXT NOT NULL,
  role TEXT NOT NULL,
  client TEXT NOT NULL,
  action TEXT NOT NULL,
  target TEXT NOT NULL,
  what TEXT NOT NULL,
  old_value TEXT NOT NULL,
  new_value TEXT NOT NULL,
  reason TEXT NOT NULL,
  result TEXT NOT NULL,
  status INTEGER NOT NULL,
  message TEXT NOT NULL,
  mac TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS audit_time ON audit(time);
CREATE TRIGGER IF NOT EXISTS audit_no_update BEFORE UPDATE ON audit
  BEGIN SELECT RAISE(ABORT, 'audit entries are append-only: UPDATE refused'); END;
CREATE TRIGGER IF NOT EXISTS audit_no_delete BEFORE DELETE ON audit
  BEGIN SELECT RAISE(ABORT, 'audit entries are append-only: DELETE refused'); END;
CREATE TABLE IF NOT EXISTS runs (
  id TEXT PRIMARY KEY,
  chart_id TEXT NOT NULL,
  chart_hash TEXT NOT NULL,
  from_grade TEXT NOT NULL,
  to_grade TEXT NOT NULL,
  mode TEXT NOT NULL,
  user TEXT NOT NULL,
  started REAL NOT NULL,
  ended REAL NOT NULL DEFAULT 0,
  final_state TEXT NOT NULL DEFAULT '',
  plant_started REAL NOT NULL,
  trend_columns TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS runs_started ON runs(started);
CREATE TABLE IF NOT EXISTS events (
  run TEXT NOT NULL REFERENCES runs(id),
  seq INTEGER NOT NULL,
  wall REAL NOT NULL,
  event TEXT NOT NULL,
  PRIMARY KEY (run, seq)) WITHOUT ROWID;
CREATE INDEX IF NOT EXISTS events_seq ON events(seq);
CREATE TABLE IF NOT EXISTS server_events (
  seq INTEGER PRIMARY KEY,
  wall REAL NOT NULL,
  event TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trend (
  run TEXT NOT NULL REFERENCES runs(id),
  time REAL NOT NULL,
  vals BLOB NOT NULL);
CREATE INDEX IF NOT EXISTS trend_run_time ON trend(run, time);
CREATE TABLE IF NOT EXISTS journal (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  saved REAL NOT NULL,
  doc TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS approvals (
  id INTEGER PRIMARY KEY,
  chart_hash TEXT NOT NULL,
  chart_id TEXT NOT NULL,
  user TEXT NOT NULL,
  time REAL NOT NULL,
  meaning TEXT NOT NULL,
  revoked INTEGER NOT NULL DEFAULT 0,
  revoked_by TEXT NOT NULL DEFAULT '',
  revoked_time REAL NOT NULL DEFAULT 0);
CREATE INDEX IF NOT EXISTS approvals_hash ON approvals(chart_hash);
)SQL";

/// Reads (or, when absent and `may_create`, creates) the key file. @returns false with *error.
bool LoadKey(const std::string& path, bool may_create, std::string* key, std::string* error) {
  struct stat sb {};
  if (::stat(path.c_str(), &sb) != 0) {
    if (errno != ENOENT)
      return Fail(error, "audit key file " + path + ": " + std::strerror(errno));
    if (!may_create)
      return Fail(error, "audit key file " + path +
                             " does not exist, but the database already has audit entries "
                             "signed with a key: give the key file of this database (--key)");
    unsigned char bytes[kKeyBytes];
    randombytes_buf(bytes, sizeof bytes);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0)
      return Fail(error, "cannot create audit key file " + path + ": " + std::strerror(errno));
    bool ok = ::fchmod(fd, 0600) == 0 &&
              ::write(fd, bytes, sizeof bytes) == static_cast<ssize_t>(sizeof bytes) &&
              ::fsync(fd) == 0;
    const int saved = errno;
    ::close(fd);
    if (!ok) {
      ::unlink(path.c_str());
      sodium_memzero(bytes, sizeof bytes);
      return Fail(error, "cannot write audit key file " + path + ": " + std::strerror(saved));
    }
    key->assign(reinterpret_cast<const char*>(bytes), sizeof bytes);
    sodium_memzero(bytes, sizeof bytes);
    return true;
  }
  if (!S_ISREG(sb.st_mode)) return Fail(error, "audit key file " + path + " is not a regular file");
  if (sb.st_mode & 077) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(sb.st_mode & 07777));
    return Fail(error, "audit key file " + path + " is accessible by group or others (mode " +
                           mode + "); refusing to use it: chmod 600 " + path);
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Fail(error, "cannot open audit key file " + path + ": " + std::strerror(errno));
  std::string bytes;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int saved = errno;
      ::close(fd);
      return Fail(error, "cannot read audit key file " + path + ": " + std::strerror(saved));
    }
    if (n == 0) break;
    bytes.append(buf, static_cast<std::size_t>(n));
    if (bytes.size() > (1u << 20)) {
      ::close(fd);
      return Fail(error, "audit key file " + path + " is larger than 1 MiB: not a key file");
    }
  }
  ::close(fd);
  sodium_memzero(buf, sizeof buf);
  if (bytes.size() < kKeyBytes)
    return Fail(error, "audit key file " + path + " holds " + std::to_string(bytes.size()) +
                           " bytes; an audit key needs at least " + std::to_string(kKeyBytes) +
                           " random bytes");
  *key = std::move(bytes);
  return true;
}

EntryText ToText(const AuditEntry& e) {
  EntryText t;
  t.seq = std::to_string(e.seq);
  t.time = FormatDouble(e.time);
  t.user = e.user;
  t.role = e.role;
  t.client = e.client;
  t.action = e.action;
  t.target = e.target;
  t.what = DumpJson(e.what);
  t.old_value = DumpJson(e.old_value);
  t.new_value = DumpJson(e.new_value);
  t.reason = e.reason;
  t.result = e.result;
  t.status = std::to_string(e.status);
  t.message = e.message;
  return t;
}

constexpr const char* kAuditColumns =
    "seq, time, user, role, client, action, target, what, old_value, new_value, reason, result, "
    "status, message, mac";

/// Reads an audit row (columns as kAuditColumns) as stored text and as an entry.
void ReadAuditRow(const Stmt& st, EntryText* text, AuditEntry* entry) {
  EntryText t;
  t.seq = std::to_string(st.Int(0));
  t.time = FormatDouble(st.Real(1));
  t.user = st.Text(2);
  t.role = st.Text(3);
  t.client = st.Text(4);
  t.action = st.Text(5);
  t.target = st.Text(6);
  t.what = st.Text(7);
  t.old_value = st.Text(8);
  t.new_value = st.Text(9);
  t.reason = st.Text(10);
  t.result = st.Text(11);
  t.status = std::to_string(st.Int(12));
  t.message = st.Text(13);
  if (entry) {  // as valid UTF-8 (rows of older versions may hold any bytes); `text` as stored
    entry->seq = st.Int(0);
    entry->time = st.Real(1);
    entry->user = ToUtf8(t.user);
    entry->role = ToUtf8(t.role);
    entry->client = ToUtf8(t.client);
    entry->action = ToUtf8(t.action);
    entry->target = ToUtf8(t.target);
    entry->what = ParseJson(t.what);
    entry->old_value = ParseJson(t.old_value);
    entry->new_value = ParseJson(t.new_value);
    entry->reason = ToUtf8(t.reason);
    entry->result = ToUtf8(t.result);
    entry->status = static_cast<int>(st.Int(12));
    entry->message = ToUtf8(t.message);
    entry->mac = ToUtf8(st.Text(14));
  }
  if (text) *text = std::move(t);
}

std::string RunColumns() {
  return "id, chart_id, chart_hash, from_grade, to_grade, mode, user, started, ended, "
         "final_state, plant_started";
}

RunRecord ReadRun(const Stmt& st) {
  RunRecord r;
  r.id = st.Utf8(0);
  r.chart_id = st.Utf8(1);
  r.chart_hash = st.Utf8(2);
  r.from_grade = st.Utf8(3);
  r.to_grade = st.Utf8(4);
  r.mode = st.Utf8(5);
  r.user = st.Utf8(6);
  r.started = st.Real(7);
  r.ended = st.Real(8);
  r.final_state = st.Utf8(9);
  r.plant_started = st.Real(10);
  return r;
}

Approval ReadApproval(const Stmt& st) {
  Approval a;
  a.chart_hash = st.Utf8(0);
  a.chart_id = st.Utf8(1);
  a.user = st.Utf8(2);
  a.time = st.Real(3);
  a.meaning = st.Utf8(4);
  a.revoked = st.Int(5) != 0;
  return a;
}

/// Runs `body` under the store's lock in one transaction.
template <typename F>
bool InTransaction(Store::Impl& s, std::string* error, F&& body) {
  std::lock_guard lock(s.mutex);
  Transaction tx(s.db);
  if (!tx.Begin(error)) return false;
  if (!body()) {
    tx.Rollback();
    ReloadAuditHead(s);
    return false;
  }
  if (!tx.Commit(error)) {
    ReloadAuditHead(s);
    return false;
  }
  return true;
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Helpers (internal.h)

bool Fail(std::string* error, std::string message) {
  if (error) *error = std::move(message);
  return false;
}

bool SodiumInit() {
  static const bool ok = sodium_init() >= 0;
  return ok;
}

std::string Hex(std::string_view bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 2);
  for (unsigned char c : bytes) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

std::string Sha256Hex(std::string_view bytes) {
  unsigned char h[crypto_hash_sha256_BYTES];
  crypto_hash_sha256(h, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
  return Hex(std::string_view(reinterpret_cast<const char*>(h), sizeof h));
}

std::string RandomHex(std::size_t n) {
  std::string bytes(n, '\0');
  randombytes_buf(bytes.data(), n);
  std::string out = Hex(bytes);
  sodium_memzero(bytes.data(), n);
  return out;
}

bool Exec(sqlite3* db, const char* sql, std::string* error) {
  char* msg = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
    std::string m = msg ? msg : sqlite3_errmsg(db);
    sqlite3_free(msg);
    const char* file = sqlite3_db_filename(db, "main");
    return Fail(error, std::string(file && *file ? file : "database") + ": " + m);
  }
  return true;
}

Stmt::Stmt(sqlite3* db, const char* sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) stmt_ = nullptr;
}
Stmt::~Stmt() { sqlite3_finalize(stmt_); }
Stmt& Stmt::Bind(int i, std::string_view text) {
  sqlite3_bind_text64(stmt_, i, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
  return *this;
}
Stmt& Stmt::BindBlob(int i, const void* data, std::size_t bytes) {
  sqlite3_bind_blob64(stmt_, i, bytes ? data : "", bytes, SQLITE_TRANSIENT);
  return *this;
}
Stmt& Stmt::Bind(int i, double v) {
  sqlite3_bind_double(stmt_, i, v);
  return *this;
}
Stmt& Stmt::Bind(int i, std::int64_t v) {
  sqlite3_bind_int64(stmt_, i, v);
  return *this;
}
Stmt& Stmt::BindNull(int i) {
  sqlite3_bind_null(stmt_, i);
  return *this;
}
int Stmt::Step() { return stmt_ ? sqlite3_step(stmt_) : SQLITE_MISUSE; }
bool Stmt::Run(const char* what, std::string* error) {
  const int rc = Step();
  if (rc == SQLITE_DONE || rc == SQLITE_ROW) return true;
  return Fail(error, Error(what));
}
void Stmt::Reset() { sqlite3_reset(stmt_); }
std::string Stmt::Text(int col) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col))) : "";
}
std::string Stmt::Utf8(int col) const { return ToUtf8(Text(col)); }
std::string Stmt::Blob(int col) const {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, col));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col))) : "";
}
double Stmt::Real(int col) const { return sqlite3_column_double(stmt_, col); }
std::int64_t Stmt::Int(int col) const { return sqlite3_column_int64(stmt_, col); }
bool Stmt::IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
std::string Stmt::Error(const char* what) const {
  const char* file = sqlite3_db_filename(db_, "main");
  return std::string(file && *file ? file : "database") + ": " + what + ": " + sqlite3_errmsg(db_);
}

Transaction::~Transaction() { Rollback(); }
bool Transaction::Begin(std::string* error) {
  if (!Exec(db_, "BEGIN IMMEDIATE", error)) return false;
  open_ = true;
  return true;
}
bool Transaction::Commit(std::string* error) {
  if (!open_) return true;
  if (!Exec(db_, "COMMIT", error)) {
    Rollback();
    return false;
  }
  open_ = false;
  return true;
}
void Transaction::Rollback() {
  if (!open_) return;
  open_ = false;
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

Store::Impl& StoreAccess::impl(Store& s) { return *s.impl_; }

Store::Impl::~Impl() {
  if (revision_stmt) sqlite3_finalize(revision_stmt);
  if (read_db) sqlite3_close_v2(read_db);
  if (db) sqlite3_close_v2(db);
  sodium_memzero(key.data(), key.size());
}

void ReloadAuditHead(Store::Impl& s) {
  Stmt st(s.db, "SELECT seq, mac FROM audit ORDER BY seq DESC LIMIT 1");
  if (st.ok() && st.Step() == SQLITE_ROW) {
    s.last_seq = st.Int(0);
    s.last_mac = st.Text(1);
  } else {
    s.last_seq = 0;
    s.last_mac.clear();
  }
}

// ------------------------------------------------------------------------------------------
// Roles, time, hashes

const char* RoleName(Role r) {
  switch (r) {
    case Role::kViewer: return "viewer";
    case Role::kOperator: return "operator";
    case Role::kEngineer: return "engineer";
    case Role::kAdmin: return "admin";
  }
  return "viewer";
}

std::optional<Role> ParseRole(std::string_view s) {
  for (Role r : {Role::kViewer, Role::kOperator, Role::kEngineer, Role::kAdmin})
    if (s == RoleName(r)) return r;
  return std::nullopt;
}

double WallNow() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

std::string ContentHash(std::string_view bytes) {
  SodiumInit();
  return Sha256Hex(bytes);
}

// ------------------------------------------------------------------------------------------
// Open

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::~Store() = default;
const StoreOptions& Store::options() const { return impl_->options; }
const std::string& Store::id() const { return impl_->id; }

namespace {

/// Opens the database and the key into a new Impl. @returns nullptr with *error.
std::unique_ptr<Store::Impl> OpenImpl(const StoreOptions& options, std::string* error) {
  using Impl = Store::Impl;
  if (!SodiumInit()) return Fail(error, "libsodium cannot be initialised"), nullptr;
  if (options.path.empty()) return Fail(error, "no database file given"), nullptr;
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  if (impl->options.key_file.empty()) impl->options.key_file = options.path + ".key";
  const std::string& path = impl->options.path;
  const std::string& key_path = impl->options.key_file;
  const bool inspect = options.inspect;

  // A database file that is absent or empty holds no records. Beside an existing key file that
  // means they were deleted, emptied or moved: never start afresh without being told to.
  struct stat db_stat {};
  const bool db_present = ::stat(path.c_str(), &db_stat) == 0;
  if (db_present && !S_ISREG(db_stat.st_mode))
    return Fail(error, "database " + path + " is not a regular file"), nullptr;
  const bool db_empty = !db_present || db_stat.st_size == 0;
  struct stat key_stat {};
  const bool key_present = ::stat(key_path.c_str(), &key_stat) == 0;
  if (db_empty && key_present && !options.init) {
    return Fail(error, "database " + path + (db_present ? " is empty" : " does not exist") +
                           ", but its audit key file " + key_path +
                           " does: the records were deleted, emptied or moved. Restore the "
                           "database from a backup, or give --init to start a new, empty store "
                           "(bound to that key)"),
           nullptr;
  }
  if (db_empty && inspect)
    return Fail(error, "database " + path + (db_present ? " is empty" : " does not exist")), nullptr;

  // A new database is created 0600 (whatever the umask): it holds the users' password hashes
  // and the audit trail. SQLite gives its -wal and -shm files the mode of the database file.
  if (!db_present) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0 && errno != EEXIST)
      return Fail(error, "cannot create database " + path + ": " + std::strerror(errno)), nullptr;
    if (fd >= 0) {
      const bool ok = ::fchmod(fd, 0600) == 0;
      const int saved = errno;
      ::close(fd);
      if (!ok) return Fail(error, "cannot chmod 600 database " + path + ": " + std::strerror(saved)), nullptr;
    }
  }
  if (sqlite3_open_v2(path.c_str(), &impl->db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    std::string m = impl->db ? sqlite3_errmsg(impl->db) : "out of memory";
    return Fail(error, "cannot open database " + path + ": " + m), nullptr;
  }
  sqlite3* db = impl->db;
  sqlite3_busy_timeout(db, 10000);
  sqlite3_extended_result_codes(db, 1);
  std::string e;
  auto damaged = [&](const std::string& what) {
    return "database " + path + " is damaged (" + what +
           "): restore it from a backup (docs/records.md, \"Opening a store\")";
  };
  {
    Stmt wal(db, "PRAGMA journal_mode=WAL");
    if (!wal.ok() || wal.Step() != SQLITE_ROW) {
      const int code = sqlite3_errcode(db);
      if (code == SQLITE_CORRUPT || code == SQLITE_NOTADB)
        return Fail(error, damaged(sqlite3_errmsg(db))), nullptr;
      return Fail(error, wal.Error("journal_mode=WAL")), nullptr;
    }
    if (wal.Text(0) != "wal")
      return Fail(error, "database " + path + ": cannot switch to WAL journal mode (got " +
                             wal.Text(0) + ")"),
             nullptr;
  }
  if (!Exec(db, options.synchronous_full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL",
            &e) ||
      !Exec(db, "PRAGMA foreign_keys=ON", &e))
    return Fail(error, e), nullptr;
  if (options.max_bytes > 0) {
    Stmt ps(db, "PRAGMA page_size");
    const std::int64_t page = ps.ok() && ps.Step() == SQLITE_ROW ? ps.Int(0) : 4096;
    const std::string sql =
        "PRAGMA max_page_count=" + std::to_string(std::max<std::int64_t>(1, options.max_bytes / page));
    if (!Exec(db, sql.c_str(), &e)) return Fail(error, e), nullptr;
  }
  if (!db_empty) {
    // SQLite's structural check (pages, free lists, rows against their indexes; no full
    // index cross-check): a truncated or overwritten file is found here, before it is used.
    Stmt qc(db, "PRAGMA quick_check(5)");
    std::string problems;
    int rc = qc.ok() ? qc.Step() : SQLITE_ERROR;
    for (; rc == SQLITE_ROW; rc = qc.Step())
      if (qc.Text(0) != "ok") problems += (problems.empty() ? "" : "; ") + qc.Text(0);
    if (rc != SQLITE_DONE) problems += (problems.empty() ? "" : "; ") + std::string(sqlite3_errmsg(db));
    if (!problems.empty()) {
      if (!inspect) return Fail(error, damaged("SQLite quick_check: " + problems)), nullptr;
      impl->damage = "SQLite quick_check: " + problems;
    }
  }

  Transaction tx(db);
  if (!tx.Begin(&e)) return Fail(error, "database " + path + ": " + e), nullptr;
  bool fresh = false;
  {
    Stmt st(db, "SELECT count(*), sum(name = 'schema_version') FROM sqlite_master WHERE type = 'table'");
    if (!st.ok() || st.Step() != SQLITE_ROW) return Fail(error, damaged(sqlite3_errmsg(db))), nullptr;
    const std::int64_t tables = st.Int(0);
    const bool has_version = st.Int(1) > 0;
    if (!has_version && tables > 0)
      return Fail(error, "database " + path + " is an SQLite database but not a gradeflow records store"),
             nullptr;
    fresh = tables == 0;
    if (fresh && inspect) return Fail(error, "database " + path + " holds no records"), nullptr;
    if (fresh && key_present && !options.init)
      return Fail(error, "database " + path + " holds no records, but its audit key file " + key_path +
                             " exists: the records were deleted or moved. Restore the database from "
                             "a backup, or give --init to start a new, empty store (bound to that key)"),
             nullptr;
    if (has_version) {
      Stmt v(db, "SELECT max(version) FROM schema_version");
      const std::int64_t version = v.ok() && v.Step() == SQLITE_ROW ? v.Int(0) : 0;
      if (version > kSchemaVersion)
        return Fail(error, "database " + path + " has schema version " + std::to_string(version) +
                               "; this gradeflow knows version " +
                               std::to_string(kSchemaVersion) + " and older"),
               nullptr;
    }
  }
  if (!inspect) {
    if (!Exec(db, kSchema, &e) || !CreateUserSchema(db, &e))
      return Fail(error, "creating the schema of " + path + ": " + e), nullptr;
    Stmt v(db, "SELECT count(*) FROM schema_version");
    if (v.ok() && v.Step() == SQLITE_ROW && v.Int(0) == 0) {
      Stmt ins(db, "INSERT INTO schema_version(version) VALUES(?1)");
      ins.Bind(1, kSchemaVersion);
      if (!ins.Run("schema_version", &e)) return Fail(error, e), nullptr;
    }
  }
  // The key and its binding to this store: meta "store_id" (random, made at creation) and
  // "audit_key_check" = "v2:" HMAC(key, label, store id). Stores made before the binding hold
  // a check without the id ("v1") and are given an id at their first open.
  const std::optional<std::string> check = GetMeta(db, "audit_key_check");
  if (!fresh && !check) {
    const std::string m = "the database has no audit key binding (its meta rows are missing)";
    if (!inspect) return Fail(error, damaged(m)), nullptr;
    impl->damage += (impl->damage.empty() ? "" : "; ") + m;
  }
  if (!LoadKey(key_path, fresh, &impl->key, &e)) return Fail(error, e), nullptr;
  impl->id = GetMeta(db, "store_id").value_or("");
  const bool v2 = check && check->rfind("v2:", 0) == 0;
  const auto bound = [&](const std::string& id) {
    return "v2:" + Hmac(impl->key, {kKeyCheckLabel2, ":", id});
  };
  auto same = [](const std::string& a, const std::string& b) {
    return a.size() == b.size() && sodium_memcmp(a.data(), b.data(), a.size()) == 0;
  };
  bool migrate = false;
  if (fresh) {
    impl->id = RandomHex(16);
    migrate = true;
  } else if (check) {
    impl->key_ok = v2 ? !impl->id.empty() && same(*check, bound(impl->id))
                      : same(*check, Hmac(impl->key, {kKeyCheckLabel}));
    migrate = impl->key_ok && !v2;
    if (migrate) impl->id = RandomHex(16);
  } else {
    impl->key_ok = false;
  }
  if (!impl->key_ok && !inspect) {
    return Fail(error, "wrong key: the audit key file " + key_path + " is not the key of database " +
                           path + (impl->id.empty() ? "" : " (store " + impl->id + ")") +
                           ": give the key file this store was created with (--audit-key / --key)"),
           nullptr;
  }
  if (migrate && !inspect) {
    if (!SetMeta(db, "store_id", impl->id, &e) || !SetMeta(db, "audit_key_check", bound(impl->id), &e))
      return Fail(error, e), nullptr;
  }
  // The audit head: the keyed tag of the newest entry. A store always has one from its
  // creation on (seq 0), so removing entries at the end, or the whole trail, is seen here.
  ReloadAuditHead(*impl);
  if (impl->key_ok) {
    const std::optional<std::string> head = GetMeta(db, "audit_head");
    const std::string expected = HeadTag(impl->key, impl->last_seq, impl->last_mac);
    std::string problem;
    if (!head) {
      if (impl->last_seq == 0 && (fresh || migrate)) {
        if (!inspect && !SetMeta(db, "audit_head", expected, &e)) return Fail(error, e), nullptr;
      } else {
        problem = "the audit trail's head record is missing (newest entry " +
                  std::to_string(impl->last_seq) + ")";
      }
    } else if (!same(*head, expected)) {
      const std::int64_t head_seq = std::atoll(head->c_str());
      problem = head_seq > impl->last_seq
                    ? "the audit trail ends at entry " + std::to_string(impl->last_seq) +
                          " but its head names entry " + std::to_string(head_seq) +
                          ": entries were removed or the database was rolled back"
                    : "the audit trail's newest entry (" + std::to_string(impl->last_seq) +
                          ") does not match its recorded head";
    }
    if (!problem.empty()) {
      if (!inspect)
        return Fail(error, "database " + path + ": " + problem +
                               "; restore it from a backup (`gradeflow audit verify --store " +
                               path + "` shows more)"),
               nullptr;
      impl->damage += (impl->damage.empty() ? "" : "; ") + problem;
    }
  }
  if (!tx.Commit(&e)) return Fail(error, "database " + path + ": " + e), nullptr;
  // The access revision's own connection (Store::AccessRevision).
  if (sqlite3_open_v2(path.c_str(), &impl->read_db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    std::string m = impl->read_db ? sqlite3_errmsg(impl->read_db) : "out of memory";
    return Fail(error, "cannot open database " + path + " (second connection): " + m), nullptr;
  }
  sqlite3_busy_timeout(impl->read_db, 10000);
  if (sqlite3_prepare_v2(impl->read_db,
                         "SELECT CAST(value AS INTEGER) FROM meta WHERE name = 'access_revision'",
                         -1, &impl->revision_stmt, nullptr) != SQLITE_OK)
    return Fail(error, std::string("database ") + path + ": access revision query: " +
                           sqlite3_errmsg(impl->read_db)),
           nullptr;
  return impl;
}

}  // namespace

std::unique_ptr<Store> Store::Open(const StoreOptions& options, std::string* error) {
  std::error_code ec;
  const bool existed = !options.path.empty() && std::filesystem::exists(options.path, ec);
  auto impl = OpenImpl(options, error);
  if (!impl) {
    // A database this call created is removed again: a refused open leaves nothing behind.
    if (!existed && !options.path.empty())
      for (const char* suffix : {"", "-wal", "-shm", "-journal"})
        std::filesystem::remove(options.path + suffix, ec);
    return nullptr;
  }
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

// ------------------------------------------------------------------------------------------
// Audit

bool AppendLocked(Store::Impl& s, AuditEntry* entries, std::size_t n, std::string* error) {
  if (s.options.inspect)
    return Fail(error, "database " + s.options.path + " is open for examination only: refusing to append");
  if (!s.key_ok)
    return Fail(error, "audit key file " + s.options.key_file +
                           " does not match the database's audit key: refusing to append");
  if (n == 0) return true;
  ReloadAuditHead(s);  // another process may have appended since
  Stmt ins(s.db,
           "INSERT INTO audit(seq, time, user, role, client, action, target, what, old_value, "
           "new_value, reason, result, status, message, mac) "
           "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)");
  if (!ins.ok()) return Fail(error, ins.Error("audit append"));
  std::int64_t seq = s.last_seq;
  std::string mac = s.last_mac;
  const double now = WallNow();
  for (std::size_t i = 0; i < n; ++i) {
    AuditEntry& e = entries[i];
    e.seq = ++seq;
    // What is stored is valid UTF-8 (requests may carry any bytes); the MAC covers it as stored.
    for (std::string* f : {&e.user, &e.role, &e.client, &e.action, &e.target, &e.reason, &e.result,
                           &e.message})
      if (!IsUtf8(*f)) *f = ToUtf8(*f);
    if (e.time == 0) e.time = now;
    const EntryText t = ToText(e);
    e.mac = EntryMac(s.key, mac, t);
    ins.Reset();
    ins.Bind(1, e.seq).Bind(2, e.time).Bind(3, t.user).Bind(4, t.role).Bind(5, t.client);
    ins.Bind(6, t.action).Bind(7, t.target).Bind(8, t.what).Bind(9, t.old_value);
    ins.Bind(10, t.new_value).Bind(11, t.reason).Bind(12, t.result).Bind(13, e.status);
    ins.Bind(14, t.message).Bind(15, e.mac);
    if (!ins.Run("audit append", error)) return false;
    mac = e.mac;
  }
  if (!SetMeta(s.db, "audit_head", HeadTag(s.key, seq, mac), error)) return false;
  s.last_seq = seq;
  s.last_mac = mac;
  return true;
}

bool Store::Append(AuditEntry* entry, std::string* error) {
  return InTransaction(*impl_, error, [&] { return AppendLocked(*impl_, entry, 1, error); });
}

bool Store::AppendBatch(std::vector<AuditEntry>* entries, std::string* error) {
  return InTransaction(*impl_, error, [&] {
    return AppendLocked(*impl_, entries->data(), entries->size(), error);
  });
}

std::vector<AuditEntry> Store::Audit(const AuditQuery& q, std::string* error) const {
  std::vector<AuditEntry> out;
  std::string sql = std::string("SELECT ") + kAuditColumns + " FROM audit WHERE seq > ?1";
  if (q.since) sql += " AND time >= ?2";
  if (q.until) sql += " AND time <= ?3";
  if (!q.user.empty()) sql += " AND user = ?4";
  if (!q.action.empty()) sql += " AND action = ?5";
  if (!q.target.empty()) sql += " AND target = ?6";
  if (!q.result.empty()) sql += " AND result = ?7";
  sql += " ORDER BY seq LIMIT ?8";
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db, sql.c_str());
  if (!st.ok()) return Fail(error, st.Error("audit query")), out;
  st.Bind(1, q.after_seq);
  if (q.since) st.Bind(2, *q.since);
  if (q.until) st.Bind(3, *q.until);
  if (!q.user.empty()) st.Bind(4, q.user);
  if (!q.action.empty()) st.Bind(5, q.action);
  if (!q.target.empty()) st.Bind(6, q.target);
  if (!q.result.empty()) st.Bind(7, q.result);
  st.Bind(8, static_cast<std::int64_t>(std::min<std::size_t>(q.limit, INT64_MAX)));
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    AuditEntry e;
    ReadAuditRow(st, nullptr, &e);
    out.push_back(std::move(e));
  }
  if (rc != SQLITE_DONE) Fail(error, st.Error("audit query"));
  return out;
}

VerifyReport Store::Verify() const {
  VerifyReport r;
  std::lock_guard lock(impl_->mutex);
  const Impl& s = *impl_;
  if (!s.key_ok) {
    r.message = "wrong key: the audit key file " + s.options.key_file +
                " is not the key of this database (its key check value differs); the chain "
                "cannot be checked";
    return r;
  }
  // One read transaction: a consistent snapshot even while others append.
  std::string e;
  if (!Exec(s.db, "BEGIN", &e)) {
    r.message = "cannot read the audit trail: " + e;
    return r;
  }
  Stmt st(s.db, (std::string("SELECT ") + kAuditColumns + " FROM audit ORDER BY seq").c_str());
  if (!st.ok()) {
    r.message = st.Error("audit verify");
    sqlite3_exec(s.db, "ROLLBACK", nullptr, nullptr, nullptr);
    return r;
  }
  std::int64_t expected = 1, bad_macs = 0, missing = 0;
  std::string prev_mac, first_problem;
  auto problem = [&](std::int64_t seq, std::string what) {
    if (first_problem.empty()) {
      r.first_bad = seq;
      first_problem = std::move(what);
    }
  };
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    EntryText t;
    ReadAuditRow(st, &t, nullptr);
    const std::int64_t seq = st.Int(0);
    const std::string stored = st.Text(14);
    ++r.entries;
    if (seq != expected) {
      missing += seq > expected ? seq - expected : 0;
      problem(seq, seq > expected
                       ? (seq - expected == 1
                              ? "entry " + std::to_string(expected) + " is missing (before " +
                                    std::to_string(seq) + ")"
                              : "entries " + std::to_string(expected) + ".." +
                                    std::to_string(seq - 1) + " are missing (before " +
                                    std::to_string(seq) + ")")
                       : "entry " + std::to_string(seq) + " is out of order");
    }
    const std::string mac = EntryMac(s.key, prev_mac, t);
    if (mac.size() != stored.size() ||
        sodium_memcmp(mac.data(), stored.data(), mac.size()) != 0) {
      ++bad_macs;
      problem(seq, "entry " + std::to_string(seq) +
                       " does not match its MAC (changed, inserted, or its predecessor removed)");
    }
    prev_mac = stored;
    expected = seq + 1;
  }
  if (rc != SQLITE_DONE) {
    r.message = st.Error("audit verify");
    sqlite3_exec(s.db, "ROLLBACK", nullptr, nullptr, nullptr);
    return r;
  }
  // The keyed head tag names the newest entry the product wrote: removing entries at the end
  // (or the whole trail) shows up here.
  const std::optional<std::string> head = GetMeta(s.db, "audit_head");
  sqlite3_exec(s.db, "COMMIT", nullptr, nullptr, nullptr);
  if (head) {
    const auto colon = head->find(':');
    const std::int64_t head_seq = colon == std::string::npos ? -1 : std::atoll(head->c_str());
    if (head_seq != expected - 1 || *head != HeadTag(s.key, head_seq, prev_mac)) {
      if (head_seq > expected - 1)
        problem(expected, "entries " + std::to_string(expected) + ".." +
                              std::to_string(head_seq) + " are missing at the end");
      else
        problem(expected - 1, "the newest entry (" + std::to_string(expected - 1) +
                                  ") does not match the recorded head of the trail");
    }
  } else if (r.entries > 0 || !s.id.empty()) {
    // Every store has a head from its creation on: without one, it was removed.
    problem(r.entries > 0 ? 1 : 0, "the recorded head of the trail is missing");
  }
  r.ok = r.first_bad == 0 && first_problem.empty() && s.damage.empty();
  if (r.ok) {
    r.message = std::to_string(r.entries) + " entries, chain intact";
  } else {
    r.message = std::to_string(r.entries) + " entries checked, chain BROKEN";
    if (!first_problem.empty())
      r.message += ": first problem at seq " + std::to_string(r.first_bad) + ": " + first_problem;
    if (!s.damage.empty()) r.message += "; " + s.damage;
    if (bad_macs) r.message += "; " + std::to_string(bad_macs) + " entries with a wrong MAC";
    if (missing) r.message += "; " + std::to_string(missing) + " entries missing";
  }
  return r;
}

// ------------------------------------------------------------------------------------------
// Runs, events, trends

bool BeginRunLocked(Store::Impl& s, const RunRecord& r,
                    const std::vector<std::string>& trend_columns, std::string* error) {
  if (r.id.empty()) return Fail(error, "run record without an id");
  Stmt st(s.db,
          "INSERT INTO runs(id, chart_id, chart_hash, from_grade, to_grade, mode, user, started, "
          "ended, final_state, plant_started, trend_columns) "
          "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)");
  if (!st.ok()) return Fail(error, st.Error("run begin"));
  // Stored as valid UTF-8 (a chart's id is its file name, which may hold any bytes).
  st.Bind(1, r.id).Bind(2, ToUtf8(r.chart_id)).Bind(3, ToUtf8(r.chart_hash)).Bind(4, ToUtf8(r.from_grade));
  st.Bind(5, ToUtf8(r.to_grade)).Bind(6, ToUtf8(r.mode)).Bind(7, ToUtf8(r.user));
  st.Bind(8, r.started != 0 ? r.started : WallNow());
  st.Bind(9, r.ended).Bind(10, ToUtf8(r.final_state)).Bind(11, r.plant_started);
  st.Bind(12, DumpJson(Json(trend_columns)));
  if (st.Step() != SQLITE_DONE) {
    if (sqlite3_extended_errcode(s.db) == SQLITE_CONSTRAINT_PRIMARYKEY)
      return Fail(error, "run " + r.id + " is already recorded in " + s.options.path);
    return Fail(error, st.Error(("run begin " + r.id).c_str()));
  }
  return true;
}

bool EndRunLocked(Store::Impl& s, const std::string& run, double ended,
                  const std::string& final_state, std::string* error) {
  Stmt st(s.db, "UPDATE runs SET ended = ?2, final_state = ?3 WHERE id = ?1");
  if (!st.ok()) return Fail(error, st.Error("run end"));
  st.Bind(1, run).Bind(2, ended != 0 ? ended : WallNow()).Bind(3, final_state);
  if (!st.Run("run end", error)) return false;
  if (sqlite3_changes(s.db) == 0) return Fail(error, "run end: no run " + run + " is recorded");
  return true;
}

bool AddEventsLocked(Store::Impl& s, const EventRecord* events, std::size_t n,
                     std::string* error) {
  if (n == 0) return true;
  Stmt st(s.db, "INSERT OR REPLACE INTO events(run, seq, wall, event) VALUES(?1, ?2, ?3, ?4)");
  if (!st.ok()) return Fail(error, st.Error("events"));
  Stmt server(s.db, "INSERT OR REPLACE INTO server_events(seq, wall, event) VALUES(?1, ?2, ?3)");
  if (!server.ok()) return Fail(error, server.Error("server events"));
  for (std::size_t i = 0; i < n; ++i) {
    const EventRecord& e = events[i];
    const double wall = e.wall != 0 ? e.wall : WallNow();
    if (e.run.empty()) {  // a server-wide event (DCS loop alarms, plant errors)
      server.Reset();
      server.Bind(1, e.seq).Bind(2, wall).Bind(3, DumpJson(e.event));
      if (!server.Run("server events", error)) return false;
      continue;
    }
    st.Reset();
    st.Bind(1, e.run).Bind(2, e.seq).Bind(3, wall).Bind(4, DumpJson(e.event));
    if (st.Step() != SQLITE_DONE) {
      if (sqlite3_extended_errcode(s.db) == SQLITE_CONSTRAINT_FOREIGNKEY)
        return Fail(error, "event " + std::to_string(e.seq) + ": no run " + e.run + " is recorded");
      return Fail(error, st.Error("events"));
    }
  }
  return true;
}

bool AddTrendLocked(Store::Impl& s, const TrendRecord* samples, std::size_t n,
                    std::string* error) {
  if (n == 0) return true;
  Stmt st(s.db, "INSERT INTO trend(run, time, vals) VALUES(?1, ?2, ?3)");
  if (!st.ok()) return Fail(error, st.Error("trend"));
  for (std::size_t i = 0; i < n; ++i) {
    const TrendRecord& t = samples[i];
    st.Reset();
    st.Bind(1, t.run).Bind(2, t.time).BindBlob(3, t.values.data(), t.values.size() * sizeof(double));
    if (st.Step() != SQLITE_DONE) {
      if (sqlite3_extended_errcode(s.db) == SQLITE_CONSTRAINT_FOREIGNKEY)
        return Fail(error, "trend sample: no run " + t.run + " is recorded");
      return Fail(error, st.Error("trend"));
    }
  }
  return true;
}

bool Store::BeginRun(const RunRecord& run, const std::vector<std::string>& trend_columns,
                     std::string* error) {
  return InTransaction(*impl_, error,
                       [&] { return BeginRunLocked(*impl_, run, trend_columns, error); });
}

bool Store::EndRun(const std::string& run, double ended, const std::string& final_state,
                   std::string* error) {
  return InTransaction(*impl_, error,
                       [&] { return EndRunLocked(*impl_, run, ended, final_state, error); });
}

bool Store::AddEvents(const std::vector<EventRecord>& events, std::string* error) {
  return InTransaction(*impl_, error, [&] {
    return AddEventsLocked(*impl_, events.data(), events.size(), error);
  });
}

bool Store::AddTrend(const std::vector<TrendRecord>& samples, std::string* error) {
  return InTransaction(*impl_, error, [&] {
    return AddTrendLocked(*impl_, samples.data(), samples.size(), error);
  });
}

std::vector<RunRecord> Store::Runs(const RunQuery& q, std::string* error) const {
  std::vector<RunRecord> out;
  std::string sql = "SELECT " + RunColumns() + " FROM runs WHERE 1";
  if (q.since) sql += " AND started >= ?1";
  if (q.until) sql += " AND started <= ?2";
  if (!q.chart_id.empty()) sql += " AND chart_id = ?3";
  sql += q.oldest_first ? " ORDER BY started, rowid LIMIT ?4"
                        : " ORDER BY started DESC, rowid DESC LIMIT ?4";
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db, sql.c_str());
  if (!st.ok()) return Fail(error, st.Error("runs query")), out;
  if (q.since) st.Bind(1, *q.since);
  if (q.until) st.Bind(2, *q.until);
  if (!q.chart_id.empty()) st.Bind(3, q.chart_id);
  st.Bind(4, static_cast<std::int64_t>(std::min<std::size_t>(q.limit, INT64_MAX)));
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) out.push_back(ReadRun(st));
  if (rc != SQLITE_DONE) Fail(error, st.Error("runs query"));
  return out;
}

std::optional<RunRecord> Store::FindRun(const std::string& id, std::string* error) const {
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db, ("SELECT " + RunColumns() + " FROM runs WHERE id = ?1").c_str());
  if (!st.ok()) return Fail(error, st.Error("run query")), std::nullopt;
  st.Bind(1, id);
  const int rc = st.Step();
  if (rc == SQLITE_ROW) return ReadRun(st);
  if (rc == SQLITE_DONE) Fail(error, "no run " + id + " is recorded");
  else Fail(error, st.Error("run query"));
  return std::nullopt;
}

namespace {

/// Reads the rows (run, seq, wall, event) of an events query into *out.
void ReadEventRows(Stmt& st, std::vector<EventRecord>* out, std::string* error) {
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    EventRecord e;
    e.run = st.Utf8(0);
    e.seq = st.Int(1);
    e.wall = st.Real(2);
    e.event = ParseJson(st.Text(3));
    out->push_back(std::move(e));
  }
  if (rc != SQLITE_DONE) Fail(error, st.Error("events query"));
}

}  // namespace

std::vector<EventRecord> Store::Events(const std::string& run, std::int64_t after_seq,
                                       std::size_t limit, std::string* error) const {
  std::vector<EventRecord> out;
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db,
          "SELECT run, seq, wall, event FROM events WHERE run = ?1 AND seq > ?2 ORDER BY seq "
          "LIMIT ?3");
  if (!st.ok()) return Fail(error, st.Error("events query")), out;
  st.Bind(1, run).Bind(2, after_seq);
  st.Bind(3, static_cast<std::int64_t>(std::min<std::size_t>(limit, INT64_MAX)));
  ReadEventRows(st, &out, error);
  return out;
}

std::vector<EventRecord> Store::EventsAfter(std::int64_t after_seq, std::size_t limit,
                                            std::string* error) const {
  std::vector<EventRecord> out;
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db,
          "SELECT run, seq, wall, event FROM events WHERE seq > ?1 "
          "UNION ALL SELECT '', seq, wall, event FROM server_events WHERE seq > ?1 "
          "ORDER BY 2 LIMIT ?2");
  if (!st.ok()) return Fail(error, st.Error("events query")), out;
  st.Bind(1, after_seq);
  st.Bind(2, static_cast<std::int64_t>(std::min<std::size_t>(limit, INT64_MAX)));
  ReadEventRows(st, &out, error);
  return out;
}

std::optional<std::int64_t> Store::LastEventSeq(std::string* error) const {
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db,
          "SELECT max(coalesce((SELECT max(seq) FROM events), 0), "
          "coalesce((SELECT max(seq) FROM server_events), 0))");
  if (!st.ok() || st.Step() != SQLITE_ROW) return Fail(error, st.Error("last event")), std::nullopt;
  return st.Int(0);
}

bool Store::Trend(const std::string& run, double since, double until,
                  std::vector<std::string>* columns, std::vector<TrendRecord>* samples,
                  std::string* error) const {
  std::lock_guard lock(impl_->mutex);
  Stmt c(impl_->db, "SELECT trend_columns FROM runs WHERE id = ?1");
  if (!c.ok()) return Fail(error, c.Error("trend query"));
  c.Bind(1, run);
  if (c.Step() != SQLITE_ROW) return Fail(error, "no run " + run + " is recorded");
  if (columns) {
    columns->clear();
    const Json cols = ParseJson(c.Text(0));
    if (cols.is_array())
      for (const auto& x : cols)
        if (x.is_string()) columns->push_back(x.get<std::string>());
  }
  Stmt st(impl_->db,
          "SELECT time, vals FROM trend WHERE run = ?1 AND time >= ?2 AND time <= ?3 "
          "ORDER BY time, rowid");
  if (!st.ok()) return Fail(error, st.Error("trend query"));
  st.Bind(1, run).Bind(2, since).Bind(3, until);
  if (samples) samples->clear();
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    if (!samples) continue;
    TrendRecord t;
    t.run = run;
    t.time = st.Real(0);
    const std::string b = st.Blob(1);
    t.values.resize(b.size() / sizeof(double));
    if (!t.values.empty()) std::memcpy(t.values.data(), b.data(), t.values.size() * sizeof(double));
    samples->push_back(std::move(t));
  }
  if (rc != SQLITE_DONE) return Fail(error, st.Error("trend query"));
  return true;
}

// ------------------------------------------------------------------------------------------
// Journal

bool SaveJournalLocked(Store::Impl& s, const Json& journal, std::string* error) {
  Stmt st(s.db, "INSERT OR REPLACE INTO journal(id, saved, doc) VALUES(1, ?1, ?2)");
  if (!st.ok()) return Fail(error, st.Error("journal save"));
  st.Bind(1, WallNow()).Bind(2, DumpJson(journal));
  return st.Run("journal save", error);
}

bool ClearJournalLocked(Store::Impl& s, std::string* error) {
  return Exec(s.db, "DELETE FROM journal", error);
}

bool Store::SaveJournal(const Json& journal, std::string* error) {
  return InTransaction(*impl_, error, [&] { return SaveJournalLocked(*impl_, journal, error); });
}

std::optional<Json> Store::LoadJournal(std::string* error) const {
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db, "SELECT doc FROM journal WHERE id = 1");
  if (!st.ok()) return Fail(error, st.Error("journal load")), std::nullopt;
  const int rc = st.Step();
  if (rc == SQLITE_DONE) return std::nullopt;
  if (rc != SQLITE_ROW) return Fail(error, st.Error("journal load")), std::nullopt;
  Json j = Json::parse(st.Text(0), nullptr, false);
  if (j.is_discarded())
    return Fail(error, impl_->options.path + ": the saved journal is not valid JSON"), std::nullopt;
  return j;
}

bool Store::ClearJournal(std::string* error) {
  return InTransaction(*impl_, error, [&] { return ClearJournalLocked(*impl_, error); });
}

// ------------------------------------------------------------------------------------------
// Approvals

bool Store::Approve(const Approval& a, std::string* error) {
  if (a.chart_hash.empty()) return Fail(error, "approval without a chart hash");
  if (a.user.empty()) return Fail(error, "approval of " + a.chart_id + " without a user");
  return InTransaction(*impl_, error, [&] {
    Stmt st(impl_->db,
            "INSERT INTO approvals(chart_hash, chart_id, user, time, meaning) "
            "VALUES(?1, ?2, ?3, ?4, ?5)");
    if (!st.ok()) return Fail(error, st.Error("approve"));
    st.Bind(1, a.chart_hash).Bind(2, a.chart_id).Bind(3, a.user);
    st.Bind(4, a.time != 0 ? a.time : WallNow()).Bind(5, a.meaning);
    return st.Run("approve", error);
  });
}

bool Store::Revoke(const std::string& chart_hash, const std::string& user, std::string* error) {
  return InTransaction(*impl_, error, [&] {
    Stmt st(impl_->db,
            "UPDATE approvals SET revoked = 1, revoked_by = ?2, revoked_time = ?3 "
            "WHERE chart_hash = ?1 AND revoked = 0");
    if (!st.ok()) return Fail(error, st.Error("revoke"));
    st.Bind(1, chart_hash).Bind(2, user).Bind(3, WallNow());
    if (!st.Run("revoke", error)) return false;
    if (sqlite3_changes(impl_->db) == 0)
      return Fail(error, "no approval in force for chart hash " + chart_hash);
    return true;
  });
}

std::optional<Approval> Store::FindApproval(const std::string& chart_hash,
                                            std::string* error) const {
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db,
          "SELECT chart_hash, chart_id, user, time, meaning, revoked FROM approvals "
          "WHERE chart_hash = ?1 AND revoked = 0 ORDER BY time DESC, id DESC LIMIT 1");
  if (!st.ok()) return Fail(error, st.Error("approval query")), std::nullopt;
  st.Bind(1, chart_hash);
  const int rc = st.Step();
  if (rc == SQLITE_ROW) return ReadApproval(st);
  if (rc != SQLITE_DONE) Fail(error, st.Error("approval query"));
  return std::nullopt;
}

std::vector<Approval> Store::Approvals(std::string* error) const {
  std::vector<Approval> out;
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db,
          "SELECT chart_hash, chart_id, user, time, meaning, revoked FROM approvals "
          "ORDER BY time, id");
  if (!st.ok()) return Fail(error, st.Error("approvals query")), out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) out.push_back(ReadApproval(st));
  if (rc != SQLITE_DONE) Fail(error, st.Error("approvals query"));
  return out;
}

}  // namespace gradeflow::store

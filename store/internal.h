#pragma once
/// @file
/// Store internals shared by store.cc (database, audit, runs, journal, approvals), users.cc
/// (users, sessions, API keys) and recorder.cc (batched writes). Not part of the public interface.

#include <sqlite3.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>

#include "store/store.h"

namespace gradeflow::store {

struct Store::Impl {
  StoreOptions options;
  sqlite3* db{nullptr};
  mutable std::mutex mutex;  ///< guards db (one connection)
  std::string key;           ///< audit HMAC key bytes
  std::string last_mac;      ///< MAC of the newest audit entry ("" none)
  std::int64_t last_seq{0};
  bool key_ok{true};         ///< the key matches the database's key check value
  std::string id;            ///< the store's random id (meta "store_id")
  /// What an inspecting open found wrong (StoreOptions::inspect; "" nothing): Verify() says it.
  std::string damage;
  /// A second connection for Store::AccessRevision only, so that the read never waits for the
  /// main connection's writes (the Recorder's commits); guarded by read_mutex.
  sqlite3* read_db{nullptr};
  sqlite3_stmt* revision_stmt{nullptr};  ///< prepared on read_db
  mutable std::mutex read_mutex;

  ~Impl();
};

/// Runs SQL without results. @returns false with *error "what: sqlite message".
bool Exec(sqlite3* db, const char* sql, std::string* error);

/// Creates the tables of users.cc (users, sessions, api_keys) if absent. Called by Store::Open
/// inside its schema transaction.
bool CreateUserSchema(sqlite3* db, std::string* error);

/// Increases the access revision (Store::AccessRevision; meta row "access_revision"). The
/// caller holds Impl::mutex and an open transaction.
bool BumpAccessRevision(sqlite3* db, std::string* error);

/// Lowercase hex of bytes.
std::string Hex(std::string_view bytes);

/// Lowercase hex SHA-256 of bytes (libsodium crypto_hash_sha256).
std::string Sha256Hex(std::string_view bytes);

/// `n` random bytes as lowercase hex (libsodium randombytes_buf).
std::string RandomHex(std::size_t n);

/// Initialises libsodium once (thread-safe). @returns false when it cannot be initialised.
bool SodiumInit();

/// Sets *error (when not null) and returns false.
bool Fail(std::string* error, std::string message);

/// A prepared statement (finalised on destruction). Errors name the statement's purpose.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  bool ok() const { return stmt_ != nullptr; }
  /// Bind by 1-based index.
  Stmt& Bind(int i, std::string_view text);
  Stmt& BindBlob(int i, const void* data, std::size_t bytes);
  Stmt& Bind(int i, double v);
  Stmt& Bind(int i, std::int64_t v);
  Stmt& Bind(int i, int v) { return Bind(i, static_cast<std::int64_t>(v)); }
  Stmt& BindNull(int i);
  /// sqlite3_step: SQLITE_ROW, SQLITE_DONE or an error code.
  int Step();
  /// Steps to completion (no rows expected). @returns false with *error "what: message".
  bool Run(const char* what, std::string* error);
  /// Resets for another execution (keeps bindings unless cleared).
  void Reset();
  std::string Text(int col) const;
  /// Text(col) made valid UTF-8 (ToUtf8): for rows shown to users, which older versions or other
  /// writers may have stored with any bytes.
  std::string Utf8(int col) const;
  std::string Blob(int col) const;
  double Real(int col) const;
  std::int64_t Int(int col) const;
  bool IsNull(int col) const;
  /// "what: sqlite message" for the connection's last error.
  std::string Error(const char* what) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_{nullptr};
};

/// BEGIN IMMEDIATE ... COMMIT; rolled back on destruction unless committed.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) {}
  ~Transaction();
  bool Begin(std::string* error);
  bool Commit(std::string* error);
  void Rollback();

 private:
  sqlite3* db_;
  bool open_{false};
};

// Unlocked operations: the caller holds Impl::mutex and an open transaction. The public Store
// methods wrap each in a lock and one transaction; the Recorder puts a whole batch in one.
bool AppendLocked(Store::Impl& s, AuditEntry* entries, std::size_t n, std::string* error);
bool BeginRunLocked(Store::Impl& s, const RunRecord& run,
                    const std::vector<std::string>& trend_columns, std::string* error);
bool EndRunLocked(Store::Impl& s, const std::string& run, double ended,
                  const std::string& final_state, std::string* error);
bool AddEventsLocked(Store::Impl& s, const EventRecord* events, std::size_t n,
                     std::string* error);
bool AddTrendLocked(Store::Impl& s, const TrendRecord* samples, std::size_t n,
                    std::string* error);
bool SaveJournalLocked(Store::Impl& s, const Json& journal, std::string* error);
bool ClearJournalLocked(Store::Impl& s, std::string* error);
/// Re-reads last_seq / last_mac from the database (after a rolled-back transaction).
void ReloadAuditHead(Store::Impl& s);

/// Access for the Recorder (a friend of Store).
struct StoreAccess {
  static Store::Impl& impl(Store& s);
};

}  // namespace gradeflow::store

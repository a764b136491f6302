#pragma once
/// @file
/// Durable records in one SQLite database (WAL journal mode, synchronous=FULL by default):
///  - the audit trail: every operator and plant-system command (who, role, when, from where,
///    what, old and new value, reason, result — refusals too), append-only and tamper-evident
///    (each entry carries an HMAC-SHA-256 over its content and the previous entry's MAC, keyed
///    with a secret held in a file outside the database; Verify() checks the chain);
///  - runs (chart, its content hash, grades, mode, start, end, final state), run events and
///    sampled trends per run;
///  - the recovery journal: the latest saved state of each unfinished run and of the plant;
///  - approvals of library charts, keyed by chart content hash;
///  - users (roles, Argon2id password hashes), browser sessions and API keys.
///
/// Every method is thread-safe (one connection behind a mutex). Methods never throw: they
/// return false / std::nullopt and set *error to a message naming what failed. The control loop
/// never calls the store directly: it goes through a Recorder (store/recorder.h), which writes on
/// its own thread. The database schema is documented in docs/records.md.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gradeflow::store {

using Json = nlohmann::ordered_json;

// ------------------------------------------------------------------------------------------
// Roles

/// Roles in increasing order of rights: each role may do everything the one before it may.
enum class Role : std::uint8_t { kViewer = 0, kOperator = 1, kEngineer = 2, kAdmin = 3 };
const char* RoleName(Role r);  ///< "viewer", "operator", "engineer", "admin"
std::optional<Role> ParseRole(std::string_view s);

// ------------------------------------------------------------------------------------------
// Audit trail

/// One audit entry. The store assigns seq, mac and (when 0) time.
struct AuditEntry {
  std::int64_t seq{0};     ///< 1, 2, ... in order of appending
  double time{0};          ///< wall clock, Unix seconds (UTC)
  std::string user;        ///< who ("" anonymous, e.g. a failed login names the user tried in target)
  std::string role;        ///< the role the user acted in ("" none)
  std::string client;      ///< from where: client address, or "cli", "host"
  std::string action;      ///< what, e.g. "command", "run.start", "tag.write", "loop.write",
                           ///< "alarm", "login", "logout", "approve", "user.add", "key.add"
  std::string target;      ///< on what: run id, tag, loop, chart id, user name ("" none)
  Json what;               ///< the request in the runtime's command schema (or the REST body)
  Json old_value;          ///< null when not applicable
  Json new_value;          ///< null when not applicable
  std::string reason;      ///< as given by the user ("" none)
  std::string result;      ///< "accepted" or "refused"
  int status{200};         ///< HTTP-like status of the answer
  std::string message;     ///< the answer's message (why it was refused)
  std::string mac;         ///< hex HMAC-SHA-256(key, prev_mac || canonical content)
};

struct AuditQuery {
  std::int64_t after_seq{0};  ///< entries with seq > after_seq
  std::optional<double> since, until;  ///< wall-clock bounds (inclusive)
  std::string user;           ///< "" any
  std::string action;         ///< "" any
  std::string target;         ///< "" any
  std::string result;         ///< "" any
  std::size_t limit{1000};
};

struct VerifyReport {
  bool ok{false};
  std::int64_t entries{0};       ///< entries checked
  std::int64_t first_bad{0};     ///< seq of the first entry whose MAC or order is wrong (0 none)
  std::string message;           ///< in words: "1234 entries, chain intact" or what is wrong
};

// ------------------------------------------------------------------------------------------
// Runs, events, trends

struct RunRecord {
  std::string id;            ///< the host's run id ("r1", ...), unique per database
  std::string chart_id;      ///< library id
  std::string chart_hash;    ///< content hash of the chart file (library index's hash)
  std::string from_grade, to_grade;
  std::string mode;          ///< start mode
  std::string user;          ///< who started it
  double started{0};         ///< wall clock (Unix s)
  double ended{0};           ///< 0 while unfinished
  std::string final_state;   ///< run state at the end ("" while unfinished)
  double plant_started{0};   ///< plant time at the start (s)
};

struct EventRecord {
  std::string run;
  std::int64_t seq{0};       ///< the host's event sequence number
  double wall{0};            ///< Unix s
  Json event;                ///< the event as the REST API shows it (docs/api.md)
};

struct TrendRecord {
  std::string run;
  double time{0};                ///< plant time (s)
  std::vector<double> values;    ///< in the order of the run's trend columns
};

struct RunQuery {
  std::optional<double> since, until;  ///< start time bounds (wall clock)
  std::string chart_id;  ///< "" any
  std::size_t limit{1000};  ///< at most this many: the newest (or, oldest_first, the oldest)
  bool oldest_first{false};  ///< order by start time ascending (default: newest first)
};

// ------------------------------------------------------------------------------------------
// Approvals, users, sessions, API keys

struct Approval {
  std::string chart_hash;
  std::string chart_id;
  std::string user;      ///< the engineer who approved (signed)
  double time{0};
  std::string meaning;   ///< the signature's meaning, e.g. "approved for operation"
  bool revoked{false};
};

struct User {
  std::string name;
  Role role{Role::kViewer};
  double created{0};
  bool disabled{false};
};

struct Session {
  std::string token;     ///< random, 32 bytes hex (the cookie value); stored only as a hash
  std::string csrf;      ///< random, 32 bytes hex (sent back in the X-CSRF-Token header)
  std::string user;
  Role role{Role::kViewer};
  double created{0};
  double expires{0};     ///< absolute (Unix s)
};

struct ApiKey {
  std::string id;        ///< public part, shown in lists ("k_…")
  std::string name;      ///< what system uses it
  Role role{Role::kViewer};
  double created{0};
  bool revoked{false};
};

// ------------------------------------------------------------------------------------------

struct StoreOptions {
  std::string path;              ///< database file (created with its schema when absent)
  std::string key_file;          ///< audit HMAC key (32+ random bytes); created 0600 when absent
  bool synchronous_full{true};   ///< PRAGMA synchronous=FULL (else NORMAL)
  /// Creates a new, empty store at `path` although its key file exists (the key is then bound
  /// to the new store). Without it, a missing or empty database beside an existing key file is
  /// refused: its records were deleted, emptied or moved, and the way forward is to restore
  /// them from a backup (docs/records.md, "Opening a store").
  bool init{false};
  /// Opens the store for examination only (`gradeflow audit verify`, `audit export`): a
  /// damaged database, a wrong key or an audit head that does not match its newest entry are
  /// reported by Verify() instead of refusing the open; nothing can be appended.
  bool inspect{false};
  /// The largest the database file may grow, in bytes (0: no limit); past it, writes fail as
  /// they do on a full disk (SQLITE_FULL). A quota for the records.
  std::int64_t max_bytes{0};
};

class Store {
 public:
  /// Opens the database and its key, or creates both when neither exists. Refuses (nullptr
  /// with *error naming the file and what is wrong) a key that is not the store's own (the key
  /// is bound to the store's random id by an HMAC), a database that fails SQLite's
  /// quick_check, an audit trail whose newest entry does not match its keyed head, a store
  /// whose key binding is missing, and a missing or empty database beside an existing key file
  /// (unless StoreOptions::init). StoreOptions::inspect relaxes the checks for examination.
  static std::unique_ptr<Store> Open(const StoreOptions& options, std::string* error);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const StoreOptions& options() const;
  /// The store's random id (hex), made when it was created; the audit key is bound to it.
  const std::string& id() const;

  // --- audit (store/store.cc) ---
  /// Appends one entry (assigns seq, mac, and time when 0). Entries are never changed or removed
  /// by the product; the table has triggers refusing UPDATE and DELETE.
  bool Append(AuditEntry* entry, std::string* error);
  /// Appends several in one transaction (the Recorder's batches).
  bool AppendBatch(std::vector<AuditEntry>* entries, std::string* error);
  std::vector<AuditEntry> Audit(const AuditQuery& query, std::string* error) const;
  VerifyReport Verify() const;

  // --- runs, events, trends (store/store.cc) ---
  bool BeginRun(const RunRecord& run, const std::vector<std::string>& trend_columns,
                std::string* error);
  bool EndRun(const std::string& run, double ended, const std::string& final_state,
              std::string* error);
  bool AddEvents(const std::vector<EventRecord>& events, std::string* error);
  bool AddTrend(const std::vector<TrendRecord>& samples, std::string* error);
  std::vector<RunRecord> Runs(const RunQuery& query, std::string* error) const;
  std::optional<RunRecord> FindRun(const std::string& id, std::string* error) const;
  std::vector<EventRecord> Events(const std::string& run, std::int64_t after_seq,
                                  std::size_t limit, std::string* error) const;
  /// Every stored event with seq > after_seq, of every run and the server-wide ones (an
  /// EventRecord with an empty run is stored as server-wide), in order of seq, at most `limit`.
  std::vector<EventRecord> EventsAfter(std::int64_t after_seq, std::size_t limit,
                                       std::string* error) const;
  /// The highest event sequence number ever stored (0 when none).
  std::optional<std::int64_t> LastEventSeq(std::string* error) const;
  /// Trend columns of a run and its samples with since <= t <= until.
  bool Trend(const std::string& run, double since, double until,
             std::vector<std::string>* columns, std::vector<TrendRecord>* samples,
             std::string* error) const;

  // --- recovery journal (store/store.cc) ---
  /// Saves (replaces) the journal of the host: one JSON document holding the plant, the DCS
  /// and every unfinished run (host/journal.h defines its content). Written in one transaction.
  bool SaveJournal(const Json& journal, std::string* error);
  /// The last saved journal (std::nullopt when none, e.g. a fresh database).
  std::optional<Json> LoadJournal(std::string* error) const;
  bool ClearJournal(std::string* error);

  // --- approvals (store/store.cc) ---
  bool Approve(const Approval& approval, std::string* error);
  bool Revoke(const std::string& chart_hash, const std::string& user, std::string* error);
  /// The approval in force for a chart content hash (not revoked), if any.
  std::optional<Approval> FindApproval(const std::string& chart_hash, std::string* error) const;
  std::vector<Approval> Approvals(std::string* error) const;

  // --- users, sessions, API keys (store/users.cc) ---
  /// Adds a user with an Argon2id hash of the password (libsodium crypto_pwhash_str,
  /// interactive limits). Refuses an existing name, a bad name or a password under 8 characters.
  bool AddUser(const std::string& name, Role role, const std::string& password,
               std::string* error);
  /// Sets a user's password and ends every session of the user (in the same transaction),
  /// except the one of the token `keep_session` when given (the session that made the change).
  bool SetPassword(const std::string& name, const std::string& password, std::string* error,
                   const std::string& keep_session = "");
  bool SetRole(const std::string& name, Role role, std::string* error);
  bool SetDisabled(const std::string& name, bool disabled, std::string* error);
  std::vector<User> Users(std::string* error) const;
  std::optional<User> FindUser(const std::string& name, std::string* error) const;
  /// Checks a password (constant time in the hash). @returns the user when it matches and the
  /// user is enabled; std::nullopt otherwise (*error says which, for the log, not for the client).
  std::optional<User> CheckPassword(const std::string& name, const std::string& password,
                                    std::string* error) const;

  /// Creates a session for a user, valid for `lifetime` seconds from now.
  std::optional<Session> CreateSession(const std::string& user, double lifetime,
                                       std::string* error);
  /// The session for a token when it exists and has not expired (std::nullopt otherwise).
  std::optional<Session> FindSession(const std::string& token, std::string* error) const;
  /// Moves a session's expiry (idle time-out).
  bool TouchSession(const std::string& token, double expires, std::string* error);
  bool DeleteSession(const std::string& token, std::string* error);

  /// Creates an API key; *secret receives the full key ("<id>.<secret>") once; only a hash is
  /// stored.
  std::optional<ApiKey> CreateApiKey(const std::string& name, Role role, std::string* secret,
                                     std::string* error);
  /// The key for a full key string when valid and not revoked.
  std::optional<ApiKey> CheckApiKey(const std::string& full_key, std::string* error) const;
  bool RevokeApiKey(const std::string& id, std::string* error);
  std::vector<ApiKey> ApiKeys(std::string* error) const;

  /// The access revision: a counter that every change of a user's role, password or state
  /// (SetRole, SetPassword, SetDisabled) and every API key revocation increases in its own
  /// transaction, whichever process makes it (the server or the command line). A server that
  /// answers known sessions and keys from memory reads it for each request and checks them
  /// again when it has moved. Read on a connection of its own, so it never waits for the
  /// writes of the Recorder (a few microseconds). @returns std::nullopt with *error on failure.
  std::optional<std::int64_t> AccessRevision(std::string* error) const;

  struct Impl;  ///< store/internal.h

 private:
  friend struct StoreAccess;  ///< store/internal.h: the Recorder's batched transactions
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Content hash of a chart file (lowercase hex SHA-256 of its bytes), as approvals use it.
std::string ContentHash(std::string_view bytes);

/// Wall clock, Unix seconds.
double WallNow();

}  // namespace gradeflow::store

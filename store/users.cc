// Users (Argon2id password hashes), browser sessions and API keys (store/store.h; schema in
// docs/records.md).

#include <sodium.h>

#include <algorithm>
#include <mutex>

#include "store/internal.h"
#include "store/store.h"
#include "store/utf8.h"

namespace gradeflow::store {

namespace {

constexpr std::size_t kMinPassword = 8;
constexpr std::size_t kMaxPassword = 4096;

bool ValidName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-'))
      return false;
  return true;
}

bool CheckName(const std::string& name, std::string* error) {
  if (ValidName(name)) return true;
  return Fail(error, "invalid user name '" + ToUtf8(name, 80) +
                         "': use 1 to 64 characters of a-z, 0-9, '_', '.' and '-'");
}

bool CheckNewPassword(const std::string& password, std::string* error) {
  if (password.size() < kMinPassword)
    return Fail(error, "password too short: at least " + std::to_string(kMinPassword) +
                           " characters are needed");
  if (password.size() > kMaxPassword)
    return Fail(error, "password too long: at most " + std::to_string(kMaxPassword) + " bytes");
  return true;
}

/// Argon2id hash string ("$argon2id$..."), interactive limits.
bool HashPassword(const std::string& password, std::string* hash, std::string* error) {
  char out[crypto_pwhash_STRBYTES];
  if (crypto_pwhash_str_alg(out, password.data(), password.size(),
                            crypto_pwhash_OPSLIMIT_INTERACTIVE,
                            crypto_pwhash_MEMLIMIT_INTERACTIVE, crypto_pwhash_ALG_ARGON2ID13) != 0)
    return Fail(error, "cannot hash the password (out of memory)");
  *hash = out;
  return true;
}

User ReadUser(const Stmt& st) {
  User u;
  u.name = st.Utf8(0);
  u.role = ParseRole(st.Text(1)).value_or(Role::kViewer);
  u.created = st.Real(2);
  u.disabled = st.Int(3) != 0;
  return u;
}

ApiKey ReadKey(const Stmt& st) {
  ApiKey k;
  k.id = st.Text(0);
  k.name = st.Utf8(1);
  k.role = ParseRole(st.Text(2)).value_or(Role::kViewer);
  k.created = st.Real(3);
  k.revoked = st.Int(4) != 0;
  return k;
}

/// Runs `body` under the store's lock in one transaction.
template <typename F>
bool Locked(Store::Impl& s, std::string* error, F&& body) {
  std::lock_guard lock(s.mutex);
  Transaction tx(s.db);
  if (!tx.Begin(error)) return false;
  if (!body()) return false;
  return tx.Commit(error);
}

/// An UPDATE of one user's row, with the access revision increased in the same transaction
/// (and `then`, when given, run in it too). @returns false with "no user NAME" when none changed.
bool UpdateUser(Store::Impl& s, const char* sql, const std::string& name, std::string_view value,
                std::int64_t ivalue, bool text, std::string* error, const char* then = nullptr) {
  return Locked(s, error, [&] {
    Stmt st(s.db, sql);
    if (!st.ok()) return Fail(error, st.Error("user update"));
    st.Bind(1, name);
    if (text) st.Bind(2, value);
    else st.Bind(2, ivalue);
    if (!st.Run("user update", error)) return false;
    if (sqlite3_changes(s.db) == 0) return Fail(error, "no user " + name);
    if (then) {
      Stmt more(s.db, then);
      if (!more.ok()) return Fail(error, more.Error("user update"));
      more.Bind(1, name);
      if (!more.Run("user update", error)) return false;
    }
    return BumpAccessRevision(s.db, error);
  });
}

}  // namespace

bool BumpAccessRevision(sqlite3* db, std::string* error) {
  Stmt st(db,
          "INSERT INTO meta(name, value) VALUES('access_revision', '1') ON CONFLICT(name) DO "
          "UPDATE SET value = CAST(CAST(value AS INTEGER) + 1 AS TEXT)");
  if (!st.ok()) return Fail(error, st.Error("access revision"));
  return st.Run("access revision", error);
}

bool CreateUserSchema(sqlite3* db, std::string* error) {
  return Exec(db, R"SQL(
CREATE TABLE IF NOT EXISTS users (
  name TEXT PRIMARY KEY,
  role TEXT NOT NULL,
  hash TEXT NOT NULL,
  created REAL NOT NULL,
  disabled INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS sessions (
  token_hash TEXT PRIMARY KEY,
  csrf TEXT NOT NULL,
  user TEXT NOT NULL REFERENCES users(name) ON DELETE CASCADE,
  created REAL NOT NULL,
  expires REAL NOT NULL);
CREATE INDEX IF NOT EXISTS sessions_expires ON sessions(expires);
CREATE TABLE IF NOT EXISTS api_keys (
  id TEXT PRIMARY KEY,
  name TEXT NOT NULL,
  role TEXT NOT NULL,
  secret_hash TEXT NOT NULL,
  created REAL NOT NULL,
  revoked INTEGER NOT NULL DEFAULT 0);
)SQL",
              error);
}

// ------------------------------------------------------------------------------------------
// Users

bool Store::AddUser(const std::string& name, Role role, const std::string& password,
                    std::string* error) {
  if (!CheckName(name, error) || !CheckNewPassword(password, error)) return false;
  if (FindUser(name, nullptr)) return Fail(error, "user " + name + " already exists");
  std::string hash;
  if (!HashPassword(password, &hash, error)) return false;  // outside the lock: ~0.1 s
  return Locked(*impl_, error, [&] {
    Stmt st(impl_->db, "INSERT INTO users(name, role, hash, created) VALUES(?1, ?2, ?3, ?4)");
    if (!st.ok()) return Fail(error, st.Error("user add"));
    st.Bind(1, name).Bind(2, std::string_view(RoleName(role))).Bind(3, hash).Bind(4, WallNow());
    if (st.Step() != SQLITE_DONE) {
      if (sqlite3_extended_errcode(impl_->db) == SQLITE_CONSTRAINT_PRIMARYKEY)
        return Fail(error, "user " + name + " already exists");
      return Fail(error, st.Error("user add"));
    }
    return true;
  });
}

bool Store::SetPassword(const std::string& name, const std::string& password,
                        std::string* error, const std::string& keep_session) {
  if (!CheckNewPassword(password, error)) return false;
  if (!FindUser(name, error)) return false;
  std::string hash;
  if (!HashPassword(password, &hash, error)) return false;
  // The user's sessions end in the same transaction (all but `keep_session`).
  return Locked(*impl_, error, [&] {
    Stmt st(impl_->db, "UPDATE users SET hash = ?2 WHERE name = ?1");
    if (!st.ok()) return Fail(error, st.Error("password change"));
    st.Bind(1, name).Bind(2, hash);
    if (!st.Run("password change", error)) return false;
    if (sqlite3_changes(impl_->db) == 0) return Fail(error, "no user " + name);
    Stmt end(impl_->db, "DELETE FROM sessions WHERE user = ?1 AND token_hash <> ?2");
    if (!end.ok()) return Fail(error, end.Error("password change"));
    const std::string keep = keep_session.empty() ? std::string() : Sha256Hex(keep_session);
    end.Bind(1, name).Bind(2, keep);
    if (!end.Run("password change", error)) return false;
    return BumpAccessRevision(impl_->db, error);
  });
}

bool Store::SetRole(const std::string& name, Role role, std::string* error) {
  return UpdateUser(*impl_, "UPDATE users SET role = ?2 WHERE name = ?1", name, RoleName(role), 0,
                    true, error);
}

bool Store::SetDisabled(const std::string& name, bool disabled, std::string* error) {
  // A disabled user's sessions end (in the same transaction).
  return UpdateUser(*impl_, "UPDATE users SET disabled = ?2 WHERE name = ?1", name, {},
                    disabled ? 1 : 0, false, error,
                    disabled ? "DELETE FROM sessions WHERE user = ?1" : nullptr);
}

std::vector<User> Store::Users(std::string* error) const {
  std::vector<User> out;
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db, "SELECT name, role, created, disabled FROM users ORDER BY name");
  if (!st.ok()) return Fail(error, st.Error("users query")), out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) out.push_back(ReadUser(st));
  if (rc != SQLITE_DONE) Fail(error, st.Error("users query"));
  return out;
}

std::optional<User> Store::FindUser(const std::string& name, std::string* error) const {
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db, "SELECT name, role, created, disabled FROM users WHERE name = ?1");
  if (!st.ok()) return Fail(error, st.Error("user query")), std::nullopt;
  st.Bind(1, name);
  const int rc = st.Step();
  if (rc == SQLITE_ROW) return ReadUser(st);
  if (rc == SQLITE_DONE) Fail(error, "no user " + name);
  else Fail(error, st.Error("user query"));
  return std::nullopt;
}

std::optional<User> Store::CheckPassword(const std::string& name, const std::string& password,
                                         std::string* error) const {
  std::string hash;
  User u;
  bool found = false;
  {
    std::lock_guard lock(impl_->mutex);
    Stmt st(impl_->db, "SELECT name, role, created, disabled, hash FROM users WHERE name = ?1");
    if (!st.ok()) return Fail(error, st.Error("user query")), std::nullopt;
    st.Bind(1, name);
    if (st.Step() == SQLITE_ROW) {
      u = ReadUser(st);
      hash = st.Text(4);
      found = true;
    }
  }
  if (!found || password.size() > kMaxPassword) {
    // Spend the same time as a real check, so that a missing user does not answer faster.
    static const std::string dummy = [] {
      std::string h;
      HashPassword("gradeflow-no-such-user", &h, nullptr);
      return h;
    }();
    if (crypto_pwhash_str_verify(dummy.c_str(), password.data(),
                                 std::min(password.size(), kMaxPassword)) == 0)
      return Fail(error, "no user " + name), std::nullopt;
    return Fail(error, found ? "password too long for user " + name : "no user " + name),
           std::nullopt;
  }
  if (crypto_pwhash_str_verify(hash.c_str(), password.data(), password.size()) != 0)
    return Fail(error, "wrong password for user " + name), std::nullopt;
  if (u.disabled) return Fail(error, "user " + name + " is disabled"), std::nullopt;
  return u;
}

// ------------------------------------------------------------------------------------------
// Sessions

std::optional<Session> Store::CreateSession(const std::string& user, double lifetime,
                                            std::string* error) {
  std::optional<User> u = FindUser(user, error);
  if (!u) return std::nullopt;
  if (u->disabled) return Fail(error, "user " + user + " is disabled"), std::nullopt;
  Session s;
  s.token = RandomHex(32);
  s.csrf = RandomHex(32);
  s.user = u->name;
  s.role = u->role;
  s.created = WallNow();
  s.expires = s.created + lifetime;
  const bool ok = Locked(*impl_, error, [&] {
    // Expired sessions are removed as new ones are made.
    Stmt gc(impl_->db, "DELETE FROM sessions WHERE expires < ?1");
    gc.Bind(1, s.created);
    if (!gc.Run("session clean-up", error)) return false;
    Stmt st(impl_->db,
            "INSERT INTO sessions(token_hash, csrf, user, created, expires) "
            "VALUES(?1, ?2, ?3, ?4, ?5)");
    if (!st.ok()) return Fail(error, st.Error("session create"));
    st.Bind(1, Sha256Hex(s.token)).Bind(2, s.csrf).Bind(3, s.user).Bind(4, s.created);
    st.Bind(5, s.expires);
    return st.Run("session create", error);
  });
  if (!ok) return std::nullopt;
  return s;
}

std::optional<Session> Store::FindSession(const std::string& token, std::string* error) const {
  if (token.size() != 64) return Fail(error, "no such session"), std::nullopt;
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db,
          "SELECT s.csrf, s.user, u.role, s.created, s.expires, u.disabled FROM sessions s "
          "JOIN users u ON u.name = s.user WHERE s.token_hash = ?1");
  if (!st.ok()) return Fail(error, st.Error("session query")), std::nullopt;
  st.Bind(1, Sha256Hex(token));
  if (st.Step() != SQLITE_ROW) return Fail(error, "no such session"), std::nullopt;
  Session s;
  s.token = token;
  s.csrf = st.Text(0);
  s.user = st.Utf8(1);
  s.role = ParseRole(st.Text(2)).value_or(Role::kViewer);
  s.created = st.Real(3);
  s.expires = st.Real(4);
  if (st.Int(5) != 0) return Fail(error, "user " + s.user + " is disabled"), std::nullopt;
  if (s.expires <= WallNow())
    return Fail(error, "session of " + s.user + " has expired"), std::nullopt;
  return s;
}

bool Store::TouchSession(const std::string& token, double expires, std::string* error) {
  return Locked(*impl_, error, [&] {
    Stmt st(impl_->db, "UPDATE sessions SET expires = ?2 WHERE token_hash = ?1");
    if (!st.ok()) return Fail(error, st.Error("session touch"));
    st.Bind(1, Sha256Hex(token)).Bind(2, expires);
    if (!st.Run("session touch", error)) return false;
    if (sqlite3_changes(impl_->db) == 0) return Fail(error, "no such session");
    return true;
  });
}

bool Store::DeleteSession(const std::string& token, std::string* error) {
  return Locked(*impl_, error, [&] {
    Stmt st(impl_->db, "DELETE FROM sessions WHERE token_hash = ?1");
    if (!st.ok()) return Fail(error, st.Error("session delete"));
    st.Bind(1, Sha256Hex(token));
    if (!st.Run("session delete", error)) return false;
    if (sqlite3_changes(impl_->db) == 0) return Fail(error, "no such session");
    return true;
  });
}

// ------------------------------------------------------------------------------------------
// API keys

std::optional<ApiKey> Store::CreateApiKey(const std::string& name, Role role, std::string* secret,
                                          std::string* error) {
  if (name.empty() || name.size() > 200)
    return Fail(error, "an API key needs a name of 1 to 200 characters"), std::nullopt;
  if (std::size_t bad = 0; !IsUtf8(name, &bad))
    return Fail(error, "the API key's name is not valid UTF-8 (byte " + std::to_string(bad) + ")"),
           std::nullopt;
  ApiKey k;
  k.id = "k_" + RandomHex(8);
  k.name = name;
  k.role = role;
  k.created = WallNow();
  const std::string s = RandomHex(32);
  const bool ok = Locked(*impl_, error, [&] {
    Stmt st(impl_->db,
            "INSERT INTO api_keys(id, name, role, secret_hash, created) VALUES(?1, ?2, ?3, ?4, ?5)");
    if (!st.ok()) return Fail(error, st.Error("API key create"));
    st.Bind(1, k.id).Bind(2, name).Bind(3, std::string_view(RoleName(role)));
    st.Bind(4, Sha256Hex(s)).Bind(5, k.created);
    return st.Run("API key create", error);
  });
  if (!ok) return std::nullopt;
  if (secret) *secret = k.id + "." + s;
  return k;
}

std::optional<ApiKey> Store::CheckApiKey(const std::string& full_key, std::string* error) const {
  const auto dot = full_key.find('.');
  if (full_key.rfind("k_", 0) != 0 || dot == std::string::npos)
    return Fail(error, "malformed API key (expected k_<id>.<secret>)"), std::nullopt;
  const std::string id = full_key.substr(0, dot);
  const std::string given = Sha256Hex(std::string_view(full_key).substr(dot + 1));
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db,
          "SELECT id, name, role, created, revoked, secret_hash FROM api_keys WHERE id = ?1");
  if (!st.ok()) return Fail(error, st.Error("API key query")), std::nullopt;
  st.Bind(1, id);
  if (st.Step() != SQLITE_ROW) return Fail(error, "no API key " + id), std::nullopt;
  ApiKey k = ReadKey(st);
  const std::string stored = st.Text(5);
  if (stored.size() != given.size() ||
      sodium_memcmp(stored.data(), given.data(), given.size()) != 0)
    return Fail(error, "wrong secret for API key " + id), std::nullopt;
  if (k.revoked) return Fail(error, "API key " + id + " is revoked"), std::nullopt;
  return k;
}

bool Store::RevokeApiKey(const std::string& id, std::string* error) {
  return Locked(*impl_, error, [&] {
    Stmt st(impl_->db, "UPDATE api_keys SET revoked = 1 WHERE id = ?1");
    if (!st.ok()) return Fail(error, st.Error("API key revoke"));
    st.Bind(1, id);
    if (!st.Run("API key revoke", error)) return false;
    if (sqlite3_changes(impl_->db) == 0) return Fail(error, "no API key " + id);
    return BumpAccessRevision(impl_->db, error);
  });
}

std::optional<std::int64_t> Store::AccessRevision(std::string* error) const {
  std::lock_guard lock(impl_->read_mutex);
  sqlite3_stmt* st = impl_->revision_stmt;
  const int rc = sqlite3_step(st);
  std::optional<std::int64_t> v;
  if (rc == SQLITE_ROW) v = sqlite3_column_int64(st, 0);
  else if (rc == SQLITE_DONE) v = 0;  // never changed
  else Fail(error, std::string("access revision query: ") + sqlite3_errmsg(impl_->read_db));
  sqlite3_reset(st);  // ends the read transaction
  return v;
}

std::vector<ApiKey> Store::ApiKeys(std::string* error) const {
  std::vector<ApiKey> out;
  std::lock_guard lock(impl_->mutex);
  Stmt st(impl_->db, "SELECT id, name, role, created, revoked FROM api_keys ORDER BY created, id");
  if (!st.ok()) return Fail(error, st.Error("API keys query")), out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) out.push_back(ReadKey(st));
  if (rc != SQLITE_DONE) Fail(error, st.Error("API keys query"));
  return out;
}

}  // namespace gradeflow::store

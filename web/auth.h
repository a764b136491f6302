#pragma once
/// @file
/// Access control of the web server (docs/security.md): who is asking (browser sessions from the
/// `gradeflow_session` cookie, API keys from `Authorization: Bearer`), what each role may do
/// (the role matrix), login with brute-force back-off, and electronic signatures (the password
/// re-entered). Password checks (Argon2id, ~0.1 s) and every store call that may touch the disk
/// run on a small worker pool of their own, never on the control loop's or an I/O thread.
/// Sessions and API keys that were checked recently are answered from memory, as long as the
/// store's access revision (store::Store::AccessRevision, read for every request) has not moved
/// since: a key revoked, a user disabled or given another role by another process (the command
/// line) takes effect at the next request.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "store/store.h"
#include "web/principal.h"

namespace gradeflow::web {

/// One row of the role matrix: an action and the least role that may perform it.
struct Permission {
  const char* action;   ///< e.g. "read", "command.step", "tag.write", "user.add"
  store::Role role;     ///< the least role allowed
  const char* words;    ///< the action in words, for refusals: "forcing a step"
  bool reason{false};   ///< a non-empty `reason` is required
  bool signature{false};///< the user's password re-entered in the body (`password`) is required
};

/// The role matrix (docs/security.md documents the same table).
const std::vector<Permission>& Permissions();
/// The row of an action; unknown actions need the admin role.
const Permission& PermissionFor(std::string_view action);
/// Whether `p` may perform `perm`.
bool Allowed(const Permission& perm, const Principal& p);
/// The refusal in words: "forcing a step needs the engineer role; you are operator".
std::string RoleRefusal(const Permission& perm, const Principal& p);

struct AuthOptions {
  double idle_timeout{30 * 60};    ///< s without a request before a session ends
  double lifetime{12 * 3600};      ///< s a session lasts at most (absolute)
  /// Login back-off (docs/security.md, "Brute force"). Every password check (login or
  /// electronic signature) is counted when it arrives, before it is queued, against three
  /// counters; a wrong one stays counted, a right one is taken back (and clears its
  /// (user, address) counter). Past its free checks a counter makes the next ones wait
  /// `first_backoff`, doubling with each further check, up to its cap; attempts that are
  /// refused (429) are not checked and count for nothing. A counter quiet for `max_backoff`
  /// starts over.
  int free_failures{3};            ///< per (user, client address): checks before back-off
  double first_backoff{1};         ///< s: the first wait
  double max_backoff{15 * 60};     ///< s: the longest back-off (per pair and per address)
  int address_free_failures{10};   ///< per client address, whatever the user
  /// Per user, from every address together: a distributed guesser. It holds back only the
  /// addresses that have already failed for this user (a fresh address, such as the real
  /// user's, is never held by it), and only for at most `user_max_backoff`.
  int user_free_failures{30};
  double user_max_backoff{30};     ///< s
  double key_recheck{60};          ///< s an API key check is trusted from memory at most (it
                                   ///< is checked again at once when the access revision moves)
  int workers{2};                  ///< password / store worker threads
  std::size_t worker_queue{256};   ///< queued jobs before new ones are refused (503)
};

/// Runs jobs on its own threads. Post() never blocks.
class WorkerPool {
 public:
  WorkerPool(int threads, std::size_t capacity);
  /// Runs what is queued, then joins.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  /// @returns false when the queue is full (the job is not run).
  bool Post(std::function<void()> job);
  /// Runs what is queued and stops the threads (idempotent).
  void Stop();

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stop_{false};
  std::vector<std::thread> threads_;
};

/// The outcome of identifying a caller.
struct AuthResult {
  int status{200};             ///< 200 identified; 401 no or bad credentials; 503 busy
  std::string error;           ///< why not (for the client)
  Principal principal;
  std::string session_token;   ///< via == "session": the cookie's token
  std::string csrf;            ///< via == "session": the session's CSRF token
  double expires{0};           ///< via == "session": the absolute end of the session (Unix s)
  bool had_credentials{false}; ///< a cookie or an Authorization header was sent
};

struct LoginResult {
  int status{200};            ///< 200, 401 wrong, 429 backing off, 503 busy
  std::string error;
  double retry_after{0};      ///< s, with 429
  store::Session session;
  std::string role;
};

class Auth {
 public:
  static constexpr const char* kCookie = "gradeflow_session";

  Auth(store::Store* store, AuthOptions options);
  ~Auth();
  Auth(const Auth&) = delete;
  Auth& operator=(const Auth&) = delete;

  const AuthOptions& options() const { return options_; }
  store::Store* store() const { return store_; }

  /// Identifies the caller from the Cookie and Authorization headers. `done` is called once: at
  /// once when the credentials are known from memory, else on a worker thread.
  void Authenticate(const std::string& cookie_header, const std::string& authorization,
                    const std::string& client, std::function<void(AuthResult)> done);

  /// Checks a password and opens a session (on a worker). The attempt is counted at once
  /// (AuthOptions, "Login back-off"): concurrent attempts cannot outrun the back-off.
  void Login(const std::string& user, const std::string& password, const std::string& client,
             std::function<void(LoginResult)> done);
  /// Ends a session: refused from memory at once, then deleted from the store on a worker;
  /// `done(error)` after the deletion ("" when it was removed), so that the logout is answered
  /// only once another server on the same store would refuse the session too.
  void Logout(const std::string& token, std::function<void(std::string)> done);

  /// Checks the password of `user` again: an electronic signature (on a worker). Wrong
  /// passwords count as failed logins. done(status, error): 200, 403 wrong, 429, 503.
  void CheckSignature(const std::string& user, const std::string& password, const std::string& client,
                      std::function<void(int status, std::string error, double retry_after)> done);

  /// Runs a job on the worker pool. @returns false when it is full.
  bool Post(std::function<void()> job);

  /// Whether a WebSocket's credentials still hold: its session has neither ended nor expired,
  /// its API key has not been revoked. When the store's access revision has moved, the known
  /// sessions and keys are checked again on a worker (so a change made by another process is
  /// seen by the next call after that check, about a second later for the server's sockets).
  bool Alive(const Principal& p, const std::string& session_token);

  /// Forgets the sessions of a user (after a change of role, password or state), except the
  /// one of `keep_token` (when given): the next request reads them again from the store, with
  /// the user's present role, or finds them ended.
  void ForgetUser(const std::string& user, const std::string& keep_token = "");
  /// Forgets a revoked API key.
  void ForgetKey(const std::string& id);

  /// Drains and stops the worker pool (the server calls it before it stops its threads).
  void Stop();

  /// The value of cookie `name` in a Cookie header ("" when absent).
  static std::string CookieValue(std::string_view header, std::string_view name);
  /// Constant-time comparison.
  static bool SafeEqual(std::string_view a, std::string_view b);

 private:
  struct CachedSession {
    store::Session session;
    double last_seen{0};   ///< wall clock of the last request
    double stored_expires{0};  ///< the expiry last written to the store
    double absolute{0};    ///< created + lifetime
    std::int64_t revision{-1};  ///< the access revision it was read at
  };
  struct CachedKey {
    store::ApiKey key;
    double checked{0};
    std::int64_t revision{-1};  ///< the access revision it was checked at
  };
  struct Failures {
    int count{0};
    double until{0};  ///< wall clock: attempts refused before this
    double last{0};
  };

  /// The outcome of counting an attempt.
  struct Admission {
    double wait{0};       ///< s: > 0 refused (retry after it)
    std::string why;      ///< refused: which counter, in words
  };

  AuthResult FromSession(const CachedSession& c, const std::string& client) const;
  /// Forgets a session; it is refused from memory from now on (kEndedMemory seconds). The
  /// caller holds mutex_. @returns the deletion from the store, for DeleteEnded() once the
  /// lock is released.
  std::function<void()> EndSessionLocked(const std::string& token);
  /// Runs a deletion of EndSessionLocked on a worker (on this thread when none is free).
  void DeleteEnded(std::function<void()> job);
  /// Counts a password check of `user` from `client` as it arrives (as failed until it is
  /// known otherwise), or refuses it while one of its counters backs off.
  Admission Admit(const std::string& user, const std::string& client);
  /// The password was right, or it was not checked (queue full): takes the count back; a right
  /// one also clears the (user, address) counter.
  void Uncount(const std::string& user, const std::string& client, bool succeeded);
  /// The store's access revision (-2 when it cannot be read: nothing is answered from memory).
  std::int64_t Revision() const;
  /// Checks every known session and key again that was read before `revision` (on a worker).
  void Refresh(std::int64_t revision);

  store::Store* store_;
  AuthOptions options_;
  std::mutex mutex_;
  std::unordered_map<std::string, CachedSession> sessions_;
  std::unordered_map<std::string, CachedKey> keys_;
  std::set<std::string> revoked_keys_;
  /// Sessions ended (logout, time-out) and when: refused from memory for kEndedMemory seconds,
  /// so that neither a queued deletion nor a read of the store begun before it lets one in.
  std::unordered_set<std::string> ended_sessions_;
  std::deque<std::pair<double, std::string>> ended_order_;  ///< (when, token), oldest first
  static constexpr double kEndedMemory = 600;
  std::int64_t refreshed_revision_{-1};  ///< Refresh() has brought the caches up to this one
  bool refreshing_{false};               ///< a Refresh() is queued or running
  /// "p:ADDRESS NAME" (pair), "c:ADDRESS" and "u:NAME"
  std::map<std::string, Failures> failures_;
  WorkerPool pool_;
};

}  // namespace gradeflow::web

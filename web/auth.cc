// Access control: the role matrix, sessions, API keys, login back-off, signatures.

#include "web/auth.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <iostream>

namespace gradeflow::web {

using store::Role;

// ---- the role matrix ----

const std::vector<Permission>& Permissions() {
  // action, least role, in words, reason required, signature required
  static const std::vector<Permission> matrix = {
      {"read", Role::kViewer, "reading the plant, runs, events, trends and alarms"},
      {"session.logout", Role::kViewer, "logging out"},
      {"run.start", Role::kOperator, "starting a grade change"},
      {"command.start", Role::kOperator, "starting a run"},
      {"command.hold", Role::kOperator, "holding a run"},
      {"command.resume", Role::kOperator, "resuming a run"},
      {"command.stop", Role::kOperator, "stopping a run", true},
      {"command.abort", Role::kOperator, "aborting a run", true},
      {"command.reset", Role::kOperator, "resetting a run"},
      {"command.acknowledge", Role::kOperator, "acknowledging a request or an alarm"},
      {"command.fire", Role::kOperator, "firing a transition"},
      {"command.mode", Role::kOperator, "changing a mode"},
      {"command.set", Role::kOperator, "writing a tag"},
      {"command.step", Role::kEngineer, "forcing a step", false, true},
      {"command.break", Role::kEngineer, "setting a breakpoint"},
      {"run.preview", Role::kOperator, "previewing a manual action"},
      {"command.advance", Role::kEngineer, "advancing a held run by single scans"},
      {"tag.write", Role::kOperator, "writing a tag"},
      {"tag.takeover", Role::kOperator, "taking over a tag from a chart", true},
      {"loop.write", Role::kOperator, "changing a loop"},
      {"loop.takeover", Role::kOperator, "taking over a loop from a chart", true},
      {"alarm.acknowledge", Role::kOperator, "acknowledging an alarm"},
      {"alarm.shelve", Role::kOperator, "shelving an alarm", true},
      {"alarm.unshelve", Role::kOperator, "unshelving an alarm"},
      {"stats.reset", Role::kEngineer, "resetting the loop statistics"},
      {"user.list", Role::kAdmin, "listing users"},
      {"user.add", Role::kAdmin, "adding a user", false, true},
      {"user.change", Role::kAdmin, "changing a user", false, true},
      {"key.list", Role::kAdmin, "listing API keys"},
      {"key.add", Role::kAdmin, "creating an API key"},
      {"key.revoke", Role::kAdmin, "revoking an API key"},
      {"audit.read", Role::kEngineer, "reading the audit trail"},
      {"audit.verify", Role::kEngineer, "checking the audit chain"},
      {"chart.approve", Role::kEngineer, "approving a chart", false, true},
      {"chart.revoke", Role::kEngineer, "revoking an approval of a chart", true, true},
  };
  return matrix;
}

const Permission& PermissionFor(std::string_view action) {
  static const Permission unknown{"unknown", Role::kAdmin, "this action"};
  for (const auto& p : Permissions())
    if (action == p.action) return p;
  return unknown;
}

bool Allowed(const Permission& perm, const Principal& p) {
  return static_cast<int>(p.role) >= static_cast<int>(perm.role);
}

std::string RoleRefusal(const Permission& perm, const Principal& p) {
  return std::string(perm.words) + " needs the " + store::RoleName(perm.role) + " role; you are " +
         store::RoleName(p.role);
}

// ---- worker pool ----

WorkerPool::WorkerPool(int threads, std::size_t capacity) : capacity_(capacity) {
  for (int i = 0; i < std::max(1, threads); ++i)
    threads_.emplace_back([this] {
      for (;;) {
        std::function<void()> job;
        {
          std::unique_lock<std::mutex> lock(mutex_);
          wake_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
          if (jobs_.empty()) return;  // stopping, nothing left
          job = std::move(jobs_.front());
          jobs_.pop_front();
        }
        try {  // the jobs answer their own errors; this is the thread's last resort
          job();
        } catch (const std::exception& e) {
          std::cerr << "gradeflow serve: internal error in a worker: " << e.what() << "\n";
        } catch (...) {
          std::cerr << "gradeflow serve: internal error in a worker\n";
        }
      }
    });
}

WorkerPool::~WorkerPool() { Stop(); }

bool WorkerPool::Post(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_ || jobs_.size() >= capacity_) return false;
    jobs_.push_back(std::move(job));
  }
  wake_.notify_one();
  return true;
}

void WorkerPool::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

// ---- Auth ----

namespace {

bool IsToken(std::string_view t) {
  if (t.size() < 32 || t.size() > 256) return false;
  return std::all_of(t.begin(), t.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
}

constexpr const char* kBusy = "the server is busy checking credentials; retry shortly";

}  // namespace

Auth::Auth(store::Store* store, AuthOptions options)
    : store_(store), options_(options), pool_(options.workers, options.worker_queue) {}

Auth::~Auth() { Stop(); }

void Auth::Stop() { pool_.Stop(); }

bool Auth::Post(std::function<void()> job) { return pool_.Post(std::move(job)); }

std::string Auth::CookieValue(std::string_view h, std::string_view name) {
  while (!h.empty()) {
    auto semi = h.find(';');
    std::string_view part = h.substr(0, semi);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    auto eq = part.find('=');
    if (eq != std::string_view::npos && part.substr(0, eq) == name) {
      std::string_view v = part.substr(eq + 1);
      while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
      if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
      return std::string(v);
    }
    if (semi == std::string_view::npos) break;
    h.remove_prefix(semi + 1);
  }
  return "";
}

bool Auth::SafeEqual(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d = static_cast<unsigned char>(d | (static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i])));
  return d == 0;
}

AuthResult Auth::FromSession(const CachedSession& c, const std::string& client) const {
  AuthResult r;
  r.had_credentials = true;
  r.principal.user = c.session.user;
  r.principal.role = c.session.role;
  r.principal.via = "session";
  r.principal.client = client;
  r.session_token = c.session.token;
  r.csrf = c.session.csrf;
  r.expires = c.absolute;
  return r;
}

void Auth::Authenticate(const std::string& cookie, const std::string& authorization,
                        const std::string& client, std::function<void(AuthResult)> done) {
  AuthResult fail;
  fail.status = 401;
  fail.principal.client = client;
  const double now = store::WallNow();
  // API key first: a plant system's explicit credentials win over a stray cookie.
  if (!authorization.empty()) {
    fail.had_credentials = true;
    std::string_view a(authorization);
    if (a.size() < 7 || !std::equal(a.begin(), a.begin() + 7, "Bearer ", [](char x, char y) {
          return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
        })) {
      fail.error = "the Authorization header must be 'Bearer <API key>'";
      return done(std::move(fail));
    }
    std::string key(a.substr(7));
    while (!key.empty() && key.front() == ' ') key.erase(0, 1);
    while (!key.empty() && key.back() == ' ') key.pop_back();
    if (!IsToken(key)) {
      fail.error = "the API key is not valid";
      return done(std::move(fail));
    }
    auto ok = [client](const store::ApiKey& k) {
      AuthResult r;
      r.had_credentials = true;
      r.principal.user = k.name;
      r.principal.role = k.role;
      r.principal.via = "api-key";
      r.principal.key_id = k.id;
      r.principal.client = client;
      return r;
    };
    const std::int64_t revision = Revision();
    std::optional<store::ApiKey> known;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = keys_.find(key);
      if (it != keys_.end() && revision >= 0 && it->second.revision == revision &&
          now - it->second.checked < options_.key_recheck &&
          !revoked_keys_.count(it->second.key.id))
        known = it->second.key;
    }
    if (known) return done(ok(*known));
    auto job = [this, key, fail, ok, done]() mutable {
      std::string error;
      const std::int64_t at = Revision();  // before the check: a change after it moves it again
      auto k = store_->CheckApiKey(key, &error);
      if (!k || k->revoked) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          auto it = keys_.find(key);
          if (it != keys_.end()) {  // it was valid: revoked since (its WebSockets close)
            revoked_keys_.insert(it->second.key.id);
            keys_.erase(it);
          }
        }
        fail.error = "the API key is not valid or has been revoked";
        return done(std::move(fail));
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (keys_.size() > 10000) keys_.clear();
        keys_[key] = {*k, store::WallNow(), at};
        revoked_keys_.erase(k->id);
      }
      done(ok(*k));
    };
    if (!pool_.Post(job)) {
      fail.status = 503;
      fail.error = kBusy;
      done(std::move(fail));
    }
    return;
  }
  const std::string token = CookieValue(cookie, kCookie);
  if (token.empty()) {
    fail.error = "log in first (POST /api/v1/session) or send an API key (Authorization: Bearer)";
    return done(std::move(fail));
  }
  fail.had_credentials = true;
  if (!IsToken(token)) {
    fail.error = "the session is not valid; log in again";
    return done(std::move(fail));
  }
  // Answered from memory when known and read at the present access revision (the callback runs
  // after the lock is released).
  const std::int64_t revision = Revision();
  std::optional<AuthResult> known;
  std::function<void()> delete_ended;  // run after the lock is released
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = sessions_.find(token);
    if (ended_sessions_.count(token)) {
      fail.error = "the session has ended; log in again";
      known = fail;
    } else if (it != sessions_.end()) {
      CachedSession& c = it->second;
      if (now > c.absolute || now > c.last_seen + options_.idle_timeout) {
        const bool idle = now <= c.absolute;
        delete_ended = EndSessionLocked(token);
        it = sessions_.end();
        fail.error = idle ? "the session has ended after " +
                                std::to_string(static_cast<int>(options_.idle_timeout / 60)) +
                                " min without a request; log in again"
                          : "the session has reached its lifetime; log in again";
        known = std::move(fail);
      }
    }
    if (!known && it != sessions_.end() && revision >= 0 && it->second.revision == revision) {
      CachedSession& c = it->second;
      c.last_seen = now;
      AuthResult r = FromSession(c, client);
      // Keep the stored expiry (the idle time-out across restarts) roughly current, and read the
      // user again now and then (a user disabled by the command line ends its sessions).
      if (c.stored_expires - now < options_.idle_timeout - 60) {
        const double expires = std::min(c.absolute, now + options_.idle_timeout);
        c.stored_expires = expires;
        const std::string user = c.session.user;
        pool_.Post([this, token, expires, user] {
          std::string e;
          auto u = store_->FindUser(user, &e);
          if (!u || u->disabled) {
            std::lock_guard<std::mutex> l(mutex_);
            sessions_.erase(token);
            return;
          }
          store_->TouchSession(token, expires, &e);
        });
      }
      known = std::move(r);
    }
  }
  if (delete_ended) DeleteEnded(std::move(delete_ended));
  if (known) return done(std::move(*known));
  auto job = [this, token, client, fail, done]() mutable {
    std::string error;
    const std::int64_t at = Revision();  // before the reads: a change after them moves it again
    auto s = store_->FindSession(token, &error);
    const double t = store::WallNow();
    auto forget = [this, &token] {
      std::lock_guard<std::mutex> lock(mutex_);
      sessions_.erase(token);  // its WebSockets close
    };
    if (!s || s->expires < t) {
      forget();
      fail.error = "the session has ended or is not valid; log in again";
      return done(std::move(fail));
    }
    auto u = store_->FindUser(s->user, &error);
    if (!u || u->disabled) {
      forget();
      store_->DeleteSession(token, &error);
      fail.error = "the session's user '" + s->user + "' is disabled or no longer exists";
      return done(std::move(fail));
    }
    CachedSession c;
    c.session = *s;
    c.session.token = token;
    c.session.role = u->role;
    c.last_seen = t;
    c.stored_expires = s->expires;
    c.absolute = s->created + options_.lifetime;
    c.revision = at;
    if (t > c.absolute) {
      forget();
      store_->DeleteSession(token, &error);
      fail.error = "the session has reached its lifetime; log in again";
      return done(std::move(fail));
    }
    AuthResult r = FromSession(c, client);
    bool ended = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ended = ended_sessions_.count(token) > 0;  // logged out while the store was read
      if (!ended && sessions_.size() > 10000) {  // bounded: drop the expired ones
        for (auto it = sessions_.begin(); it != sessions_.end();)
          it = t > it->second.last_seen + options_.idle_timeout ? sessions_.erase(it) : std::next(it);
      }
      if (!ended) sessions_[token] = c;
    }
    if (ended) {
      fail.error = "the session has ended; log in again";
      return done(std::move(fail));
    }
    done(std::move(r));
  };
  if (!pool_.Post(job)) {
    fail.status = 503;
    fail.error = kBusy;
    done(std::move(fail));
  }
}

Auth::Admission Auth::Admit(const std::string& user, const std::string& client) {
  const double now = store::WallNow();
  struct Counter {
    std::string key;
    int free;
    double cap;
    const char* why;
  };
  const Counter counters[3] = {
      {"p:" + client + " " + user, options_.free_failures, options_.max_backoff,
       "for this user from this address"},
      {"c:" + client, options_.address_free_failures, options_.max_backoff, "from this address"},
      {"u:" + user, options_.user_free_failures, options_.user_max_backoff,
       "for this user (from several addresses)"},
  };
  std::lock_guard<std::mutex> lock(mutex_);
  if (failures_.size() > 100000) {  // bounded: drop what is quiet for the longest back-off
    for (auto it = failures_.begin(); it != failures_.end();)
      it = now - it->second.last > options_.max_backoff && now > it->second.until ? failures_.erase(it)
                                                                                   : std::next(it);
  }
  Failures* f[3];
  for (int i = 0; i < 3; ++i) {
    f[i] = &failures_[counters[i].key];
    if (now - f[i]->last > options_.max_backoff && now > f[i]->until) *f[i] = {};  // quiet: start over
  }
  // The per-user counter holds back only addresses that have failed for this user already.
  const bool pair_failed = f[0]->count > 0;
  Admission a;
  for (int i = 0; i < 3; ++i) {
    if (i == 2 && !pair_failed) continue;
    if (f[i]->until - now > a.wait) {
      a.wait = f[i]->until - now;
      a.why = counters[i].why;
    }
  }
  if (a.wait > 0) return a;
  for (int i = 0; i < 3; ++i) {
    ++f[i]->count;
    f[i]->last = now;
    if (f[i]->count >= counters[i].free) {
      const double wait = std::min(counters[i].cap, options_.first_backoff *
                                                        std::pow(2.0, std::min(f[i]->count - counters[i].free, 40)));
      f[i]->until = std::max(f[i]->until, now + wait);
    }
  }
  return a;
}

void Auth::Uncount(const std::string& user, const std::string& client, bool succeeded) {
  const std::pair<std::string, int> counters[3] = {
      {"p:" + client + " " + user, options_.free_failures},
      {"c:" + client, options_.address_free_failures},
      {"u:" + user, options_.user_free_failures},
  };
  std::lock_guard<std::mutex> lock(mutex_);
  for (int i = 0; i < 3; ++i) {
    auto it = failures_.find(counters[i].first);
    if (it == failures_.end()) continue;
    if (i == 0 && succeeded) {
      failures_.erase(it);
      continue;
    }
    Failures& f = it->second;
    if (f.count > 0) --f.count;
    if (f.count < counters[i].second) f.until = 0;  // the back-off this attempt started is undone
  }
}

void Auth::Login(const std::string& user, const std::string& password, const std::string& client,
                 std::function<void(LoginResult)> done) {
  LoginResult busy;
  if (const Admission a = Admit(user, client); a.wait > 0) {
    busy.status = 429;
    busy.retry_after = std::ceil(a.wait);
    busy.error = "too many failed logins " + a.why + "; retry in " +
                 std::to_string(static_cast<long>(busy.retry_after)) + " s";
    return done(std::move(busy));
  }
  auto job = [this, user, password, client, done] {
    LoginResult r;
    std::string error;
    const std::int64_t at = Revision();
    auto u = store_->CheckPassword(user, password, &error);
    if (!u) {  // stays counted
      r.status = 401;
      r.error = "wrong user name or password, or the user is disabled";
      return done(std::move(r));
    }
    Uncount(user, client, true);
    auto s = store_->CreateSession(u->name, std::min(options_.idle_timeout, options_.lifetime), &error);
    if (!s) {
      r.status = 500;
      r.error = "cannot open a session: " + error;
      return done(std::move(r));
    }
    s->role = u->role;
    CachedSession c;
    c.session = *s;
    c.last_seen = store::WallNow();
    c.stored_expires = s->expires;
    c.absolute = s->created + options_.lifetime;
    c.revision = at;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      sessions_[s->token] = c;
    }
    r.session = *s;
    r.session.expires = c.absolute;
    r.role = store::RoleName(u->role);
    done(std::move(r));
  };
  if (!pool_.Post(job)) {
    Uncount(user, client, false);
    busy.status = 503;
    busy.error = kBusy;
    done(std::move(busy));
  }
}

void Auth::Logout(const std::string& token, std::function<void(std::string)> done) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EndSessionLocked(token);  // from memory now; the store's copy is deleted below
  }
  auto job = [this, token, done = std::move(done)] {
    std::string e;
    try {
      // Already gone (a second logout with the same cookie, or removed as expired by the
      // store): ended all the same.
      if (!store_->DeleteSession(token, &e) && e == "no such session") e.clear();
    } catch (const std::exception& x) {
      e = x.what();
    }
    done(e);
  };
  if (!pool_.Post(job)) job();  // on the caller's thread, without mutex_
}

std::function<void()> Auth::EndSessionLocked(const std::string& token) {
  // Refused from memory from now on: a request whose read of the store began before the
  // deletion would otherwise find the session there, or put it back in the cache.
  sessions_.erase(token);
  const double now = store::WallNow();
  while (!ended_order_.empty() && now - ended_order_.front().first > kEndedMemory) {
    ended_sessions_.erase(ended_order_.front().second);
    ended_order_.pop_front();
  }
  if (ended_sessions_.insert(token).second) ended_order_.emplace_back(now, token);
  return [this, token] {
    std::string e;
    store_->DeleteSession(token, &e);
  };
}

void Auth::DeleteEnded(std::function<void()> job) {
  if (!pool_.Post(job)) job();  // on the caller's thread, without mutex_
}

void Auth::CheckSignature(const std::string& user, const std::string& password,
                          const std::string& client,
                          std::function<void(int, std::string, double)> done) {
  if (const Admission a = Admit(user, client); a.wait > 0) {
    const double s = std::ceil(a.wait);
    return done(429, "too many wrong passwords " + a.why + "; retry in " +
                         std::to_string(static_cast<long>(s)) + " s",
                s);
  }
  auto job = [this, user, password, client, done] {
    std::string error;
    auto u = store_->CheckPassword(user, password, &error);
    if (!u) return done(403, "the password (electronic signature) is wrong", 0);  // stays counted
    Uncount(user, client, true);
    done(200, "", 0);
  };
  if (!pool_.Post(job)) {
    Uncount(user, client, false);
    done(503, kBusy, 1);
  }
}

std::int64_t Auth::Revision() const {
  const auto r = store_->AccessRevision(nullptr);
  return r ? *r : -2;
}

void Auth::Refresh(std::int64_t revision) {
  std::vector<std::string> keys, tokens;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [full, k] : keys_)
      if (k.revision != revision) keys.push_back(full);
    for (const auto& [token, c] : sessions_)
      if (c.revision != revision) tokens.push_back(token);
  }
  for (const std::string& full : keys) {
    std::string e;
    auto k = store_->CheckApiKey(full, &e);
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = keys_.find(full);
    if (it == keys_.end()) continue;
    if (!k || k->revoked) {
      revoked_keys_.insert(it->second.key.id);
      keys_.erase(it);
    } else if (it->second.revision < revision) {
      it->second.key = *k;
      it->second.revision = revision;
    }
  }
  for (const std::string& token : tokens) {
    std::string e;
    auto s = store_->FindSession(token, &e);  // none when the user is disabled
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = sessions_.find(token);
    if (it == sessions_.end()) continue;
    if (!s) {
      sessions_.erase(it);
    } else if (it->second.revision < revision) {
      it->second.session.role = s->role;
      it->second.revision = revision;
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  refreshed_revision_ = std::max(refreshed_revision_, revision);
  refreshing_ = false;
}

bool Auth::Alive(const Principal& p, const std::string& token) {
  const std::int64_t revision = p.via == "open" ? -1 : Revision();
  std::lock_guard<std::mutex> lock(mutex_);
  if (revision >= 0 && revision != refreshed_revision_ && !refreshing_) {
    refreshing_ = true;
    if (!pool_.Post([this, revision] { Refresh(revision); })) refreshing_ = false;
  }
  if (p.via == "api-key") return !revoked_keys_.count(p.key_id);
  if (p.via != "session") return true;
  auto it = sessions_.find(token);
  if (it == sessions_.end()) return false;
  const double now = store::WallNow();
  return now <= it->second.absolute && now <= it->second.last_seen + options_.idle_timeout;
}

void Auth::ForgetUser(const std::string& user, const std::string& keep_token) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = sessions_.begin(); it != sessions_.end();)
    it = it->second.session.user == user && (keep_token.empty() || it->first != keep_token)
             ? sessions_.erase(it)
             : std::next(it);
}

void Auth::ForgetKey(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  revoked_keys_.insert(id);
  for (auto it = keys_.begin(); it != keys_.end();)
    it = it->second.key.id == id ? keys_.erase(it) : std::next(it);
}

}  // namespace gradeflow::web

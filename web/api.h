#pragma once
/// @file
/// The REST API (docs/api.md) as plain request → response handling, without any networking:
/// the Beast server (web/server.h) parses HTTP and hands requests here, and tests call it
/// directly. Reads are answered from the host's published snapshots; changes go to the control
/// loop through its queue and are answered when the loop has applied them (possibly on the
/// loop thread). Every body is checked in full before anything is sent to the loop.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "host/host.h"
#include "store/recorder.h"
#include "store/store.h"
#include "web/auth.h"
#include "web/message.h"
#include "web/principal.h"
#include "web/routes.h"

namespace gradeflow::web {

struct ApiOptions {
  std::string static_dir;            ///< browser files (web/static); "" serves none
  std::size_t body_limit{64 * 1024};
  /// Token buckets per client address: state-changing requests, and reads. 0: no limit.
  double write_rate{50}, write_burst{100};
  double read_rate{2000}, read_burst{4000};
  /// Durable records (store/store.h). With a store, access control is on (docs/security.md):
  /// every request needs a session or an API key. Without one the server runs "open" (every
  /// request acts as admin) and refuses to bind to anything but loopback.
  store::Store* store{nullptr};
  /// Writes the audit trail; every state-changing request is answered after its entry is
  /// committed. Needed with a store (a store without a recorder audits synchronously).
  store::Recorder* recorder{nullptr};
  /// Sessions, back-off and workers (used with a store).
  AuthOptions auth;
};

class Api {
 public:
  Api(host::Host* host, ApiOptions options);
  ~Api();
  Api(const Api&) = delete;
  Api& operator=(const Api&) = delete;

  /// Handles one request. `done` is called exactly once, on this thread or on the control
  /// loop's thread.
  void Handle(const HttpRequest& request, std::function<void(HttpResponse)> done);

  /// The WebSocket messages (docs/api.md, "WebSocket push"): the full snapshot (with the last
  /// 100 events, or every event after `since`), and the changes from `prev` to `cur`.
  std::string SnapshotMessage(const host::Snapshot& snap, std::optional<std::uint64_t> since) const;
  std::string UpdateMessage(const host::Snapshot& prev, const host::Snapshot& cur) const;

  /// Whether a WebSocket upgrade request may proceed (rate limit of its client).
  bool AllowConnection(const std::string& client);

  /// Whether access control is on (a store was given).
  bool access_control() const { return auth_ != nullptr; }
  /// Identifies the client of a WebSocket upgrade (cookie or API key); `done` once, possibly on
  /// a worker thread. Without access control every client is admin ("open").
  void AuthenticateSocket(const HttpRequest& request, std::function<void(AuthResult)> done);
  /// Whether a WebSocket's credentials still hold (Auth::Alive); always true when open.
  bool Alive(const Principal& p, const std::string& session_token);
  /// Stops the workers of the access control (the server calls it before its threads stop).
  void Shutdown();

  /// The route table (web/routes.h): every route the API serves, the live plant's
  /// (web/api_routes.cc) and then the records' (web/records_api.cc). Dispatch, the role checks,
  /// the index and the OpenAPI document are read from it.
  static const std::vector<Route>& Routes();

  /// The 503 answer while the durable records cannot be written; `carried_out`: the request
  /// took effect, only its audit entry failed.
  static HttpResponse RecordsUnavailable(const std::string& why, bool carried_out);
  /// A JSON error response: {"status", "error", "field"?}.
  static HttpResponse Error(int status, const std::string& message, const std::string& field = "");

 private:
  struct Bucket {
    double tokens{0};
    std::chrono::steady_clock::time_point last;
  };
  friend struct ApiRoutes;  // the live plant's route handlers (web/api_routes.cc)
  using Done = std::function<void(HttpResponse)>;
  /// Refused requests of clients without credentials: the first kRefusalsAuditedPerMinute of
  /// each address and minute are audited one by one, the rest counted and audited as one
  /// "request.flood" entry when the minute has ended (at the next such request, or at
  /// Shutdown), so that no client can grow the store faster than a bounded rate.
  static constexpr int kRefusalsAuditedPerMinute = 10;
  static constexpr std::size_t kRefusalClients = 10000;  ///< windows kept at most
  struct RefusalWindow {
    double minute{0};          ///< start of the window (Unix s, a multiple of 60)
    int written{0};            ///< audited one by one
    std::int64_t suppressed{0};///< counted only
  };
  /// Counts a refusal of `client`. @returns whether to audit it one by one.
  bool AuditRefusal(const std::string& client);
  static store::AuditEntry FloodEntry(const std::string& client, const RefusalWindow& w, double now);
  void FlushRefusals();
  /// Appends an entry without an answer waiting for it.
  void PushAudit(store::AuditEntry e);
  bool Allow(const std::string& client, bool write);
  /// Handle without its last-resort catch.
  void Start(const HttpRequest& r, Done done);
  HttpResponse Static(const HttpRequest& r) const;
  void Continue(const HttpRequest& r, AuthResult a, Done done);
  /// Matches the route (web/routes.h), checks its query and role, and calls its handler.
  void Dispatch(const HttpRequest& r, const AuthResult& a, Done done);
  /// Hands a request to the control loop and answers its reply (no-store; 503 with
  /// Retry-After when the loop's queue is full). `shape`, when given, adjusts the answer of the
  /// reply before it is sent (on the thread the reply comes on).
  void Submit(host::Request r, Done done,
              std::function<void(const host::Reply&, HttpResponse*)> shape = nullptr);
  /// Writes the audit entry of an answer and sends the answer once it is committed.
  void Audit(store::AuditEntry e, HttpResponse resp, Done done);

  host::Host* host_;
  ApiOptions options_;
  std::unique_ptr<Auth> auth_;  ///< null: open (no access control)
  std::mutex limit_mutex_;
  std::map<std::string, std::pair<Bucket, Bucket>> buckets_;
  std::mutex refusal_mutex_;
  std::map<std::string, RefusalWindow> refusals_;
  double refusals_minute_{0};  ///< the minute of the last sweep of ended windows
};

/// The OpenAPI 3 description of the API (served at /api/v1/openapi.json).
const Json& OpenApi();

/// Static files: resolves a request path below `root` (no "..", no hidden or absolute parts,
/// "/" and folders give index.html). @returns false with a reason when the path is refused.
bool ResolveStaticPath(const std::string& root, const std::string& path, std::string* file,
                       std::string* why);
/// The content type for a file name, by extension ("application/octet-stream" if unknown).
const char* ContentType(const std::string& file);

}  // namespace gradeflow::web

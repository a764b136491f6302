#pragma once
/// @file
/// The web server: HTTP (the REST API of web/api.h and the browser's static files) and the
/// WebSocket push on one port, with Boost.Beast (docs/api.md). Beast stays inside server.cc.
///
/// Limits: body 64 KiB (413), header 8 KiB (431), 10 s for a connection's first request and
/// 30 s idle time-out after it, a connection cap overall and per client address, per client
/// rate limits (Api), WebSocket client messages of at most 4 KiB, and a bounded queue per
/// WebSocket client (a client that falls behind is disconnected; it resynchronizes on
/// reconnect). When accept() fails (e.g. out of file descriptors) the listener backs off
/// (100 ms doubling to 1 s) and says so once on stderr.
///
/// Host policy (docs/security.md, "DNS rebinding"): a request whose Host header names neither a
/// loopback name (localhost, 127.x.x.x, [::1]), nor the address the connection arrived at, nor
/// a name of `allow_hosts` is refused (421), in every mode. A WebSocket handshake, and any
/// state-changing request, whose Origin header names another host than Host is refused (403).

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "host/host.h"
#include "web/api.h"

namespace gradeflow::web {

struct ServerOptions {
  std::string bind{"127.0.0.1"};
  unsigned short port{8080};      ///< 0: any free port (see Server::port())
  int threads{1};                 ///< I/O threads
  std::size_t max_connections{1024};
  std::size_t max_connections_per_address{64};  ///< open connections from one client address
  /// s a new connection has to send its first request (complete, TLS handshake included);
  /// after it, `idle_seconds` between requests. A WebSocket has its own keep-alive.
  int request_seconds{10};
  std::size_t ws_queue_limit{64}; ///< queued messages per WebSocket client before it is dropped
  /// Socket send buffer per connection in bytes (SO_SNDBUF); 0: the system's default, which
  /// the kernel grows to megabytes, so that a stalled client is noticed only once they are full.
  int send_buffer{0};
  int idle_seconds{30};
  /// More host names the Host header may give (`gradeflow serve --allow-host`), e.g. the DNS
  /// name of this machine when it serves other hosts. Lowercase names or IP literals, no port.
  std::vector<std::string> allow_hosts;
  /// TLS (HTTPS and WSS on the port): certificate chain and private key, PEM files. Both
  /// empty: plain HTTP.
  std::string tls_cert, tls_key;
  ApiOptions api;
};

class Server {
 public:
  Server(host::Host* host, ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds and starts serving on the I/O threads. @returns false with the reason.
  bool Start(std::string* error);
  /// The port bound (after Start()).
  unsigned short port() const;
  /// Stops serving: closes every connection and joins the I/O threads.
  void Stop();
  /// WebSocket clients connected now.
  std::size_t websocket_clients() const;

  Api& api();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gradeflow::web

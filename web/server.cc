// The Boost.Beast server: listener, HTTP sessions, WebSocket sessions and the broadcaster that
// turns the host's published snapshots into WebSocket updates. The only translation unit that
// includes Beast.

#include "web/server.h"
#include "web/http_util.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <exception>
#include <iostream>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <cctype>
#include <cerrno>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <unordered_map>
#include <vector>

namespace gradeflow::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

constexpr std::size_t kHeaderLimit = 8 * 1024;
constexpr std::size_t kWsMessageLimit = 4 * 1024;

/// What the broadcaster sees of a WebSocket session (plain or TLS).
class WsBase {
 public:
  virtual ~WsBase() = default;
  virtual void Send(std::shared_ptr<const std::string> msg) = 0;
  virtual void End() = 0;
  virtual const Principal& principal() const = 0;
  virtual const std::string& session_token() const = 0;
};
using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

/// What every session shares.
struct Shared {
  host::Host* host{nullptr};
  Api* api{nullptr};
  ServerOptions options;
  std::atomic<std::size_t> connections{0};
  std::mutex connections_mutex;
  std::unordered_map<std::string, std::size_t> per_address;  ///< open connections per client
  std::set<std::string> allow_hosts;  ///< options.allow_hosts, lowercase

  // Broadcasting.
  std::mutex mutex;
  std::vector<std::weak_ptr<WsBase>> sessions;
  std::shared_ptr<net::ssl::context> tls;  ///< set: every connection speaks TLS
  std::shared_ptr<const host::Snapshot> last;  ///< the snapshot the last update was made to
  std::uint64_t message_seq{0};                ///< seq of the last WebSocket message
  std::atomic<bool> pending{false};
};

/// Counts a connection for the session's lifetime, overall and for its client address.
struct ConnectionToken {
  std::shared_ptr<Shared> shared;
  std::string client;
  ConnectionToken(std::shared_ptr<Shared> s, std::string c) : shared(std::move(s)), client(std::move(c)) {
    ++shared->connections;
    std::lock_guard<std::mutex> lock(shared->connections_mutex);
    ++shared->per_address[client];
  }
  ~ConnectionToken() {
    --shared->connections;
    std::lock_guard<std::mutex> lock(shared->connections_mutex);
    auto it = shared->per_address.find(client);
    if (it != shared->per_address.end() && --it->second == 0) shared->per_address.erase(it);
  }
  ConnectionToken(const ConnectionToken&) = delete;
  ConnectionToken& operator=(const ConnectionToken&) = delete;
};

std::string ClientOf(const tcp::socket& s) {
  boost::system::error_code ec;
  auto ep = s.remote_endpoint(ec);
  return ec ? std::string("?") : ep.address().to_string();
}

/// The host of a Host header or of an Origin's authority ("name", "name:port", "[v6]:port"),
/// lowercase, without a trailing dot; "" when it is malformed.
std::string HostName(std::string_view h) {
  while (!h.empty() && (h.front() == ' ' || h.front() == '\t')) h.remove_prefix(1);
  while (!h.empty() && (h.back() == ' ' || h.back() == '\t')) h.remove_suffix(1);
  std::string_view name = h;
  if (!h.empty() && h.front() == '[') {
    const auto e = h.find(']');
    if (e == std::string_view::npos || (e + 1 < h.size() && h[e + 1] != ':')) return "";
    name = h.substr(0, e + 1);
  } else if (const auto c = h.find(':'); c != std::string_view::npos) {
    if (h.find(':', c + 1) != std::string_view::npos) return "";  // a bare IPv6 address
    name = h.substr(0, c);
  }
  std::string out(name);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (!out.empty() && out.back() == '.') out.pop_back();
  return out;
}

/// Whether a host name (HostName()) names this server: a loopback name, the address the
/// connection arrived at (`local`), or a name of --allow-host. Anything else may be a DNS name
/// of an attacker's that resolves to this machine (DNS rebinding).
bool HostAllowed(const std::string& name, const Shared& shared, const net::ip::address& local) {
  if (name.empty()) return false;
  if (name == "localhost" || shared.allow_hosts.count(name)) return true;
  std::string literal = name;
  if (literal.front() == '[') literal = literal.substr(1, literal.size() - 2);
  else if (literal.find_first_not_of("0123456789.") != std::string::npos) return false;
  beast::error_code ec;
  const auto a = net::ip::make_address(literal, ec);
  if (ec || (name.front() == '[') != a.is_v6()) return false;
  auto plain = [](const net::ip::address& x) {  // an IPv4-mapped IPv6 address as IPv4
    if (x.is_v6() && x.to_v6().is_v4_mapped())
      return net::ip::address(net::ip::make_address_v4(net::ip::v4_mapped, x.to_v6()));
    return x;
  };
  return a.is_loopback() || plain(a) == plain(local);
}

/// The refusal of a Host header that HostAllowed() does not accept.
std::string HostRefusal(std::string_view host) {
  return "Host '" + std::string(host) +
         "' is not a name of this server: it answers to localhost, 127.0.0.1, [::1], the address "
         "it was reached at and the names given with --allow-host (a web page must not reach "
         "the plant through a DNS name of its own)";
}

template <class Stream>
class WsSession : public WsBase, public std::enable_shared_from_this<WsSession<Stream>> {
 public:
  WsSession(Stream&& stream, std::shared_ptr<Shared> shared,
            std::unique_ptr<ConnectionToken> token, Principal principal, std::string session_token)
      : ws_(std::move(stream)), shared_(std::move(shared)), token_(std::move(token)),
        principal_(std::move(principal)), session_token_(std::move(session_token)) {}

  using std::enable_shared_from_this<WsSession<Stream>>::shared_from_this;
  using std::enable_shared_from_this<WsSession<Stream>>::weak_from_this;

  const Principal& principal() const override { return principal_; }
  const std::string& session_token() const override { return session_token_; }

  /// Closes the socket because its credentials no longer hold (logout, expiry, revocation).
  void End() override {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      if (self->closed_) return;
      self->closed_ = true;
      self->ws_.async_close(websocket::close_reason(websocket::close_code::policy_error,
                                                    "the session has ended; log in again"),
                            [self](beast::error_code) {});
    });
  }

  void Run(http::request<http::string_body> req) {
    // An optional ?since=E: the events after E come with the snapshot.
    const std::string target(req.target());
    if (auto q = target.find("since="); q != std::string::npos) {
      std::uint64_t v = 0;
      const char* b = target.data() + q + 6;
      const char* e = target.data() + target.size();
      const char* amp = std::find(b, e, '&');
      auto r = std::from_chars(b, amp, v);
      if (r.ec == std::errc() && r.ptr == amp) since_ = v;
    }
    beast::get_lowest_layer(ws_).expires_never();  // the WebSocket's own time-outs from here
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "gradeflow"); }));
    ws_.read_message_max(kWsMessageLimit);
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::OnAcceptGuarded, shared_from_this()));
  }

  /// Queues a message (on the session's strand).
  void Send(std::shared_ptr<const std::string> msg) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), msg = std::move(msg)] {
      if (self->closed_) return;
      if (self->queue_.size() >= self->shared_->options.ws_queue_limit) {
        // Too slow: drop it at once; the client resynchronizes when it reconnects. A close
        // frame would queue behind the write that is stuck on the full socket, so the
        // connection is closed under it (the pending write fails, the session ends).
        // (The queue stays: the pending write still refers to its front.)
        self->closed_ = true;
        beast::get_lowest_layer(self->ws_).close();
        return;
      }
      self->queue_.push_back(msg);
      if (self->queue_.size() == 1) self->Write();
    });
  }

 private:
  void OnAcceptGuarded(beast::error_code ec) {
    Guard("a WebSocket", [&] { OnAccept(ec); }, [this](const std::string&) {
      closed_ = true;
      beast::get_lowest_layer(ws_).close();
    });
  }

  void OnAccept(beast::error_code ec) {
    if (ec) return;
    std::shared_ptr<const std::string> first;
    {
      // Registering and choosing the snapshot under the broadcaster's lock: the next update
      // this client gets continues exactly from this snapshot.
      std::lock_guard<std::mutex> lock(shared_->mutex);
      if (!shared_->last) shared_->last = shared_->host->snapshot();
      shared_->sessions.push_back(weak_from_this());
      std::string m = shared_->api->SnapshotMessage(*shared_->last, since_);
      // The WebSocket seq: the broadcaster's message counter.
      const std::string key = "\"seq\":";
      if (auto p = m.find(key); p != std::string::npos) {
        auto e = m.find(',', p);
        m = m.substr(0, p + key.size()) + std::to_string(shared_->message_seq) + ",\"snapshot_seq\":" +
            m.substr(p + key.size(), e - p - key.size()) + m.substr(e);
      }
      first = std::make_shared<const std::string>(std::move(m));
    }
    queue_.push_back(first);
    Write();
    Read();
  }

  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->closed_ = true;
        return;
      }
      self->buffer_.consume(self->buffer_.size());  // client messages are not needed
      self->Read();
    });
  }

  void Write() {
    ws_.text(true);
    ws_.async_write(net::buffer(*queue_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      if (ec) {
                        self->closed_ = true;
                        return;
                      }
                      self->queue_.erase(self->queue_.begin());
                      if (!self->queue_.empty() && !self->closed_) self->Write();
                    });
  }

  websocket::stream<Stream> ws_;
  std::shared_ptr<Shared> shared_;
  std::unique_ptr<ConnectionToken> token_;
  beast::flat_buffer buffer_;
  std::vector<std::shared_ptr<const std::string>> queue_;
  std::optional<std::uint64_t> since_;
  bool closed_{false};
  Principal principal_;
  std::string session_token_;
};

template <class Stream>
class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;

  HttpSession(tcp::socket&& socket, std::shared_ptr<Shared> shared, std::string client)
      : stream_(MakeStream(std::move(socket), *shared)), shared_(std::move(shared)),
        token_(std::make_unique<ConnectionToken>(shared_, client)), client_(std::move(client)) {
    beast::error_code ec;
    local_ = beast::get_lowest_layer(stream_).socket().local_endpoint(ec).address();
  }

  using std::enable_shared_from_this<HttpSession<Stream>>::shared_from_this;

  void Run() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      if constexpr (kTls) {
        beast::get_lowest_layer(self->stream_).expires_after(std::chrono::seconds(self->shared_->options.request_seconds));
        self->stream_.async_handshake(net::ssl::stream_base::server, [self](beast::error_code ec) {
          if (!ec) self->Read();  // a failed handshake (e.g. plain HTTP on the TLS port) just closes
        });
      } else {
        self->Read();
      }
    });
  }

 private:
  static Stream MakeStream(tcp::socket&& socket, Shared& shared) {
    if constexpr (kTls) return Stream(std::move(socket), *shared.tls);
    else return Stream(std::move(socket));
  }

  void Read() {
    parser_.emplace();
    parser_->body_limit(shared_->options.api.body_limit);
    parser_->header_limit(kHeaderLimit);
    // A connection that has not sent a complete request yet gets the short time-out.
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(
        requests_ == 0 ? shared_->options.request_seconds : shared_->options.idle_seconds));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::OnReadGuarded, shared_from_this()));
  }

  /// OnRead, answering 500 (and closing) when it throws.
  void OnReadGuarded(beast::error_code ec, std::size_t n) {
    Guard("an HTTP request", [&] { OnRead(ec, n); }, [this](const std::string& what) { Fail(what); });
  }

  /// The last resort: 500 and close, unless the connection became a WebSocket already.
  void Fail(const std::string& what) {
    if (upgraded_) return;
    if (response_) {  // an answer is being written: no second one, just close
      beast::error_code ec;
      beast::get_lowest_layer(stream_).socket().close(ec);
      return;
    }
    head_ = false;
    SendError(500, "internal error: " + what + " (the server goes on; see its log)", false);
  }

  void OnRead(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout) return Close();
    if (ec == http::error::body_limit) {
      return SendError(413, "the body is larger than " + std::to_string(shared_->options.api.body_limit) + " bytes", false);
    }
    if (ec == http::error::header_limit) return SendError(431, "the request header is larger than 8 KiB", false);
    if (ec) return SendError(400, std::string("bad HTTP request: ") + ec.message(), false);
    auto req = parser_->release();
    ++requests_;
    const std::string target(req.target());
    if (target.empty() || target[0] != '/') return SendError(400, "the target must start with '/'", false);
    // DNS rebinding: only names of this server (a request without Host, HTTP/1.0, names none).
    if (auto host = req.find(http::field::host);
        host != req.end() && !HostAllowed(HostName(std::string(host->value())), *shared_, local_))
      return SendError(421, HostRefusal(std::string(host->value())), false);
    // A browser names the page's origin: a WebSocket or a state-changing request from a page
    // of another host is refused (an absent Origin is a client that is not a browser).
    const bool changes = req.method() != http::verb::get && req.method() != http::verb::head &&
                         req.method() != http::verb::options;
    if (auto origin = req.find(http::field::origin);
        origin != req.end() && (changes || websocket::is_upgrade(req))) {
      std::string o(origin->value());
      if (auto p = o.find("://"); p != std::string::npos) o = o.substr(p + 3);
      if (o != std::string(req[http::field::host]))
        return SendError(403, std::string(websocket::is_upgrade(req) ? "WebSocket origin '" : "origin '") +
                                  std::string(origin->value()) + "' is not this server", false);
    }
    if (websocket::is_upgrade(req)) {
      const std::string path = target.substr(0, target.find('?'));
      if (path != "/api/v1/ws") return SendError(404, "no WebSocket at " + path, false);
      if (!shared_->api->AllowConnection(client_)) return SendError(429, "too many requests from this client", false);
      // Credentials: the session cookie or an API key (docs/security.md).
      HttpRequest hr;
      hr.method = "GET";
      hr.target = target;
      hr.client = client_;
      hr.cookie = std::string(req[http::field::cookie]);
      hr.authorization = std::string(req[http::field::authorization]);
      version_ = req.version();
      auto upgrade = std::make_shared<http::request<http::string_body>>(std::move(req));
      auto self = shared_from_this();
      shared_->api->AuthenticateSocket(hr, [self, upgrade](AuthResult a) {
        net::post(self->stream_.get_executor(), [self, upgrade, a = std::move(a)]() mutable {
          Guard("a WebSocket upgrade", [&] {
            if (a.status != 200) {
              self->keep_alive_ = false;
              HttpResponse r = Api::Error(a.status, a.error);
              if (a.status == 401) r.headers.push_back({"WWW-Authenticate", "Bearer realm=\"gradeflow\""});
              return self->Send(std::move(r));
            }
            beast::get_lowest_layer(self->stream_).expires_never();
            self->upgraded_ = true;
            std::make_shared<WsSession<Stream>>(std::move(self->stream_), self->shared_, std::move(self->token_),
                                                std::move(a.principal), std::move(a.session_token))
                ->Run(std::move(*upgrade));
          }, [&self](const std::string& what) { self->Fail(what); });
        });
      });
      return;
    }
    HttpRequest r;
    r.method = std::string(req.method_string());
    r.target = target;
    r.content_type = std::string(req[http::field::content_type]);
    r.body = std::move(req.body());
    r.client = client_;
    r.cookie = std::string(req[http::field::cookie]);
    r.authorization = std::string(req[http::field::authorization]);
    r.csrf = std::string(req["X-CSRF-Token"]);
    r.secure = kTls;
    keep_alive_ = req.keep_alive();
    head_ = req.method() == http::verb::head;
    version_ = req.version();
    auto self = shared_from_this();
    shared_->api->Handle(r, [self](HttpResponse resp) {
      net::post(self->stream_.get_executor(), [self, resp = std::move(resp)]() mutable {
        Guard("an HTTP answer", [&] { self->Send(std::move(resp)); },
              [&self](const std::string& what) { self->Fail(what); });
      });
    });
  }

  void SendError(int status, const std::string& message, bool keep) {
    keep_alive_ = keep;
    Send(Api::Error(status, message));
  }

  void Send(HttpResponse r) {
    auto res = std::make_shared<http::response<http::string_body>>();
    res->version(version_);
    res->result(static_cast<unsigned>(r.status));
    res->set(http::field::server, "gradeflow");
    res->set(http::field::content_type, r.content_type);
    res->set("X-Content-Type-Options", "nosniff");
    for (const auto& [k, v] : r.headers) res->set(k, v);
    const std::size_t n = r.body.size();
    if (!head_) res->body() = std::move(r.body);
    res->keep_alive(keep_alive_);
    res->prepare_payload();
    if (head_) res->content_length(n);
    response_ = res;
    http::async_write(stream_, *res,
                      beast::bind_front_handler(&HttpSession::OnWrite, shared_from_this(), res->need_eof()));
  }

  void OnWrite(bool close, beast::error_code ec, std::size_t) {
    response_.reset();
    if (ec) return;
    if (close) return Close();
    head_ = false;
    Read();
  }

  void Close() {
    if constexpr (kTls) {
      beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(5));
      stream_.async_shutdown([self = shared_from_this()](beast::error_code) {});
    } else {
      beast::error_code ec;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    }
  }

  Stream stream_;
  std::shared_ptr<Shared> shared_;
  std::unique_ptr<ConnectionToken> token_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;
  std::string client_;
  net::ip::address local_;     ///< the address the connection arrived at
  std::uint64_t requests_{0};  ///< complete requests read
  bool keep_alive_{false};
  bool head_{false};
  bool upgraded_{false};  ///< the stream went to a WebSocket session
  unsigned version_{11};
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, std::shared_ptr<Shared> shared)
      : ioc_(ioc), acceptor_(net::make_strand(ioc)), retry_(acceptor_.get_executor()),
        shared_(std::move(shared)) {}

  bool Open(const tcp::endpoint& ep, std::string* error) {
    beast::error_code ec;
    acceptor_.open(ep.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(ep, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec) {
      *error = "cannot listen on " + ep.address().to_string() + ":" + std::to_string(ep.port()) + ": " + ec.message();
      return false;
    }
    return true;
  }
  unsigned short port() const {
    beast::error_code ec;
    return acceptor_.local_endpoint(ec).port();
  }
  void Accept() {
    acceptor_.async_accept(net::make_strand(ioc_),
                           beast::bind_front_handler(&Listener::OnAccept, shared_from_this()));
  }
  void Close() {
    net::post(acceptor_.get_executor(), [self = shared_from_this()] {
      beast::error_code ec;
      self->acceptor_.close(ec);
      self->retry_.cancel();
    });
  }

 private:
  void OnAccept(beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (ec == net::error::connection_aborted) return Accept();  // the client gave up: next one
    if (ec) {
      // Out of file descriptors (EMFILE, ENFILE) or memory, or another failure: the pending
      // connection stays queued, so accepting again at once would only spin. Back off, and say
      // so once per burst.
      if (backoff_ms_ == 0) {
        std::cerr << "gradeflow serve: cannot accept connections: " << ec.message()
                  << (ec.value() == EMFILE || ec.value() == ENFILE
                          ? " (out of file descriptors: raise ulimit -n, or lower --max-connections)"
                          : "")
                  << "; retrying every second at most" << std::endl;
        backoff_ms_ = 100;
      } else {
        backoff_ms_ = std::min(2 * backoff_ms_, 1000);
      }
      retry_.expires_after(std::chrono::milliseconds(backoff_ms_));
      retry_.async_wait([self = shared_from_this()](beast::error_code e) {
        if (!e && self->acceptor_.is_open()) self->Accept();
      });
      return;
    }
    if (backoff_ms_ != 0) {
      std::cerr << "gradeflow serve: accepting connections again" << std::endl;
      backoff_ms_ = 0;
    }
    std::string client = ClientOf(socket);
    if (!Admit(client)) {
      beast::error_code ignored;
      socket.close(ignored);
    } else {
      if (shared_->options.send_buffer > 0) {
        beast::error_code ignored;
        socket.set_option(net::socket_base::send_buffer_size(shared_->options.send_buffer), ignored);
      }
      if (shared_->tls) std::make_shared<HttpSession<TlsStream>>(std::move(socket), shared_, std::move(client))->Run();
      else std::make_shared<HttpSession<PlainStream>>(std::move(socket), shared_, std::move(client))->Run();
    }
    Accept();
  }

  /// Whether one more connection fits, overall and from its client address. (Only this strand
  /// adds connections, so the counts cannot grow between this check and the session's token.)
  bool Admit(const std::string& client) {
    if (shared_->connections.load() >= shared_->options.max_connections) return false;
    std::lock_guard<std::mutex> lock(shared_->connections_mutex);
    auto it = shared_->per_address.find(client);
    return it == shared_->per_address.end() || it->second < shared_->options.max_connections_per_address;
  }

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  net::steady_timer retry_;  ///< accepting again after a failure
  int backoff_ms_{0};        ///< 0: accepting; else the present back-off
  std::shared_ptr<Shared> shared_;
};

}  // namespace

struct Server::Impl {
  host::Host* host;
  ServerOptions options;
  net::io_context ioc;  // before api: the API's workers post to it until they are joined
  std::unique_ptr<Api> api;
  std::chrono::steady_clock::time_point last_alive_check;
  std::optional<net::executor_work_guard<net::io_context::executor_type>> work;
  std::shared_ptr<Shared> shared;
  std::shared_ptr<Listener> listener;
  std::vector<std::thread> threads;
  unsigned short port{0};

  void Broadcast() {
    shared->pending = false;
    std::vector<std::shared_ptr<WsBase>> live;
    std::shared_ptr<const std::string> msg;
    {
      std::lock_guard<std::mutex> lock(shared->mutex);
      auto cur = host->snapshot();
      if (!shared->last) {
        shared->last = cur;
        return;
      }
      if (!cur || cur->seq == shared->last->seq) return;
      std::string m = api->UpdateMessage(*shared->last, *cur);
      shared->last = cur;
      ++shared->message_seq;
      const std::string key = "\"seq\":";
      if (auto p = m.find(key); p != std::string::npos) {
        auto e = m.find(',', p);
        m = m.substr(0, p + key.size()) + std::to_string(shared->message_seq) + ",\"snapshot_seq\":" +
            m.substr(p + key.size(), e - p - key.size()) + m.substr(e);
      }
      msg = std::make_shared<const std::string>(std::move(m));
      auto& ss = shared->sessions;
      for (auto it = ss.begin(); it != ss.end();) {
        if (auto s = it->lock()) {
          live.push_back(std::move(s));
          ++it;
        } else {
          it = ss.erase(it);
        }
      }
    }
    for (auto& s : live) s->Send(msg);
    // Once a second: close the sockets whose session ended or whose API key was revoked.
    const auto now = std::chrono::steady_clock::now();
    if (api->access_control() && now - last_alive_check > std::chrono::seconds(1)) {
      last_alive_check = now;
      for (auto& s : live)
        if (!api->Alive(s->principal(), s->session_token())) s->End();
    }
  }
};

Server::Server(host::Host* host, ServerOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->host = host;
  impl_->options = std::move(options);
  impl_->api = std::make_unique<Api>(host, impl_->options.api);
}

Server::~Server() { Stop(); }

Api& Server::api() { return *impl_->api; }

bool Server::Start(std::string* error) {
  Impl& m = *impl_;
  beast::error_code ec;
  const auto address = net::ip::make_address(m.options.bind, ec);
  if (ec) {
    *error = "--bind " + m.options.bind + ": not an IP address";
    return false;
  }
  if (!m.api->access_control() && !address.is_loopback()) {
    *error = "--bind " + m.options.bind +
             ": access control is off (no --store), so the server binds only to loopback "
             "(127.0.0.1 or ::1); give --store to serve other hosts";
    return false;
  }
  m.shared = std::make_shared<Shared>();
  if (!m.options.tls_cert.empty() || !m.options.tls_key.empty()) {
    if (m.options.tls_cert.empty() || m.options.tls_key.empty()) {
      *error = "TLS needs both --tls-cert and --tls-key";
      return false;
    }
    auto ctx = std::make_shared<net::ssl::context>(net::ssl::context::tls_server);
    ctx->set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 |
                     net::ssl::context::no_sslv3 | net::ssl::context::no_tlsv1 |
                     net::ssl::context::no_tlsv1_1 | net::ssl::context::single_dh_use);
    ctx->use_certificate_chain_file(m.options.tls_cert, ec);
    if (ec) {
      *error = "--tls-cert " + m.options.tls_cert + ": " + ec.message();
      return false;
    }
    ctx->use_private_key_file(m.options.tls_key, net::ssl::context::pem, ec);
    if (ec) {
      *error = "--tls-key " + m.options.tls_key + ": " + ec.message();
      return false;
    }
    m.shared->tls = std::move(ctx);
  }
  m.shared->host = m.host;
  m.shared->api = m.api.get();
  m.shared->options = m.options;
  for (const std::string& name : m.options.allow_hosts) {
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    const std::string h = HostName(lower);
    if (h.empty() || h != lower || h.find_first_of("/@?#% ") != std::string::npos) {
      *error = "--allow-host '" + name + "': expected a host name or an IP address, without a port";
      return false;
    }
    m.shared->allow_hosts.insert(h);
  }
  m.listener = std::make_shared<Listener>(m.ioc, m.shared);
  if (!m.listener->Open(tcp::endpoint(address, m.options.port), error)) return false;
  m.port = m.listener->port();
  m.listener->Accept();
  m.work.emplace(m.ioc.get_executor());
  Impl* impl = impl_.get();
  m.host->SetPublishCallback([impl] {
    if (!impl->shared->pending.exchange(true))
      net::post(impl->ioc, [impl] { Guard("the broadcaster", [impl] { impl->Broadcast(); }, [](const std::string&) {}); });
  });
  // The handlers guard themselves; should anything still escape one, the thread logs it and
  // runs on (an I/O thread never ends the process).
  for (int i = 0; i < std::max(1, m.options.threads); ++i)
    m.threads.emplace_back([impl] {
      for (;;) {
        try {
          impl->ioc.run();
          return;
        } catch (const std::exception& e) {
          std::cerr << "gradeflow serve: internal error on an I/O thread: " << e.what() << "\n";
        } catch (...) {
          std::cerr << "gradeflow serve: internal error on an I/O thread\n";
        }
      }
    });
  return true;
}

unsigned short Server::port() const { return impl_->port; }

std::size_t Server::websocket_clients() const {
  if (!impl_->shared) return 0;
  std::lock_guard<std::mutex> lock(impl_->shared->mutex);
  std::size_t n = 0;
  for (const auto& w : impl_->shared->sessions) n += !w.expired();
  return n;
}

void Server::Stop() {
  Impl& m = *impl_;
  if (m.threads.empty()) return;
  m.host->SetPublishCallback(nullptr);
  m.listener->Close();
  // Answers still in the making (password checks, audit entries) go out before the threads stop.
  m.api->Shutdown();
  if (m.options.api.recorder) m.options.api.recorder->Flush();
  m.work.reset();
  m.ioc.stop();
  for (auto& t : m.threads) t.join();
  m.threads.clear();
}

}  // namespace gradeflow::web

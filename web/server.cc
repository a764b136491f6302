// The Boost.Beast server: listener, HTTP sessions, WebSocket sessions and the broadcaster that
// turns the host's published snapshots into WebSocket updates. The only translation unit that
// includes Beast.

#include "web/server.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <mutex>
#include <optional>
#include <thread>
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

class WsSession;

/// What every session shares.
struct Shared {
  host::Host* host{nullptr};
  Api* api{nullptr};
  ServerOptions options;
  std::atomic<std::size_t> connections{0};

  // Broadcasting.
  std::mutex mutex;
  std::vector<std::weak_ptr<WsSession>> sessions;
  std::shared_ptr<const host::Snapshot> last;  ///< the snapshot the last update was made to
  std::uint64_t message_seq{0};                ///< seq of the last WebSocket message
  std::atomic<bool> pending{false};
};

/// Counts a connection for the session's lifetime.
struct ConnectionToken {
  std::shared_ptr<Shared> shared;
  explicit ConnectionToken(std::shared_ptr<Shared> s) : shared(std::move(s)) { ++shared->connections; }
  ~ConnectionToken() { --shared->connections; }
  ConnectionToken(const ConnectionToken&) = delete;
  ConnectionToken& operator=(const ConnectionToken&) = delete;
};

std::string ClientOf(const tcp::socket& s) {
  boost::system::error_code ec;
  auto ep = s.remote_endpoint(ec);
  return ec ? std::string("?") : ep.address().to_string();
}

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, std::shared_ptr<Shared> shared,
            std::unique_ptr<ConnectionToken> token)
      : ws_(std::move(socket)), shared_(std::move(shared)), token_(std::move(token)) {}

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
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "gradeflow"); }));
    ws_.read_message_max(kWsMessageLimit);
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::OnAccept, shared_from_this()));
  }

  /// Queues a message (on the session's strand).
  void Send(std::shared_ptr<const std::string> msg) {
    net::post(ws_.get_executor(), [self = shared_from_this(), msg = std::move(msg)] {
      if (self->closed_) return;
      if (self->queue_.size() >= self->shared_->options.ws_queue_limit) {
        // Too slow: drop it; the client resynchronizes when it reconnects.
        self->closed_ = true;
        self->ws_.async_close(websocket::close_reason(websocket::close_code::try_again_later, "too slow"),
                              [self](beast::error_code) {});
        return;
      }
      self->queue_.push_back(msg);
      if (self->queue_.size() == 1) self->Write();
    });
  }

 private:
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

  websocket::stream<beast::tcp_stream> ws_;
  std::shared_ptr<Shared> shared_;
  std::unique_ptr<ConnectionToken> token_;
  beast::flat_buffer buffer_;
  std::vector<std::shared_ptr<const std::string>> queue_;
  std::optional<std::uint64_t> since_;
  bool closed_{false};
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<Shared> shared)
      : stream_(std::move(socket)), shared_(std::move(shared)),
        token_(std::make_unique<ConnectionToken>(shared_)) {
    client_ = ClientOf(stream_.socket());
  }

  void Run() {
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::Read, shared_from_this()));
  }

 private:
  void Read() {
    parser_.emplace();
    parser_->body_limit(shared_->options.api.body_limit);
    parser_->header_limit(kHeaderLimit);
    stream_.expires_after(std::chrono::seconds(shared_->options.idle_seconds));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::OnRead, shared_from_this()));
  }

  void OnRead(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout) return Close();
    if (ec == http::error::body_limit) {
      return SendError(413, "the body is larger than " + std::to_string(shared_->options.api.body_limit) + " bytes", false);
    }
    if (ec == http::error::header_limit) return SendError(431, "the request header is larger than 8 KiB", false);
    if (ec) return SendError(400, std::string("bad HTTP request: ") + ec.message(), false);
    auto req = parser_->release();
    const std::string target(req.target());
    if (target.empty() || target[0] != '/') return SendError(400, "the target must start with '/'", false);
    if (websocket::is_upgrade(req)) {
      const std::string path = target.substr(0, target.find('?'));
      if (path != "/api/v1/ws") return SendError(404, "no WebSocket at " + path, false);
      auto origin = req.find(http::field::origin);
      if (origin != req.end()) {
        std::string o(origin->value());
        if (auto p = o.find("://"); p != std::string::npos) o = o.substr(p + 3);
        if (o != std::string(req[http::field::host]))
          return SendError(403, "WebSocket origin '" + std::string(origin->value()) + "' is not this server", false);
      }
      if (!shared_->api->AllowConnection(client_)) return SendError(429, "too many requests from this client", false);
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), shared_, std::move(token_))->Run(std::move(req));
      return;
    }
    HttpRequest r;
    r.method = std::string(req.method_string());
    r.target = target;
    r.content_type = std::string(req[http::field::content_type]);
    r.body = std::move(req.body());
    r.client = client_;
    keep_alive_ = req.keep_alive();
    head_ = req.method() == http::verb::head;
    version_ = req.version();
    auto self = shared_from_this();
    shared_->api->Handle(r, [self](HttpResponse resp) {
      net::post(self->stream_.get_executor(), [self, resp = std::move(resp)]() mutable {
        self->Send(std::move(resp));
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
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  std::shared_ptr<Shared> shared_;
  std::unique_ptr<ConnectionToken> token_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;
  std::string client_;
  bool keep_alive_{false};
  bool head_{false};
  unsigned version_{11};
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, std::shared_ptr<Shared> shared)
      : ioc_(ioc), acceptor_(net::make_strand(ioc)), shared_(std::move(shared)) {}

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
    });
  }

 private:
  void OnAccept(beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (!ec) {
      if (shared_->connections.load() >= shared_->options.max_connections) {
        beast::error_code ignored;
        socket.close(ignored);
      } else {
        std::make_shared<HttpSession>(std::move(socket), shared_)->Run();
      }
    }
    Accept();
  }

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  std::shared_ptr<Shared> shared_;
};

}  // namespace

struct Server::Impl {
  host::Host* host;
  ServerOptions options;
  std::unique_ptr<Api> api;
  net::io_context ioc;
  std::optional<net::executor_work_guard<net::io_context::executor_type>> work;
  std::shared_ptr<Shared> shared;
  std::shared_ptr<Listener> listener;
  std::vector<std::thread> threads;
  unsigned short port{0};

  void Broadcast() {
    shared->pending = false;
    std::vector<std::shared_ptr<WsSession>> live;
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
  m.shared = std::make_shared<Shared>();
  m.shared->host = m.host;
  m.shared->api = m.api.get();
  m.shared->options = m.options;
  m.listener = std::make_shared<Listener>(m.ioc, m.shared);
  if (!m.listener->Open(tcp::endpoint(address, m.options.port), error)) return false;
  m.port = m.listener->port();
  m.listener->Accept();
  m.work.emplace(m.ioc.get_executor());
  Impl* impl = impl_.get();
  m.host->SetPublishCallback([impl] {
    if (!impl->shared->pending.exchange(true)) net::post(impl->ioc, [impl] { impl->Broadcast(); });
  });
  for (int i = 0; i < std::max(1, m.options.threads); ++i) m.threads.emplace_back([impl] { impl->ioc.run(); });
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
  m.work.reset();
  m.ioc.stop();
  for (auto& t : m.threads) t.join();
  m.threads.clear();
}

}  // namespace gradeflow::web

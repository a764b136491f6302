// The Beast server over real sockets on loopback: HTTP, limits, WebSocket push with a monotonic
// seq, resynchronization after a reconnect, Origin check.

#include <boost/asio/connect.hpp>
#include <boost/asio/write.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <iostream>

#include "store/recorder.h"
#include "store/store.h"
#include "store/utf8.h"
#include "web/server.h"
#include "web_test_util.h"

namespace gradeflow::web::testing {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class ServerTest : public HostFixture {
 protected:
  void SetUp() override {
    HostFixture::SetUp();
    ServerOptions so;
    so.port = 0;
    so.api.static_dir = (dir_ / "static").string();
    so.api.write_rate = 0;
    so.api.read_rate = 0;
    server_ = std::make_unique<Server>(host_.get(), so);
    std::string why;
    ASSERT_TRUE(server_->Start(&why)) << why;
    port_ = server_->port();
    ASSERT_NE(port_, 0);
  }
  void TearDown() override {
    server_->Stop();
    HostFixture::TearDown();
  }

  http::response<http::string_body> Request(http::verb verb, const std::string& target,
                                            const std::string& body = "",
                                            const std::string& ct = "application/json") {
    net::io_context ioc;
    beast::tcp_stream stream(ioc);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
    http::request<http::string_body> req{verb, target, 11};
    req.set(http::field::host, "127.0.0.1");
    if (!body.empty()) {
      req.set(http::field::content_type, ct);
      req.body() = body;
      req.prepare_payload();
    }
    http::write(stream, req);
    beast::flat_buffer buf;
    http::response_parser<http::string_body> parser;
    parser.body_limit(16 * 1024 * 1024);
    parser.skip(verb == http::verb::head);  // a HEAD response has a length but no body
    beast::error_code ec;
    http::read(stream, buf, parser, ec);
    http::response<http::string_body> res = parser.release();
    EXPECT_FALSE(ec && ec != http::error::end_of_stream) << ec.message();
    return res;
  }

  std::unique_ptr<Server> server_;
  unsigned short port_{0};
};

struct WsClient {
  net::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
  void Connect(unsigned short port, const std::string& target, const std::string& origin = "",
               const std::string& cookie = "", const std::string& bearer = "") {
    net::connect(ws.next_layer(), std::vector<tcp::endpoint>{tcp::endpoint(net::ip::make_address("127.0.0.1"), port)});
    ws.set_option(websocket::stream_base::decorator([origin, cookie, bearer](websocket::request_type& r) {
      if (!origin.empty()) r.set(http::field::origin, origin);
      if (!cookie.empty()) r.set(http::field::cookie, cookie);
      if (!bearer.empty()) r.set(http::field::authorization, "Bearer " + bearer);
    }));
    ws.handshake("127.0.0.1:" + std::to_string(port), target);
  }
  Json Next() {
    beast::flat_buffer b;
    ws.read(b);
    return Json::parse(beast::buffers_to_string(b.data()));
  }
};


/// A raw TCP connection to 127.0.0.1:port from the loopback address `source` (127.0.0.2 is a
/// second client address). @returns the socket, or -1.
int Dial(unsigned short port, const char* source = "127.0.0.1") {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in src{};
  src.sin_family = AF_INET;
  ::inet_pton(AF_INET, source, &src.sin_addr);
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  dst.sin_port = htons(port);
  ::inet_pton(AF_INET, "127.0.0.1", &dst.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src) != 0 ||
      ::connect(fd, reinterpret_cast<sockaddr*>(&dst), sizeof dst) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Reads what arrives within `seconds` (until the peer closes). *closed: it did.
std::string ReadFor(int fd, double seconds, bool* closed = nullptr, bool stop_at_header_end = false) {
  std::string got;
  if (closed) *closed = false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    pollfd p{fd, POLLIN, 0};  // at least one look, also with no time left
    if (::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(0, left.count()))) <= 0) break;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      if (closed) *closed = true;
      break;
    }
    got.append(buf, static_cast<std::size_t>(n));
    if (stop_at_header_end && got.find("\r\n\r\n") != std::string::npos) break;
  }
  return got;
}

/// Sends a raw request on a new connection and returns the status line's code (0: none).
int RawStatus(unsigned short port, const std::string& request, const char* source = "127.0.0.1",
              std::string* answer = nullptr) {
  const int fd = Dial(port, source);
  if (fd < 0) return 0;
  if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) {
    ::close(fd);
    return 0;
  }
  const std::string got = ReadFor(fd, 10, nullptr, true);
  ::close(fd);
  if (answer) *answer = got;
  if (got.rfind("HTTP/1.1 ", 0) != 0 || got.size() < 12) return 0;
  return std::atoi(got.substr(9, 3).c_str());
}

/// A GET (or `method` with a JSON body) with the given Host (and Origin, when not empty).
std::string Raw(const std::string& method, const std::string& target, const std::string& host,
                const std::string& origin = "", const std::string& body = "") {
  std::string r = method + " " + target + " HTTP/1.1\r\nHost: " + host + "\r\nConnection: close\r\n";
  if (!origin.empty()) r += "Origin: " + origin + "\r\n";
  if (!body.empty())
    r += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  return r + "\r\n" + body;
}

/// A WebSocket upgrade request.
std::string Upgrade(const std::string& host, const std::string& origin) {
  std::string r = "GET /api/v1/ws HTTP/1.1\r\nHost: " + host +
                  "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                  "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
  if (!origin.empty()) r += "Origin: " + origin + "\r\n";
  return r + "\r\n";
}

TEST_F(ServerTest, HttpRoutesAndLimits) {
  auto res = Request(http::verb::get, "/api/v1/plant");
  ASSERT_EQ(res.result_int(), 200u);
  EXPECT_EQ(res[http::field::content_type], "application/json");
  EXPECT_EQ(res["X-Content-Type-Options"], "nosniff");
  EXPECT_EQ(Json::parse(res.body())["plant"], "quadtank");
  res = Request(http::verb::get, "/");
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_EQ(res[http::field::content_type], "text/html; charset=utf-8");
  res = Request(http::verb::head, "/api/v1/plant");
  EXPECT_EQ(res.result_int(), 200u);
  // An oversized body is refused by the parser, before the API sees it.
  const auto before = Json::parse(Request(http::verb::get, "/api/v1/tags/LC1.sp").body())["value"];
  res = Request(http::verb::put, "/api/v1/tags/LC1.sp",
                "{\"value\": 8, \"reason\": \"" + std::string(100000, 'x') + "\"}");
  EXPECT_EQ(res.result_int(), 413u);
  EXPECT_EQ(Json::parse(res.body())["status"], 413);
  EXPECT_EQ(Json::parse(Request(http::verb::get, "/api/v1/tags/LC1.sp").body())["value"], before);
  res = Request(http::verb::put, "/api/v1/tags/LC1.sp", R"({"value": 7.1})");
  EXPECT_EQ(res.result_int(), 200u) << res.body();
  // Traversal over the wire.
  res = Request(http::verb::get, "/../../etc/passwd");
  EXPECT_EQ(res.result_int(), 404u);
  res = Request(http::verb::get, "/api/v1/ws");
  EXPECT_EQ(res.result_int(), 426u);
}

TEST_F(ServerTest, WebSocketSnapshotThenMonotonicUpdates) {
  WsClient c;
  c.Connect(port_, "/api/v1/ws");
  auto first = c.Next();
  ASSERT_EQ(first["type"], "snapshot");
  EXPECT_TRUE(first["tags"].contains("x1"));
  std::uint64_t seq = first["seq"].get<std::uint64_t>();
  // A change in the control loop reaches the client.
  ASSERT_EQ(Request(http::verb::put, "/api/v1/tags/LC2.sp", R"({"value": 12.3})").result_int(), 200u);
  bool seen = false;
  for (int i = 0; i < 200 && !seen; ++i) {
    auto m = c.Next();
    ASSERT_EQ(m["type"], "update");
    EXPECT_EQ(m["seq"].get<std::uint64_t>(), seq + 1) << "gap in the push sequence";
    seq = m["seq"].get<std::uint64_t>();
    if (m["tags"].contains("LC2.sp")) {
      EXPECT_DOUBLE_EQ(m["tags"]["LC2.sp"]["value"].get<double>(), 12.3);
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
  const std::uint64_t event_seq = first["event_seq"].get<std::uint64_t>();
  c.ws.close(websocket::close_code::normal);

  // Events made while disconnected come back on reconnect with ?since=.
  ASSERT_EQ(Request(http::verb::post, "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "mode": "semi"})").result_int(), 201u);
  WsClient d;
  d.Connect(port_, "/api/v1/ws?since=" + std::to_string(event_seq));
  auto snap = d.Next();
  ASSERT_EQ(snap["type"], "snapshot");
  bool created = false;
  std::uint64_t prev = event_seq;
  for (const auto& e : snap["events"]) {
    EXPECT_EQ(e["seq"].get<std::uint64_t>(), prev + 1) << "events must come without loss";
    prev = e["seq"].get<std::uint64_t>();
    created = created || e["type"] == "run-created";
  }
  EXPECT_TRUE(created);
  ASSERT_EQ(snap["runs"].size(), 1u);
  EXPECT_EQ(snap["runs"][0]["run_state"], "running");
}

TEST_F(ServerTest, WebSocketOriginChecked) {
  WsClient c;
  EXPECT_THROW(c.Connect(port_, "/api/v1/ws", "http://evil.example"), beast::system_error);
  WsClient ok;
  ok.Connect(port_, "/api/v1/ws", "http://127.0.0.1:" + std::to_string(port_));
  EXPECT_EQ(ok.Next()["type"], "snapshot");
  WsClient wrong_path;
  EXPECT_THROW(wrong_path.Connect(port_, "/ws"), beast::system_error);
}

TEST_F(ServerTest, ManyClients) {
  std::vector<std::unique_ptr<WsClient>> clients;
  std::vector<std::uint64_t> first_seq;
  for (int i = 0; i < 20; ++i) {
    clients.push_back(std::make_unique<WsClient>());
    clients.back()->Connect(port_, "/api/v1/ws");
    auto snap = clients.back()->Next();
    EXPECT_EQ(snap["type"], "snapshot");
    first_seq.push_back(snap["seq"].get<std::uint64_t>());
  }
  EXPECT_TRUE(WaitFor([&] { return server_->websocket_clients() == 20; }));
  // Each client's first update continues its snapshot, and all of them reach the same seq.
  std::vector<std::uint64_t> seqs;
  for (std::size_t i = 0; i < clients.size(); ++i) {
    seqs.push_back(clients[i]->Next()["seq"].get<std::uint64_t>());
    EXPECT_EQ(seqs.back(), first_seq[i] + 1) << "client " << i;
  }
  const std::uint64_t target = *std::max_element(seqs.begin(), seqs.end()) + 2;
  for (auto& c : clients) {
    Json m;
    do m = c->Next();
    while (m["seq"].get<std::uint64_t>() < target);
    EXPECT_EQ(m["seq"].get<std::uint64_t>(), target);
  }
}

TEST_F(ServerTest, SlowWebSocketClientIsDroppedOthersKeepReceiving) {
  // Small socket buffers and a small per-client queue, so that a client that stops reading
  // fills them within a few updates.
  server_->Stop();
  ServerOptions so;
  so.port = 0;
  so.api.static_dir = (dir_ / "static").string();
  so.api.write_rate = 0;
  so.api.read_rate = 0;
  so.ws_queue_limit = 4;
  so.send_buffer = 4096;
  server_ = std::make_unique<Server>(host_.get(), so);
  std::string why;
  ASSERT_TRUE(server_->Start(&why)) << why;
  port_ = server_->port();

  WsClient fast;
  fast.Connect(port_, "/api/v1/ws");
  std::uint64_t seq = fast.Next()["seq"].get<std::uint64_t>();
  // The slow client: a small receive buffer, the handshake, then it does not read.
  WsClient slow;
  slow.ws.next_layer().open(tcp::v4());
  slow.ws.next_layer().set_option(net::socket_base::receive_buffer_size(2048));
  slow.ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  slow.ws.handshake("127.0.0.1:" + std::to_string(port_), "/api/v1/ws");
  ASSERT_TRUE(WaitFor([&] { return server_->websocket_clients() == 2; }));
  // A running chart makes every update carry the run (a few KiB each).
  ASSERT_EQ(Request(http::verb::post, "/api/v1/runs", R"({"chart": "quadtank-a-to-b", "mode": "auto"})").result_int(), 201u);

  // The slow client is dropped within a few updates; the reading one receives every update,
  // without a gap, and the control loop keeps time.
  const double t0 = host_->snapshot()->time;
  const auto w0 = std::chrono::steady_clock::now();
  int received = 0;
  bool dropped = false;
  while (std::chrono::steady_clock::now() - w0 < std::chrono::seconds(2)) {
    auto m = fast.Next();
    ASSERT_EQ(m["type"], "update");
    ASSERT_EQ(m["seq"].get<std::uint64_t>(), seq + 1) << "gap in the push sequence of the reading client";
    seq = m["seq"].get<std::uint64_t>();
    ++received;
    if (server_->websocket_clients() == 1) dropped = true;
  }
  EXPECT_TRUE(dropped) << "the client that does not read is still served after 2 s";
  EXPECT_EQ(server_->websocket_clients(), 1u);
  EXPECT_GT(received, 20);
  const double dw = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  EXPECT_GT(host_->snapshot()->time - t0, 0.5 * host_->options().speed * dw) << "the loop fell behind";

  // Reading at last, the slow client gets what its socket held, then the end of the
  // connection — not the updates published since.
  beast::error_code ec;
  std::uint64_t slow_last = 0;
  int got = 0;
  bool timed_out = false;
  for (;;) {
    beast::flat_buffer b;
    bool done = false;
    slow.ws.async_read(b, [&](beast::error_code e, std::size_t) {
      ec = e;
      done = true;
    });
    slow.ioc.restart();
    slow.ioc.run_for(std::chrono::seconds(3));
    if (!done) {
      timed_out = true;
      break;
    }
    if (ec) break;
    slow_last = Json::parse(beast::buffers_to_string(b.data()))["seq"].get<std::uint64_t>();
    ++got;
  }
  EXPECT_FALSE(timed_out) << "the dropped connection was not closed";
  EXPECT_TRUE(ec) << "the connection ends";
  EXPECT_GE(got, 1) << "the snapshot at least";
  EXPECT_LT(slow_last + 10, seq) << "it was dropped early, not served to the end";
  // The reading client goes on.
  EXPECT_EQ(fast.Next()["seq"].get<std::uint64_t>(), seq + 1);
}

TEST_F(ServerTest, OpenServerBindsOnlyToLoopback) {
  ServerOptions so;
  so.bind = "0.0.0.0";
  so.port = 0;
  Server open(host_.get(), so);
  std::string why;
  EXPECT_FALSE(open.Start(&why));
  EXPECT_NE(why.find("access control is off"), std::string::npos) << why;
}

// DNS rebinding: a page of evil.example whose name resolves to 127.0.0.1 sends
// "Host: evil.example" (and its own Origin). Only names of this server are served, in open mode
// too; WebSockets and state-changing requests from a page of another origin are refused.
TEST_F(ServerTest, HostHeaderMustNameThisServer) {
  const std::string port = std::to_string(port_);
  std::string answer;
  EXPECT_EQ(RawStatus(port_, Raw("GET", "/api/v1/plant", "evil.example:" + port), "127.0.0.1", &answer), 421) << answer;
  EXPECT_NE(answer.find("is not a name of this server"), std::string::npos) << answer;
  const std::string run = R"({"chart": "quadtank-a-to-b", "mode": "semi"})";
  EXPECT_EQ(RawStatus(port_, Raw("POST", "/api/v1/runs", "evil.example:" + port, "http://evil.example:" + port, run)), 421);
  EXPECT_EQ(RawStatus(port_, Upgrade("evil.example:" + port, "http://evil.example:" + port)), 421);
  EXPECT_EQ(RawStatus(port_, Upgrade("evil.example:" + port, "")), 421);
  for (const char* bad : {"127.0.0.1.evil.example", "localhost.evil.example", "10.0.0.1", "[::2]", "::1", "", "evil.example:80:80"})
    EXPECT_EQ(RawStatus(port_, Raw("GET", "/api/v1/plant", bad)), 421) << bad;
  for (const std::string& good : std::vector<std::string>{"127.0.0.1:" + port, "127.0.0.1", "localhost:" + port,
                                                          "LocalHost.", "[::1]:" + port, "127.0.0.2"})
    EXPECT_EQ(RawStatus(port_, Raw("GET", "/api/v1/plant", good)), 200) << good;
  // The right Host, but a page of another origin: refused for writes and WebSockets.
  EXPECT_EQ(RawStatus(port_, Raw("POST", "/api/v1/runs", "127.0.0.1:" + port, "http://evil.example", run), "127.0.0.1", &answer), 403) << answer;
  EXPECT_EQ(RawStatus(port_, Raw("PUT", "/api/v1/tags/LC2.sp", "127.0.0.1:" + port, "null", R"({"value": 12.1})")), 403);
  EXPECT_EQ(RawStatus(port_, Upgrade("127.0.0.1:" + port, "http://evil.example:" + port)), 403);
  EXPECT_EQ(RawStatus(port_, Raw("GET", "/api/v1/plant", "127.0.0.1:" + port, "http://evil.example")), 200) << "reads are not refused (the browser does not let the page read them)";
  // Same origin, or no Origin (not a browser): served.
  EXPECT_EQ(RawStatus(port_, Upgrade("127.0.0.1:" + port, "http://127.0.0.1:" + port)), 101);
  EXPECT_EQ(RawStatus(port_, Upgrade("127.0.0.1:" + port, "")), 101);
  EXPECT_EQ(RawStatus(port_, Raw("PUT", "/api/v1/tags/LC2.sp", "127.0.0.1:" + port, "http://127.0.0.1:" + port, R"({"value": 12.1})")), 200);
  EXPECT_EQ(Json::parse(Request(http::verb::get, "/api/v1/runs").body())["runs"].size(), 0u) << "no run was created";

  // --allow-host: more names.
  ServerOptions so;
  so.port = 0;
  so.allow_hosts = {"plant.example", "Control-Room.example"};
  Server named(host_.get(), so);
  std::string why;
  ASSERT_TRUE(named.Start(&why)) << why;
  const std::string p2 = std::to_string(named.port());
  EXPECT_EQ(RawStatus(named.port(), Raw("GET", "/api/v1/plant", "plant.example:" + p2)), 200);
  EXPECT_EQ(RawStatus(named.port(), Raw("GET", "/api/v1/plant", "control-room.example")), 200);
  EXPECT_EQ(RawStatus(named.port(), Upgrade("plant.example:" + p2, "http://plant.example:" + p2)), 101);
  EXPECT_EQ(RawStatus(named.port(), Raw("GET", "/api/v1/plant", "other.example:" + p2)), 421);
  named.Stop();
  for (const char* bad : {"plant.example:8080", "", "http://plant.example", "a b"}) {
    ServerOptions wrong;
    wrong.port = 0;
    wrong.allow_hosts = {bad};
    Server s(host_.get(), wrong);
    EXPECT_FALSE(s.Start(&why)) << bad;
    EXPECT_NE(why.find("--allow-host"), std::string::npos) << why;
  }
}

// Idle connections from one address cannot refuse the others: a cap per client address, and a
// short time-out for a connection's first request.
TEST_F(HostFixture, ConnectionsArePerAddressAndIdleOnesTimeOut) {
  ServerOptions so;
  so.port = 0;
  so.max_connections = 100;  // the global cap, below what one address opens here
  so.max_connections_per_address = 64;
  so.request_seconds = 30;   // not this test's concern yet
  Server server(host_.get(), so);
  std::string why;
  ASSERT_TRUE(server.Start(&why)) << why;
  const unsigned short port = server.port();
  std::vector<int> idle;
  for (int i = 0; i < 120; ++i) {
    const int fd = Dial(port, "127.0.0.1");
    ASSERT_GE(fd, 0) << "connection " << i;
    idle.push_back(fd);
  }
  // The connections past 64 are closed at once.
  int closed = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (closed < 120 - 64 && std::chrono::steady_clock::now() < until) {
    for (int& fd : idle) {
      bool c = false;
      if (fd < 0) continue;
      ReadFor(fd, 0.001, &c);
      if (c) {
        ::close(fd);
        fd = -1;
        ++closed;
      }
    }
  }
  for (int fd : idle) {  // and no more than those
    bool c = false;
    if (fd >= 0) ReadFor(fd, 0.001, &c);
    closed += c;
  }
  EXPECT_EQ(closed, 120 - 64) << "connections refused from the first address";
  // Another address is served.
  std::string answer;
  EXPECT_EQ(RawStatus(port, Raw("GET", "/api/v1/plant", "127.0.0.1"), "127.0.0.2", &answer), 200) << answer;
  for (int fd : idle)
    if (fd >= 0) ::close(fd);
  server.Stop();

  // A connection that sends nothing is closed after request_seconds; one that has sent a
  // request waits idle_seconds; a WebSocket stays.
  so.request_seconds = 1;
  so.idle_seconds = 30;
  Server quick(host_.get(), so);
  ASSERT_TRUE(quick.Start(&why)) << why;
  const int silent = Dial(quick.port());
  const int partial = Dial(quick.port());
  const int served = Dial(quick.port());
  ASSERT_GE(silent, 0);
  ASSERT_GE(partial, 0);
  ASSERT_GE(served, 0);
  const std::string half = "GET /api/v1/plant HTTP/1.1\r\nHost: 127.0.0.1\r\n";  // never ends
  ASSERT_EQ(::send(partial, half.data(), half.size(), MSG_NOSIGNAL), static_cast<ssize_t>(half.size()));
  const std::string get = "GET /api/v1/plant HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_EQ(::send(served, get.data(), get.size(), MSG_NOSIGNAL), static_cast<ssize_t>(get.size()));
  EXPECT_EQ(ReadFor(served, 5, nullptr, true).rfind("HTTP/1.1 200", 0), 0u);
  WsClient ws;
  ws.Connect(quick.port(), "/api/v1/ws");
  EXPECT_EQ(ws.Next()["type"], "snapshot");
  const auto t0 = std::chrono::steady_clock::now();
  bool c1 = false, c2 = false, c3 = false;
  ReadFor(silent, 5, &c1);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(c1) << "a connection without a request is closed";
  EXPECT_LT(waited, 4.0);
  ReadFor(partial, 3, &c2);
  EXPECT_TRUE(c2) << "a request that never completes is closed";
  ReadFor(served, 0.5, &c3);
  EXPECT_FALSE(c3) << "a keep-alive connection after a request waits idle_seconds";
  EXPECT_EQ(ws.Next()["type"], "update") << "the WebSocket goes on";
  ::close(silent);
  ::close(partial);
  ::close(served);
  quick.Stop();
}

// Out of file descriptors, the listener neither spins nor stops: it backs off, and serves again
// once descriptors are free.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

TEST_F(HostFixture, AcceptBacksOffWhenOutOfFileDescriptors) {
  // The sanitizers' runtime needs descriptors of its own (UBSan's check of a vptr probes memory
  // through a pipe, the symbolizer through a socket): out of descriptors it reports errors of
  // its own making. The release build runs this test.
  if (kSanitized) GTEST_SKIP() << "needs file descriptors the sanitizer runtime would lack";
  ServerOptions so;
  so.port = 0;
  Server server(host_.get(), so);
  std::string why;
  ASSERT_TRUE(server.Start(&why)) << why;
  const unsigned short port = server.port();
  auto cpu = [] {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
  };
  // What the process spends anyway (the control loop at speed 20).
  double c0 = cpu();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const double baseline = cpu() - c0;

  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &old), 0);
  int highest = 0;  // the highest descriptor open now
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd"))
    highest = std::max(highest, std::atoi(e.path().filename().c_str()));
  rlimit low = old;
  low.rlim_cur = static_cast<rlim_t>(highest + 16);
  ASSERT_LT(low.rlim_cur, old.rlim_cur);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  std::vector<int> filler;
  for (;;) {  // every descriptor in use
    const int fd = ::dup(2);
    if (fd < 0) break;
    filler.push_back(fd);
  }
  if (filler.empty()) {
    ::setrlimit(RLIMIT_NOFILE, &old);
    FAIL() << "no descriptor to fill";
  }
  // A client in another process (its own descriptors): its connection waits in the backlog.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(filler.back());
    const int fd = Dial(port);
    if (fd < 0) ::_exit(3);
    const char req[] = "GET /api/v1/plant HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    if (::send(fd, req, sizeof req - 1, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof req - 1)) ::_exit(4);
    char buf[16] = {};
    std::size_t got = 0;
    pollfd p{fd, POLLIN, 0};
    while (got < 12 && ::poll(&p, 1, 30000) > 0) {
      const ssize_t n = ::recv(fd, buf + got, 12 - got, 0);
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
    ::_exit(got == 12 && std::memcmp(buf, "HTTP/1.1 200", 12) == 0 ? 0 : 5);  // no malloc after fork
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  c0 = cpu();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const double starved = cpu() - c0;
  for (int fd : filler) ::close(fd);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &old), 0);
  std::cerr << "CPU over 1.5 s: " << baseline << " s normally, " << starved << " s out of descriptors\n";
  EXPECT_LT(starved, baseline + 0.25) << "the accept loop spins";
  int status = -1;
  for (int i = 0; i < 1000 && ::waitpid(child, &status, WNOHANG) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (status == -1) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the waiting client is served once descriptors are free";
  EXPECT_EQ(RawStatus(port, Raw("GET", "/api/v1/plant", "127.0.0.1")), 200);
  server.Stop();
}

/// The server with access control: a real store in the test's folder.
class SecureServerTest : public HostFixture {
 protected:
  void SetUp() override {
    HostFixture::SetUp();
    if (HasFatalFailure()) return;
    store::StoreOptions sto;
    sto.path = (dir_ / "records.db").string();
    sto.key_file = (dir_ / "records.key").string();
    std::string why;
    store_ = store::Store::Open(sto, &why);
    ASSERT_NE(store_, nullptr) << why;
    ASSERT_TRUE(store_->AddUser("otto", store::Role::kOperator, "otto-password", &why)) << why;
    recorder_ = std::make_unique<store::Recorder>(store_.get());
    ServerOptions so;
    so.port = 0;
    so.api.static_dir = (dir_ / "static").string();
    so.api.write_rate = 0;
    so.api.read_rate = 0;
    so.api.store = store_.get();
    so.api.recorder = recorder_.get();
    server_ = std::make_unique<Server>(host_.get(), so);
    ASSERT_TRUE(server_->Start(&why)) << why;
    port_ = server_->port();
  }
  void TearDown() override {
    if (server_) server_->Stop();
    server_.reset();
    if (host_) host_->Stop();
    recorder_.reset();
    store_.reset();
    HostFixture::TearDown();
  }
  http::response<http::string_body> Request(http::verb verb, const std::string& target, const std::string& body = "",
                                            const std::string& cookie = "", const std::string& csrf = "") {
    net::io_context ioc;
    beast::tcp_stream stream(ioc);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
    http::request<http::string_body> req{verb, target, 11};
    req.set(http::field::host, "127.0.0.1");
    if (!cookie.empty()) req.set(http::field::cookie, cookie);
    if (!csrf.empty()) req.set("X-CSRF-Token", csrf);
    if (!body.empty()) {
      req.set(http::field::content_type, "application/json");
      req.body() = body;
      req.prepare_payload();
    }
    http::write(stream, req);
    beast::flat_buffer buf;
    http::response<http::string_body> res;
    beast::error_code ec;
    http::read(stream, buf, res, ec);
    return res;
  }
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<store::Recorder> recorder_;
  std::unique_ptr<Server> server_;
  unsigned short port_{0};
};

TEST_F(SecureServerTest, WebSocketNeedsCredentialsAndClosesOnLogout) {
  // Without credentials: 401, over HTTP and for the upgrade.
  EXPECT_EQ(Request(http::verb::get, "/api/v1/tags").result_int(), 401u);
  WsClient none;
  try {
    none.Connect(port_, "/api/v1/ws");
    ADD_FAILURE() << "a WebSocket without credentials was accepted";
  } catch (const beast::system_error&) {
  }
  // A forged cookie: refused too.
  WsClient forged;
  EXPECT_THROW(forged.Connect(port_, "/api/v1/ws", "", "gradeflow_session=" + std::string(64, 'f')), beast::system_error);
  // Log in over the wire: the cookie works for the socket (same origin), not cross-origin.
  auto login = Request(http::verb::post, "/api/v1/session", R"({"user": "otto", "password": "otto-password"})");
  ASSERT_EQ(login.result_int(), 200u) << login.body();
  const std::string set = std::string(login[http::field::set_cookie]);
  const std::string cookie = set.substr(0, set.find(';'));
  const std::string csrf = Json::parse(login.body())["csrf"];
  WsClient evil;
  EXPECT_THROW(evil.Connect(port_, "/api/v1/ws", "http://evil.example", cookie), beast::system_error);
  WsClient c;
  c.Connect(port_, "/api/v1/ws", "http://127.0.0.1:" + std::to_string(port_), cookie);
  EXPECT_EQ(c.Next()["type"], "snapshot");
  // Logging out closes the socket (within about a second).
  EXPECT_EQ(Request(http::verb::delete_, "/api/v1/session", "", cookie, csrf).result_int(), 200u);
  bool closed = false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!closed && std::chrono::steady_clock::now() < end) {
    try {
      c.Next();
    } catch (const beast::system_error& e) {
      closed = true;
      EXPECT_EQ(c.ws.reason().code, websocket::close_code::policy_error) << e.what();
    }
  }
  EXPECT_TRUE(closed) << "the socket of an ended session stays open";
  EXPECT_EQ(Request(http::verb::get, "/api/v1/tags", "", cookie).result_int(), 401u);
  // An API key opens a socket without a cookie.
  std::string secret, why;
  ASSERT_TRUE(store_->CreateApiKey("display", store::Role::kViewer, &secret, &why)) << why;
  WsClient k;
  k.Connect(port_, "/api/v1/ws", "", "", secret);
  EXPECT_EQ(k.Next()["type"], "snapshot");
}

/// Sends `bytes` as they are and reads the answer: its status and body (0 and "" when the
/// server closed without one).
std::pair<unsigned, std::string> RawExchange(unsigned short port, const std::string& bytes) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  stream.expires_after(std::chrono::seconds(20));
  net::write(stream, net::buffer(bytes));
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  beast::error_code ec;
  http::read(stream, buf, res, ec);
  if (ec) return {0u, ""};
  return {res.result_int(), res.body()};
}

TEST_F(SecureServerTest, NoByteSequenceStopsTheServer) {
  std::string why;
  ASSERT_TRUE(store_->AddUser("erin", store::Role::kEngineer, "erin-password", &why)) << why;
  const std::string host = "Host: 127.0.0.1\r\n";
  auto post = [&](const std::string& target, const std::string& ct, const std::string& body) {
    return "POST " + target + " HTTP/1.1\r\n" + host + "Content-Type: " + ct + "\r\nContent-Length: " +
           std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
  };
  const std::string upgrade_tail = "Connection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\n"
                                   "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
  struct Case {
    const char* what;
    std::string bytes;
    unsigned status;
  };
  const std::vector<Case> cases = {
      {"login body", post("/api/v1/session", "application/json", "{\"user\": \"\xFF\", \"password\": \"x\"}"), 400},
      {"login Content-Type", post("/api/v1/session", "application/\xFF", R"({"user": "otto", "password": "x"})"), 415},
      {"WebSocket Origin", "GET /api/v1/ws HTTP/1.1\r\n" + host + "Origin: http://\xFF\xFE\r\n" + upgrade_tail + "\r\n", 403},
      {"WebSocket path", "GET /api/v1/\xFFws HTTP/1.1\r\n" + host + upgrade_tail + "\r\n", 404},
      {"raw path", post("/api/v1/\xFF", "application/json", "{}"), 401},
  };
  for (const auto& c : cases) {
    auto [status, body] = RawExchange(port_, c.bytes);
    EXPECT_EQ(status, c.status) << c.what << ": " << body;
    EXPECT_TRUE(IsUtf8(body)) << c.what;
    EXPECT_TRUE(Json::parse(body, nullptr, false).is_object()) << c.what << ": " << body;
  }
  // Still serving: the audit trail with the raw path's entry reads (it stopped the server).
  auto login = Request(http::verb::post, "/api/v1/session", R"({"user": "erin", "password": "erin-password"})");
  ASSERT_EQ(login.result_int(), 200u) << login.body();
  const std::string set = std::string(login[http::field::set_cookie]);
  const std::string cookie = set.substr(0, set.find(';'));
  recorder_->Flush();
  auto audit = Request(http::verb::get, "/api/v1/audit?action=request", "", cookie);
  ASSERT_EQ(audit.result_int(), 200u) << audit.body();
  EXPECT_NE(audit.body().find("POST /api/v1/\xEF\xBF\xBD"), std::string::npos) << audit.body();
  EXPECT_EQ(Request(http::verb::get, "/api/v1/audit.csv", "", cookie).result_int(), 200u);
  EXPECT_EQ(Request(http::verb::get, "/api/v1/tags/%ff", "", cookie).result_int(), 400u);
  EXPECT_EQ(Request(http::verb::get, "/api/v1/tags?%ff=1", "", cookie).result_int(), 400u);
  // Frames after an upgrade: a text frame that is not UTF-8 closes that socket, nothing else.
  WsClient ws;
  ws.Connect(port_, "/api/v1/ws", "", cookie);
  EXPECT_EQ(ws.Next()["type"], "snapshot");
  ws.ws.binary(false);
  beast::error_code ec;
  // Beast's client checks its own text frames, so the bad frame goes out as raw bytes: FIN,
  // opcode text, masked, 1 byte payload 0xFF (mask 0).
  net::write(ws.ws.next_layer(), net::buffer(std::string("\x81\x81\x00\x00\x00\x00\xFF", 7)), ec);
  EXPECT_FALSE(ec) << ec.message();
  EXPECT_EQ(Request(http::verb::get, "/api/v1/session", "", cookie).result_int(), 200u);
}

/// HTTPS and WSS on one port, with a self-signed certificate made for the test by the openssl
/// command line.
TEST_F(HostFixture, TlsServesHttpsAndWss) {
  const auto cert = dir_ / "cert.pem", key = dir_ / "key.pem";
  const std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 -keyout '" +
                          key.string() + "' -out '" + cert.string() + "' >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "the openssl command is not available";
  store::StoreOptions sto;
  sto.path = (dir_ / "records.db").string();
  sto.key_file = (dir_ / "records.key").string();
  std::string why;
  auto st = store::Store::Open(sto, &why);
  ASSERT_NE(st, nullptr) << why;
  ASSERT_TRUE(st->AddUser("otto", store::Role::kOperator, "otto-password", &why)) << why;
  store::Recorder recorder(st.get());
  ServerOptions so;
  so.port = 0;
  so.api.write_rate = 0;
  so.api.read_rate = 0;
  so.api.store = st.get();
  so.api.recorder = &recorder;
  // A missing key file is refused with its name.
  ServerOptions bad = so;
  bad.tls_cert = cert.string();
  bad.tls_key = (dir_ / "nope.pem").string();
  Server refused(host_.get(), bad);
  EXPECT_FALSE(refused.Start(&why));
  EXPECT_NE(why.find("--tls-key"), std::string::npos) << why;

  so.tls_cert = cert.string();
  so.tls_key = key.string();
  Server server(host_.get(), so);
  ASSERT_TRUE(server.Start(&why)) << why;
  const auto ep = tcp::endpoint(net::ip::make_address("127.0.0.1"), server.port());
  net::ssl::context ctx(net::ssl::context::tls_client);
  ctx.load_verify_file(cert.string());  // trust exactly this certificate
  ctx.set_verify_mode(net::ssl::verify_peer);
  net::io_context ioc;
  // HTTPS: log in; the cookie is Secure.
  std::string cookie;
  {
    beast::ssl_stream<beast::tcp_stream> s(ioc, ctx);
    beast::get_lowest_layer(s).connect(ep);
    s.handshake(net::ssl::stream_base::client);
    http::request<http::string_body> req{http::verb::post, "/api/v1/session", 11};
    req.set(http::field::host, "127.0.0.1");
    req.set(http::field::content_type, "application/json");
    req.body() = R"({"user": "otto", "password": "otto-password"})";
    req.prepare_payload();
    http::write(s, req);
    beast::flat_buffer buf;
    http::response<http::string_body> res;
    http::read(s, buf, res);
    ASSERT_EQ(res.result_int(), 200u) << res.body();
    const std::string set(res[http::field::set_cookie]);
    EXPECT_NE(set.find("; Secure"), std::string::npos) << set;
    cookie = set.substr(0, set.find(';'));
  }
  // WSS with the cookie: the snapshot comes.
  {
    websocket::stream<beast::ssl_stream<beast::tcp_stream>> ws(ioc, ctx);
    beast::get_lowest_layer(ws).connect(ep);
    ws.next_layer().handshake(net::ssl::stream_base::client);
    ws.set_option(websocket::stream_base::decorator(
        [cookie](websocket::request_type& r) { r.set(http::field::cookie, cookie); }));
    ws.handshake("127.0.0.1:" + std::to_string(server.port()), "/api/v1/ws");
    beast::flat_buffer b;
    ws.read(b);
    EXPECT_EQ(Json::parse(beast::buffers_to_string(b.data()))["type"], "snapshot");
  }
  // Plain HTTP on the TLS port gets no answer.
  {
    beast::tcp_stream s(ioc);
    s.connect(ep);
    http::request<http::string_body> req{http::verb::get, "/api/v1/openapi.json", 11};
    req.set(http::field::host, "127.0.0.1");
    http::write(s, req);
    beast::flat_buffer buf;
    http::response<http::string_body> res;
    beast::error_code ec;
    s.expires_after(std::chrono::seconds(10));
    http::read(s, buf, res, ec);
    EXPECT_TRUE(ec) << "plain HTTP was answered: " << res.result_int();
  }
  server.Stop();
}

}  // namespace
}  // namespace gradeflow::web::testing

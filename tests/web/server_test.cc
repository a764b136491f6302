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
#include <cstdlib>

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

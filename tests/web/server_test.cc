// The Beast server over real sockets on loopback: HTTP, limits, WebSocket push with a monotonic
// seq, resynchronization after a reconnect, Origin check.

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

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
  void Connect(unsigned short port, const std::string& target, const std::string& origin = "") {
    net::connect(ws.next_layer(), std::vector<tcp::endpoint>{tcp::endpoint(net::ip::make_address("127.0.0.1"), port)});
    if (!origin.empty())
      ws.set_option(websocket::stream_base::decorator(
          [origin](websocket::request_type& r) { r.set(http::field::origin, origin); }));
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

}  // namespace
}  // namespace gradeflow::web::testing

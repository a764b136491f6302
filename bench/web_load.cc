// web_load: a bounded load generator for `gradeflow serve` on loopback (docs/api.md,
// "Performance"). Measures the control loop's lateness against its absolute deadlines without
// load, then with N WebSocket clients and M keep-alive REST connections issuing GETs back to
// back: REST requests per second, push latency (receive time − the loop's publication time,
// both CLOCK_MONOTONIC on this machine) and the loop's lateness p50/p99/max.
//
//   web_load --port 8080 [--ws 200] [--rest 4] [--path /api/v1/tags] [--seconds 10]

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Stats {
  std::vector<double> push_us;
  std::int64_t requests{0}, errors{0}, messages{0}, dropped{0};
  bool running{true};
};

nlohmann::json Sync(const std::string& host, unsigned short port, http::verb verb, const std::string& target) {
  net::io_context ioc;
  beast::tcp_stream s(ioc);
  s.connect(tcp::endpoint(net::ip::make_address(host), port));
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, host);
  req.prepare_payload();
  http::write(s, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(s, b, res);
  return nlohmann::json::parse(res.body());
}

class Ws : public std::enable_shared_from_this<Ws> {
 public:
  Ws(net::io_context& ioc, Stats* st) : ws_(ioc), stats_(st) {}
  void Start(const tcp::endpoint& ep, const std::string& hostport) {
    ws_.next_layer().connect(ep);
    ws_.handshake(hostport, "/api/v1/ws");
    Read();
  }
  void Close() {
    beast::error_code ec;
    ws_.next_layer().close(ec);
  }

 private:
  void Read() {
    ws_.async_read(buf_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        if (self->stats_->running) ++self->stats_->dropped;
        return;
      }
      const std::int64_t now = NowNs();
      const std::string s = beast::buffers_to_string(self->buf_.data());
      self->buf_.consume(self->buf_.size());
      ++self->stats_->messages;
      if (self->counted_ && self->stats_->running) {
        auto p = s.find("\"published_ns\":");
        if (p != std::string::npos) {
          const std::int64_t pub = std::strtoll(s.c_str() + p + 15, nullptr, 10);
          self->stats_->push_us.push_back(static_cast<double>(now - pub) / 1000.0);
        }
      }
      self->counted_ = true;  // the first message is the snapshot, not a push
      self->Read();
    });
  }
  websocket::stream<tcp::socket> ws_;
  beast::flat_buffer buf_;
  Stats* stats_;
  bool counted_{false};
};

class Rest : public std::enable_shared_from_this<Rest> {
 public:
  Rest(net::io_context& ioc, Stats* st, std::string host, std::string path)
      : s_(ioc), stats_(st), host_(std::move(host)), path_(std::move(path)) {}
  void Start(const tcp::endpoint& ep) {
    s_.connect(ep);
    Send();
  }

 private:
  void Send() {
    if (!stats_->running) return;
    req_ = {http::verb::get, path_, 11};
    req_.set(http::field::host, host_);
    req_.keep_alive(true);
    http::async_write(s_, req_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        ++self->stats_->errors;
        return;
      }
      self->res_ = {};
      http::async_read(self->s_, self->buf_, self->res_, [self](beast::error_code ec2, std::size_t) {
        if (ec2) {
          ++self->stats_->errors;
          return;
        }
        if (self->res_.result_int() == 200) ++self->stats_->requests;
        else ++self->stats_->errors;
        self->Send();
      });
    });
  }
  beast::tcp_stream s_;
  Stats* stats_;
  std::string host_, path_;
  beast::flat_buffer buf_;
  http::request<http::empty_body> req_;
  http::response<http::string_body> res_;
};

double Pct(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1),
                                                           q * static_cast<double>(v.size())));
  return v[i];
}

}  // namespace

int main(int argc, char** argv) {
  std::string host = "127.0.0.1", path = "/api/v1/tags";
  unsigned short port = 8080;
  int nws = 200, nrest = 4;
  double seconds = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--port") port = static_cast<unsigned short>(std::stoi(v));
    else if (k == "--host") host = v;
    else if (k == "--ws") nws = std::stoi(v);
    else if (k == "--rest") nrest = std::stoi(v);
    else if (k == "--path") path = v;
    else if (k == "--seconds") seconds = std::stod(v);
    else {
      std::cerr << "web_load: unknown option " << k << "\n";
      return 2;
    }
  }
  auto lateness = [&] { return Sync(host, port, http::verb::get, "/api/v1/plant")["loop"]; };
  // 1. No load.
  Sync(host, port, http::verb::post, "/api/v1/stats/reset");
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const auto idle = lateness();

  // 2. Load.
  net::io_context ioc;
  Stats st;
  const tcp::endpoint ep(net::ip::make_address(host), port);
  std::vector<std::shared_ptr<Ws>> ws;
  for (int i = 0; i < nws; ++i) {
    ws.push_back(std::make_shared<Ws>(ioc, &st));
    ws.back()->Start(ep, host + ":" + std::to_string(port));
  }
  Sync(host, port, http::verb::post, "/api/v1/stats/reset");
  std::vector<std::shared_ptr<Rest>> rest;
  for (int i = 0; i < nrest; ++i) {
    rest.push_back(std::make_shared<Rest>(ioc, &st, host, path));
    rest.back()->Start(ep);
  }
  const auto t0 = std::chrono::steady_clock::now();
  net::steady_timer timer(ioc, std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(seconds)));
  timer.async_wait([&](beast::error_code) {
    st.running = false;
    ioc.stop();
  });
  ioc.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto loaded = lateness();
  for (auto& w : ws) w->Close();

  nlohmann::ordered_json out;
  out["ws_clients"] = nws;
  out["rest_connections"] = nrest;
  out["rest_path"] = path;
  out["seconds"] = wall;
  out["rest_requests_per_s"] = static_cast<double>(st.requests) / wall;
  out["rest_errors"] = st.errors;
  out["ws_messages_per_s"] = static_cast<double>(st.messages) / wall;
  out["ws_dropped"] = st.dropped;
  out["push_latency_us"] = {{"p50", Pct(st.push_us, 0.5)}, {"p99", Pct(st.push_us, 0.99)},
                            {"max", st.push_us.empty() ? 0.0 : *std::max_element(st.push_us.begin(), st.push_us.end())}};
  out["loop_lateness_us_no_load"] = idle["lateness_us"];
  out["loop_lateness_us_load"] = loaded["lateness_us"];
  out["loop_scans_load"] = loaded["scans"];
  out["loop_overruns_load"] = loaded["overruns"];
  std::cout << out.dump(2) << std::endl;
  return 0;
}

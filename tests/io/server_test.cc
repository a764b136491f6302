// The Modbus server (io/modbus_server.h) in process, with a libmodbus client: reads answered
// from the tags, writes through the tag table's checks (read-only, bounds, ownership, locks,
// whole 32-bit values), refusals as Modbus exceptions that change nothing, and a stream of
// malformed requests that neither stops the server nor touches a tag.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <modbus.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cerrno>
#include <chrono>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "io/modbus_server.h"

namespace gradeflow::io {
namespace {

using nlohmann::json;

struct Fixture {
  tags::TagTable table;
  std::unique_ptr<ModbusServer> server;
  std::atomic<bool> stop{false};
  std::thread thread;
  std::vector<std::string> refusals;

  Fixture() {
    const auto x1 = table.Declare({"x1", ValueType::kReal, "cm", "", 0.0, 20.0, 7.25});
    table.SetReadOnly(x1, "is measured by the plant");
    table.Declare({"sp", ValueType::kReal, "cm", "", 0.0, 20.0, 7});
    table.Declare({"owned", ValueType::kReal, "", "", {}, {}, 1});
    table.Claim(*table.Find("owned"), "chart:A-B");
    const auto out = table.Declare({"out", ValueType::kReal, "V", "", 0.0, 10.0, 3});
    table.Lock(out, "dcs", "is driven by LC1 in auto");
    table.Declare({"count", ValueType::kInt, "", "", {}, {}, 42});
    table.Declare({"run", ValueType::kBool, "", "", {}, {}, 0});
    ModbusMap map;
    std::vector<std::string> errors;
    const json j = {{"points",
                     {{{"tag", "x1"}, {"table", "input"}, {"address", 0}, {"type", "float32"}},
                      {{"tag", "sp"}, {"table", "holding"}, {"address", 0}, {"type", "float32"}, {"access", "read-write"}},
                      {{"tag", "owned"}, {"table", "holding"}, {"address", 2}, {"type", "float32"}, {"access", "read-write"}},
                      {{"tag", "out"}, {"table", "holding"}, {"address", 4}, {"type", "int16"}, {"scale", 0.01}, {"access", "read-write"}},
                      {{"tag", "count"}, {"table", "holding"}, {"address", 5}, {"type", "uint16"}},
                      {{"tag", "run"}, {"table", "coil"}, {"address", 0}, {"access", "read-write"}}}}};
    EXPECT_TRUE(ParseModbusMap(j, MapRole::kServer, "s.json", &map, &errors)) << (errors.empty() ? "" : errors[0]);
    std::string why;
    server = ModbusServer::Listen("127.0.0.1", 0, map, &table, "modbus", &why);
    EXPECT_TRUE(server) << why;
    if (!server) return;
    server->set_on_refusal([this](const std::string& w) { refusals.push_back(w); });
    thread = std::thread([this] {
      double now = 0;
      while (!stop) {
        server->Publish();
        server->Serve(std::chrono::steady_clock::now() + std::chrono::milliseconds(5), now += 0.005);
      }
    });
  }
  ~Fixture() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
};

modbus_t* Connect(int port) {
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", port);
  modbus_set_response_timeout(ctx, 2, 0);
  EXPECT_EQ(modbus_connect(ctx), 0) << modbus_strerror(errno);
  return ctx;
}

TEST(ModbusServer, ReadsTheTagsAndWritesThroughTheChecks) {
  Fixture f;
  ASSERT_TRUE(f.server);
  modbus_t* c = Connect(f.server->port());
  std::uint16_t r[8] = {};
  ASSERT_EQ(modbus_read_input_registers(c, 0, 2, r), 2) << modbus_strerror(errno);
  EXPECT_FLOAT_EQ(modbus_get_float_abcd(r), 7.25f);
  ASSERT_EQ(modbus_read_registers(c, 0, 6, r), 6);
  EXPECT_FLOAT_EQ(modbus_get_float_abcd(r), 7.0f);
  EXPECT_EQ(r[4], 300);  // out = 3 V at scale 0.01
  EXPECT_EQ(r[5], 42);

  // A good write: sp = 9.5 (0x41180000, high word first), as two registers. (Written by hand:
  // libmodbus 3.1.6's modbus_set_float_abcd swaps the bytes of each word on little-endian
  // machines.)
  auto set_float = [](float v, std::uint16_t* regs) {
    const auto u = std::bit_cast<std::uint32_t>(v);
    regs[0] = static_cast<std::uint16_t>(u >> 16);
    regs[1] = static_cast<std::uint16_t>(u & 0xffff);
  };
  std::uint16_t w[2];
  set_float(9.5f, w);
  EXPECT_EQ(modbus_write_registers(c, 0, 2, w), 2) << modbus_strerror(errno);
  // Refused, each with its exception, changing nothing:
  set_float(25.0f, w);  // out of the tag's bounds
  EXPECT_EQ(modbus_write_registers(c, 0, 2, w), -1);
  EXPECT_EQ(errno, EMBXILVAL);
  EXPECT_EQ(modbus_write_register(c, 0, 0x4100), -1);  // half of a float32
  EXPECT_EQ(errno, EMBXILADD);
  set_float(2.0f, w);
  EXPECT_EQ(modbus_write_registers(c, 2, 2, w), -1);  // owned by a chart
  EXPECT_EQ(errno, EMBXILVAL);
  EXPECT_EQ(modbus_write_register(c, 4, 500), -1);  // locked by the loop in auto
  EXPECT_EQ(errno, EMBXILVAL);
  EXPECT_EQ(modbus_write_register(c, 5, 1), -1);  // read-only in the map
  EXPECT_EQ(errno, EMBXILADD);
  EXPECT_EQ(modbus_write_register(c, 100, 1), -1);  // not mapped
  EXPECT_EQ(errno, EMBXILADD);
  std::uint16_t both[6];
  set_float(8.0f, both);
  set_float(2.0f, both + 2);
  EXPECT_EQ(modbus_write_registers(c, 0, 4, both), -1) << "one refused value refuses the whole request";
  EXPECT_EQ(modbus_write_bit(c, 0, 1), 1);
  EXPECT_EQ(modbus_read_input_registers(c, 100, 1, r), -1);  // outside the image
  EXPECT_EQ(errno, EMBXILADD);
  std::uint8_t bits[1];
  EXPECT_EQ(modbus_mask_write_register(c, 0, 0xFFFF, 0), -1);  // a function not offered
  EXPECT_EQ(errno, EMBXILFUN);
  ASSERT_EQ(modbus_read_registers(c, 0, 2, r), 2);
  EXPECT_FLOAT_EQ(modbus_get_float_abcd(r), 9.5f);
  ASSERT_EQ(modbus_read_bits(c, 0, 1, bits), 1);
  EXPECT_EQ(bits[0], 1);
  modbus_close(c);
  modbus_free(c);
  f.stop = true;
  f.thread.join();
  f.thread = std::thread([] {});
  EXPECT_DOUBLE_EQ(f.table.value(*f.table.Find("sp")), 9.5);
  EXPECT_EQ(f.table.owner(*f.table.Find("sp")), "modbus");
  EXPECT_EQ(f.table.value(*f.table.Find("owned")), 1);
  EXPECT_EQ(f.table.value(*f.table.Find("out")), 3);
  EXPECT_EQ(f.table.value(*f.table.Find("count")), 42);
  EXPECT_EQ(f.table.value(*f.table.Find("run")), 1);
  EXPECT_GE(f.refusals.size(), 6u);
  EXPECT_GE(f.server->stats().refused, 8u);
}

TEST(ModbusServer, MalformedRequestsNeitherStopItNorTouchATag) {
  Fixture f;
  ASSERT_TRUE(f.server);
  std::mt19937 gen(9);
  std::uniform_int_distribution<int> byte(0, 255), len(1, 300);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 120; ++k) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(static_cast<std::uint16_t>(f.server->port()));
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
    std::vector<std::uint8_t> msg(static_cast<std::size_t>(len(gen)));
    for (auto& b : msg) b = static_cast<std::uint8_t>(byte(gen));
    if (k % 3 == 0 && msg.size() > 8) {  // a plausible MBAP header with a wrong length or function
      msg[2] = msg[3] = 0;
      msg[4] = 0;
      msg[5] = static_cast<std::uint8_t>(byte(gen));
      msg[7] = static_cast<std::uint8_t>(k % 2 ? 16 : byte(gen));
    }
    (void)!::send(fd, msg.data(), msg.size(), MSG_NOSIGNAL);
    if (k % 2) ::shutdown(fd, SHUT_WR);
    ::close(fd);
  }
  // The server still answers. (A burst of connections beyond its limit is dropped, as a
  // client may be in it: it connects again, as a SCADA does.)
  modbus_t* c = nullptr;
  std::uint16_t r[6];
  int got = -1;
  for (int attempt = 0; attempt < 20 && got != 6; ++attempt) {
    if (c) {
      modbus_close(c);
      modbus_free(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    c = Connect(f.server->port());
    got = modbus_read_registers(c, 0, 6, r);
  }
  ASSERT_EQ(got, 6) << "the server does not answer any more";
  // Nothing of it waited out a timeout: 120 connections in well under 120 · 50 ms (libmodbus's
  // flush after a bad request, or a client's SYN retransmitted from a full backlog).
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_FLOAT_EQ(modbus_get_float_abcd(r), 7.0f);
  modbus_close(c);
  modbus_free(c);
  f.stop = true;
  f.thread.join();
  f.thread = std::thread([] {});
  EXPECT_EQ(f.table.value(*f.table.Find("sp")), 7) << "no garbage became a write";
  EXPECT_EQ(f.table.value(*f.table.Find("run")), 0);
  EXPECT_EQ(f.table.value(*f.table.Find("count")), 42);
}

int RawConnect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(port));
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
  return fd;
}

/// How long a well-formed read takes on a connection of its own.
double ReadSeconds(int port) {
  const auto t0 = std::chrono::steady_clock::now();
  modbus_t* c = Connect(port);
  std::uint16_t r[2];
  EXPECT_EQ(modbus_read_registers(c, 0, 2, r), 2) << modbus_strerror(errno);
  modbus_close(c);
  modbus_free(c);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A request sent one byte at a time, and a client that sends requests without reading the
// answers: neither holds up the others (the server frames requests itself and never blocks in
// a send).
TEST(ModbusServer, ASlowClientAndOneThatDoesNotReadHoldNobodyUp) {
  Fixture f;
  ASSERT_TRUE(f.server);
  const int slow = RawConnect(f.server->port());
  const std::uint8_t req[] = {0, 1, 0, 0, 0, 6, 1, 3, 0, 0, 0, 2};
  std::thread dribble([&] {
    for (std::uint8_t b : req) {
      (void)!::send(slow, &b, 1, MSG_NOSIGNAL);
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_LT(ReadSeconds(f.server->port()), 0.3) << "held up by the slow client";
  dribble.join();
  std::uint8_t ans[64];
  timeval tv{2, 0};
  ::setsockopt(slow, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  EXPECT_GE(::recv(slow, ans, sizeof ans, 0), 13) << "the slow request is answered when it is whole";
  ::close(slow);

  const int greedy = RawConnect(f.server->port());
  std::vector<std::uint8_t> many;
  for (int k = 0; k < 4000; ++k) many.insert(many.end(), req, req + sizeof req);
  std::thread flood([&] {
    std::size_t off = 0;
    timeval stv{3, 0};
    ::setsockopt(greedy, SOL_SOCKET, SO_SNDTIMEO, &stv, sizeof stv);
    while (off < many.size()) {
      const ssize_t n = ::send(greedy, many.data() + off, many.size() - off, MSG_NOSIGNAL);
      if (n <= 0) break;  // (the server closed it, or stopped reading it)
      off += static_cast<std::size_t>(n);
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LT(ReadSeconds(f.server->port()), 0.5) << "held up by a client that does not read its answers";
  flood.join();
  ::close(greedy);
}

}  // namespace
}  // namespace gradeflow::io

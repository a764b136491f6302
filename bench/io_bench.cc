// Field I/O over Modbus TCP (docs/io.md "Speed"): against gradeflow's own Modbus server in this
// process (io/modbus_server.h, serving 100 holding registers from a tag table on a thread of
// its own, over loopback):
//  - the poll cycle: one read of 100 registers (function 3) by libmodbus, the request the
//    client's poll of a 100-point group makes;
//  - the write latency: a tag change queued by FieldProcess's path (ModbusClient::Write) until
//    the client thread has the device's confirmation;
//  - the client's poll rate with a group of 100 points and a 1 ms period.
// Median and p99 over the runs, in µs.
//
//   BUILD/bench/io_bench [SAMPLES]

#include <modbus.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "io/modbus_client.h"
#include "io/modbus_server.h"

using namespace gradeflow;
using Clock = std::chrono::steady_clock;

namespace {

double Us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

void Report(const char* what, std::vector<double> us) {
  std::sort(us.begin(), us.end());
  std::printf("%-44s median %8.1f us  p99 %8.1f us  (%zu)\n", what, us[us.size() / 2],
              us[std::min(us.size() - 1, us.size() * 99 / 100)], us.size());
}

}  // namespace

int main(int argc, char** argv) {
  const int samples = argc > 1 ? std::max(10, std::atoi(argv[1])) : 2000;
  tags::TagTable table;
  nlohmann::json server_points = nlohmann::json::array(), client_points = nlohmann::json::array();
  for (int i = 0; i < 100; ++i) {
    const std::string tag = "r" + std::to_string(i);
    table.Declare({tag, ValueType::kReal, "", "", {}, {}, static_cast<double>(i)});
    server_points.push_back({{"tag", tag}, {"table", "holding"}, {"address", i}, {"access", "read-write"}});
    client_points.push_back({{"tag", tag}, {"table", "holding"}, {"address", i}, {"access", i == 0 ? "write" : "read"}});
  }
  io::ModbusMap smap;
  std::vector<std::string> errors;
  if (!io::ParseModbusMap({{"points", server_points}}, io::MapRole::kServer, "server", &smap, &errors)) {
    std::fprintf(stderr, "io_bench: %s\n", errors[0].c_str());
    return 1;
  }
  std::string why;
  auto server = io::ModbusServer::Listen("127.0.0.1", 0, smap, &table, "modbus", &why);
  if (!server) {
    std::fprintf(stderr, "io_bench: %s\n", why.c_str());
    return 1;
  }
  std::atomic<bool> stop{false};
  std::thread serving([&] {
    double now = 0;
    while (!stop) {
      server->Publish();
      server->Serve(Clock::now() + std::chrono::milliseconds(2), now += 0.002);
    }
  });

  {  // The poll cycle.
    modbus_t* ctx = modbus_new_tcp("127.0.0.1", server->port());
    if (modbus_connect(ctx) != 0) {
      std::fprintf(stderr, "io_bench: cannot connect: %s\n", modbus_strerror(errno));
      return 1;
    }
    std::uint16_t regs[100];
    std::vector<double> us;
    for (int k = 0; k < samples; ++k) {
      const auto t0 = Clock::now();
      if (modbus_read_registers(ctx, 0, 100, regs) != 100) {
        std::fprintf(stderr, "io_bench: read failed: %s\n", modbus_strerror(errno));
        return 1;
      }
      us.push_back(Us(Clock::now() - t0));
    }
    Report("poll cycle: read 100 holding registers", us);
    modbus_close(ctx);
    modbus_free(ctx);
  }

  {  // The client: write latency and poll rate.
    io::ModbusMap cmap;
    const nlohmann::json cj = {{"device", {{"host", "127.0.0.1"}, {"port", server->port()}}},
                               {"groups", {{{"name", "all"}, {"period_ms", 1}, {"points", client_points}}}}};
    if (!io::ParseModbusMap(cj, io::MapRole::kClient, "client", &cmap, &errors)) {
      std::fprintf(stderr, "io_bench: %s\n", errors[0].c_str());
      return 1;
    }
    io::ModbusClient client(cmap);
    client.Start();
    std::vector<io::ModbusClient::PointState> pts;
    io::ModbusClient::Status st;
    for (int k = 0; k < 1000; ++k) {
      client.Take(&pts, &st);
      if (st.connected && st.polls > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const std::uint64_t polls0 = st.polls;
    const auto p0 = Clock::now();
    std::vector<double> us;
    for (int k = 0; k < samples / 4; ++k) {
      const auto t0 = Clock::now();
      const std::uint64_t seq = client.Write(0, {static_cast<std::uint16_t>(k), 0});
      for (;;) {
        client.Take(&pts, &st);
        if (pts[0].written_seq >= seq) break;
        std::this_thread::yield();
      }
      us.push_back(Us(Clock::now() - t0));
    }
    client.Take(&pts, &st);
    const double seconds = std::chrono::duration<double>(Clock::now() - p0).count();
    Report("write latency: queued -> confirmed", us);
    std::printf("%-44s %8.0f polls/s of 100 points while writing\n", "client poll rate (1 ms period)",
                static_cast<double>(st.polls - polls0) / seconds);
    client.Stop();
  }
  stop = true;
  serving.join();
  return 0;
}

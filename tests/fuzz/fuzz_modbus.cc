// libFuzzer target: raw bytes to gradeflow's Modbus TCP server (io/modbus_server.h), the
// device `gradeflow simulate --modbus-listen` serves. Each input is sent on a fresh connection
// (then half-closed) to one server kept for the whole run, which is served on this thread
// until it has closed the connection or answered what it could. Besides crashes and sanitizer
// reports it aborts when the server stops answering a well-formed read on a second connection,
// when a read-only tag changes, or when a tag leaves its bounds: garbage must never reach the
// plant, only well-formed writes within the checks may.
//
// Build: tests/fuzz/CMakeLists.txt (GRADEFLOW_FUZZ=ON); run: tests/fuzz/run_fuzzers.sh.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "io/modbus_server.h"

namespace {

using Clock = std::chrono::steady_clock;

[[noreturn]] void Fail(const std::string& why) {
  std::fprintf(stderr, "fuzz_modbus: invariant failed: %s\n", why.c_str());
  std::abort();
}

struct Harness {
  gradeflow::tags::TagTable table;
  std::unique_ptr<gradeflow::io::ModbusServer> server;
  std::size_t measured{0}, sp{0}, mode{0}, run{0};

  Harness() {
    using gradeflow::ValueType;
    measured = table.Declare({"x1", ValueType::kReal, "cm", "", 0.0, 20.0, 7.5});
    table.SetReadOnly(measured, "is measured by the plant");
    sp = table.Declare({"sp", ValueType::kReal, "cm", "", 0.0, 20.0, 7});
    mode = table.Declare({"mode", ValueType::kInt, "", "", 0.0, 1.0, 1});
    run = table.Declare({"run", ValueType::kBool, "", "", {}, {}, 0});
    const nlohmann::json j = {
        {"points",
         {{{"tag", "x1"}, {"table", "input"}, {"address", 0}, {"type", "float32"}},
          {{"tag", "sp"}, {"table", "holding"}, {"address", 0}, {"type", "float32"}, {"access", "read-write"}},
          {{"tag", "mode"}, {"table", "holding"}, {"address", 2}, {"type", "uint16"}, {"access", "read-write"}},
          {{"tag", "run"}, {"table", "coil"}, {"address", 0}, {"access", "read-write"}}}}};
    gradeflow::io::ModbusMap map;
    std::vector<std::string> errors;
    if (!gradeflow::io::ParseModbusMap(j, gradeflow::io::MapRole::kServer, "fuzz", &map, &errors))
      Fail(errors[0]);
    std::string why;
    server = gradeflow::io::ModbusServer::Listen("127.0.0.1", 0, map, &table, "modbus", &why);
    if (!server) Fail(why);
  }

  /// A connection to the server. Each comes from another loopback source address (127.0.0.2 …
  /// 127.0.0.251 in turn): the harness closes first, so every connection leaves a TIME_WAIT on
  /// its source port for a minute, and tens of thousands of runs from one address would run
  /// out of ephemeral ports (EADDRNOTAVAIL) before the server had done anything wrong.
  int Connect() const {
    static unsigned k = 0;
    std::string why;
    for (int attempt = 0; attempt < 200; ++attempt) {
      const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in src{};
      src.sin_family = AF_INET;
      src.sin_addr.s_addr = htonl(0x7F000002u + (k++ % 250));
      sockaddr_in sa{};
      sa.sin_family = AF_INET;
      sa.sin_port = htons(static_cast<std::uint16_t>(server->port()));
      sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (::bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src) == 0 &&
          ::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == 0)
        return fd;
      why = std::strerror(errno);
      ::close(fd);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    Fail("the server does not accept connections: " + why);
    return -1;
  }

  /// Serves until fd has seen the server close it (or `limit` passes).
  void ServeUntilClosed(int fd, double limit) {
    const auto end = Clock::now() + std::chrono::duration<double>(limit);
    char buf[512];
    while (Clock::now() < end) {
      server->Serve(Clock::now() + std::chrono::milliseconds(1), 0);
      for (;;) {
        const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n == 0) return;  // closed by the server
        if (n < 0) break;    // nothing (yet)
      }
    }
  }

  void CheckAlive() {
    // A well-formed read on a connection of its own: read input register 0–1 (function 4).
    const std::uint8_t req[] = {0x12, 0x34, 0, 0, 0, 6, 1, 4, 0, 0, 0, 2};
    const int fd = Connect();
    if (::send(fd, req, sizeof req, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof req)) Fail("cannot send the read");
    std::uint8_t ans[64];
    std::size_t got = 0;
    const auto end = Clock::now() + std::chrono::seconds(5);
    while (got < 13 && Clock::now() < end) {
      server->Serve(Clock::now() + std::chrono::milliseconds(1), 0);
      const ssize_t n = ::recv(fd, ans + got, sizeof ans - got, MSG_DONTWAIT);
      if (n > 0) got += static_cast<std::size_t>(n);
      if (n == 0) break;
    }
    ::close(fd);
    if (got < 13 || ans[0] != 0x12 || ans[1] != 0x34 || ans[7] != 4 || ans[8] != 4)
      Fail("the server does not answer a well-formed read (" + std::to_string(got) + " bytes)");
    // 7.5f = 0x40F00000
    if (ans[9] != 0x40 || ans[10] != 0xF0 || ans[11] != 0 || ans[12] != 0) Fail("x1 reads wrong");
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Harness* h = new Harness();
  const int fd = h->Connect();
  if (size > 0) (void)!::send(fd, data, size, MSG_NOSIGNAL);
  ::shutdown(fd, SHUT_WR);
  h->ServeUntilClosed(fd, 2.0);
  ::close(fd);
  h->server->Publish();
  if (h->table.value(h->measured) != 7.5) Fail("the read-only tag x1 changed");
  const double sp = h->table.value(h->sp), mode = h->table.value(h->mode);
  if (!(sp >= 0 && sp <= 20)) Fail("sp left its bounds: " + std::to_string(sp));
  if (!(mode >= 0 && mode <= 1)) Fail("mode left its bounds: " + std::to_string(mode));
  static unsigned n = 0;
  if (++n % 64 == 0) h->CheckAlive();
  return 0;
}

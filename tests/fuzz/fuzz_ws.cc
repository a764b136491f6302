// libFuzzer target: WebSocket frames to the server's WebSocket session. Each input is sent on
// a connection that first upgrades with valid credentials (tests/fuzz/server_harness.h; the
// first byte: bit 0 the API key instead of the session cookie, bit 1 "?since=0" on the
// target), then carries the rest of the input as raw frame bytes (masked or not, any opcode,
// fragmented, oversized, text that is not UTF-8 ...). Besides crashes and sanitizer reports it
// aborts when the upgrade is not accepted, when the server does not finish with an input in
// time or stops answering afterwards.
//
// Build: tests/fuzz/CMakeLists.txt (GRADEFLOW_FUZZ=ON); run: tests/fuzz/run_fuzzers.sh.

#include <cstddef>
#include <cstdint>
#include <string>

#include "server_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using gradeflow::fuzz::ServerHarness;
  ServerHarness& h = ServerHarness::Get("fuzz_ws");
  if (size == 0) return 0;
  const unsigned mode = data[0];
  std::string upgrade = std::string("GET /api/v1/ws") + ((mode & 2) ? "?since=0" : "") +
                        " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
                        "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
  upgrade += (mode & 1) ? "Authorization: Bearer " + h.api_key() + "\r\n" : "Cookie: " + h.cookie() + "\r\n";
  upgrade += "\r\n";
  const std::string answer = h.Exchange(upgrade + std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  if (answer.rfind("HTTP/1.1 101", 0) != 0)
    gradeflow::fuzz::Fail("fuzz_ws", "the upgrade was not accepted: " + answer.substr(0, 300));
  h.CheckAlive(8);
  return 0;
}

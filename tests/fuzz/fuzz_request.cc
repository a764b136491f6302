// libFuzzer target: the whole request path of the server on arbitrary bytes — the bytes are
// one connection's request line, headers and body (one or more requests), read by the real
// Beast parser, routed by the Api and answered by its handlers, with the access control on
// (tests/fuzz/server_harness.h). The first byte chooses the credentials added after the
// request line: bit 0 an engineer's session cookie and its CSRF token, bit 1 an admin's API
// key (both, or none: the rest of the input may carry its own). Besides crashes and sanitizer
// reports it aborts when the server does not finish with an input in time or stops answering,
// and when an answer's JSON body is not valid UTF-8.
//
// Build: tests/fuzz/CMakeLists.txt (GRADEFLOW_FUZZ=ON); run: tests/fuzz/run_fuzzers.sh.

#include <cstddef>
#include <cstdint>
#include <string>

#include "server_harness.h"
#include "store/utf8.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using gradeflow::fuzz::ServerHarness;
  ServerHarness& h = ServerHarness::Get("fuzz_request");
  if (size == 0) return 0;
  const unsigned mode = data[0];
  std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string credentials;
  if (mode & 1) credentials += "Cookie: " + h.cookie() + "\r\nX-CSRF-Token: " + h.csrf() + "\r\n";
  if (mode & 2) credentials += "Authorization: Bearer " + h.api_key() + "\r\n";
  if (!credentials.empty()) {
    const auto eol = bytes.find("\r\n");
    bytes.insert(eol == std::string::npos ? bytes.size() : eol + 2, credentials);
  }
  const std::string answer = h.Exchange(bytes);
  // Every JSON answer is valid UTF-8 (the server serializes what it echoes as such).
  for (std::size_t p = answer.find("application/json"); p != std::string::npos;
       p = answer.find("application/json", p + 1)) {
    const auto body = answer.find("\r\n\r\n", p);
    if (body == std::string::npos) break;
    const auto next = answer.find("HTTP/1.", body);
    const std::string b = answer.substr(body + 4, next == std::string::npos ? std::string::npos : next - body - 4);
    if (!gradeflow::IsUtf8(b)) gradeflow::fuzz::Fail("fuzz_request", "a JSON answer is not valid UTF-8: " + b.substr(0, 300));
  }
  if (answer.find("\"status\":\"logged out\"") != std::string::npos) h.NewSession();
  h.CheckAlive(8);
  return 0;
}

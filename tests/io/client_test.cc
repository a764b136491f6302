// The Modbus client (io/modbus_client.h) against a device of pymodbus (Debian python3-pymodbus,
// tests/io/pymodbus_device.py) started by the test: every table and encoding read, writes
// landing with the right registers, a Modbus exception making its request's tags bad, a device
// that stops answering (SIGSTOP: timeouts) and one that is killed and started again (a write
// made while it is away arrives once, after the reconnect).

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "io/modbus_client.h"

namespace gradeflow::io {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa);
  socklen_t len = sizeof sa;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  ::close(fd);
  return ntohs(sa.sin_port);
}

bool Connectable(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(port));
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == 0;
  ::close(fd);
  return ok;
}

/// The pymodbus device, as a child process.
class Device {
 public:
  Device(int port, std::string log) : port_(port), log_(std::move(log)) { Start(); }
  ~Device() { Kill(); }
  void Start() {
    pid_ = ::fork();
    if (pid_ == 0) {
      const std::string script = std::string(GRADEFLOW_SOURCE_DIR) + "/tests/io/pymodbus_device.py";
      const std::string port = std::to_string(port_);
      ::execl("/usr/bin/python3", "python3", script.c_str(), port.c_str(), log_.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    for (int k = 0; k < 200 && !Connectable(port_); ++k) std::this_thread::sleep_for(50ms);
    ASSERT_TRUE(Connectable(port_)) << "pymodbus did not start (apt-get install python3-pymodbus)";
  }
  void Kill() {
    if (pid_ > 0) {
      ::kill(pid_, SIGCONT);
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  void Pause() { ::kill(pid_, SIGSTOP); }
  void Resume() { ::kill(pid_, SIGCONT); }

 private:
  int port_;
  std::string log_;
  pid_t pid_{-1};
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int Count(const std::string& text, const std::string& line) {
  int n = 0;
  for (std::size_t at = text.find(line); at != std::string::npos; at = text.find(line, at + 1)) ++n;
  return n;
}

json Map(int port) {
  auto pt = [](const char* tag, const char* table, int address, const char* type, json extra = json::object()) {
    json p = {{"tag", tag}, {"table", table}, {"address", address}, {"type", type}};
    p.update(extra);
    return p;
  };
  return {{"device", {{"host", "127.0.0.1"}, {"port", port}, {"timeout_ms", 300}, {"reconnect_ms", {50, 400}}}},
          {"groups",
           {{{"name", "fast"},
             {"period_ms", 50},
             {"points",
              {pt("f_hi", "holding", 0, "float32"), pt("f_lo", "holding", 2, "float32", {{"word_order", "low-first"}}),
               pt("i16", "holding", 4, "int16"), pt("u16s", "holding", 5, "uint16", {{"scale", 0.1}}),
               pt("i32", "holding", 6, "int32"), pt("u32lo", "holding", 8, "uint32", {{"word_order", "low-first"}}),
               pt("level", "input", 0, "float32", {{"unit", "cm"}}), pt("coil_r", "coil", 0, "bool"),
               pt("di", "discrete", 0, "bool"),
               pt("w_f", "holding", 10, "float32", {{"access", "write"}, {"min", 0}, {"max", 10}}),
               pt("w_i16", "holding", 12, "int16", {{"access", "write"}, {"scale", 0.01}}),
               pt("w_coil", "coil", 1, "bool", {{"access", "write"}}), pt("nan_f", "holding", 14, "float32"),
               pt("rw", "holding", 16, "uint16", {{"access", "read-write"}})}}},
            {{"name", "missing"}, {"period_ms", 100}, {"points", {pt("beyond", "input", 500, "uint16")}}}}}};
}

struct Loop {
  tags::TagTable table;
  std::unique_ptr<ModbusClient> client;
  std::unique_ptr<FieldProcess> process;
  std::vector<std::string> reports;
  double t{0};

  explicit Loop(int port) {
    ModbusMap map;
    std::vector<std::string> errors;
    EXPECT_TRUE(ParseModbusMap(Map(port), MapRole::kClient, "test", &map, &errors)) << (errors.empty() ? "" : errors[0]);
    EXPECT_TRUE(DeclareTags(map, &table, &errors));
    DeclareStatusTags(&table);
    client = std::make_unique<ModbusClient>(map);
    process = std::make_unique<FieldProcess>(client.get(), &table,
                                             [this](double, const std::string& what) { reports.push_back(what); });
    client->Start();
  }
  double v(const char* tag) const { return table.value(*table.Find(tag)); }
  tags::Quality q(const char* tag) const { return table.quality(*table.Find(tag)); }
  /// Scans (10 ms each) until `done` or `seconds` have passed. @returns whether done.
  bool Until(const std::function<bool()>& done, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      const char* msg = "";
      process->Advance(t, &msg);
      process->Control();
      if (done()) return true;
      std::this_thread::sleep_for(10ms);
      t += 0.01;
    }
    return false;
  }
};

TEST(ModbusClient, AgainstPymodbusEveryEncodingFailuresAndAReturn) {
  const int port = FreePort();
  const std::string log = ::testing::TempDir() + "/pymodbus_writes_" + std::to_string(port) + ".log";
  std::remove(log.c_str());
  Device device(port, log);
  Loop l(port);
  ASSERT_TRUE(l.Until([&] { return l.q("f_hi") == tags::Quality::kGood && l.q("di") == tags::Quality::kGood; }, 10))
      << "no good reading";
  EXPECT_EQ(l.v("io.connected"), 1);
  EXPECT_DOUBLE_EQ(l.v("f_hi"), 12.5);
  EXPECT_DOUBLE_EQ(l.v("f_lo"), -3.25);
  EXPECT_DOUBLE_EQ(l.v("i16"), -1234);
  EXPECT_NEAR(l.v("u16s"), 655.3, 1e-9);
  EXPECT_DOUBLE_EQ(l.v("i32"), -100000);
  EXPECT_DOUBLE_EQ(l.v("u32lo"), 3000000000.0);
  EXPECT_DOUBLE_EQ(l.v("level"), 7.0);
  EXPECT_EQ(l.v("coil_r"), 1);
  EXPECT_EQ(l.v("di"), 1);
  // A read beyond the device's registers: a Modbus exception, its tag bad, the others good.
  ASSERT_TRUE(l.Until([&] { return l.v("io.failed_polls") > 0; }, 5));
  EXPECT_EQ(l.q("beyond"), tags::Quality::kBad);
  EXPECT_EQ(l.q("level"), tags::Quality::kGood);
  EXPECT_EQ(l.v("io.connected"), 1) << "an exception is not a lost connection";

  // Writes: each with its registers.
  l.table.Write(*l.table.Find("w_f"), 4.75, l.t, "chart:test");     // 0x40980000
  l.table.Write(*l.table.Find("w_i16"), -1.5, l.t, "chart:test");   // -150 = 65386
  l.table.Write(*l.table.Find("w_coil"), 1, l.t, "chart:test");
  ASSERT_TRUE(l.Until([&] {
    const std::string w = ReadFile(log);
    return w.find("hr 10 16536 0") != std::string::npos && w.find("hr 12 65386") != std::string::npos &&
           w.find("co 1 1") != std::string::npos;
  }, 5)) << ReadFile(log);
  // A written point's tag is good once the device has confirmed it; a NaN read is bad.
  ASSERT_TRUE(l.Until([&] { return l.q("w_f") == tags::Quality::kGood; }, 2)) << "bad before any write, good after";
  EXPECT_EQ(l.q("nan_f"), tags::Quality::kBad);
  EXPECT_EQ(l.q("f_hi"), tags::Quality::kGood);
  // A read-write point: written, it keeps the written value (not the reading from before).
  EXPECT_EQ(l.v("rw"), 3);
  l.table.Write(*l.table.Find("rw"), 5, l.t, "chart:test");  // (as a chart writes: between Advance and Control)
  l.process->Control();
  bool flipped = false;
  ASSERT_TRUE(l.Until([&] {
    flipped |= l.v("rw") != 5;
    return ReadFile(log).find("hr 16 5") != std::string::npos;
  }, 5));
  l.Until([&] { flipped |= l.v("rw") != 5; return false; }, 0.3);
  EXPECT_FALSE(flipped) << "the tag went back to the old reading";
  EXPECT_EQ(l.q("rw"), tags::Quality::kGood);
  // Out of the point's bounds: not sent, the tag bad, reported.
  l.table.Write(*l.table.Find("w_f"), 11, l.t, "chart:test");
  l.Until([] { return false; }, 0.3);
  EXPECT_EQ(l.q("w_f"), tags::Quality::kBad);
  EXPECT_EQ(Count(ReadFile(log), "hr 10 "), 1) << ReadFile(log);

  // The device stops answering: timeouts, every read tag bad; back when it answers again.
  device.Pause();
  ASSERT_TRUE(l.Until([&] { return l.q("level") == tags::Quality::kBad; }, 5));
  EXPECT_EQ(l.q("f_hi"), tags::Quality::kBad);
  device.Resume();
  ASSERT_TRUE(l.Until([&] { return l.q("level") == tags::Quality::kGood; }, 10));

  // The device is killed; a write made while it is away arrives once it is back.
  device.Kill();
  ASSERT_TRUE(l.Until([&] { return l.v("io.connected") == 0; }, 5));
  EXPECT_EQ(l.q("f_hi"), tags::Quality::kBad);
  l.table.Write(*l.table.Find("w_f"), 2.5, l.t, "chart:test");  // 0x40200000
  l.Until([] { return false; }, 0.2);
  std::remove(log.c_str());
  device.Start();
  ASSERT_TRUE(l.Until([&] { return l.v("io.connected") == 1 && l.q("f_hi") == tags::Quality::kGood; }, 10));
  ASSERT_TRUE(l.Until([&] { return ReadFile(log).find("hr 10 16416 0") != std::string::npos; }, 5)) << ReadFile(log);
  l.Until([] { return false; }, 0.3);
  EXPECT_EQ(Count(ReadFile(log), "hr 10 "), 1) << "written once: " << ReadFile(log);
  EXPECT_DOUBLE_EQ(l.v("f_hi"), 12.5);
  bool lost = false, back = false, late = false, not_sent = false;
  for (const auto& r : l.reports) {
    lost |= r.find("Modbus device lost") != std::string::npos;
    back |= r.find("connected") != std::string::npos && r.find("lost") == std::string::npos;
    late |= r.find("w_f = 2.5 confirmed after the reconnect") != std::string::npos;
    not_sent |= r.find("write of w_f not sent: w_f: 11 is outside [0, 10]") != std::string::npos;
  }
  EXPECT_TRUE(lost && back && late && not_sent) << ::testing::PrintToString(l.reports);
  // The last scan's write is sent before the client stops.
  l.table.Write(*l.table.Find("w_i16"), 2, l.t, "chart:test");  // 200
  l.process->Control();
  l.client->Stop();
  EXPECT_TRUE(l.client->Unconfirmed().empty());
  EXPECT_NE(ReadFile(log).find("hr 12 200"), std::string::npos) << ReadFile(log);
}

}  // namespace
}  // namespace gradeflow::io

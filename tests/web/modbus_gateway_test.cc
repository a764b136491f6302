// The SCADA-facing Modbus TCP server of `gradeflow serve` (web/modbus_gateway.h) against the
// real host (quadruple tank at grade A, its loops and CVODES plant, running), read and written
// with libmodbus's client over loopback: the tags and run state a SCADA sees, writes through the
// host's checks (bounds, a chart's ownership), the audit entry of each write (a real store), and
// what the map must say before anything listens.

#include <modbus.h>

#include <cerrno>
#include <cstring>

#include "store/recorder.h"
#include "store/store.h"
#include "tests/web/web_test_util.h"
#include "web/modbus_gateway.h"

namespace gradeflow::web {
namespace {

using testing::HostFixture;

io::ModbusMap Map(const std::string& text, std::vector<std::string>* errors) {
  io::ModbusMap m;
  EXPECT_TRUE(io::ParseModbusMap(nlohmann::json::parse(text), io::MapRole::kServer, "scada.json", &m, errors))
      << (errors->empty() ? "" : errors->front());
  return m;
}

const char* kMap = R"({
  "acts_as": {"user": "scada", "role": "operator"},
  "points": [
    {"tag": "x1", "table": "input", "address": 0, "type": "float32"},
    {"tag": "gradeflow.run_state", "table": "input", "address": 10, "type": "uint16"},
    {"tag": "gradeflow.grade", "table": "input", "address": 11, "type": "uint16"},
    {"tag": "gradeflow.target_grade", "table": "input", "address": 12, "type": "uint16"},
    {"tag": "gradeflow.heartbeat", "table": "input", "address": 13, "type": "uint16"},
    {"tag": "LC1.sp", "table": "holding", "address": 0, "type": "float32", "access": "read-write"},
    {"tag": "LC1.mode", "table": "holding", "address": 4, "type": "uint16"}
  ]})";

class GatewayTest : public HostFixture {
 protected:
  void SetUp() override {
    HostFixture::SetUp();
    if (HasFatalFailure()) return;
    store::StoreOptions so;
    so.path = (dir_ / "records.db").string();
    so.key_file = (dir_ / "audit.key").string();
    so.synchronous_full = false;
    std::string error;
    store_ = store::Store::Open(so, &error);
    ASSERT_NE(store_, nullptr) << error;
    recorder_ = std::make_unique<store::Recorder>(store_.get());
  }
  void TearDown() override {
    if (ctx_) {
      modbus_close(ctx_);
      modbus_free(ctx_);
    }
    gateway_.reset();
    if (host_) host_->Stop();  // (before the records: a pending write's answer is recorded)
    recorder_.reset();
    store_.reset();
    HostFixture::TearDown();
  }

  std::unique_ptr<ModbusGateway> Start(const std::string& map, std::vector<std::string>* errors) {
    ModbusGateway::Options o;
    o.map = Map(map, errors);
    o.store = store_.get();
    o.recorder = recorder_.get();
    return ModbusGateway::Start(host_.get(), std::move(o), errors);
  }
  void Connect() {
    std::vector<std::string> errors;
    gateway_ = Start(kMap, &errors);
    ASSERT_NE(gateway_, nullptr) << (errors.empty() ? "" : errors.front());
    ctx_ = modbus_new_tcp("127.0.0.1", gateway_->port());
    ASSERT_NE(ctx_, nullptr);
    modbus_set_response_timeout(ctx_, 3, 0);
    ASSERT_EQ(modbus_connect(ctx_), 0) << modbus_strerror(errno);
  }
  double Float(int table_fc, int address) {
    std::uint16_t r[2] = {0, 0};
    const int rc = table_fc == 4 ? modbus_read_input_registers(ctx_, address, 2, r)
                                 : modbus_read_registers(ctx_, address, 2, r);
    EXPECT_EQ(rc, 2) << modbus_strerror(errno);
    return modbus_get_float_abcd(r);
  }
  int Input(int address) {
    std::uint16_t r = 0;
    EXPECT_EQ(modbus_read_input_registers(ctx_, address, 1, &r), 1) << modbus_strerror(errno);
    return r;
  }
  /// Writes LC1.sp (float32, high word first). @returns 0, or the errno of the exception.
  int WriteSp(float v) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, 4);
    const std::uint16_t r[2] = {static_cast<std::uint16_t>(bits >> 16), static_cast<std::uint16_t>(bits & 0xFFFF)};
    return modbus_write_registers(ctx_, 0, 2, r) == 2 ? 0 : errno;
  }
  double Tag(const std::string& name) { return host_->snapshot()->tags[*host_->FindTag(name)].value; }
  std::vector<store::AuditEntry> Audit() {
    EXPECT_TRUE(recorder_->Flush());
    store::AuditQuery q;
    q.action = "tag.write";
    std::string error;
    auto v = store_->Audit(q, &error);
    EXPECT_EQ(error, "");
    return v;
  }
  static int Number(const host::Host& h, const std::string& grade) {
    const auto& g = h.grade_views();
    for (std::size_t k = 0; k < g.size(); ++k)
      if (g[k].name == grade) return static_cast<int>(k + 1);
    return -1;
  }

  std::unique_ptr<store::Store> store_;
  std::unique_ptr<store::Recorder> recorder_;
  std::unique_ptr<ModbusGateway> gateway_;
  modbus_t* ctx_{nullptr};
};

TEST_F(GatewayTest, TheMapMustSayWhomWritesAreMadeAsAndWithARoleThatMayWrite) {
  std::vector<std::string> errors;
  const std::string points =
      R"("points": [{"tag": "LC1.sp", "table": "holding", "address": 0, "type": "float32", "access": "read-write"}])";
  EXPECT_EQ(Start("{" + points + "}", &errors), nullptr);
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors.back().find("scada.json: points[0] (LC1.sp) is writable: the map must name whom"), std::string::npos)
      << errors.back();
  errors.clear();
  EXPECT_EQ(Start(R"({"acts_as": {"user": "scada", "role": "viewer"}, )" + points + "}", &errors), nullptr);
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors.back().find("writing a tag needs the operator role"), std::string::npos) << errors.back();
  errors.clear();
  EXPECT_EQ(Start(R"({"acts_as": {"user": "scada", "role": "chief"}, )" + points + "}", &errors), nullptr);
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors.back().find("role \"chief\" is not one of"), std::string::npos) << errors.back();
  errors.clear();
  EXPECT_EQ(Start(R"({"acts_as": {"user": "scada", "role": "operator"}, "points": [
      {"tag": "x1", "table": "holding", "address": 0, "type": "float32", "access": "read-write"},
      {"tag": "nope", "table": "input", "address": 0}]})",
                  &errors),
            nullptr);
  ASSERT_EQ(errors.size(), 1u) << "one message, a line per problem";
  EXPECT_NE(errors[0].find("x1 is measured by the plant: it cannot be written over Modbus"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("\nscada.json: points[1] (nope): the plant has no tag nope"), std::string::npos) << errors[0];
  errors.clear();
  // Read-only maps need no acts_as.
  EXPECT_NE(Start(R"({"points": [{"tag": "x1", "table": "input", "address": 0, "type": "float32"}]})", &errors), nullptr)
      << (errors.empty() ? "" : errors.front());
}

TEST_F(GatewayTest, ASCADAReadsTheTagsAndTheRunState) {
  Connect();
  EXPECT_NEAR(Float(4, 0), 7.0, 0.05) << "x1 at grade A";
  EXPECT_NEAR(Float(3, 0), 7.0, 1e-6) << "LC1.sp";
  EXPECT_EQ(Input(10), 0) << "no run";
  EXPECT_EQ(Input(11), Number(*host_, "A"));
  EXPECT_EQ(Input(12), 0) << "no target grade";
  const int beat = Input(13);
  ASSERT_TRUE(WaitFor([&] { return Input(13) != beat; }, 5)) << "the heartbeat moves";
  // A read outside the map: an exception, not a stall.
  std::uint16_t r[4];
  EXPECT_EQ(modbus_read_input_registers(ctx_, 20, 4, r), -1);
  EXPECT_EQ(errno, EMBXILADD);
}

TEST_F(GatewayTest, AWriteGoesThroughTheHostsChecksAndIsAudited) {
  Connect();
  const int first = WriteSp(7.5f);
  ASSERT_EQ(first, 0) << modbus_strerror(first);
  EXPECT_EQ(Tag("LC1.sp"), 7.5) << "applied before it is answered";
  EXPECT_EQ(host_->snapshot()->tags[*host_->FindTag("LC1.sp")].writer, "scada");
  EXPECT_EQ(WriteSp(25.0f), EMBXILVAL) << "outside LC1.sp's [0, 20]";
  EXPECT_EQ(Tag("LC1.sp"), 7.5);
  std::uint16_t mode = 0;
  EXPECT_EQ(modbus_write_register(ctx_, 4, mode), -1) << "LC1.mode is read-only in the map";
  EXPECT_EQ(errno, EMBXILADD);
  EXPECT_EQ(Tag("LC1.mode"), 1);

  const auto audit = Audit();
  ASSERT_EQ(audit.size(), 2u) << "the write and the refusal (the unmapped write is refused before the host)";
  EXPECT_EQ(audit[0].user, "scada");
  EXPECT_EQ(audit[0].role, "operator");
  EXPECT_EQ(audit[0].client.rfind("modbus 127.0.0.1:", 0), 0u) << audit[0].client;
  EXPECT_EQ(audit[0].target, "LC1.sp");
  EXPECT_EQ(audit[0].result, "accepted");
  EXPECT_EQ(audit[0].old_value["LC1.sp"], 7.0);
  EXPECT_EQ(audit[0].new_value["LC1.sp"], 7.5);
  EXPECT_EQ(audit[1].result, "refused");
  EXPECT_EQ(audit[1].status, 400);
  EXPECT_NE(audit[1].message.find("25 is outside [0, 20]"), std::string::npos) << audit[1].message;
}

TEST_F(GatewayTest, ATagAChartOwnsIsRefusedAndTheRunStateShows) {
  Connect();
  host::Request start;
  start.op = host::Request::Op::kStartRun;
  start.chart = "quadtank-a-to-b";
  start.user = "op1";
  auto started = std::make_shared<std::promise<host::Reply>>();
  auto f = started->get_future();
  start.done = [started](host::Reply r) { started->set_value(std::move(r)); };
  ASSERT_TRUE(host_->Submit(std::move(start)));
  ASSERT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  const host::Reply rep = f.get();
  ASSERT_TRUE(rep.ok()) << rep.refusal.error;
  ASSERT_TRUE(WaitFor([&] { return !host_->snapshot()->tags[*host_->FindTag("LC1.sp")].owner.empty(); }, 20))
      << "the chart claims LC1.sp";
  EXPECT_TRUE(WaitFor([&] { return Input(10) == 2; }, 5)) << "running: " << Input(10);
  EXPECT_EQ(Input(12), Number(*host_, "B"));
  EXPECT_EQ(WriteSp(8.0f), EMBXILVAL);
  const auto audit = Audit();
  ASSERT_EQ(audit.size(), 1u);
  EXPECT_EQ(audit[0].result, "refused");
  EXPECT_EQ(audit[0].status, 409);
  EXPECT_NE(audit[0].message.find("is owned by chart:"), std::string::npos) << audit[0].message;
  EXPECT_NE(Tag("LC1.sp"), 8.0);
}

}  // namespace
}  // namespace gradeflow::web

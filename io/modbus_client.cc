#include "io/modbus_client.h"

#include <modbus.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "base/text.h"

namespace gradeflow::io {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

template <std::size_t N>
void CopyText(std::array<char, N>* to, const std::string& s) {
  const std::size_t n = std::min(s.size(), N - 1);
  std::memcpy(to->data(), s.data(), n);
  (*to)[n] = '\0';
}

/// A Modbus exception from the device (it answered, and said no), rather than a failure of
/// the connection or of the reply's framing.
bool IsDeviceException(int err) {
  return err > MODBUS_ENOBASE && err < MODBUS_ENOBASE + MODBUS_EXCEPTION_MAX;
}

std::string ErrorText(int err) { return modbus_strerror(err); }

}  // namespace

struct ModbusClient::Shared {
  mutable std::mutex mu;
  std::condition_variable cv;
  bool stop{false};
  std::vector<PointState> points;
  std::vector<Clock::time_point> read_at;  ///< the last good read of each point
  std::vector<std::array<std::uint16_t, 2>> pending;  ///< the registers of write_seq
  Status status;
  std::uint64_t seq{0};
  bool wake{false};
};

ModbusClient::ModbusClient(ModbusMap map) : map_(std::move(map)), s_(std::make_unique<Shared>()) {
  s_->points.resize(map_.points.size());
  s_->read_at.assign(map_.points.size(), Clock::time_point{});
  s_->pending.resize(map_.points.size());
}

ModbusClient::~ModbusClient() { Stop(); }

void ModbusClient::Start() {
  if (thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(s_->mu);
    s_->stop = false;
  }
  thread_ = std::thread([this] { Run(); });
}

void ModbusClient::Stop() {
  {
    std::lock_guard<std::mutex> lock(s_->mu);
    s_->stop = true;
  }
  s_->cv.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ModbusClient::Take(std::vector<PointState>* points, Status* status) const {
  const auto now = Clock::now();
  std::lock_guard<std::mutex> lock(s_->mu);
  points->resize(s_->points.size());
  for (std::size_t i = 0; i < s_->points.size(); ++i) {
    (*points)[i] = s_->points[i];
    (*points)[i].age = s_->read_at[i] == Clock::time_point{} ? 1e300 : Seconds(now - s_->read_at[i]);
  }
  *status = s_->status;
}

ModbusClient::Status ModbusClient::status() const {
  std::lock_guard<std::mutex> lock(s_->mu);
  return s_->status;
}

std::uint64_t ModbusClient::Write(int i, const std::array<std::uint16_t, 2>& regs) {
  std::uint64_t seq = 0;
  {
    std::lock_guard<std::mutex> lock(s_->mu);
    seq = ++s_->seq;
    s_->points[static_cast<std::size_t>(i)].write_seq = seq;
    s_->pending[static_cast<std::size_t>(i)] = regs;
    s_->wake = true;
  }
  s_->cv.notify_all();
  return seq;
}

void ModbusClient::Run() {
  const Device& dev = map_.device;
  const std::string port_text = std::to_string(dev.port);
  // (_pi: the host may be a name, resolved by getaddrinfo at each connect.)
  modbus_t* ctx = modbus_new_tcp_pi(dev.host.c_str(), port_text.c_str());
  if (!ctx) {
    std::lock_guard<std::mutex> lock(s_->mu);
    CopyText(&s_->status.last_error, "cannot make a Modbus TCP context for " + dev.host + ":" + port_text);
    s_->status.gave_up = true;
    return;
  }
  modbus_set_slave(ctx, dev.unit);
  const auto timeout_us = static_cast<std::uint32_t>(std::lround(dev.timeout * 1e6));
  modbus_set_response_timeout(ctx, timeout_us / 1000000, timeout_us % 1000000);
  const std::string where = dev.host + ":" + port_text;

  bool connected = false;
  double backoff = dev.reconnect_min;
  bool backoff_due = false;  ///< the last connection failed before any request succeeded on it
  std::vector<Clock::time_point> due(map_.groups.size(), Clock::now());
  std::vector<std::uint16_t> regs(125);
  std::vector<std::uint8_t> bits(2000);
  std::vector<int> link_failures(map_.points.size(), 0);  ///< of each point's pending write
  bool lost_on_write = false;  ///< the last connection was lost on a write: poll first after the reconnect
  // What the thread works on, outside the lock.
  struct Job {
    int point;
    std::uint64_t seq;
    std::array<std::uint16_t, 2> regs;
  };
  std::vector<Job> jobs;
  jobs.reserve(map_.points.size());

  // Marks the read points (all, or one request's) bad, with the reason.
  auto fail_reads = [&](const std::vector<int>* only, const std::string& why) {
    std::lock_guard<std::mutex> lock(s_->mu);
    if (only) {
      for (int i : *only) s_->points[static_cast<std::size_t>(i)].quality = tags::Quality::kBad;
    } else {
      for (std::size_t i = 0; i < map_.points.size(); ++i)
        if (Reads(map_.points[i].access)) s_->points[i].quality = tags::Quality::kBad;
    }
    ++s_->status.failed_polls;
    CopyText(&s_->status.last_error, why);
  };
  auto disconnect = [&](const std::string& why) {
    modbus_close(ctx);
    connected = false;
    fail_reads(nullptr, why);
    std::lock_guard<std::mutex> lock(s_->mu);
    s_->status.connected = false;
  };
  auto succeeded = [&] {  // a request went through: the link is good
    backoff = dev.reconnect_min;
    if (backoff_due) {
      // Connected is what answers: a device that accepts connections but answers nothing (a
      // hung PLC whose network stack still works) is not connected.
      backoff_due = false;
      std::lock_guard<std::mutex> lock(s_->mu);
      s_->status.connected = true;
      ++s_->status.connects;
      s_->status.last_error[0] = '\0';
    }
  };
  auto stopping = [&] {
    std::lock_guard<std::mutex> lock(s_->mu);
    return s_->stop;
  };
  // The queued writes, sent. @returns false when the connection was lost.
  auto send_writes = [&] {
    jobs.clear();
    {
      std::lock_guard<std::mutex> lock(s_->mu);
      s_->wake = false;
      for (std::size_t i = 0; i < map_.points.size(); ++i) {
        const PointState& p = s_->points[i];
        if (p.write_seq > p.written_seq) jobs.push_back({static_cast<int>(i), p.write_seq, s_->pending[i]});
      }
    }
    for (const Job& job : jobs) {
      const Point& p = map_.points[static_cast<std::size_t>(job.point)];
      int rc = 0;
      if (p.table == Table::kCoil)
        rc = modbus_write_bit(ctx, p.address, job.regs[0] != 0 ? 1 : 0);
      else if (Width(p.encoding) == 1)
        rc = modbus_write_register(ctx, p.address, job.regs[0]);
      else
        rc = modbus_write_registers(ctx, p.address, 2, job.regs.data());
      const int err = rc == -1 ? errno : 0;
      // Acknowledge (05): accepted, to be carried out. Busy (06) and the gateway's path or
      // target (0A, 0B): try again later, the connection is fine.
      if (err == EMBXSBUSY || err == EMBXGPATH || err == EMBXGTAR) {
        succeeded();
        continue;
      }
      if (rc == -1 && !IsDeviceException(err)) {
        const std::string why = "writing " + p.tag + " (" + TableName(p.table) + " " + std::to_string(p.address) +
                                "): " + ErrorText(err);
        auto& n = link_failures[static_cast<std::size_t>(job.point)];
        // Counted only when the device answered on this connection before (a poll went
        // through): a device that answers nothing (stopped, a cable pulled) loses no write.
        if (!backoff_due) ++n;
        lost_on_write = true;
        if (n >= 3) {
          // A write that breaks the connection every time it is sent to a device that answers
          // otherwise: given up, so that the polls go on (reported as a refusal).
          n = 0;
          std::lock_guard<std::mutex> lock(s_->mu);
          PointState& ps = s_->points[static_cast<std::size_t>(job.point)];
          ps.written_seq = std::max(ps.written_seq, job.seq);
          ps.refused_seq = job.seq;
          CopyText(&ps.refusal, "given up after 3 attempts, each losing the connection: " + ErrorText(err));
          ++s_->status.refused_writes;
        }
        disconnect(why);
        return false;  // (kept: written after the reconnect)
      }
      succeeded();
      link_failures[static_cast<std::size_t>(job.point)] = 0;
      std::lock_guard<std::mutex> lock(s_->mu);
      PointState& ps = s_->points[static_cast<std::size_t>(job.point)];
      ps.written_seq = std::max(ps.written_seq, job.seq);
      if (rc == -1 && err != EMBXACK) {
        ps.refused_seq = job.seq;
        CopyText(&ps.refusal, std::string("the device refused the write: ") + ErrorText(err));
        ++s_->status.refused_writes;
        continue;
      }
      ++s_->status.writes;
      if (job.seq == ps.write_seq) {
        // The tag keeps what was written until a poll says otherwise (not the reading from
        // before the write).
        ps.value = IsBitTable(p.table) ? DecodeBit(static_cast<std::uint8_t>(job.regs[0])) : DecodeRegisters(p, job.regs.data());
      }
    }
    return true;
  };

  while (!stopping()) {
    if (!connected) {
      if (backoff_due) {
        // The last connection was lost before anything went through on it (a device that
        // accepts and drops at once): wait before the next attempt too.
        std::unique_lock<std::mutex> lock(s_->mu);
        s_->cv.wait_for(lock, std::chrono::duration<double>(backoff), [&] { return s_->stop; });
        backoff = std::min(2 * backoff, dev.reconnect_max);
        if (s_->stop) break;
      }
      if (modbus_connect(ctx) == -1) {
        fail_reads(nullptr, "cannot connect to " + where + ": " + ErrorText(errno));
        std::unique_lock<std::mutex> lock(s_->mu);
        s_->cv.wait_for(lock, std::chrono::duration<double>(backoff), [&] { return s_->stop; });
        backoff = std::min(2 * backoff, dev.reconnect_max);
        backoff_due = false;
        continue;
      }
      connected = true;
      backoff_due = true;  // (until a request succeeds: then the status says connected)
      std::fill(due.begin(), due.end(), Clock::now());
    }

    // Writes first: what an operator or a chart changed goes out before the next poll. After a
    // connection lost on a write, the polls go first: whether the device answers at all tells
    // a device that is away from a write that breaks the connection.
    const bool poll_first = lost_on_write && backoff_due;
    if (!poll_first && !send_writes()) continue;

    // Polls of the groups that are due.
    const auto now = Clock::now();
    for (std::size_t g = 0; g < map_.groups.size() && connected; ++g) {
      if (now < due[g]) continue;
      const Group& group = map_.groups[g];
      due[g] += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(group.period));
      if (due[g] < now) due[g] = now;  // (late: no burst of catch-up polls)
      for (const ReadBlock& b : group.reads) {
        int rc = 0;
        switch (b.table) {
          case Table::kCoil: rc = modbus_read_bits(ctx, b.address, b.count, bits.data()); break;
          case Table::kDiscreteInput: rc = modbus_read_input_bits(ctx, b.address, b.count, bits.data()); break;
          case Table::kHoldingRegister: rc = modbus_read_registers(ctx, b.address, b.count, regs.data()); break;
          case Table::kInputRegister: rc = modbus_read_input_registers(ctx, b.address, b.count, regs.data()); break;
        }
        if (rc == -1) {
          const int err = errno;
          const std::string why = std::string("reading ") + TableName(b.table) + " " + std::to_string(b.address) + "–" +
                                  std::to_string(b.address + b.count - 1) + " from " + where + ": " + ErrorText(err);
          if (IsDeviceException(err)) {
            succeeded();
            fail_reads(&b.points, why);
            continue;
          }
          disconnect(why);
          break;
        }
        succeeded();
        const auto at = Clock::now();
        std::lock_guard<std::mutex> lock(s_->mu);
        ++s_->status.polls;
        for (int i : b.points) {
          const Point& p = map_.points[static_cast<std::size_t>(i)];
          PointState& ps = s_->points[static_cast<std::size_t>(i)];
          if (ps.write_seq > ps.written_seq) continue;  // a write on its way: its value, not the old one
          const int off = p.address - b.address;
          ps.value = IsBitTable(p.table) ? DecodeBit(bits[static_cast<std::size_t>(off)])
                                         : DecodeRegisters(p, regs.data() + off);
          // (A register that is not a number, a NaN float, is no reading.)
          ps.quality = std::isfinite(ps.value) ? tags::Quality::kGood : tags::Quality::kBad;
          s_->read_at[static_cast<std::size_t>(i)] = at;
        }
      }
    }
    if (!connected) continue;
    if (poll_first) {
      lost_on_write = false;
      if (!send_writes()) continue;
    }

    // Until the next group is due, or a write is queued.
    auto next = *std::min_element(due.begin(), due.end());
    std::unique_lock<std::mutex> lock(s_->mu);
    s_->cv.wait_until(lock, next, [&] { return s_->stop || s_->wake; });
  }
  // What was queued last (the last scan's writes) goes out before the thread ends, if the
  // device is there; what is left is ModbusClient::Unconfirmed()'s.
  if (connected) send_writes();
  modbus_close(ctx);
  modbus_free(ctx);
  std::lock_guard<std::mutex> lock(s_->mu);
  s_->status.connected = false;
}

std::vector<std::string> ModbusClient::Unconfirmed() const {
  std::vector<std::string> out;
  std::lock_guard<std::mutex> lock(s_->mu);
  for (std::size_t i = 0; i < s_->points.size(); ++i)
    if (s_->points[i].write_seq > s_->points[i].written_seq) out.push_back(map_.points[i].tag);
  return out;
}

// ---- The process -------------------------------------------------------------------------------

void DeclareStatusTags(tags::TagTable* table) {
  const std::size_t c = table->Declare({"io.connected", ValueType::kBool, "", "the Modbus device is connected", {}, {}, 0});
  table->SetReadOnly(c, "is the state of the device connection");
  const std::size_t f = table->Declare({"io.failed_polls", ValueType::kInt, "", "Modbus requests that failed", {}, {}, 0});
  table->SetReadOnly(f, "is counted by the Modbus client");
  const std::size_t r = table->Declare({"io.refused_writes", ValueType::kInt, "", "writes the device refused", {}, {}, 0});
  table->SetReadOnly(r, "is counted by the Modbus client");
}

namespace {
/// The same value (NaN is NaN): a change is what there is to write.
bool Same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
/// The same on the device: the same registers (or bit) in the point's encoding. A chart's
/// 3.0246848 and the float32 the device gives back for it are one value, not a change.
bool SameOnDevice(const Point& p, double a, double b) {
  if (Same(a, b)) return true;
  std::string why;
  if (IsBitTable(p.table)) {
    std::uint8_t x = 0, y = 0;
    return EncodeBit(p, a, &x, &why) && EncodeBit(p, b, &y, &why) && x == y;
  }
  std::uint16_t x[2] = {0, 0}, y[2] = {0, 0};
  return EncodeRegisters(p, a, x, &why) && EncodeRegisters(p, b, y, &why) && x[0] == y[0] && x[1] == y[1];
}
}  // namespace

FieldProcess::FieldProcess(ModbusClient* client, tags::TagTable* table,
                           std::function<void(double, const std::string&)> report)
    : client_(client), table_(table), report_(std::move(report)) {
  const auto& pts = client_->map().points;
  tag_.resize(pts.size());
  sent_.resize(pts.size());
  reported_refusal_.assign(pts.size(), 0);
  pending_since_down_.assign(pts.size(), 0);
  confirmed_.assign(pts.size(), 0);
  initial_.assign(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto t = table_->Find(pts[i].tag);
    if (!t) throw std::invalid_argument("FieldProcess: the table has no tag " + pts[i].tag + " of the map");
    tag_[i] = *t;
    // A written point's tag that someone has written already (`run --set`) is sent at the first
    // scan; one nobody wrote is not (the device keeps what it has).
    sent_[i] = table_->value(*t);
    initial_[i] = Writes(pts[i].access) && !table_->owner(*t).empty();
  }
  const auto c = table_->Find("io.connected"), f = table_->Find("io.failed_polls"), r = table_->Find("io.refused_writes");
  have_status_tags_ = c && f && r;
  if (have_status_tags_) connected_tag_ = *c, failed_tag_ = *f, refused_tag_ = *r;
  points_.reserve(pts.size());
  const auto& dev = client_->map().device;
  where_ = dev.host + ":" + std::to_string(dev.port);
}

bool FieldProcess::Advance(double t, const char** /*message*/) {
  now_ = t;
  client_->Take(&points_, &status_);
  const auto& pts = client_->map().points;
  const auto& groups = client_->map().groups;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Point& p = pts[i];
    const ModbusClient::PointState& s = points_[i];
    if (s.refused_seq > reported_refusal_[i]) {
      reported_refusal_[i] = s.refused_seq;
      table_->SetQuality(tag_[i], tags::Quality::kBad);
      if (report_) report_(t, "write of " + p.tag + " refused: " + s.refusal.data());
    }
    if (pending_since_down_[i] != 0 && s.written_seq >= pending_since_down_[i]) {
      if (report_ && s.refused_seq < pending_since_down_[i])
        report_(t, "write of " + p.tag + " = " + FormatSignificant(sent_[i], 10) + " confirmed after the reconnect");
      pending_since_down_[i] = 0;
    }
    if (!Reads(p.access)) {
      // A written point's tag is good once the device has confirmed what it holds.
      if (s.written_seq > confirmed_[i] && s.written_seq == s.write_seq && s.refused_seq < s.written_seq) {
        confirmed_[i] = s.written_seq;
        table_->SetQuality(tag_[i], tags::Quality::kGood);
      }
      continue;
    }
    tags::Quality q = s.quality;
    const double period = groups[static_cast<std::size_t>(p.group)].period;
    if (q == tags::Quality::kGood && s.age > 3 * period + client_->map().device.timeout) q = tags::Quality::kStale;
    if (s.write_seq > s.written_seq || initial_[i]) {
      // Our write is on its way (or is the first, sent at this scan's end): the tag keeps the value written; only a lost device shows.
      if (!status_.connected) table_->SetQuality(tag_[i], tags::Quality::kBad);
      continue;
    }
    if (q != tags::Quality::kBad) {
      // (A written point's read-back that is what was written, as the device encodes it, keeps
      // the writer's exact value.)
      const double have = table_->value(tag_[i]);
      const bool same = Writes(p.access) ? SameOnDevice(p, have, s.value) : Same(have, s.value);
      if (first_ || !same || table_->quality(tag_[i]) != tags::Quality::kGood)
        table_->Write(tag_[i], same && !first_ ? have : s.value, t, "io");
      sent_[i] = table_->value(tag_[i]);  // (a read-back is not a change to write)
    }
    table_->SetQuality(tag_[i], q);
  }
  if (report_) {
    const std::string& where = where_;
    if (status_.connected && !last_status_.connected) {
      if (!first_ || status_.connects > 0) report_(t, "Modbus device " + where + " connected");
      reported_failure_ = false;
    } else if (!status_.connected && last_status_.connected && !first_) {
      report_(t, std::string("Modbus device lost: ") + status_.last_error.data());
      reported_failure_ = true;
    } else if (!status_.connected && !reported_failure_ && status_.last_error[0] != '\0') {
      // (the first failure before any connection: once, not at every attempt)
      report_(t, std::string("Modbus device ") + where + " not reachable: " + status_.last_error.data());
      reported_failure_ = true;
    }
  }
  if (have_status_tags_) {
    table_->Write(connected_tag_, status_.connected ? 1 : 0, t, "io");
    table_->Write(failed_tag_, static_cast<double>(status_.failed_polls), t, "io");
    table_->Write(refused_tag_, static_cast<double>(status_.refused_writes), t, "io");
  }
  last_status_ = status_;
  first_ = false;
  return true;
}

void FieldProcess::Control() {
  const auto& pts = client_->map().points;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Point& p = pts[i];
    if (!Writes(p.access)) continue;
    const double v = table_->value(tag_[i]);
    if (SameOnDevice(p, v, sent_[i]) && !initial_[i]) continue;
    initial_[i] = 0;
    sent_[i] = v;
    std::array<std::uint16_t, 2> regs{};
    std::string why;
    bool ok = false;
    if (IsBitTable(p.table)) {
      std::uint8_t bit = 0;
      ok = EncodeBit(p, v, &bit, &why);
      regs[0] = bit;
    } else {
      ok = EncodeRegisters(p, v, regs.data(), &why);
    }
    if (!ok) {
      table_->SetQuality(tag_[i], tags::Quality::kBad);
      if (report_) report_(now_, "write of " + p.tag + " not sent: " + why);
      continue;
    }
    const std::uint64_t seq = client_->Write(static_cast<int>(i), regs);
    if (!status_.connected) pending_since_down_[i] = seq;
  }
}

}  // namespace gradeflow::io

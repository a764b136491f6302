#include "io/modbus_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <modbus.h>
#include <netinet/in.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <map>

#include "base/text.h"

namespace gradeflow::io {

namespace {

constexpr std::size_t kMaxConnections = 32;

int Table4(Table t) { return static_cast<int>(t); }

}  // namespace

struct ModbusServer::Impl {
  /// A connection and what it has sent of a request so far. Requests are framed here (by the
  /// MBAP header's length) rather than by modbus_receive, whose byte timeout starts again with
  /// every byte: a client sending one byte at a time would hold the server for seconds.
  struct Client {
    int fd{-1};
    std::string peer;  ///< "address:port"
    std::vector<std::uint8_t> buf;
    std::chrono::steady_clock::time_point since{};  ///< when the first byte of buf arrived
  };
  modbus_t* ctx{nullptr};
  modbus_mapping_t* mapping{nullptr};
  int listen_fd{-1};
  std::vector<Client> clients;
  int start[4]{0, 0, 0, 0}, count[4]{0, 0, 0, 0};
  /// (table, address) → point and the register's index within it.
  std::map<std::pair<int, int>, std::pair<int, int>> owner;

  ~Impl() {
    for (const Client& c : clients) ::close(c.fd);
    if (listen_fd >= 0) ::close(listen_fd);
    if (mapping) modbus_mapping_free(mapping);
    if (ctx) modbus_free(ctx);
  }
};

std::unique_ptr<ModbusServer> ModbusServer::Listen(const std::string& address, int port, ModbusMap map,
                                                   tags::TagTable* table, std::string writer, std::string* error) {
  std::vector<std::string> problems;
  if (!CheckAgainstTable(map, *table, &problems)) {
    *error = problems.front();
    for (std::size_t i = 1; i < problems.size(); ++i) *error += "\n" + problems[i];
    return nullptr;
  }
  std::unique_ptr<ModbusServer> s(new ModbusServer);
  s->impl_ = std::make_unique<Impl>();
  Impl& im = *s->impl_;
  s->map_ = std::move(map);
  s->table_ = table;
  s->writer_ = std::move(writer);
  int lo[4] = {INT_MAX, INT_MAX, INT_MAX, INT_MAX}, hi[4] = {-1, -1, -1, -1};
  for (std::size_t i = 0; i < s->map_.points.size(); ++i) {
    const Point& p = s->map_.points[i];
    s->tag_.push_back(*table->Find(p.tag));
    const int t = Table4(p.table);
    lo[t] = std::min(lo[t], p.address);
    hi[t] = std::max(hi[t], p.address + Width(p.encoding) - 1);
    for (int k = 0; k < Width(p.encoding); ++k) im.owner[{t, p.address + k}] = {static_cast<int>(i), k};
  }
  for (int t = 0; t < 4; ++t) {
    im.start[t] = hi[t] < 0 ? 0 : lo[t];
    im.count[t] = hi[t] < 0 ? 0 : hi[t] - lo[t] + 1;
  }
  // (An address outside a table's range is answered with "illegal data address" by libmodbus.)
  im.mapping = modbus_mapping_new_start_address(
      static_cast<unsigned>(im.start[Table4(Table::kCoil)]), static_cast<unsigned>(im.count[Table4(Table::kCoil)]),
      static_cast<unsigned>(im.start[Table4(Table::kDiscreteInput)]), static_cast<unsigned>(im.count[Table4(Table::kDiscreteInput)]),
      static_cast<unsigned>(im.start[Table4(Table::kHoldingRegister)]), static_cast<unsigned>(im.count[Table4(Table::kHoldingRegister)]),
      static_cast<unsigned>(im.start[Table4(Table::kInputRegister)]), static_cast<unsigned>(im.count[Table4(Table::kInputRegister)]));
  if (!im.mapping) {
    *error = std::string("cannot make the register image: ") + modbus_strerror(errno);
    return nullptr;
  }
  im.ctx = modbus_new_tcp(address.c_str(), port);
  if (!im.ctx) {
    *error = "cannot listen on " + address + ":" + std::to_string(port) + ": " + modbus_strerror(errno);
    return nullptr;
  }
  // (Requests are framed by Serve itself, not by modbus_receive: no receive timeouts apply.)
  modbus_set_response_timeout(im.ctx, 0, 50000);
  im.listen_fd = modbus_tcp_listen(im.ctx, 256);
  if (im.listen_fd < 0) {
    *error = "cannot listen on " + address + ":" + std::to_string(port) + ": " + modbus_strerror(errno);
    return nullptr;
  }
  ::fcntl(im.listen_fd, F_SETFL, ::fcntl(im.listen_fd, F_GETFL) | O_NONBLOCK);
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  if (::getsockname(im.listen_fd, reinterpret_cast<sockaddr*>(&sa), &len) == 0) s->port_ = ntohs(sa.sin_port);
  s->Publish();
  return s;
}

ModbusServer::~ModbusServer() = default;

void ModbusServer::Publish() {
  Impl& im = *impl_;
  for (std::size_t i = 0; i < map_.points.size(); ++i) {
    const Point& p = map_.points[i];
    const double v = table_->value(tag_[i]);
    const int t = Table4(p.table);
    const int off = p.address - im.start[t];
    if (IsBitTable(p.table)) {
      std::uint8_t* bits = p.table == Table::kCoil ? im.mapping->tab_bits : im.mapping->tab_input_bits;
      bits[off] = v != 0 ? 1 : 0;
      continue;
    }
    std::uint16_t* regs = p.table == Table::kHoldingRegister ? im.mapping->tab_registers : im.mapping->tab_input_registers;
    std::uint16_t r[2] = {0, 0};
    EncodeSaturated(p, v, r);  // (what the plant has, as a PLC shows it: the point's bounds are for writes)
    for (int k = 0; k < Width(p.encoding); ++k) regs[off + k] = r[k];
  }
}

bool ModbusServer::HandleWrite(const std::uint8_t* req, int length, double now, const std::string& peer,
                               int* exception) {
  Impl& im = *impl_;
  const int h = modbus_get_header_length(im.ctx);
  const int fc = req[h];
  auto u16 = [&](int at) { return static_cast<int>((req[at] << 8) | req[at + 1]); };
  if (length < h + 5) {
    *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    return false;
  }
  const int address = u16(h + 1);
  Table table = Table::kHoldingRegister;
  int count = 1;
  std::vector<std::uint16_t> values;  // registers, or bits as 0/1
  switch (fc) {
    case MODBUS_FC_WRITE_SINGLE_COIL: {
      table = Table::kCoil;
      const int v = u16(h + 3);
      if (v != 0xFF00 && v != 0x0000) {
        *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
        return false;
      }
      values.push_back(v == 0xFF00 ? 1 : 0);
      break;
    }
    case MODBUS_FC_WRITE_SINGLE_REGISTER:
      values.push_back(static_cast<std::uint16_t>(u16(h + 3)));
      break;
    case MODBUS_FC_WRITE_MULTIPLE_COILS: {
      table = Table::kCoil;
      count = u16(h + 3);
      const int bytes = length >= h + 6 ? req[h + 5] : -1;
      if (count < 1 || count > MODBUS_MAX_WRITE_BITS || bytes != (count + 7) / 8 || length < h + 6 + bytes) {
        *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
        return false;
      }
      for (int k = 0; k < count; ++k) values.push_back((req[h + 6 + k / 8] >> (k % 8)) & 1);
      break;
    }
    case MODBUS_FC_WRITE_MULTIPLE_REGISTERS: {
      count = u16(h + 3);
      const int bytes = length >= h + 6 ? req[h + 5] : -1;
      if (count < 1 || count > MODBUS_MAX_WRITE_REGISTERS || bytes != 2 * count || length < h + 6 + bytes) {
        *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
        return false;
      }
      for (int k = 0; k < count; ++k) values.push_back(static_cast<std::uint16_t>(u16(h + 6 + 2 * k)));
      break;
    }
    default:
      *exception = MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
      return false;
  }
  // Every register belongs to a writable point, and each point is written whole.
  std::map<int, std::array<std::uint16_t, 2>> points;  // point → its registers
  std::map<int, int> seen;
  for (int k = 0; k < count; ++k) {
    const auto it = im.owner.find({Table4(table), address + k});
    if (it == im.owner.end() || !Writes(map_.points[static_cast<std::size_t>(it->second.first)].access)) {
      *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
      if (on_refusal_)
        on_refusal_(std::string(TableName(table)) + " " + std::to_string(address + k) +
                    (it == im.owner.end() ? " is not mapped" : " (" + map_.points[static_cast<std::size_t>(it->second.first)].tag + ") is read-only"));
      return false;
    }
    points[it->second.first][static_cast<std::size_t>(it->second.second)] = values[static_cast<std::size_t>(k)];
    ++seen[it->second.first];
  }
  for (const auto& [i, n] : seen) {
    const Point& p = map_.points[static_cast<std::size_t>(i)];
    if (n != Width(p.encoding)) {
      *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
      if (on_refusal_) on_refusal_(p.tag + " is " + EncodingName(p.encoding) + ": both of its registers are written together");
      return false;
    }
  }
  // Every value through the checks first; then all of them.
  std::vector<std::pair<int, double>> apply;
  for (const auto& [i, r] : points) {
    const Point& p = map_.points[static_cast<std::size_t>(i)];
    const double v = IsBitTable(p.table) ? DecodeBit(static_cast<std::uint8_t>(r[0])) : DecodeRegisters(p, r.data());
    std::string why;
    std::uint16_t check[2];
    if (!IsBitTable(p.table) && !EncodeRegisters(p, v, check, &why)) {
      *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      if (on_refusal_) on_refusal_(why);
      return false;
    }
    const std::size_t ti = tag_[static_cast<std::size_t>(i)];
    const auto& info = table_->info(ti);
    if (write_through_) {
      // (The caller checks bounds, locks and owners itself, and records its refusals.)
      apply.emplace_back(i, v);
      continue;
    }
    if (!std::isfinite(v) || (info.min && v < *info.min) || (info.max && v > *info.max)) {
      *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      if (on_refusal_) on_refusal_(p.tag + ": " + FormatSignificant(v, 10) + " is outside the tag's bounds");
      return false;
    }
    if (!table_->Writable(ti, writer_) || (!table_->claimant(ti).empty() && table_->claimant(ti) != writer_)) {
      *exception = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      if (on_refusal_)
        on_refusal_(p.tag + " is " + (!table_->claimant(ti).empty() ? "owned by " + table_->claimant(ti)
                                                                     : "locked: " + table_->lock_reason(ti)));
      return false;
    }
    apply.emplace_back(i, v);
  }
  if (write_through_) {
    std::vector<std::pair<std::string, double>> writes;
    for (const auto& [i, v] : apply) writes.emplace_back(map_.points[static_cast<std::size_t>(i)].tag, v);
    std::string why;
    const int code = write_through_(writes, peer, &why);
    if (code != 0) {
      *exception = code;
      if (on_refusal_) on_refusal_(why);
      return false;
    }
    return true;
  }
  for (const auto& [i, v] : apply) {
    std::string msg;
    if (table_->CheckedWrite(map_.points[static_cast<std::size_t>(i)].tag, v, now, writer_, false, &msg) !=
        tags::TagTable::WriteStatus::kOk) {
      // (Checked above; a refusal here is a change between the check and the write: none in
      // one thread.)
      *exception = MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE;
      if (on_refusal_) on_refusal_(msg);
      return false;
    }
  }
  return true;
}

namespace {

/// The length a request of function `fc` must have (the MBAP header's length field: unit id
/// and PDU), given its first bytes; 0 when any length will do (a function not offered: it is
/// answered "illegal function" whatever follows), -1 when it cannot be known yet.
int RequiredMbapLength(const std::uint8_t* f, std::size_t n) {
  if (n < 8) return -1;
  switch (f[7]) {
    case MODBUS_FC_READ_COILS:
    case MODBUS_FC_READ_DISCRETE_INPUTS:
    case MODBUS_FC_READ_HOLDING_REGISTERS:
    case MODBUS_FC_READ_INPUT_REGISTERS:
    case MODBUS_FC_WRITE_SINGLE_COIL:
    case MODBUS_FC_WRITE_SINGLE_REGISTER: return 6;
    case MODBUS_FC_WRITE_MULTIPLE_COILS:
    case MODBUS_FC_WRITE_MULTIPLE_REGISTERS: return n < 13 ? -1 : 7 + f[12];
    default: return 0;
  }
}

constexpr auto kRequestTime = std::chrono::seconds(2);  ///< a request must arrive whole within this

}  // namespace

void ModbusServer::Serve(std::chrono::steady_clock::time_point deadline, double now) {
  Impl& im = *impl_;
  for (bool first = true;; first = false) {
    const auto t = std::chrono::steady_clock::now();
    if (!first && t >= deadline) return;  // (busy clients do not keep it past its deadline)
    fd_set rd;
    FD_ZERO(&rd);
    FD_SET(im.listen_fd, &rd);
    int maxfd = im.listen_fd;
    for (const auto& c : im.clients) {
      FD_SET(c.fd, &rd);
      maxfd = std::max(maxfd, c.fd);
    }
    const auto us = std::max<long long>(0, std::chrono::duration_cast<std::chrono::microseconds>(deadline - t).count());
    timeval tv{static_cast<time_t>(us / 1000000), static_cast<suseconds_t>(us % 1000000)};
    const int n = ::select(maxfd + 1, &rd, nullptr, nullptr, &tv);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return;  // (an error of select: try again next time)
    if (FD_ISSET(im.listen_fd, &rd)) {
      // Every connection waiting, so that the backlog never fills (a client's SYN would then
      // wait for its retransmission, a second later). Not modbus_tcp_accept: on a failed accept
      // it closes the listening socket. Non-blocking, so that a client that does not read its
      // answers cannot block the server in a send (the connection is closed instead).
      for (;;) {
        const int fd = ::accept4(im.listen_fd, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
        if (fd < 0) break;  // (EAGAIN: none left; anything else: try again at the next select)
        if (im.clients.size() >= kMaxConnections || fd >= FD_SETSIZE) {
          ::close(fd);
          ++stats_.dropped;
        } else {
          sockaddr_in peer{};
          socklen_t plen = sizeof peer;
          std::string who = "?";
          if (::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &plen) == 0 && peer.sin_family == AF_INET) {
            char text[INET_ADDRSTRLEN] = {0};
            ::inet_ntop(AF_INET, &peer.sin_addr, text, sizeof text);
            who = std::string(text) + ":" + std::to_string(ntohs(peer.sin_port));
          }
          im.clients.push_back({fd, std::move(who), {}, {}});
          ++stats_.connections;
        }
      }
    }
    for (std::size_t c = 0; c < im.clients.size();) {
      Impl::Client& cl = im.clients[c];
      bool close = false;
      if (FD_ISSET(cl.fd, &rd)) {
        std::uint8_t chunk[MODBUS_TCP_MAX_ADU_LENGTH];
        const ssize_t got = ::recv(cl.fd, chunk, sizeof chunk, 0);
        if (got <= 0) {
          close = got == 0 || (errno != EAGAIN && errno != EINTR);
        } else {
          if (cl.buf.empty()) cl.since = std::chrono::steady_clock::now();
          cl.buf.insert(cl.buf.end(), chunk, chunk + got);
        }
      }
      // Every whole request in the buffer.
      while (!close && cl.buf.size() >= 7) {
        const std::uint8_t* f = cl.buf.data();
        const int mbap = (f[4] << 8) | f[5];
        if (f[2] != 0 || f[3] != 0 || mbap < 2 || mbap > MODBUS_TCP_MAX_ADU_LENGTH - 6) {
          close = true;  // not Modbus TCP (protocol id 0, a length that fits an ADU)
          break;
        }
        const std::size_t whole = 6 + static_cast<std::size_t>(mbap);
        if (cl.buf.size() < whole) break;
        const int want = RequiredMbapLength(f, cl.buf.size());
        if (want > 0 && want != mbap) {
          close = true;  // a length that does not fit its function: it does not parse
          break;
        }
        modbus_set_socket(im.ctx, cl.fd);
        if (!Answer(cl.buf.data(), static_cast<int>(whole), now, cl.peer)) {
          close = true;  // (the answer could not be sent: a client that does not read them)
          break;
        }
        cl.buf.erase(cl.buf.begin(), cl.buf.begin() + static_cast<std::ptrdiff_t>(whole));
        if (!cl.buf.empty()) cl.since = std::chrono::steady_clock::now();
      }
      if (!close && !cl.buf.empty() && std::chrono::steady_clock::now() - cl.since > kRequestTime) close = true;
      if (close) {
        ::close(cl.fd);
        im.clients.erase(im.clients.begin() + static_cast<std::ptrdiff_t>(c));
        continue;
      }
      ++c;
    }
  }
}

bool ModbusServer::Answer(const std::uint8_t* query, int rc, double now, const std::string& peer) {
  Impl& im = *impl_;
  ++stats_.requests;
  const int h = modbus_get_header_length(im.ctx);
  const int fc = query[h];
  int sent = 0;
  switch (fc) {
    case MODBUS_FC_READ_COILS:
    case MODBUS_FC_READ_DISCRETE_INPUTS:
    case MODBUS_FC_READ_HOLDING_REGISTERS:
    case MODBUS_FC_READ_INPUT_REGISTERS: {
      // Checked here rather than by modbus_reply, which answers a bad quantity or address
      // only after sleeping its response timeout (to flush the line): that would hold the
      // simulation.
      const Table table = fc == MODBUS_FC_READ_COILS               ? Table::kCoil
                          : fc == MODBUS_FC_READ_DISCRETE_INPUTS    ? Table::kDiscreteInput
                          : fc == MODBUS_FC_READ_HOLDING_REGISTERS ? Table::kHoldingRegister
                                                                    : Table::kInputRegister;
      const int address = (query[h + 1] << 8) | query[h + 2];
      const int count = (query[h + 3] << 8) | query[h + 4];
      const int max = IsBitTable(table) ? MODBUS_MAX_READ_BITS : MODBUS_MAX_READ_REGISTERS;
      const int t = Table4(table);
      if (count < 1 || count > max) {
        ++stats_.refused;
        sent = modbus_reply_exception(im.ctx, query, MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE);
      } else if (address < im.start[t] || address + count > im.start[t] + im.count[t]) {
        ++stats_.refused;
        sent = modbus_reply_exception(im.ctx, query, MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
      } else {
        sent = modbus_reply(im.ctx, query, rc, im.mapping);
      }
      break;
    }
    case MODBUS_FC_WRITE_SINGLE_COIL:
    case MODBUS_FC_WRITE_SINGLE_REGISTER:
    case MODBUS_FC_WRITE_MULTIPLE_COILS:
    case MODBUS_FC_WRITE_MULTIPLE_REGISTERS: {
      int exception = 0;
      if (HandleWrite(query, rc, now, peer, &exception)) {  // (every value and address checked: no flush)
        ++stats_.writes;
        sent = modbus_reply(im.ctx, query, rc, im.mapping);
      } else {
        ++stats_.refused;
        sent = modbus_reply_exception(im.ctx, query, static_cast<unsigned>(exception));
      }
      break;
    }
    default:  // (e.g. write-and-read, mask write, diagnostics: not offered)
      ++stats_.refused;
      sent = modbus_reply_exception(im.ctx, query, MODBUS_EXCEPTION_ILLEGAL_FUNCTION);
      break;
  }
  return sent >= 0;
}

}  // namespace gradeflow::io

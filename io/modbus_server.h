#pragma once
/// @file
/// Field I/O over Modbus TCP, the server side (docs/io.md): tags of a tag table exposed as a
/// Modbus device. `gradeflow simulate --modbus-listen` makes the simulated plant and its DCS
/// such a device, so that a chart reaches it over Modbus as it would a PLC.
///
/// Reads are answered from an image of the mapped tags, refreshed by Publish(). A write (function
/// codes 5, 6, 15, 16) is checked whole before anything of it is applied: every register or bit
/// it touches belongs to a point the map marks writable, a 32-bit point is written whole, and
/// every value goes through the tag table's checked write (bounds, ownership, locks) as
/// `writer`. A write that fails any check is answered with a Modbus exception (illegal data
/// address or value) and changes nothing. A request that does not parse (not Modbus TCP, a
/// length that does not fit its function), that does not arrive whole within 2 s, or whose
/// answer cannot be sent (a client that does not read them) closes its connection. Serve
/// returns at its deadline however busy the clients are.
/// Not thread-safe: one thread calls Publish and Serve (the simulation's).

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/modbus_map.h"
#include "tags/tag_table.h"

namespace gradeflow::io {

class ModbusServer {
 public:
  struct Stats {
    std::uint64_t requests{0}, writes{0}, refused{0}, connections{0}, dropped{0};
  };

  /// Listens on address:port (numeric IPv4; "127.0.0.1" by default at the command line).
  /// @returns null with the reason in *error (the map's tags missing, the port taken).
  static std::unique_ptr<ModbusServer> Listen(const std::string& address, int port, ModbusMap map,
                                              tags::TagTable* table, std::string writer, std::string* error);
  ~ModbusServer();
  ModbusServer(const ModbusServer&) = delete;
  ModbusServer& operator=(const ModbusServer&) = delete;

  /// The mapped tags into the image that reads are answered from.
  void Publish();
  /// Answers requests until `deadline`; `now` stamps the tags written.
  void Serve(std::chrono::steady_clock::time_point deadline, double now);

  int port() const { return port_; }
  const Stats& stats() const { return stats_; }
  /// Called for each refused write, with the reason (may be empty).
  void set_on_refusal(std::function<void(const std::string&)> f) { on_refusal_ = std::move(f); }

  /// A write that passed the server's structural checks (writable points, whole 32-bit
  /// values, values the encoding carries), as (tag, value) pairs in address order, and the
  /// client's address ("127.0.0.1:50312"). The tags' bounds, locks and owners are then the
  /// callee's to check (and to record when it refuses).
  using WriteThrough = std::function<int(const std::vector<std::pair<std::string, double>>& writes,
                                         const std::string& peer, std::string* why)>;
  /// Instead of writing `table` itself, the server hands each checked write to `f` and answers
  /// with what it returns: 0 (done), or the Modbus exception code to answer (and *why, for the
  /// refusal callback). `gradeflow serve` writes through its host this way, with its checks
  /// and audit; `table` is then a mirror the caller keeps current.
  void set_write_through(WriteThrough f) { write_through_ = std::move(f); }

 private:
  ModbusServer() = default;
  bool HandleWrite(const std::uint8_t* req, int length, double now, const std::string& peer, int* exception);
  /// Answers one whole request. @returns false when the answer could not be sent.
  bool Answer(const std::uint8_t* req, int length, double now, const std::string& peer);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  ModbusMap map_;
  tags::TagTable* table_{nullptr};
  std::string writer_;
  std::vector<std::size_t> tag_;  ///< per point
  int port_{0};
  Stats stats_;
  std::function<void(const std::string&)> on_refusal_;
  WriteThrough write_through_;
};

}  // namespace gradeflow::io

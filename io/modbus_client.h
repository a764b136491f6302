#pragma once
/// @file
/// Field I/O over Modbus TCP, the client side (docs/io.md): gradeflow's tag table against a
/// PLC or DCS gateway.
///
///  - ModbusClient owns the connection (libmodbus) and a thread of its own that polls each
///    group at its period and writes what is queued. The scan never waits on the network: it
///    takes the latest readings and queues writes under a mutex held only to copy.
///  - FieldProcess is the live core's process (live::Process) over a client: each scan's
///    Advance puts the readings into the tags with their quality, Control queues a write for
///    every written point whose tag changed.
///
/// Failures: a connection that cannot be made or is lost, a timeout, or a reply that does not
/// parse makes every read point's tag bad (conditions that read them hold, the host raises
/// bad-quality alarms), and the client reconnects with a doubling back-off. A Modbus exception
/// on a read makes that request's tags bad. A write is kept until the device confirms it: while
/// the connection is down it waits (the latest value per point), and is written once it is
/// back; a Modbus exception refuses it, which FieldProcess reports as an event and marks the
/// tag bad. A write whose reply was lost is written again after the reconnect (with the same
/// value: register writes are idempotent).

#include <array>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "io/modbus_map.h"
#include "live/stepper.h"
#include "tags/tag_table.h"

namespace gradeflow::io {

class ModbusClient {
 public:
  /// One per point (write-only points: only the write fields).
  struct PointState {
    double value{0};
    tags::Quality quality{tags::Quality::kBad};
    double age{0};  ///< seconds since the last good read (at Take)
    std::uint64_t write_seq{0};      ///< the last write queued
    std::uint64_t written_seq{0};    ///< the last write the device confirmed (or refused)
    std::uint64_t refused_seq{0};    ///< the last write the device refused
    std::array<char, 120> refusal{};  ///< why (the Modbus exception), for refused_seq
  };
  struct Status {
    bool connected{false};  ///< a request went through on the present connection
    std::uint64_t connects{0}, polls{0}, failed_polls{0}, writes{0}, refused_writes{0};
    std::array<char, 160> last_error{};  ///< the last failure, "" when none since the last connect
    bool gave_up{false};  ///< the connection cannot be made at all (the thread ended)
  };

  explicit ModbusClient(ModbusMap map);
  ~ModbusClient();
  ModbusClient(const ModbusClient&) = delete;
  ModbusClient& operator=(const ModbusClient&) = delete;

  /// Starts the thread (it connects at once).
  void Start();
  /// Stops and joins it: writes still queued are sent first if the device is connected (each
  /// request waits at most a response timeout).
  void Stop();
  /// The tags of the writes not confirmed (after Stop: those the device never got).
  std::vector<std::string> Unconfirmed() const;

  const ModbusMap& map() const { return map_; }

  /// Copies the latest state of every point and the status (no allocation once `points` has
  /// the map's size).
  void Take(std::vector<PointState>* points, Status* status) const;
  /// The status alone.
  Status status() const;
  /// Queues a write of point i's registers (or bit: regs[0]); a write queued before it for the
  /// same point and not yet sent is replaced. @returns its sequence number.
  std::uint64_t Write(int i, const std::array<std::uint16_t, 2>& regs);

 private:
  struct Shared;
  void Run();

  ModbusMap map_;
  std::unique_ptr<Shared> s_;
  std::thread thread_;
};

/// The device as the live core's process.
class FieldProcess final : public live::Process {
 public:
  /// @param table has the map's tags (DeclareTags) and, with `status_tags`, io.connected (bool,
  ///   read-only), io.failed_polls and io.refused_writes (DeclareStatusTags).
  /// @param report receives what an operator must know (connection lost and back, a write
  ///   refused or confirmed late), with the scan's time; may be empty.
  FieldProcess(ModbusClient* client, tags::TagTable* table,
               std::function<void(double t, const std::string& what)> report = {});
  bool Advance(double t, const char** message) override;
  void Control() override;

 private:
  ModbusClient* client_;
  tags::TagTable* table_;
  std::function<void(double, const std::string&)> report_;
  std::vector<std::size_t> tag_;        ///< per point
  std::vector<double> sent_;            ///< per point: the value last queued or read back
  /// Per written point: a value written before the run (`run --set`), to be sent at the first
  /// scan (a read-write point's first reading does not replace it).
  std::vector<char> initial_;
  std::vector<std::uint64_t> reported_refusal_;
  std::vector<std::uint64_t> pending_since_down_;  ///< a write waiting across a connection loss
  std::vector<std::uint64_t> confirmed_;           ///< written points: the last confirmation seen
  std::vector<ModbusClient::PointState> points_;
  ModbusClient::Status status_, last_status_;
  std::size_t connected_tag_, failed_tag_, refused_tag_;
  bool have_status_tags_{false};
  bool first_{true};
  bool reported_failure_{false};
  std::string where_;  ///< "host:port", for the reports (made once: Advance runs every scan)
  double now_{0};
};

/// Declares io.connected, io.failed_polls and io.refused_writes.
void DeclareStatusTags(tags::TagTable* table);

}  // namespace gradeflow::io

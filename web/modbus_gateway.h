#pragma once
/// @file
/// The SCADA-facing Modbus TCP server of `gradeflow serve` (`--modbus-listen ADDR:PORT
/// --modbus-map FILE`, docs/io.md "SCADA"): chosen tags and the run state, read by a SCADA, and
/// writes to the tags the map marks writable, made as the user and role the map names
/// ("acts_as"), through the same path as an operator's REST write: the role matrix, the host's
/// checks (bounds, read-only, locks, a running chart's ownership, never a takeover) and the
/// audit trail.
///
/// One thread of its own serves the clients (io::ModbusServer). Reads are answered from a
/// mirror of the host's tags, refreshed from each new snapshot (the loop never waits on it); a
/// write is checked against the mirror first, then submitted to the host as a tag write, and
/// answered once the host has applied or refused it and its audit entry is committed (with a
/// store): while the records cannot be written, a write is refused. Status points (read-only):
///
///   gradeflow.run_state           0 none, 1 idle, 2 running, 3 held, 4 complete, 5 stopped, 6 aborted
///                                 (the unfinished run, else the last one)
///   gradeflow.grade               the grade the plant is at: its number in GET /grades (1, 2, …), 0 between
///   gradeflow.target_grade        the grade the unfinished run changes to (its number), 0 none
///   gradeflow.pending_requests    requests waiting for an operator's acknowledgement
///   gradeflow.alarms_active       active alarms
///   gradeflow.alarms_unacknowledged  alarms not acknowledged (active or returned to normal)
///   gradeflow.alarms_high         active high-priority alarms
///   gradeflow.heartbeat           the scan count modulo 65536 (a SCADA's watchdog)

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "host/host.h"
#include "io/modbus_map.h"
#include "io/modbus_server.h"
#include "store/recorder.h"
#include "store/store.h"
#include "tags/tag_table.h"

namespace gradeflow::web {

class ModbusGateway {
 public:
  struct Options {
    std::string address{"127.0.0.1"};
    int port{0};  ///< 0: any free port
    io::ModbusMap map;
    /// Durable records (non-owning): the audit trail of the writes. With a recorder, a write is
    /// answered after its entry is committed; with a store alone, appended directly; with
    /// neither (access control off), not recorded.
    store::Store* store{nullptr};
    store::Recorder* recorder{nullptr};
    /// How long a write waits for the host and the audit at most (s); past it, the write is
    /// answered "acknowledge" (05: accepted, its outcome is in the audit trail). Give it
    /// several wall-clock scan periods (serve: 2 s, or 5 periods + 1 s when longer).
    double reply_timeout{2.0};
    /// Writes per second and burst per client address (a token bucket; 0: no limit). A write
    /// beyond is answered "busy" (06), not applied and not recorded.
    double write_rate{50}, write_burst{100};
  };

  /// Checks the map against the host's tags and the status points, and that the role it acts
  /// as may write tags when a point is writable; listens; starts the thread.
  /// @returns null with the reasons in *errors.
  static std::unique_ptr<ModbusGateway> Start(host::Host* host, Options options, std::vector<std::string>* errors);
  ~ModbusGateway();  ///< stops the thread
  ModbusGateway(const ModbusGateway&) = delete;
  ModbusGateway& operator=(const ModbusGateway&) = delete;

  int port() const { return port_; }
  /// Writes answered done and refused so far.
  std::uint64_t writes() const { return writes_.load(); }
  std::uint64_t refused() const { return refused_.load(); }

  /// The names of the status points.
  static const std::vector<std::string>& StatusTags();

 private:
  ModbusGateway() = default;
  void Run();
  /// The mirror from the host's snapshot (the gateway's thread).
  void Refresh(const host::Snapshot& s);
  int Write(const std::vector<std::pair<std::string, double>>& writes, const std::string& peer, std::string* why);

  host::Host* host_{nullptr};
  Options options_;
  tags::TagTable mirror_;
  std::size_t status0_{0};  ///< the first status tag's index in the mirror
  std::unique_ptr<io::ModbusServer> server_;
  std::uint64_t seen_seq_{0};
  int port_{0};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> writes_{0}, refused_{0};
  struct Bucket {
    double tokens{0};
    std::chrono::steady_clock::time_point last;
  };
  std::map<std::string, Bucket> buckets_;  ///< per client address (the gateway's thread)
  std::thread thread_;
};

}  // namespace gradeflow::web

#pragma once
/// @file
/// The scan of the live core: one base scan at a time, the same for `gradeflow run` (headless,
/// on simulated time, cli/headless.h) and for `gradeflow serve` (the host's loop thread, paced
/// by the wall clock, host/host.h). A test drives both with the same chart and commands and
/// requires the same events and tag values, scan by scan (tests/live/).
///
/// Base scan k, at time t = k · period:
///   1. Begin(k): the process (the simulated plant; later field I/O) moves from the previous
///      scan to t and writes its measurements stamped t;
///   2. the caller applies the commands of this scan (the headless script, the host's queue);
///   3. ScanCharts(): every chart whose scan-multiple divides k scans at t;
///   4. End(): the DCS executes its loops and sets the plant inputs from what the charts wrote.
/// Trend samples, alarms, publication and records follow, and are the caller's.
///
/// Allocation-free once the charts are added. Not thread-safe: one thread steps it.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/instance.h"

namespace gradeflow::plants {
class Simulator;
}

namespace gradeflow::live {

/// What moves beside the charts in a base scan.
class Process {
 public:
  virtual ~Process() = default;
  /// Moves from the previous scan to time t and writes the measurements stamped t.
  /// @returns false with a static message in *message when it cannot (the process is then
  ///   neither advanced nor controlled again).
  virtual bool Advance(double t, const char** message) = 0;
  /// The DCS's part of a scan, after the charts.
  virtual void Control() = 0;
};

/// The simulated plant and its DCS (plants/simulator.h), not owned.
class SimulatedProcess final : public Process {
 public:
  explicit SimulatedProcess(plants::Simulator* simulator) : sim_(simulator) {}
  bool Advance(double t, const char** message) override;
  void Control() override;

 private:
  plants::Simulator* sim_;
};

/// How a chart run begins, in `gradeflow run` and `gradeflow serve` alike, on an instance just
/// created (idle): a mode command when the mode differs from the instance's (automatic), then,
/// with `start`, a start command, both at time `now` and by `user`.
struct ChartStart {
  charts::Mode mode{charts::Mode::kAuto};
  bool start{true};
  std::string user, reason;
};
/// @returns the result of the start command (of the mode command when it was refused, or when
///   there is no start).
engine::CommandResult StartChart(engine::Instance* instance, const ChartStart& how, double now);

class Stepper {
 public:
  /// @param period base scan period (s), > 0.
  /// @param process may be null (charts against a bare tag table).
  /// @param at_scan the scan the process is at: Begin(at_scan) does not move it.
  Stepper(double period, Process* process, std::int64_t at_scan = 0);

  /// The charts scanned by ScanCharts (not owned), in order.
  void AddChart(engine::Instance* chart) { charts_.push_back(chart); }
  void ClearCharts() { charts_.clear(); }
  /// Makes `chart` (or none, when null) the only chart; allocation-free after the first call.
  void SetChart(engine::Instance* chart) {
    charts_.clear();
    if (chart) charts_.push_back(chart);
  }

  /// The process and the charts are at scan `at_scan` (after a restore).
  void Rebase(std::int64_t at_scan) { scan_ = at_scan; now_ = TimeOfScan(at_scan); }
  /// Marks the process failed (a restored state whose process had failed).
  void SetProcessFailed(bool failed) { failed_ = failed; }

  /// Step 1 of scan k (k >= the present scan). @returns false when the process failed in this
  /// scan's advance (message in failure()); then and afterwards it is left alone.
  bool Begin(std::int64_t k);
  /// Step 3: scans every chart due at this scan; calls scanned(instance, run state before).
  template <class Scanned>
  void ScanCharts(Scanned&& scanned) {
    for (engine::Instance* in : charts_) {
      const int n = in->chart().options().scan_multiple;
      if (n > 1 && scan_ % n != 0) continue;
      const engine::RunState before = in->state().run_state;
      in->Scan(now_);
      scanned(*in, before);
    }
  }
  void ScanCharts() {
    ScanCharts([](engine::Instance&, engine::RunState) {});
  }
  /// Step 4.
  void End();

  double TimeOfScan(std::int64_t k) const { return static_cast<double>(k) * period_; }
  std::int64_t scan() const { return scan_; }
  double now() const { return now_; }
  double period() const { return period_; }
  bool process_failed() const { return failed_; }
  /// The message of the process's failure (static text), or "".
  const char* failure() const { return failure_; }

 private:
  double period_;
  Process* process_;
  std::int64_t scan_;
  double now_;
  bool failed_{false};
  const char* failure_{""};
  std::vector<engine::Instance*> charts_;
};

}  // namespace gradeflow::live

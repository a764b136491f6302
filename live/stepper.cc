#include "live/stepper.h"

#include <stdexcept>

#include "plants/simulator.h"

namespace gradeflow::live {

bool SimulatedProcess::Advance(double t, const char** message) {
  const auto st = sim_->Advance(t);
  if (!st.ok) *message = st.message;
  return st.ok;
}

void SimulatedProcess::Control() { sim_->Control(); }

engine::CommandResult StartChart(engine::Instance* in, const ChartStart& how, double now) {
  engine::CommandResult res;
  res.status = engine::CommandResult::Status::kAccepted;
  if (in->state().mode != how.mode) {
    engine::Command mode;
    mode.kind = engine::CommandKind::kMode;
    mode.mode = how.mode;
    mode.user = how.user;
    res = in->Apply(mode, now);
    if (!res.accepted()) return res;
  }
  if (!how.start) return res;
  engine::Command start;
  start.kind = engine::CommandKind::kStart;
  start.user = how.user;
  start.reason = how.reason;
  return in->Apply(start, now);
}

Stepper::Stepper(double period, Process* process, std::int64_t at_scan)
    : period_(period), process_(process), scan_(at_scan), now_(TimeOfScan(at_scan)) {
  if (!(period > 0)) throw std::invalid_argument("Stepper: the scan period must be positive");
  charts_.reserve(4);
}

bool Stepper::Begin(std::int64_t k) {
  const double t = TimeOfScan(k);
  bool ok = true;
  if (process_ && !failed_ && k > scan_) {
    const char* message = "";
    if (!process_->Advance(t, &message)) {
      failed_ = true;
      failure_ = message;
      ok = false;
    }
  }
  scan_ = k;
  now_ = t;
  return ok;
}

void Stepper::End() {
  if (process_ && !failed_) process_->Control();
}

}  // namespace gradeflow::live

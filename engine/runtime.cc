#include "engine/runtime.h"

#include <stdexcept>
#include <thread>

namespace gradeflow::engine {

WallClock::WallClock(double period) : period_(period), start_(std::chrono::steady_clock::now()) {}

void WallClock::WaitForScan(std::int64_t k) {
  auto due = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(static_cast<double>(k) * period_));
  std::this_thread::sleep_until(due);
}

Runtime::Runtime(std::unique_ptr<Clock> clock, double period)
    : clock_(std::move(clock)), period_(period) {
  if (!clock_) throw std::invalid_argument("Runtime: no clock");
  if (!(period > 0)) throw std::invalid_argument("Runtime: the scan period must be positive");
}

void Runtime::Add(Instance* instance) { instances_.push_back(instance); }

void Runtime::Step() {
  clock_->WaitForScan(scan_);
  const double now = clock_->TimeOfScan(scan_);
  for (Instance* in : instances_) {
    const int n = in->chart().options().scan_multiple;
    if (scan_ % n == 0) in->Scan(now);
  }
  ++scan_;
}

}  // namespace gradeflow::engine

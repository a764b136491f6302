#include "engine/runtime.h"

#include <thread>

namespace gradeflow::engine {

WallClock::WallClock(double period) : period_(period), start_(std::chrono::steady_clock::now()) {}

void WallClock::WaitForScan(std::int64_t k) {
  auto due = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(static_cast<double>(k) * period_));
  std::this_thread::sleep_until(due);
}

}  // namespace gradeflow::engine

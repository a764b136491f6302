#pragma once
/// @file
/// Clocks: when base scan k happens. The scan itself (charts every n-th base scan, the process
/// before them, the DCS after) is the live core's, live/stepper.h.

#include <chrono>
#include <cstdint>

namespace gradeflow::engine {

/// Where time comes from. Now() is the time of the current base scan in seconds.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Time of base scan number k (k >= 0).
  virtual double TimeOfScan(std::int64_t k) const = 0;
  /// Waits until base scan k is due (the simulated clock does not wait).
  virtual void WaitForScan(std::int64_t k) = 0;
};

/// Simulated time: scan k happens at k * period, at once. Deterministic.
class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(double period) : period_(period) {}
  double TimeOfScan(std::int64_t k) const override { return static_cast<double>(k) * period_; }
  void WaitForScan(std::int64_t) override {}

 private:
  double period_;
};

/// Wall-clock time: scan k is due at start + k * period; a late scan runs at once.
class WallClock final : public Clock {
 public:
  explicit WallClock(double period);
  double TimeOfScan(std::int64_t k) const override { return static_cast<double>(k) * period_; }
  void WaitForScan(std::int64_t k) override;

 private:
  double period_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace gradeflow::engine

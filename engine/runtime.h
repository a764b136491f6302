#pragma once
/// @file
/// Clocks and the runtime: one base scan period for all instances; each chart runs every
/// n-th base scan (its scan-multiple).

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/instance.h"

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

/// Runs instances on one base period.
class Runtime {
 public:
  /// @param period base scan period in seconds (default 10 ms).
  Runtime(std::unique_ptr<Clock> clock, double period);

  /// Adds an instance (not owned; must outlive the runtime's use of it).
  void Add(Instance* instance);

  /// Runs base scan number scan(): every instance whose scan-multiple divides it.
  void Step();

  std::int64_t scan() const { return scan_; }
  double now() const { return clock_->TimeOfScan(scan_); }
  double period() const { return period_; }

 private:
  std::unique_ptr<Clock> clock_;
  double period_;
  std::int64_t scan_{0};
  std::vector<Instance*> instances_;
};

}  // namespace gradeflow::engine

#pragma once
/// @file
/// The host's trend buffer: samples of every tag at the trend period (a row: plant time, then
/// each tag's value in table order), the newest `capacity` rows. Thread-safe: the loop adds,
/// any thread reads a window.

#include <cstddef>
#include <deque>
#include <mutex>
#include <vector>

namespace gradeflow::host {

/// Trend samples in columns: t[k], and series[i][k] of tag i at t[k].
struct TrendWindow {
  std::vector<double> t;
  std::vector<std::vector<double>> series;
};

class TrendBuffer {
 public:
  TrendBuffer(std::size_t tags, std::size_t capacity) : tags_(tags), capacity_(capacity) {}

  /// Appends a row (t, then one value per tag). @throws std::invalid_argument when it does not
  /// have 1 + tags values.
  void Add(std::vector<double> row);
  /// The samples with since <= t <= until (1e-9 s of tolerance at both ends), oldest first.
  TrendWindow Between(double since, double until) const;
  std::size_t size() const;
  std::size_t tags() const { return tags_; }

 private:
  const std::size_t tags_;
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::deque<std::vector<double>> rows_;
};

}  // namespace gradeflow::host

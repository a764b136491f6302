#include "host/trend_buffer.h"

#include <stdexcept>
#include <string>

namespace gradeflow::host {

void TrendBuffer::Add(std::vector<double> row) {
  if (row.size() != tags_ + 1)
    throw std::invalid_argument("trend row of " + std::to_string(row.size()) + " values; expected t and " +
                                std::to_string(tags_) + " tag values");
  std::lock_guard<std::mutex> lock(mutex_);
  rows_.push_back(std::move(row));
  while (rows_.size() > capacity_) rows_.pop_front();
}

TrendWindow TrendBuffer::Between(double since, double until) const {
  TrendWindow w;
  w.series.resize(tags_);
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& row : rows_) {
    if (row[0] < since - 1e-9 || row[0] > until + 1e-9) continue;
    w.t.push_back(row[0]);
    for (std::size_t i = 0; i < tags_; ++i) w.series[i].push_back(row[i + 1]);
  }
  return w;
}

std::size_t TrendBuffer::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rows_.size();
}

}  // namespace gradeflow::host

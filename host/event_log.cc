#include "host/event_log.h"

#include <algorithm>

#include "store/store.h"

namespace gradeflow::host {

std::uint64_t EventLog::Add(const std::string& run, Json event, Json* stored) {
  std::lock_guard<std::mutex> lock(mutex_);
  Json j;
  const std::uint64_t seq = ++seq_;
  j["seq"] = seq;
  if (!run.empty()) j["run"] = run;
  for (auto& [k, v] : event.items()) j[k] = std::move(v);
  if (stored) *stored = j;
  events_.emplace_back(run, std::move(j));
  while (events_.size() > capacity_) events_.pop_front();
  return seq;
}

std::uint64_t EventLog::last_seq() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return seq_;
}

void EventLog::ContinueAfter(std::uint64_t seq) {
  std::lock_guard<std::mutex> lock(mutex_);
  seq_ = std::max(seq_, seq);
}

void EventLog::Reload(std::vector<std::pair<std::string, Json>> events, std::uint64_t seq) {
  std::sort(events.begin(), events.end(),
            [](const auto& a, const auto& b) { return SeqOf(a) < SeqOf(b); });
  std::lock_guard<std::mutex> lock(mutex_);
  events_.clear();
  for (auto& e : events) {
    seq = std::max(seq, SeqOf(e));
    events_.push_back(std::move(e));
  }
  while (events_.size() > capacity_) events_.pop_front();
  seq_ = std::max(seq_, seq);
}

std::vector<EventLog::Json> EventLog::Since(std::uint64_t since, std::size_t limit,
                                            const std::string& run, std::uint64_t* last) const {
  std::vector<Json> out;
  std::unique_lock<std::mutex> lock(mutex_);
  *last = seq_;
  const std::uint64_t first = events_.empty() ? seq_ + 1 : SeqOf(events_.front());
  // Sequence numbers have gaps (events of other runs, restarts): search, never index.
  if (since + 1 < first && durable_) {
    // Older than what is in memory: from the durable records, up to where memory begins.
    lock.unlock();
    std::string error;
    for (auto& e : durable_->EventsAfter(static_cast<std::int64_t>(since), limit, &error)) {
      if (static_cast<std::uint64_t>(e.seq) >= first) break;
      if (run.empty() || e.run == run) out.push_back(std::move(e.event));
      if (out.size() >= limit) return out;
    }
    lock.lock();
    *last = seq_;
  }
  auto it = std::partition_point(events_.begin(), events_.end(),
                                 [&](const auto& e) { return SeqOf(e) <= since; });
  for (; it != events_.end() && out.size() < limit; ++it)
    if (run.empty() || it->first == run) out.push_back(it->second);
  return out;
}

}  // namespace gradeflow::host

#pragma once
/// @file
/// The host's event log: every event of the runs and of the server (alarm changes, restarts),
/// numbered by a sequence that grows by one per event over the whole life of the store, the
/// newest `capacity` kept in memory. A reader asking for events older than memory holds gets
/// them from the store (when there is one), then the rest from memory, without gaps or
/// repeats. Thread-safe: the loop adds, any thread reads.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace gradeflow::store {
class Store;
}

namespace gradeflow::host {

class EventLog {
 public:
  using Json = nlohmann::ordered_json;

  /// `durable` (optional, non-owning): where events older than memory are read from.
  explicit EventLog(std::size_t capacity, const store::Store* durable = nullptr)
      : capacity_(capacity), durable_(durable) {}

  /// Appends an event of `run` ("" server-wide): it is stored as {"seq", "run" (unless ""),
  /// then the event's own members}, and copied to *stored when given. @returns its seq.
  std::uint64_t Add(const std::string& run, Json event, Json* stored = nullptr);

  /// The newest sequence number (0 before the first event).
  std::uint64_t last_seq() const;
  /// Numbers continue after at least `seq` (the store's last event, at a restart).
  void ContinueAfter(std::uint64_t seq);
  /// Replaces the events in memory with `events` ((run, stored event) in any order; the newest
  /// `capacity` are kept, by seq) and continues the numbering after the largest of `seq` and
  /// theirs: the events of restored runs.
  void Reload(std::vector<std::pair<std::string, Json>> events, std::uint64_t seq);

  /// Events with seq > since, of `run` (every run and the server's when empty), at most
  /// `limit`, oldest first. *last: the newest sequence number when they were read.
  std::vector<Json> Since(std::uint64_t since, std::size_t limit, const std::string& run,
                          std::uint64_t* last) const;

 private:
  static std::uint64_t SeqOf(const std::pair<std::string, Json>& e) {
    return e.second.value("seq", std::uint64_t{0});
  }

  const std::size_t capacity_;
  const store::Store* const durable_;
  mutable std::mutex mutex_;
  std::deque<std::pair<std::string, Json>> events_;  ///< (run, stored event), by seq
  std::uint64_t seq_{0};
};

}  // namespace gradeflow::host

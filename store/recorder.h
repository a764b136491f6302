#pragma once
/// @file
/// The Recorder writes records to a Store on its own thread, so that the control loop and the
/// web threads never wait on the disk. Records are written in the order they were pushed, in
/// batches of one transaction each (at most `batch_every` apart). A push never blocks: when the
/// queue is full the record is dropped and counted (dropped()), and the host raises an alarm.
///
/// A record pushed with a callback gets it, on the recorder's thread, once the transaction that
/// holds it has committed (true) or failed (false): the web server answers a command only after
/// its audit entry — and so everything pushed before it, e.g. the run's journal — is on disk.
/// A failed batch is written again record by record; a record then reports true only when
/// every record of the batch before it was written too.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "store/store.h"

namespace gradeflow::store {

struct RecorderOptions {
  std::size_t capacity{65536};   ///< queued records before pushes are dropped
  double batch_every{0.05};      ///< s: the longest a record waits for its transaction
  std::size_t batch_max{4096};   ///< records per transaction at most
};

struct RunBegin {
  RunRecord run;
  std::vector<std::string> trend_columns;
};
struct RunEnd {
  std::string run;
  double ended{0};
  std::string final_state;
};
struct JournalRecord {
  Json journal;  ///< replaces the saved journal (Store::SaveJournal)
};
struct JournalClear {};

using Record = std::variant<AuditEntry, RunBegin, RunEnd, EventRecord, TrendRecord,
                            JournalRecord, JournalClear>;

class Recorder {
 public:
  /// The store must outlive the recorder.
  Recorder(Store* store, RecorderOptions options = {});
  /// Writes what is queued, then stops the thread.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Queues a record. @returns false when the queue is full (the record is dropped).
  bool Push(Record record, std::function<void(bool committed)> done = nullptr);
  /// Blocks until everything pushed before the call is committed. @returns false when a record
  /// failed since the previous Flush (or since the start): one pushed before this call, whether
  /// it failed before the call or during it.
  bool Flush();

  std::int64_t written() const;   ///< records committed
  std::int64_t dropped() const;   ///< records dropped because the queue was full
  std::int64_t failed() const;    ///< records whose transaction failed
  std::string last_error() const; ///< the last write failure ("" none)
  /// Whether the last transaction wrote every record of its batch (true before the first).
  /// While it is false the web server refuses commands ("records unavailable"); the next batch
  /// that commits whole makes it true again.
  bool healthy() const;
  Store* store() const { return store_; }

 private:
  struct Item {
    Record record;
    std::function<void(bool)> done;
  };
  void Run();

  Store* store_;
  RecorderOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, flushed_;
  std::deque<Item> queue_;
  std::int64_t pushed_{0}, committed_seq_{0};
  std::int64_t written_{0}, dropped_{0}, failed_{0};
  std::int64_t failed_at_flush_{0};  ///< failed_ when the last Flush returned
  std::string last_error_;
  bool healthy_{true};
  bool stop_{false};
  std::thread thread_;
};

}  // namespace gradeflow::store

// The Recorder (store/recorder.h): one writer thread, FIFO, one transaction per batch.

#include "store/recorder.h"

#include <chrono>
#include <type_traits>
#include <utility>

#include "store/internal.h"

namespace gradeflow::store {

namespace {

/// Writes one record inside the caller's transaction.
bool WriteOne(Store::Impl& s, Record& r, std::string* error) {
  return std::visit(
      [&](auto& x) -> bool {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, AuditEntry>) return AppendLocked(s, &x, 1, error);
        else if constexpr (std::is_same_v<T, RunBegin>)
          return BeginRunLocked(s, x.run, x.trend_columns, error);
        else if constexpr (std::is_same_v<T, RunEnd>)
          return EndRunLocked(s, x.run, x.ended, x.final_state, error);
        else if constexpr (std::is_same_v<T, EventRecord>) return AddEventsLocked(s, &x, 1, error);
        else if constexpr (std::is_same_v<T, TrendRecord>) return AddTrendLocked(s, &x, 1, error);
        else if constexpr (std::is_same_v<T, JournalRecord>)
          return SaveJournalLocked(s, x.journal, error);
        else return ClearJournalLocked(s, error);
      },
      r);
}

/// Writes items [begin, end) in one transaction. @returns false (rolled back) on any failure.
template <typename It>
bool WriteBatch(Store::Impl& s, It begin, It end, std::string* error) {
  std::lock_guard lock(s.mutex);
  Transaction tx(s.db);
  if (!tx.Begin(error)) return false;
  for (It it = begin; it != end; ++it) {
    // Consecutive audit entries share one prepared statement and one head update.
    if (std::holds_alternative<AuditEntry>(it->record)) {
      std::vector<AuditEntry> run;
      It j = it;
      while (j != end && std::holds_alternative<AuditEntry>(j->record))
        run.push_back(std::get<AuditEntry>(j++->record));
      if (!AppendLocked(s, run.data(), run.size(), error)) {
        tx.Rollback();
        ReloadAuditHead(s);
        return false;
      }
      std::size_t k = 0;
      for (; it != j; ++it) std::get<AuditEntry>(it->record) = std::move(run[k++]);
      --it;
      continue;
    }
    if (!WriteOne(s, it->record, error)) {
      tx.Rollback();
      ReloadAuditHead(s);
      return false;
    }
  }
  if (!tx.Commit(error)) {
    ReloadAuditHead(s);
    return false;
  }
  return true;
}

}  // namespace

Recorder::Recorder(Store* store, RecorderOptions options)
    : store_(store), options_(options) {
  if (options_.batch_max == 0) options_.batch_max = 1;
  if (options_.capacity == 0) options_.capacity = 1;
  thread_ = std::thread([this] { Run(); });
}

Recorder::~Recorder() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool Recorder::Push(Record record, std::function<void(bool committed)> done) {
  {
    std::lock_guard lock(mutex_);
    if (queue_.size() >= options_.capacity || stop_) {
      ++dropped_;
      return false;
    }
    queue_.push_back(Item{std::move(record), std::move(done)});
    ++pushed_;
  }
  wake_.notify_one();
  return true;
}

bool Recorder::Flush() {
  std::unique_lock lock(mutex_);
  const std::int64_t target = pushed_;
  flushed_.wait(lock, [&] { return committed_seq_ >= target; });
  const bool ok = failed_ == failed_at_flush_;
  failed_at_flush_ = failed_;
  return ok;
}

std::int64_t Recorder::written() const {
  std::lock_guard lock(mutex_);
  return written_;
}
std::int64_t Recorder::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}
std::int64_t Recorder::failed() const {
  std::lock_guard lock(mutex_);
  return failed_;
}
bool Recorder::healthy() const {
  std::lock_guard lock(mutex_);
  return healthy_;
}
std::string Recorder::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

void Recorder::Run() {
  Store::Impl& s = StoreAccess::impl(*store_);
  std::vector<Item> batch;
  std::vector<char> ok;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      // Whatever has queued while the previous transaction ran goes into this one (group
      // commit): a record waits at most one transaction's time, well under batch_every.
      const std::size_t n = std::min(queue_.size(), options_.batch_max);
      batch.clear();
      batch.reserve(n);
      for (std::size_t i = 0; i < n; ++i) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
    }
    ok.assign(batch.size(), 1);
    std::string error;
    if (!WriteBatch(s, batch.begin(), batch.end(), &error)) {
      // One bad record must not take the others with it: write them one by one.
      for (std::size_t i = 0; i < batch.size(); ++i) {
        std::string e;
        if (!WriteBatch(s, batch.begin() + static_cast<std::ptrdiff_t>(i),
                        batch.begin() + static_cast<std::ptrdiff_t>(i + 1), &e)) {
          ok[i] = 0;
          error = std::move(e);
        }
      }
    }
    std::int64_t good = 0;
    for (char c : ok) good += c;
    const bool all = good == static_cast<std::int64_t>(batch.size());
    {
      std::lock_guard lock(mutex_);
      written_ += good;
      failed_ += static_cast<std::int64_t>(batch.size()) - good;
      if (!all) last_error_ = error;
      healthy_ = all;
      committed_seq_ += static_cast<std::int64_t>(batch.size());
    }
    // A record counts as committed only when everything of its batch before it was committed
    // too: the answer to a command waits for its events and journal, not only its audit entry.
    bool prefix = true;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      prefix = prefix && ok[i] != 0;
      if (batch[i].done) batch[i].done(prefix);
    }
    flushed_.notify_all();
    batch.clear();
  }
}

}  // namespace gradeflow::store

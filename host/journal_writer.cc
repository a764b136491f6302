#include "host/journal_writer.h"

namespace gradeflow::host {

JournalWriter::JournalWriter(std::function<void(const Capture&)> write) : write_(std::move(write)) {}

JournalWriter::~JournalWriter() { Stop(); }

void JournalWriter::Start() {
  if (thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = false;
  }
  thread_ = std::thread([this] { Run(); });
}

void JournalWriter::Stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void JournalWriter::Hand(std::unique_ptr<Capture> c) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) {  // not written yet: the newer state replaces it, its answers wait on
      auto& older = pending_->answers;  // given first, in their order
      c->answers.insert(c->answers.begin(), std::make_move_iterator(older.begin()),
                        std::make_move_iterator(older.end()));
    }
    pending_ = std::move(c);
  }
  wake_.notify_one();
}

void JournalWriter::AnswerAfterPending(std::vector<Answer>* answers) {
  if (answers->empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto* wait = pending_ ? &pending_->answers : writing_ ? &late_ : nullptr;
    if (wait) {
      for (auto& a : *answers) wait->push_back(std::move(a));
      answers->clear();
      return;
    }
  }
  for (auto& [done, reply] : *answers) done(std::move(reply));
  answers->clear();
}

void JournalWriter::Run() {
  for (;;) {
    std::unique_ptr<Capture> c;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return pending_ || stop_; });
      if (!pending_ && stop_) return;
      c = std::move(pending_);
      writing_ = true;
    }
    write_(*c);
    for (auto& [done, reply] : c->answers) done(std::move(reply));
    // Then the answers of the scans after it that needed no journal, in their order; while
    // there are any, later ones join them (and are not given at once by AnswerAfterPending).
    for (;;) {
      std::vector<Answer> late;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (late_.empty()) {
          writing_ = false;
          break;
        }
        late.swap(late_);
      }
      for (auto& [done, reply] : late) done(std::move(reply));
    }
  }
}

}  // namespace gradeflow::host

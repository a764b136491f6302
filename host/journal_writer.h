#pragma once
/// @file
/// The journal writer: a thread of its own that takes the loop's journal captures (plain
/// values, host/journal.h), has them written (the JSON built and pushed to the recorder, by
/// the `write` function it is given), and only then gives the answers of the requests each one
/// covers — so that an answer never precedes the journal that holds its change, nor the
/// journal of an earlier scan.
///
/// Threads: Hand() and AnswerAfterPending() are called by one thread (the host's loop, or the
/// host's Stop()); `write` and the answers run on the writer's thread, except the answers
/// AnswerAfterPending() gives at once, on the calling thread, when nothing is pending. The
/// loop never waits on the writer: a hand-over replaces a capture not yet taken (one slot).

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "host/journal.h"
#include "host/views.h"

namespace gradeflow::host {

class JournalWriter {
 public:
  /// A request's answer: its callback and its reply.
  using Answer = std::pair<std::function<void(Reply)>, Reply>;
  struct Capture {
    bool clear{false};  ///< no run is unfinished: clear the journal
    Journal journal;    ///< what it holds (unless clear)
    std::vector<Answer> answers;  ///< given after it is written, in their order
  };

  /// `write` is called on the writer's thread for each capture it takes.
  explicit JournalWriter(std::function<void(const Capture&)> write);
  ~JournalWriter();  ///< Stop()
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;

  void Start();
  /// Writes what was handed over and gives its answers, then ends the thread. Start() may
  /// follow.
  void Stop();

  /// Hands a capture over. One not yet taken is replaced by it (the newer state is the one to
  /// keep); the older one's answers are given first, then its own.
  void Hand(std::unique_ptr<Capture> capture);
  /// Answers that need no journal of their own: given after the journal still waiting or being
  /// written, in their order — or at once, here, when there is none. Empties *answers.
  void AnswerAfterPending(std::vector<Answer>* answers);

 private:
  void Run();

  std::function<void(const Capture&)> write_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::unique_ptr<Capture> pending_;
  /// The writer has taken a capture and not yet given its answers: later answers that need no
  /// journal wait in `late_`.
  bool writing_{false};
  std::vector<Answer> late_;
  bool stop_{false};
  std::thread thread_;
};

}  // namespace gradeflow::host

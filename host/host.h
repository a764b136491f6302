#pragma once
/// @file
/// The live host: one control-loop thread that runs, at the base scan period on the wall clock
/// (times a speed factor), the chart instances, the DCS loops and the plant simulation. Other
/// threads (the web server) never touch the loop's state: they read immutable snapshots it
/// publishes (with a monotonic sequence number) and send it requests through a bounded queue.
/// The loop never waits on them. What it publishes and answers is plain values (host/views.h:
/// the snapshot's run views and alarm list, typed outcomes, results and refusals, the plant's
/// and grades' descriptions); web/ writes them as JSON (web/views_json.h) and maps an outcome to
/// an HTTP status. Events are the exception: an event is made once as the JSON object that is
/// its durable form (host/event_log.h).
///
/// Threads (docs/architecture.md, "Threads"; tests/*/ run under ThreadSanitizer in CI):
///  - the loop: the scan, the requests, runs, alarms, trend and event log, snapshots, the
///    journal capture (plain values). Owns every member not marked shared below.
///  - the journal writer (with a recorder): turns a capture into the journal document, pushes
///    it, then calls the Request::done of the requests it covers — so with a recorder a reply
///    comes on this thread; without one, on the loop thread. A reply that needs no journal of
///    its own waits for one still queued or being pushed (host/journal_writer.h).
///  - the recorder's thread (store/recorder.h): writes what was pushed; its callbacks (the web
///    API's answers after their audit entry) run there.
///  - any thread: Submit, snapshot, EventsSince, Trend, the accessors (each under its mutex).
/// One write request over REST thus crosses: a web I/O thread (parse, route, check) → Submit →
/// the loop (apply) → the journal writer (after the journal is pushed) → the recorder (after
/// the audit entry is committed) → the connection's strand (the answer is written).
///
/// Per base scan k (simulated time t_k = k · period, due at wall time start + t_k / speed):
///  1. wait for the absolute deadline of scan k; record the lateness (wake-up time − deadline);
///  then the live core's scan (live/stepper.h), the same as `gradeflow run`'s:
///  2. integrate the plant from t_{k−1} to t_k (plants::Simulator::Advance);
///  3. apply the queued requests (run start, operator commands, tag writes, alarm actions);
///  4. scan the chart instance of the current run (every scan-multiple-th base scan);
///  5. the DCS loops and the plant inputs (plants::Simulator::Control);
///  and after it:
///  6. trend sampling, alarm evaluation, and, every publish period, a new snapshot.
/// RunScans() runs the same scans without the thread and the wall clock.
///
/// One grade change runs per plant unit at a time: a run can be started only when no other run
/// is idle, running or held.
///
/// Durable records (docs/recovery.md): with a store and a recorder the loop pushes, without ever
/// waiting, each run's start, events, trend samples and end, and the recovery journal
/// (host/journal.h) — after each request that changed a run or the plant (before the request is
/// answered), after each scan that emitted events, and every second of plant time while a run is
/// unfinished; it clears the journal when no run is unfinished. Recover() continues from the
/// journal after a crash. With a store, a chart starts only with an approval in force for its
/// content hash.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/command.h"
#include "engine/instance.h"
#include "host/alarms.h"
#include "host/event_log.h"
#include "host/forecast.h"
#include "host/journal.h"
#include "host/journal_writer.h"
#include "host/library_source.h"
#include "host/plant_setup.h"
#include "host/trend_buffer.h"
#include "host/views.h"
#include "io/modbus_map.h"
#include "live/stepper.h"
#include "store/recorder.h"
#include "store/store.h"
#include "tags/tag_table.h"

namespace gradeflow::io {
class ModbusClient;
}

namespace gradeflow::host {

using Json = nlohmann::ordered_json;

struct HostOptions {
  PlantArgs plant;             ///< the plant, its configuration, DCS and start grade
  /// Field I/O (`serve --io modbus --map FILE`, docs/io.md): the plant is a device over Modbus
  /// TCP instead of the simulation. The tag table is then the map's points and the client's
  /// status tags; `plant` still names the model (its grades, and the DCS configuration whose
  /// loops the device carries: a loop is shown when the map has its sp, pv, out and mode);
  /// the start grade, mismatch, disturbances and noise do not apply. The journal then holds
  /// the runs, alarms and the tags' owners, not the plant (the device keeps its own state).
  std::optional<io::ModbusMap> field;
  double period{0.01};         ///< base scan period (s of plant time)
  double speed{1};             ///< plant seconds per wall-clock second
  std::size_t queue_capacity{256};
  double trend_every{0.5};     ///< trend sampling period (s of plant time)
  std::size_t trend_capacity{14400};
  std::size_t event_capacity{100000};
  double publish_every{0.05};  ///< snapshot publication period (s of wall-clock time)
  double deviation_band{1.0};  ///< deviation alarm: |pv − sp| of a loop the chart drives [pv unit]
  bool realtime{false};        ///< try SCHED_FIFO for the loop thread (needs the privilege)
  /// Durable records (non-owning; both outlive the host). With a store: approvals are checked
  /// at run start, and Recover() reads the journal. With a recorder: runs, events, trends and
  /// the journal are recorded.
  store::Store* store{nullptr};
  store::Recorder* recorder{nullptr};
};

/// What Recover() did.
struct RecoveryReport {
  bool ok{true};          ///< false: the journal was refused (the server must not start)
  bool restored{false};   ///< the plant, the DCS and the unfinished runs were restored
  bool discarded{false};  ///< a journal that did not fit was discarded (and audited)
  std::vector<std::string> messages;  ///< what happened, or why the journal was refused
};

/// Lateness of the scans against their absolute deadlines, and the loop's own work per scan
/// (wake-up to the end of the scan: plant, requests, chart, DCS, trend, alarms, records), in µs.
struct LatencyStats {
  double p50_us{0}, p99_us{0}, max_us{0};
  double work_p50_us{0}, work_p99_us{0}, work_max_us{0};
  std::int64_t scans{0};
  std::int64_t overruns{0};  ///< scans that started later than one period
};

struct TagValue {
  double value{0};
  double timestamp{0};
  tags::Quality quality{tags::Quality::kGood};
  std::string owner;  ///< the claimant ("" nobody)
  std::string writer; ///< the last writer
  bool writable{true};
};

/// What the loop publishes. Immutable once published.
struct Snapshot {
  std::uint64_t seq{0};        ///< +1 per publication
  std::uint64_t event_seq{0};  ///< sequence number of the newest event
  double time{0};              ///< plant time of the last scan
  std::int64_t scan{0};
  std::int64_t published_ns{0};  ///< steady clock at publication
  std::vector<TagValue> tags;    ///< in table order (Host::tag_info)
  /// Every run, oldest first. A run unchanged since the previous publication keeps its
  /// pointer (web/ sends only the changed ones).
  std::vector<std::shared_ptr<const RunView>> runs;
  /// The alarm list; the same pointer while it does not change.
  std::shared_ptr<const std::vector<Alarm>> alarms;
  LatencyStats loop;
  std::size_t queue_length{0};
  std::string current_grade;   ///< the grade the plant is at; empty: between grades
  std::string plant_error;     ///< non-empty when the simulation failed
  /// With field I/O: the device ("modbus 127.0.0.1:1502"), whether it is connected, and the
  /// client's counts (docs/io.md). Empty device: the plant is simulated.
  struct Field {
    std::string device;
    bool connected{false};
    std::uint64_t connects{0}, polls{0}, failed_polls{0}, writes{0}, refused_writes{0};
    std::string last_error;
  } field;
};

/// A request to the control loop.
struct Request {
  using Op = RequestOp;
  Op op{Op::kCommand};
  std::string run;              ///< kCommand
  std::string chart;            ///< kStartRun: library id
  charts::Mode mode{charts::Mode::kAuto};
  bool start{true};
  engine::Command command;      ///< kCommand
  std::vector<std::pair<std::string, double>> writes;  ///< kWriteTags, in order
  bool takeover{false};
  std::int64_t alarm{0};        ///< kAlarm
  std::string action;           ///< kAlarm: acknowledge, shelve, unshelve
  double duration{3600};        ///< kAlarm shelve (s of plant time)
  std::string user, reason;
  /// Called once, on the thread the header's map names (or at once when the host stops first).
  std::function<void(Reply)> done;
  /// Applied at the next scan when this request succeeds (e.g. a loop's manual output after
  /// its switch to manual, which the DCS takes at its next execution); it answers instead.
  std::shared_ptr<Request> next;
  /// kWriteTags: a tag locked by its source is waited for (retried each scan) for up to this
  /// long (s of plant time) instead of being refused at once.
  double wait_unlock{0};
};

class Host {
 public:
  /// Builds the plant simulation at its start grade and solves the plant's grades.
  /// @returns nullptr with the reasons in *errors.
  static std::unique_ptr<Host> Create(const HostOptions& options, std::vector<std::string>* errors);
  ~Host();
  Host(const Host&) = delete;
  Host& operator=(const Host&) = delete;

  /// The catalog the library's charts are checked against.
  charts::TagCatalog Catalog() const { return catalog_; }
  /// Sets the charts the host can run. Only before Start().
  void SetLibrary(LibrarySource library) { library_ = std::move(library); }
  const LibrarySource& library() const { return library_; }

  /// With a store: continues from its recovery journal, if any (after SetLibrary, before
  /// Start): restores the plant, the DCS, the host's alarms and counters, and every unfinished
  /// run with its state; a run that was running is restored held, with an event "restored
  /// after restart" noting the downtime. A journal that does not fit (another plant, DCS or
  /// scan period, a chart missing or changed) is refused (ok false) and nothing is changed;
  /// with `discard_unfitting` it is discarded instead, its runs are ended as aborted in the
  /// store, and an audit entry "journal.discard" says so. Run ids continue after the store's.
  RecoveryReport Recover(bool discard_unfitting);

  /// Starts the loop thread (publishes the first snapshot before returning).
  void Start();
  /// Without the loop thread (instead of Start(), and without a recorder): runs the next n base
  /// scans at once, on simulated time — the live core driven headless, as a test or a tool
  /// does. Requests submitted before are handled at the first of them; then a snapshot is
  /// published. @throws std::logic_error while the loop thread runs, or with a recorder.
  void RunScans(std::int64_t n);
  /// Stops the loop thread; pending requests are answered kUnavailable.
  void Stop();

  /// Queues a request. @returns false (and does not call done) when the queue is full. After
  /// Stop(), answers it kUnavailable at once.
  /// With a store, a kStartRun of a chart without an approval in force for its content hash is
  /// answered kForbidden at once (on the calling thread).
  bool Submit(Request request);

  /// Records the recorder refused because its queue was full (counted on the loop thread).
  std::int64_t records_dropped() const { return records_dropped_.load(); }

  /// The latest snapshot (never null after Start()).
  std::shared_ptr<const Snapshot> snapshot() const;
  /// Called on the loop thread after each publication (keep it short: post and return).
  void SetPublishCallback(std::function<void()> f);

  /// Events with sequence number > since (of one run, or all when run is empty), at most
  /// `limit`, oldest first. *last: the newest sequence number.
  std::vector<Json> EventsSince(std::uint64_t since, std::size_t limit, const std::string& run,
                                std::uint64_t* last) const;
  /// Trend samples with since <= t <= until, a series per tag in table order (tag_info()).
  TrendWindow Trend(double since, double until) const { return trend_->Between(since, until); }

  // Immutable descriptions (any thread).
  const std::vector<tags::TagInfo>& tag_info() const { return tag_info_; }
  std::optional<std::size_t> FindTag(const std::string& name) const;
  /// Who writes a tag, in words ("plant", "dcs", "chart or operator").
  const std::string& tag_writer_role(std::size_t i) const { return tag_role_[i]; }
  /// Why a tag is read-only ("is measured by the plant"); empty when it can be written.
  const std::string& tag_read_only(std::size_t i) const { return tag_read_only_[i]; }
  const PlantView& plant_view() const { return plant_view_; }
  const std::vector<GradeView>& grade_views() const { return grade_views_; }
  /// The DCS's controller blocks (its MPCs), in configuration order.
  const std::vector<BlockView>& block_views() const { return block_views_; }
  const plants::DcsConfig& dcs() const { return setup_.dcs; }
  /// Loop output limits.
  double loop_out_min(std::size_t k) const { return loop_lo_[k]; }
  double loop_out_max(std::size_t k) const { return loop_hi_[k]; }
  /// With field I/O: the device the plant is reached at ("modbus HOST:PORT"); empty otherwise.
  const std::string& field_device() const { return field_device_; }
  const HostOptions& options() const { return options_; }
  bool realtime_active() const { return realtime_active_.load(); }

 private:
  struct Run;
  struct Lateness;

  explicit Host(const HostOptions& options);
  void Loop();
  void ScanOnce(std::int64_t k);
  void Handle(Request& r);
  Reply StartRun(const Request& r);
  Reply Command(const Request& r);
  /// A what-if of a manual action on its own thread; answers from there. @returns the refusal
  /// when there is nothing to forecast (and nothing was started).
  std::optional<Reply> Preview(Request& r);
  Reply WriteTags(const Request& r);
  Reply AlarmAction(const Request& r);
  void DrainEvents(Run& run);
  /// Starts the forecast of a run whose change has just begun (host/forecast.h) on its own
  /// thread, from a copy of the state of this scan; TakeForecast adds it to the run's
  /// predicted tables in a later scan.
  void StartForecast(const Run& run);
  void TakeForecast();
  void NoteEnded(Run& run);
  void Record(store::Record record);
  /// Hands the journal writer a capture when one is due (or a clearing), with the answers of
  /// this scan.
  void UpdateJournal();
  /// Writes a capture (on the journal writer's thread): the document, pushed to the recorder.
  void WriteJournal(const JournalWriter::Capture& c);
  /// @returns false with *why when the journal does not fit; nothing is changed then.
  bool RestoreJournal(const Json& journal, std::vector<std::string>* notes, std::string* why);
  /// Clears the journal (Recover with --discard-journal), ends the unfinished runs as aborted
  /// and audits it. `journal` may be empty (one that could not be read).
  RecoveryReport DiscardJournal(const Json& journal, const std::string& refusal,
                                const std::string& runs_text, RecoveryReport rep);
  void AddEvent(Json e, const std::string& run);
  void SampleTrend();
  void EvaluateAlarms();
  void Publish();
  /// The run as displays show it; `parts` of its transitions are compiled at the first call.
  /// A transition's condition, whole and part by part, on `slots`.
  WaitingOn Evaluate(const Run& run, charts::Index t, const double* slots) const;
  /// After a scan that ran and ended held (an advance, a breakpoint): what it did, and why.
  void ReportScan(Run& run);
  RunView MakeView(const Run& run) const;
  /// Publishes the run's view at once (a reply carries it, and the next snapshot agrees).
  void RefreshView(Run& run);
  Run* FindRun(const std::string& id);
  Run* CurrentRun();
  std::string CurrentGrade() const;

  HostOptions options_;
  tags::TagTable table_;
  PlantSetup setup_;
  charts::TagCatalog catalog_;
  LibrarySource library_;
  std::vector<tags::TagInfo> tag_info_;
  std::vector<std::string> tag_role_;
  std::vector<std::string> tag_read_only_;
  PlantView plant_view_;
  std::vector<GradeView> grade_views_;
  std::vector<BlockView> block_views_;
  JournalPlant journal_plant_;  ///< what this server's journal fits
  std::vector<plants::Grade> grades_;

  /// Per DCS loop (dcs().loops): its set point and measurement tags, its alarm tag if any.
  struct LoopTags {
    std::size_t sp{0}, pv{0};
    std::optional<std::size_t> alarm;
  };
  std::vector<LoopTags> loop_tags_;
  std::vector<double> loop_lo_, loop_hi_;
  /// Field I/O: the plant's states' tags (for the current grade; empty when the map lacks one)
  /// and io.connected.
  std::vector<std::size_t> state_tags_;
  std::size_t connected_tag_{0};
  std::vector<bool> write_only_;  ///< per tag: a point the device is only written
  static constexpr double kNotBad = -1e300;
  std::vector<double> bad_since_;  ///< per tag: plant time its quality turned bad, kNotBad when good
  double disconnected_since_{kNotBad};  ///< plant time the device's connection went down
  std::string field_device_;
  std::unique_ptr<io::ModbusClient> field_client_;
  bool field_started_{false};

  /// Create() with field I/O: the map's tags, the model, the loops the device carries.
  bool CreateField(std::vector<std::string>* errors);
  /// Starts the field client's thread (Start, RunScans).
  void StartField();
  /// Stops it: what is queued is sent first; a write the device never confirmed is an event.
  void StopField();

  // Loop state (loop thread only, after Start).
  std::unique_ptr<live::Process> process_;
  std::unique_ptr<live::Stepper> stepper_;  ///< the scan, shared with `gradeflow run`
  bool stepped_{false};                     ///< Start() or RunScans() has begun (took the first trend sample)
  std::vector<std::unique_ptr<Run>> runs_;
  AlarmList alarms_;
  std::vector<AlarmEvent> alarm_events_;  ///< scratch of an evaluation (keeps its capacity)
  std::int64_t scan_{0};
  std::int64_t next_scan_{0};  ///< 0 at a fresh start (scan 0 runs at t = 0), else scan_ + 1
  double now_{0};
  std::string plant_error_;
  std::unique_ptr<Lateness> lateness_;
  std::unique_ptr<Lateness> work_time_;  ///< scan work time, same histogram
  double next_trend_{0};
  std::int64_t last_publish_ns_{0};
  std::shared_ptr<const std::vector<Alarm>> alarms_view_;
  std::vector<Request> work_;
  std::int64_t next_run_{1};
  // Durable records (loop thread).
  bool journal_due_{false};     ///< a journal is to be pushed at the end of this scan
  bool journal_saved_{false};   ///< the store holds a journal (pushed and not cleared)
  double last_journal_t_{0};
  std::uint64_t journal_event_seq_{0};
  double last_drop_t_{-1e300};
  std::int64_t failed_seen_{0};
  double last_fail_t_{-1e300};
  std::string fail_message_;
  /// Answers held until the journal of the scan that applied them is pushed.
  std::vector<JournalWriter::Answer> replies_;
  std::atomic<std::int64_t> records_dropped_{0};
  std::int64_t dropped_seen_{0};
  // The journal writer (with a recorder): the loop captures plain values (cheap) and hands
  // them over; the writer builds the JSON, pushes it to the recorder, then gives the answers it
  // covers (host/journal_writer.h).
  std::unique_ptr<JournalWriter> journal_writer_;

  // Shared.
  mutable std::mutex queue_mutex_;
  std::vector<Request> queue_;
  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const Snapshot> snapshot_;
  std::uint64_t snapshot_seq_{0};
  std::mutex callback_mutex_;
  std::function<void()> on_publish_;
  EventLog events_;
  std::unique_ptr<TrendBuffer> trend_;  ///< made with the tag table (Create)
  std::atomic<bool> stop_{false};
  bool stopped_{false};  ///< Stop() has stopped the loop thread: Submit answers at once (queue_mutex_)
  std::atomic<bool> realtime_active_{false};
  std::thread thread_;
  // The forecast of the latest change (host/forecast.h): one at a time, on its own thread.
  std::thread forecast_thread_;
  std::mutex forecast_mutex_;
  std::optional<std::pair<std::string, Forecast>> forecast_done_;  ///< run id, forecast
  std::atomic<bool> forecast_ready_{false};
  std::atomic<bool> forecast_cancel_{false};  ///< stops the running forecast at its next scan
  std::string forecast_due_;  ///< the run whose forecast starts after this scan's DCS part
  // What-ifs of manual actions (Preview): one at a time, on a thread of their own.
  std::thread preview_thread_;
  std::atomic<bool> preview_busy_{false};
  std::atomic<bool> preview_cancel_{false};
};

}  // namespace gradeflow::host

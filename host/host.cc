#include "host/host.h"
#include "base/text.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <iterator>
#include <stdexcept>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>

#include "engine/json.h"
#include "host/block_view.h"
#include "host/journal.h"
#include "io/modbus_client.h"
#include "mpc/dcs_block.h"

namespace gradeflow::host {

namespace {

using engine::CommandKind;
using engine::RunState;

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void SleepUntilNs(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}



bool Terminal(RunState s) {
  return s == RunState::kComplete || s == RunState::kStopped || s == RunState::kAborted;
}

std::string RoleOf(const std::string& name, const plants::Simulator& sim) {
  const auto dot = name.find('.');
  if (dot != std::string::npos) {
    const std::string field = name.substr(dot + 1);
    // A loop's L.pv, L.alarm and a block's status tags are the DCS's alone (read-only).
    const auto k = sim.table().Find(name);
    if (field == "pv" || field == "alarm" || (k && !sim.table().read_only(*k).empty())) return "dcs";
    const bool out = field == "out" || (field.size() > 4 && field.compare(field.size() - 4, 4, "_out") == 0);
    if (out) return "dcs (auto); operator or chart (manual)";
    return "chart or operator";
  }
  const plants::Plant& p = sim.plant();
  if (int j = p.FindInput(name); j >= 0)
    return sim.dcs().driver(j) >= 0 ? "plant (driven by " + sim.dcs().driver_name(j) + " of the DCS)" : "chart or operator";
  return "plant";
}

/// The refusal (kConflict) of a start whose chart begins at another grade than the one the
/// plant is at (CurrentGrade()), or nullopt when the chart names no from-grade or the plant is
/// at it.
std::optional<Reply> GradeRefusal(const std::string& chart, const std::string& from,
                                  const std::string& current) {
  if (from.empty() || from == current) return std::nullopt;
  Reply r = Refused(Outcome::kConflict,
                    "chart '" + chart + "' starts from grade " + from + ", but the plant is " +
                        (current.empty() ? std::string("between grades (no grade's stationary "
                                                       "levels within 0.1 cm)")
                                         : "at grade " + current) +
                        "; nothing was started",
                    "chart");
  r.refusal.grade = GradeMismatch{from, current};
  return r;
}

/// An alarm's change as an "alarm-state" event (docs/api.md): raised with its message, an
/// operator's action with who and why, a clearing with neither.
Json AlarmEventJson(const AlarmEvent& e) {
  Json j{{"t", e.t}, {"type", "alarm-state"}, {"alarm", e.alarm}, {"kind", e.kind},
         {"source", e.source}, {"state", e.state}};
  if (!e.action.empty()) {
    j["action"] = e.action;
    j["user"] = e.user;
    j["reason"] = e.reason;
  } else if (e.state == "unack") {
    j["message"] = e.message;
  }
  return j;
}

}  // namespace

/// Lateness histogram: 1 µs bins up to 50 ms, then one overflow bin.
struct Host::Lateness {
  static constexpr std::size_t kBins = 50000;
  std::vector<std::int64_t> bins = std::vector<std::int64_t>(kBins + 1, 0);
  std::int64_t count{0}, overruns{0};
  double max_us{0};
  void Add(double us, double period_us) {
    const auto b = static_cast<std::size_t>(std::clamp(us, 0.0, static_cast<double>(kBins)));
    ++bins[b];
    ++count;
    if (us > max_us) max_us = us;
    if (us > period_us) ++overruns;
  }
  double Percentile(double q) const {
    if (count == 0) return 0;
    const auto target = static_cast<std::int64_t>(std::ceil(q * static_cast<double>(count)));
    std::int64_t acc = 0;
    for (std::size_t i = 0; i < bins.size(); ++i) {
      acc += bins[i];
      if (acc >= target) return static_cast<double>(i);
    }
    return max_us;
  }
  void Reset() {
    std::fill(bins.begin(), bins.end(), 0);
    count = overruns = 0;
    max_us = 0;
  }
};

struct Host::Run {
  std::string id;
  std::string chart_id;
  std::string chart_hash;  ///< content hash of the chart file at the start
  std::string mode;        ///< the start mode
  std::string user;        ///< who started it
  std::string from_grade, to_grade;
  double started_wall{0};  ///< Unix s
  std::unique_ptr<engine::Instance> instance;
  double started{0};
  std::optional<double> ended;
  /// Plant time the change itself began: the first firing (the start acknowledged, in
  /// semi-automatic mode). None before.
  std::optional<double> change_started;
  /// Seconds of plant time spent held, and spent waiting for an acknowledgement (running,
  /// with a request not yet acknowledged): the part of the elapsed time the plan does not have.
  double held{0}, waited{0};
  double accounted_at{NAN};  ///< plant time held and waited are counted to
  bool was_held{false}, was_waiting{false};  ///< the run as it was then
  /// Function tables placed at the clock time their step became active (copy-on-write).
  PredictedTables predicted = std::make_shared<const std::vector<PredictedTable>>();
  std::shared_ptr<const RunView> view;  ///< last published form
  bool dirty{true};
  /// The parts of each transition's condition as the drawing splits them (its top-level
  /// `and`s), compiled against the chart's slots: built at the first publication, evaluated at
  /// each one (never in the scan). Per transition; an empty program is a part that did not
  /// compile (its value is unknown).
  struct ConditionPart {
    std::string source;
    std::optional<expr::Program> program;
  };
  mutable std::vector<std::vector<ConditionPart>> parts;
  mutable bool parts_built{false};
  std::optional<ScanReport> last_scan;
  std::int64_t reported_scan{-1};
};

Host::Host(const HostOptions& options)
    : options_(options), lateness_(std::make_unique<Lateness>()), work_time_(std::make_unique<Lateness>()),
      events_(options.event_capacity, options.store) {
  if (options_.recorder)
    journal_writer_ = std::make_unique<JournalWriter>([this](const JournalWriter::Capture& c) { WriteJournal(c); });
}

Host::~Host() { Stop(); }

std::unique_ptr<Host> Host::Create(const HostOptions& options, std::vector<std::string>* errors) {
  if (!(options.period > 0) || !std::isfinite(options.period)) {
    errors->push_back("the base scan period must be a positive number of seconds");
    return nullptr;
  }
  if (!(options.speed > 0) || !std::isfinite(options.speed)) {
    errors->push_back("the speed must be a positive number");
    return nullptr;
  }
  std::unique_ptr<Host> h(new Host(options));
  if (!options.field) {
    if (!BuildPlant(options.plant, true, &h->table_, &h->setup_, errors)) return nullptr;
    for (const auto& w : h->setup_.warnings) errors->push_back(w);
    h->process_ = std::make_unique<live::SimulatedProcess>(h->setup_.sim.get());
    const plants::Dcs& dcs = h->setup_.sim->dcs();
    for (std::size_t k = 0; k < dcs.num_loops(); ++k) {
      h->loop_tags_.push_back({dcs.tags(k).sp, dcs.tags(k).measured, dcs.tags(k).alarm});
      h->loop_lo_.push_back(dcs.out_min(k));
      h->loop_hi_.push_back(dcs.out_max(k));
    }
    for (std::size_t i = 0; i < h->table_.size(); ++i)
      h->tag_role_.push_back(RoleOf(h->table_.info(i).name, *h->setup_.sim));
  } else if (!h->CreateField(errors)) {
    return nullptr;
  }
  h->stepper_ = std::make_unique<live::Stepper>(options.period, h->process_.get(), 0);
  h->catalog_ = h->table_.Catalog();
  for (std::size_t i = 0; i < h->table_.size(); ++i) {
    h->tag_info_.push_back(h->table_.info(i));
    h->tag_read_only_.push_back(h->table_.read_only(i));
  }
  h->trend_ = std::make_unique<TrendBuffer>(h->table_.size(), options.trend_capacity);
  const plants::Plant& p = *h->setup_.nominal;
  PlantView& pv = h->plant_view_;
  pv.plant = p.name();
  pv.config = p.config();
  pv.dcs = h->setup_.dcs.name;
  pv.start_grade = h->setup_.grade.name;
  pv.period = options.period;
  pv.speed = options.speed;
  pv.states = p.states();
  pv.inputs = p.inputs();
  pv.outputs = p.outputs();
  h->journal_plant_ = {pv.plant, pv.config, pv.dcs, pv.start_grade, h->field_device_};
  try {
    h->grades_ = p.SolveGrades();
  } catch (const std::exception& e) {
    errors->push_back(std::string("grades: ") + e.what());
  }
  auto named = [](const std::vector<plants::Quantity>& qs, const Eigen::VectorXd& v) {
    NamedValues o;
    for (std::size_t i = 0; i < qs.size(); ++i) o.emplace_back(qs[i].name, v(static_cast<Eigen::Index>(i)));
    return o;
  };
  for (const auto& g : h->grades_) {
    GradeView gv;
    gv.name = g.name;
    gv.description = g.description;
    gv.x = named(p.states(), g.x);
    gv.u = named(p.inputs(), g.u);
    gv.y = named(p.outputs(), g.y);
    tags::TagTable t;
    plants::SimulatorOptions so;
    so.integrator = h->setup_.dcs.integrator;
    so.blocks = mpc::MakeDcsBlock;
    try {
      plants::Simulator sim(p, h->setup_.dcs, so, &t);
      sim.Start(0, g);
      NamedValues tv;
      for (std::size_t i = 0; i < t.size(); ++i) tv.emplace_back(t.info(i).name, t.value(i));
      gv.tags = std::move(tv);
    } catch (const std::exception&) {
      // no tag values for a grade the simulator cannot start at
    }
    h->grade_views_.push_back(std::move(gv));
  }
  for (const plants::DcsBlockConfig& b : h->setup_.dcs.blocks) {
    try {
      h->block_views_.push_back(MakeBlockView(b));
    } catch (const std::exception& e) {  // the simulator made the block: this does not happen
      errors->push_back(b.where + ": " + e.what());
      return nullptr;
    }
  }
  return h;
}

bool Host::CreateField(std::vector<std::string>* errors) {
  const io::ModbusMap& map = *options_.field;
  const PlantArgs& a = options_.plant;
  if (!a.grade.empty() || !a.mismatch.empty() || !a.disturb.empty() || !a.noise.empty()) {
    errors->push_back("with field I/O the plant is the device: --grade, --mismatch, --disturb and "
                      "--noise apply to a simulated plant only");
    return false;
  }
  // The model (grades, the DCS configuration): built on a table of its own, never run.
  tags::TagTable model_table;
  if (!BuildPlant(a, false, &model_table, &setup_, errors)) return false;
  setup_.sim.reset();
  if (!io::DeclareTags(map, &table_, errors)) return false;
  io::DeclareStatusTags(&table_);
  connected_tag_ = *table_.Find("io.connected");
  field_device_ = "modbus " + map.device.host + ":" + std::to_string(map.device.port);

  // The DCS's loops the device carries (its tags L.sp, L.pv, L.out, L.mode are in the map);
  // its controller blocks (an MPC) would run in the device: not shown here.
  plants::DcsConfig& dcs = setup_.dcs;
  std::vector<plants::LoopConfig> kept;
  for (const auto& l : dcs.loops) {
    std::vector<std::string> missing;
    for (const char* f : {"sp", "pv", "out", "mode"})
      if (!table_.Find(l.name + "." + f)) missing.push_back(l.name + "." + f);
    if (!missing.empty()) {
      setup_.warnings.push_back("warning: loop " + l.name + " of DCS '" + dcs.name + "' is not shown: the map has no " +
                                JoinNames(missing));
      continue;
    }
    LoopTags lt;
    lt.sp = *table_.Find(l.name + ".sp");
    lt.pv = *table_.Find(l.name + ".pv");
    lt.alarm = table_.Find(l.name + ".alarm");
    loop_tags_.push_back(lt);
    // The output's limits: the map's bounds of L.out, else the loop's, else the input's.
    const tags::TagInfo& out = table_.info(*table_.Find(l.name + ".out"));
    double lo = l.out_min, hi = l.out_max;
    if (const int j = setup_.nominal->FindInput(l.output); j >= 0) {
      if (std::isnan(lo)) lo = setup_.nominal->inputs()[static_cast<std::size_t>(j)].min;
      if (std::isnan(hi)) hi = setup_.nominal->inputs()[static_cast<std::size_t>(j)].max;
    }
    loop_lo_.push_back(out.min ? *out.min : lo);
    loop_hi_.push_back(out.max ? *out.max : hi);
    kept.push_back(l);
  }
  dcs.loops = std::move(kept);
  for (const auto& b : dcs.blocks)
    setup_.warnings.push_back("warning: controller block " + b.name + " of DCS '" + dcs.name +
                              "' is not shown: with field I/O it runs in the device");
  dcs.blocks.clear();
  for (const auto& w : setup_.warnings) errors->push_back(w);

  // The plant's states, for the grade the plant is at.
  for (const auto& q : setup_.nominal->states()) {
    const auto i = table_.Find(q.name);
    if (!i) {
      state_tags_.clear();
      errors->push_back("warning: the map has no tag " + q.name + " (a state of " + setup_.nominal->name() +
                        "): the plant's grade is not known, so charts that start from a grade are refused");
      break;
    }
    state_tags_.push_back(*i);
  }
  for (std::size_t i = 0; i < table_.size(); ++i) {
    const std::string& name = table_.info(i).name;
    const io::Point* point = nullptr;
    for (const auto& p : map.points)
      if (p.tag == name) point = &p;
    write_only_.push_back(point && !io::Reads(point->access));
    if (!point) tag_role_.push_back("gradeflow (the connection to the device)");
    else if (!io::Writes(point->access)) tag_role_.push_back("device (read over Modbus)");
    else tag_role_.push_back(std::string("chart or operator (written to the device") +
                             (io::Reads(point->access) ? ", which may change it too)" : ")"));
  }
  bad_since_.assign(table_.size(), kNotBad);
  field_client_ = std::make_unique<io::ModbusClient>(map);
  process_ = std::make_unique<io::FieldProcess>(field_client_.get(), &table_, [this](double t, const std::string& what) {
    Run* run = CurrentRun();
    const bool live = run && !Terminal(run->instance->state().run_state);
    AddEvent(Json{{"t", t}, {"type", "io"}, {"device", field_device_}, {"message", what}}, live ? run->id : "");
  });
  return true;
}

void Host::StartField() {
  if (field_client_ && !field_started_) {
    field_client_->Start();
    field_started_ = true;
  }
}

std::optional<std::size_t> Host::FindTag(const std::string& name) const {
  for (std::size_t i = 0; i < tag_info_.size(); ++i)
    if (tag_info_[i].name == name) return i;
  return std::nullopt;
}

void Host::Start() {
  if (thread_.joinable()) return;
  stop_ = false;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stopped_ = false;
  }
  // Plant time and scan count continue from where they are: scan 0 comes first (its trend
  // sample too), or the scan after a restored journal's.
  if (!stepped_) {  // not after RunScans, which took this sample already
    next_trend_ = now_;
    if (next_scan_ > 0) SampleTrend();
  }
  stepped_ = true;
  StartField();
  EvaluateAlarms();
  Publish();
  if (journal_writer_) journal_writer_->Start();
  thread_ = std::thread([this] { Loop(); });
}

void Host::RunScans(std::int64_t n) {
  if (thread_.joinable()) throw std::logic_error("Host::RunScans: the loop thread is running");
  if (options_.recorder) throw std::logic_error("Host::RunScans: not with a recorder");
  StartField();
  if (!stepped_) {
    stepped_ = true;
    next_trend_ = now_;
    if (next_scan_ > 0) SampleTrend();
    EvaluateAlarms();
    Publish();
  }
  for (std::int64_t i = 0; i < n; ++i) ScanOnce(next_scan_);
  Publish();
}

void Host::StopField() {
  if (field_started_) {
    // The last scan's writes go out before the connection closes; what the device never got
    // is said in the event log.
    field_client_->Stop();
    field_started_ = false;
    for (const auto& tag : field_client_->Unconfirmed()) {
      Run* run = CurrentRun();
      const bool live = run && !Terminal(run->instance->state().run_state);
      AddEvent(Json{{"t", now_}, {"type", "io"}, {"device", field_device_},
                    {"message", "the write of " + tag + " was not confirmed by the device before the server stopped"}},
               live ? run->id : "");
    }
  }
}

void Host::Stop() {
  preview_cancel_ = true;
  if (preview_thread_.joinable()) preview_thread_.join();
  if (!thread_.joinable()) {
    if (forecast_thread_.joinable()) forecast_thread_.join();
    if (forecast_ready_.load()) TakeForecast();
    StopField();  // (after RunScans)
    return;
  }
  stop_ = true;
  thread_.join();
  if (forecast_thread_.joinable()) forecast_thread_.join();  // a forecast finishes (milliseconds)
  if (forecast_ready_.load()) TakeForecast();  // journalled below with its run
  StopField();
  // A clean stop saves the journal as the loop left it, so that a restart continues exactly.
  if (options_.recorder) {
    journal_due_ = true;
    UpdateJournal();
    journal_writer_->AnswerAfterPending(&replies_);
    journal_writer_->Stop();
  }
  Publish();  // the last snapshot shows the state the loop stopped in
  std::vector<Request> left;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stopped_ = true;
    left.swap(queue_);
  }
  for (auto& r : left)
    if (r.done) {
      Reply reply = Refused(Outcome::kUnavailable, "the control loop has stopped");
      reply.op = r.op;
      r.done(std::move(reply));
    }
}

bool Host::Submit(Request request) {
  if (request.op == Request::Op::kStartRun && options_.store) {
    // The approval check reads the store: here, on the caller's thread, never on the loop's.
    if (const LibraryChart* lc = library_.Find(request.chart)) {
      std::string error;
      const auto approval = options_.store->FindApproval(lc->hash, &error);
      if (!approval) {
        Reply reply;
        if (!error.empty()) {
          reply = Refused(Outcome::kUnavailable, "cannot check the approval of chart '" + lc->id + "': " + error);
        } else {
          reply = Refused(Outcome::kForbidden, "chart '" + lc->id + "' (sha256 " + lc->hash.substr(0, 12) +
                                                   "\u2026) is not approved; an engineer approves it with "
                                                   "`gradeflow approve`",
                          "chart");
          reply.refusal.chart_hash = lc->hash;
        }
        reply.op = RequestOp::kStartRun;
        if (request.done) request.done(std::move(reply));
        return true;
      }
    }
  }
  std::unique_lock<std::mutex> lock(queue_mutex_);
  if (stopped_) {
    // After Stop: answered at once, never queued for a loop that will not run.
    lock.unlock();
    Reply reply = Refused(Outcome::kUnavailable, "the control loop has stopped");
    reply.op = request.op;
    if (request.done) request.done(std::move(reply));
    return true;
  }
  if (queue_.size() >= options_.queue_capacity) return false;
  queue_.push_back(std::move(request));
  return true;
}

std::shared_ptr<const Snapshot> Host::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return snapshot_;
}

void Host::SetPublishCallback(std::function<void()> f) {
  // Waits for a call in progress, so the old callback is not running once this returns.
  std::lock_guard<std::mutex> lock(callback_mutex_);
  on_publish_ = std::move(f);
}

void Host::Loop() {
  if (options_.realtime) {
    sched_param sp{};
    sp.sched_priority = 50;
    realtime_active_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  const double wall_period_ns = options_.period / options_.speed * 1e9;
  const std::int64_t start = SteadyNs();
  const std::int64_t k0 = next_scan_;  // 0, or the one after a restored journal's
  for (std::int64_t k = k0; !stop_; ++k) {
    const std::int64_t deadline =
        start + static_cast<std::int64_t>(static_cast<double>(k - k0) * wall_period_ns);
    SleepUntilNs(deadline);
    const std::int64_t woke = SteadyNs();
    lateness_->Add(static_cast<double>(woke - deadline) / 1000.0, wall_period_ns / 1000.0);
    ScanOnce(k);
    work_time_->Add(static_cast<double>(SteadyNs() - woke) / 1000.0, wall_period_ns / 1000.0);
  }
}

void Host::ScanOnce(std::int64_t k) {
  // The live core's scan (live/stepper.h), the same as `gradeflow run`'s.
  const double t = stepper_->TimeOfScan(k);
  // 1. The plant, from the previous scan to this one.
  if (!stepper_->Begin(k)) {
    plant_error_ = std::string("plant simulation failed at t = ") + FormatSignificant(t, 6) + " s: " +
                   stepper_->failure();
    AddEvent(Json{{"t", t}, {"type", "error"}, {"message", plant_error_}}, "");
  }
  scan_ = k;
  now_ = t;
  next_scan_ = k + 1;
  // 2. Requests.
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    work_.swap(queue_);
  }
  for (auto& r : work_) Handle(r);
  work_.clear();
  // 3. The chart of the current run.
  Run* current = CurrentRun();
  stepper_->SetChart(current ? current->instance.get() : nullptr);
  stepper_->ScanCharts([&](engine::Instance&, RunState before) {
    DrainEvents(*current);
    const RunState after = current->instance->state().run_state;
    if (!Terminal(before) && Terminal(after)) {
      current->ended = t;
      NoteEnded(*current);
    }
    current->dirty = true;
  });
  // The plant time since the last scan, as the run was then (held, or running with a request
  // not yet acknowledged); and how it is now, for the time to the next scan. Every base scan,
  // whether or not the chart was due in it.
  if (current) {
    Run& r = *current;
    if (!std::isnan(r.accounted_at) && t > r.accounted_at) {
      if (r.was_held) r.held += t - r.accounted_at;
      else if (r.was_waiting) r.waited += t - r.accounted_at;
    }
    r.accounted_at = t;
    const auto& st = r.instance->state();
    r.was_held = st.run_state == RunState::kHeld;
    r.was_waiting = false;
    if (st.run_state == RunState::kRunning)
      for (const auto& rq : st.requests) r.was_waiting = r.was_waiting || !rq.acknowledged;
  }
  // 4. DCS and plant inputs.
  stepper_->End();
  if (!forecast_due_.empty()) {
    if (current && current->id == forecast_due_ && !Terminal(current->instance->state().run_state))
      StartForecast(*current);
    forecast_due_.clear();
  }
  if (forecast_ready_.load(std::memory_order_acquire)) TakeForecast();
  // 5. Trend, alarms, publication.
  if (t + options_.period / 2 >= next_trend_) SampleTrend();
  if (k % 10 == 0) EvaluateAlarms();
  // 6. Durable records: the journal, then the answers to the requests it covers.
  if (options_.recorder) {
    UpdateJournal();
    // No journal this scan (nothing changed): answer now, or after a journal still queued or
    // still being pushed (an answer never precedes the journal of an earlier scan).
    journal_writer_->AnswerAfterPending(&replies_);
  }
  const std::int64_t now_ns = SteadyNs();
  if (static_cast<double>(now_ns - last_publish_ns_) >= options_.publish_every * 1e9) Publish();
}

Host::Run* Host::FindRun(const std::string& id) {
  for (auto& r : runs_)
    if (r->id == id) return r.get();
  return nullptr;
}

Host::Run* Host::CurrentRun() {
  return runs_.empty() ? nullptr : runs_.back().get();
}

void Host::Handle(Request& r) {
  if (r.op == Request::Op::kWriteTags && r.wait_unlock > 0) {
    bool locked = false;
    for (const auto& w : r.writes)
      if (auto i = table_.Find(w.first); i && !table_.locked_by(*i).empty()) locked = true;
    if (locked) {
      r.wait_unlock -= options_.period;
      std::lock_guard<std::mutex> lock(queue_mutex_);
      queue_.push_back(std::move(r));  // again at the next scan
      return;
    }
  }
  Reply reply;
  switch (r.op) {
    case Request::Op::kStartRun: reply = StartRun(r); break;
    case Request::Op::kCommand: reply = Command(r); break;
    case Request::Op::kWriteTags: reply = WriteTags(r); break;
    case Request::Op::kAlarm: reply = AlarmAction(r); break;
    case Request::Op::kPreview:
      if (auto refused = Preview(r)) {
        reply = std::move(*refused);
        break;
      }
      return;  // answered by the preview's thread
    case Request::Op::kResetStats:
      lateness_->Reset();
      work_time_->Reset();
      reply = {};
      break;
  }
  reply.op = r.op;
  if (reply.ok() && r.op != Request::Op::kResetStats && r.op != Request::Op::kPreview) journal_due_ = true;
  if (reply.outcome == Outcome::kDone && r.next) {
    if (!r.next->done) r.next->done = std::move(r.done);
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back(std::move(*r.next));
    return;
  }
  if (!r.done) return;
  // With a recorder the answer waits for the end of the scan, after the journal that holds
  // the change has been pushed (so the web server's audit entry, pushed after the answer,
  // commits after it).
  if (options_.recorder)
    replies_.emplace_back(std::move(r.done), std::move(reply));
  else
    r.done(std::move(reply));
}

Reply Host::StartRun(const Request& r) {
  const LibraryChart* lc = library_.Find(r.chart);
  if (!lc) return Refused(Outcome::kNotFound, "field 'chart': no chart '" + r.chart + "' in the library", "chart");
  for (const auto& run : runs_) {
    const RunState s = run->instance->state().run_state;
    if (!Terminal(s)) {
      Reply e = Refused(Outcome::kConflict, "run " + run->id + " (" + run->chart_id + ") is " +
                                                engine::RunStateName(s) +
                                                ": one grade change runs per plant unit at a time");
      e.refusal.run = run->id;
      e.refusal.run_state = s;
      return e;
    }
  }
  std::string from_grade;
  if (lc->info.contains("from") && lc->info["from"].is_string()) from_grade = lc->info["from"].get<std::string>();
  if (r.start)
    if (auto refusal = GradeRefusal(lc->id, from_grade, CurrentGrade())) return *refusal;
  auto run = std::make_unique<Run>();
  run->id = "r" + std::to_string(next_run_);
  run->chart_id = lc->id;
  run->chart_hash = lc->hash;
  run->mode = charts::ModeName(r.mode);
  run->user = r.user;
  run->started_wall = store::WallNow();
  if (lc->info.contains("from") && lc->info["from"].is_string()) run->from_grade = lc->info["from"].get<std::string>();
  if (lc->info.contains("to") && lc->info["to"].is_string()) run->to_grade = lc->info["to"].get<std::string>();
  engine::Instance::Options io;
  io.name = "chart:" + run->id;
  try {
    run->instance = std::make_unique<engine::Instance>(lc->chart, &table_, io);
  } catch (const std::invalid_argument& e) {
    return Refused(Outcome::kConflict, std::string("chart '") + lc->id + "' does not fit the plant: " + e.what(), "chart");
  }
  run->started = now_;
  live::ChartStart how;
  how.mode = r.mode;
  how.start = r.start;
  how.user = r.user;
  how.reason = r.reason;
  const auto res = live::StartChart(run->instance.get(), how, now_);
  if (r.start && !res.accepted()) {
    Reply e = Refused(Outcome::kConflict, "start refused: " + res.message);
    e.refusal.valid_commands = res.valid;
    return e;
  }
  Run& ref = *run;
  runs_.push_back(std::move(run));
  ++next_run_;
  if (options_.recorder) {
    store::RunBegin b;
    b.run.id = ref.id;
    b.run.chart_id = ref.chart_id;
    b.run.chart_hash = ref.chart_hash;
    b.run.from_grade = ref.from_grade;
    b.run.to_grade = ref.to_grade;
    b.run.mode = ref.mode;
    b.run.user = ref.user;
    b.run.started = ref.started_wall;
    b.run.plant_started = ref.started;
    for (const auto& info : tag_info_) b.trend_columns.push_back(info.name);
    Record(std::move(b));
  }
  AddEvent(Json{{"t", now_}, {"type", "run-created"}, {"chart", ref.chart_id},
                {"mode", charts::ModeName(r.mode)}, {"user", r.user}},
           ref.id);
  DrainEvents(ref);
  RefreshView(ref);
  Publish();
  Reply created;
  created.outcome = Outcome::kCreated;
  created.run = ref.view;
  return created;
}

Reply Host::Command(const Request& r) {
  Run* run = FindRun(r.run);
  if (!run) return Refused(Outcome::kNotFound, "no run '" + r.run + "'");
  engine::Instance& in = *run->instance;
  const auto& c = in.chart();
  const auto& cmd = r.command;
  if (cmd.kind == CommandKind::kFire && c.FindTransition(cmd.transition) == charts::kNone)
    return Refused(Outcome::kInvalid, "field 'transition': no transition '" + cmd.transition +
                                          "' in chart '" + run->chart_id + "'",
                   "transition");
  if (cmd.kind == CommandKind::kBreak && !cmd.transition.empty() &&
      c.FindTransition(cmd.transition) == charts::kNone)
    return Refused(Outcome::kInvalid, "field 'transition': no transition '" + cmd.transition +
                                          "' in chart '" + run->chart_id + "'",
                   "transition");
  if ((cmd.kind == CommandKind::kStep || (cmd.kind == CommandKind::kBreak && !cmd.step.empty())) &&
      c.FindStep(cmd.step) == charts::kNone)
    return Refused(Outcome::kInvalid, "field 'step': no step '" + cmd.step + "' in chart '" + run->chart_id + "'", "step");
  if (cmd.kind == CommandKind::kMode && !cmd.macro.empty()) {
    const charts::Index m = c.FindStep(cmd.macro);
    if (m == charts::kNone || c.step(m).kind != charts::StepKind::kMacro)
      return Refused(Outcome::kInvalid, "field 'macro': no macro step '" + cmd.macro + "' in chart '" +
                                            run->chart_id + "'",
                     "macro");
  }
  if (cmd.kind == CommandKind::kSet) {
    if (!FindTag(cmd.tag)) return Refused(Outcome::kInvalid, "field 'tag': no tag '" + cmd.tag + "'", "tag");
  }
  if (cmd.kind == CommandKind::kStart && in.state().run_state == RunState::kIdle)
    if (auto refusal = GradeRefusal(run->chart_id, run->from_grade, CurrentGrade())) {
      refusal->refusal.run_state = in.state().run_state;
      refusal->refusal.valid_commands = in.ValidCommands();
      return *refusal;
    }
  const RunState before = in.state().run_state;
  const auto res = in.Apply(cmd, now_);
  DrainEvents(*run);
  const RunState after = in.state().run_state;
  if (!Terminal(before) && Terminal(after)) {
    run->ended = now_;
    NoteEnded(*run);
  }
  if (Terminal(before) && !Terminal(after)) run->ended.reset();
  // Refresh the run's published form at once, so the reply and the next snapshot agree.
  RefreshView(*run);
  if (res.accepted()) {
    Publish();
    Reply accepted;
    accepted.run = run->view;
    return accepted;
  }
  Reply e = Refused(Outcome::kConflict, res.message);
  e.refusal.run_state = after;
  e.refusal.valid_commands = in.ValidCommands();
  if (res.status == engine::CommandResult::Status::kNeedsConfirmation) {
    e.refusal.needs_confirmation = true;
    e.refusal.preview = engine::NamedPreviews(in, res.preview);
  }
  return e;
}

Reply Host::WriteTags(const Request& r) {
  const std::string writer = r.user.empty() ? "operator" : r.user;
  // Check everything first: a refused request writes nothing.
  for (const auto& [name, v] : r.writes) {
    auto i = table_.Find(name);
    if (!i) return Refused(Outcome::kNotFound, "no tag '" + name + "'", name);
    const auto& info = table_.info(*i);
    if (!table_.read_only(*i).empty())
      return Refused(Outcome::kForbidden, "tag '" + name + "' " + table_.read_only(*i) + ": it cannot be written", name);
    if (!table_.locked_by(*i).empty() && table_.locked_by(*i) != writer)
      return Refused(Outcome::kForbidden, "tag '" + name + "': " + table_.lock_reason(*i), name);
    if (!std::isfinite(v)) return Refused(Outcome::kInvalid, "tag '" + name + "': the value is not finite", name);
    if ((info.min && v < *info.min) || (info.max && v > *info.max))
      return Refused(Outcome::kInvalid, "tag '" + name + "': " + FormatSignificant(v, 6) + " is outside [" +
                                            (info.min ? FormatSignificant(*info.min, 6) : "-inf") + ", " +
                                            (info.max ? FormatSignificant(*info.max, 6) : "inf") + "]",
                     name);
    const std::string& owner = table_.claimant(*i);
    if (!owner.empty() && owner != writer && !r.takeover) {
      Reply e = Refused(Outcome::kConflict, "tag '" + name + "' is owned by " + owner +
                                                "; write with \"takeover\": true to take it over",
                        name);
      e.refusal.owner = owner;
      return e;
    }
  }
  Run* run = CurrentRun();
  const bool via_run = run && !Terminal(run->instance->state().run_state);
  for (const auto& [name, v] : r.writes) {
    std::string why;
    if (via_run) {
      engine::Command set;
      set.kind = CommandKind::kSet;
      set.tag = name;
      set.value = v;
      set.takeover = r.takeover;
      set.user = writer;
      set.reason = r.reason;
      const auto res = run->instance->Apply(set, now_);
      DrainEvents(*run);
      run->dirty = true;
      if (!res.accepted()) return Refused(Outcome::kConflict, res.message, name);
    } else {
      const auto st = table_.CheckedWrite(name, v, now_, writer, r.takeover, &why);
      if (st != tags::TagTable::WriteStatus::kOk) return Refused(Outcome::kConflict, why, name);
      AddEvent(Json{{"t", now_}, {"type", "set"}, {"tag", name}, {"value", v}, {"user", writer},
                    {"reason", r.reason}},
               "");
    }
  }
  Reply written;
  for (const auto& [name, v] : r.writes) {
    const double now = table_.value(*table_.Find(name));
    bool listed = false;  // a tag written twice is listed once, with its final value
    for (auto& [n, x] : written.values)
      if (n == name) listed = true, x = now;
    if (!listed) written.values.emplace_back(name, now);
  }
  Publish();
  return written;
}

Reply Host::AlarmAction(const Request& r) {
  using Acted = AlarmActionResult::Outcome;
  AlarmActionResult res = alarms_.Act(r.alarm, r.action, r.duration, now_, r.user, r.reason);
  switch (res.outcome) {
    case Acted::kNoSuchAlarm:
      return Refused(Outcome::kNotFound, "no alarm " + std::to_string(r.alarm) + " in the alarm list");
    case Acted::kUnknownAction:
      return Refused(Outcome::kInvalid, "unknown alarm action '" + r.action + "'");
    case Acted::kRefused: {
      Reply e = Refused(Outcome::kConflict, "alarm " + std::to_string(res.alarm.id) + " is " +
                                                std::string(res.alarm.State()) + ": " + res.why);
      e.refusal.alarm = res.alarm;
      return e;
    }
    case Acted::kDone:
      break;
  }
  // A chart's supervision alarm is acknowledged in its instance too (before the event).
  if (r.action == "acknowledge" && res.alarm.kind == "supervision") {
    if (Run* run = FindRun(res.alarm.run); run && !Terminal(run->instance->state().run_state)) {
      engine::Command ack;
      ack.kind = CommandKind::kAcknowledge;
      ack.alarm = res.alarm.engine_alarm;
      ack.user = r.user;
      ack.reason = r.reason;
      run->instance->Apply(ack, now_);
      DrainEvents(*run);
      run->dirty = true;
    }
  }
  AddEvent(AlarmEventJson(res.event), res.event.run);
  Reply acted;
  acted.alarm = res.alarm;
  acted.alarm_normal = res.normal;
  Publish();
  return acted;
}

void Host::DrainEvents(Run& run) {
  engine::Instance& in = *run.instance;
  ReportScan(run);
  for (const auto& e : in.events()) {
    if (e.type == engine::EventType::kFired && !run.change_started) {
      run.change_started = e.time;
      forecast_due_ = run.id;
    }
    if (e.type == engine::EventType::kActivated) {
      const auto& def = in.chart().def().steps[static_cast<std::size_t>(e.element)];
      if (def.kind == charts::StepKind::kFunctionTable) {
        PredictedTable table{def.tag, def.id, {}};
        table.points.reserve(def.table.size());
        for (const auto& p : def.table) table.points.emplace_back(e.time + p.t, p.value);
        auto tables = std::make_shared<std::vector<PredictedTable>>(*run.predicted);
        tables->push_back(std::move(table));
        run.predicted = std::move(tables);
      }
    }
    AddEvent(engine::EventToJson(in, e), run.id);
  }
  in.ClearEvents();
}

std::optional<Reply> Host::Preview(Request& r) {
  Run* run = FindRun(r.run);
  if (!run) return Refused(Outcome::kNotFound, "no run '" + r.run + "'");
  if (!setup_.sim || !setup_.nominal)
    return Refused(Outcome::kConflict, "no what-if with field I/O: the server has no model state to start from");
  const engine::Instance& in = *run->instance;
  const auto& c = in.chart();
  const auto& cmd = r.command;
  if (cmd.kind != CommandKind::kFire && cmd.kind != CommandKind::kStep)
    return Refused(Outcome::kInvalid, "field 'cmd': a what-if is of a manual action, fire or step", "cmd");
  if (cmd.kind == CommandKind::kFire && c.FindTransition(cmd.transition) == charts::kNone)
    return Refused(Outcome::kInvalid, "field 'transition': no transition '" + cmd.transition + "' in chart '" +
                                          run->chart_id + "'",
                   "transition");
  if (cmd.kind == CommandKind::kStep && c.FindStep(cmd.step) == charts::kNone)
    return Refused(Outcome::kInvalid, "field 'step': no step '" + cmd.step + "' in chart '" + run->chart_id + "'", "step");
  if (in.state().run_state != RunState::kRunning)
    return Refused(Outcome::kConflict, std::string("the run is ") + engine::RunStateName(in.state().run_state) +
                                           ": manual actions need a running run");
  if (preview_busy_.load()) return Refused(Outcome::kConflict, "a what-if is being computed; retry in a moment");
  if (preview_thread_.joinable()) preview_thread_.join();  // finished: it cleared busy
  ForecastInput base;
  base.plant = options_.plant;
  base.chart = in.chart_ptr();
  base.owner = in.options().name;
  base.state = in.state();
  base.sim = setup_.sim->Save();
  base.period = options_.period;
  base.scan = scan_;
  double horizon = 600;
  if (const LibraryChart* lc = library_.Find(run->chart_id))
    if (lc->info.contains("horizon") && lc->info["horizon"].is_number())
      horizon = lc->info["horizon"].get<double>();
  base.until = now_ + horizon + 30;
  for (const auto& q : setup_.nominal->states()) base.tags.push_back(q.name);
  for (const auto& q : setup_.nominal->inputs()) base.tags.push_back(q.name);
  base.cancel = &preview_cancel_;
  base.what_if = true;
  ForecastInput with = base;
  with.command = cmd;
  base.follow = false;  // without the action: the run as it is, nobody acting
  preview_busy_ = true;
  preview_thread_ = std::thread([this, base = std::move(base), with = std::move(with), done = std::move(r.done)] {
    const auto t0 = std::chrono::steady_clock::now();
    Forecast f_with = RunForecast(with);
    Forecast f_without = f_with.error.empty() ? RunForecast(base) : Forecast{};
    Reply reply;
    reply.op = RequestOp::kPreview;
    if (!f_with.error.empty() || !f_without.error.empty()) {
      const std::string& e = f_with.error.empty() ? f_without.error : f_with.error;
      reply = Refused(e.rfind("refused: ", 0) == 0 ? Outcome::kConflict : Outcome::kUnavailable,
                      e.rfind("refused: ", 0) == 0 ? e.substr(9) : "the what-if could not be computed: " + e);
      reply.op = RequestOp::kPreview;
    } else {
      auto w = std::make_shared<WhatIf>();
      w->with = std::move(f_with.tables);
      w->without = std::move(f_without.tables);
      for (auto& t : w->with) t.step = "what-if";
      for (auto& t : w->without) t.step = "without";
      w->end = std::max(f_with.end, f_without.end);
      w->wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      reply.what_if = std::move(w);
    }
    preview_busy_ = false;
    if (done) done(std::move(reply));
  });
  return std::nullopt;
}

void Host::StartForecast(const Run& run) {
  if (!setup_.sim || !setup_.nominal) return;  // field I/O: no model state to start from
  // One at a time: a forecast still running (of an earlier run) is cancelled; it stops at its
  // next scan, so the join is short.
  if (forecast_thread_.joinable()) {
    forecast_cancel_ = true;
    forecast_thread_.join();
    forecast_cancel_ = false;
  }
  ForecastInput in;
  in.plant = options_.plant;
  in.chart = run.instance->chart_ptr();
  in.owner = run.instance->options().name;
  in.state = run.instance->state();
  in.sim = setup_.sim->Save();
  in.period = options_.period;
  in.scan = scan_;
  double horizon = 600;
  if (const LibraryChart* lc = library_.Find(run.chart_id))
    if (lc->info.contains("horizon") && lc->info["horizon"].is_number())
      horizon = lc->info["horizon"].get<double>();
  in.until = now_ + 1.5 * horizon + 30;
  for (const auto& q : setup_.nominal->states()) in.tags.push_back(q.name);
  for (const auto& q : setup_.nominal->inputs()) in.tags.push_back(q.name);
  in.cancel = &forecast_cancel_;
  forecast_thread_ = std::thread([this, id = run.id, in = std::move(in)] {
    Forecast f = RunForecast(in);
    {
      std::lock_guard<std::mutex> lock(forecast_mutex_);
      forecast_done_.emplace(id, std::move(f));
    }
    forecast_ready_.store(true, std::memory_order_release);
  });
}

void Host::TakeForecast() {
  std::optional<std::pair<std::string, Forecast>> done;
  {
    std::lock_guard<std::mutex> lock(forecast_mutex_);
    done.swap(forecast_done_);
    forecast_ready_.store(false, std::memory_order_release);
  }
  if (!done) return;
  const auto& [id, f] = *done;
  Run* run = nullptr;
  for (auto& r : runs_)
    if (r->id == id) run = r.get();
  if (!run) return;
  if (!f.error.empty()) {
    if (f.error != "cancelled") AddEvent(Json{{"t", now_}, {"type", "forecast"}, {"error", f.error}}, id);
    return;
  }
  auto tables = std::make_shared<std::vector<PredictedTable>>(*run->predicted);
  for (const auto& t : f.tables) tables->push_back(t);
  run->predicted = std::move(tables);
  run->dirty = true;
  AddEvent(Json{{"t", now_}, {"type", "forecast"}, {"until", f.end}, {"completed", f.completed},
                {"points", f.tables.empty() ? 0 : f.tables.front().points.size()},
                {"ms", std::round(f.wall_ms * 10) / 10}},
           id);
}

void Host::AddEvent(Json e, const std::string& run) {
  if (!options_.recorder) {
    events_.Add(run, std::move(e));
    return;
  }
  // Run events and server-wide ones (run ""): every seq is kept.
  store::EventRecord rec{run, 0, store::WallNow(), Json()};
  rec.seq = static_cast<std::int64_t>(events_.Add(run, std::move(e), &rec.event));
  Record(std::move(rec));
}

void Host::NoteEnded(Run& run) {
  if (!options_.recorder) return;
  Record(store::RunEnd{run.id, store::WallNow(),
                       engine::RunStateName(run.instance->state().run_state)});
}

void Host::Record(store::Record record) {
  if (!options_.recorder) return;
  if (!options_.recorder->Push(std::move(record))) records_dropped_.fetch_add(1);
}

void Host::UpdateJournal() {
  bool unfinished = false;
  for (const auto& r : runs_) unfinished |= !Terminal(r->instance->state().run_state);
  std::unique_ptr<JournalWriter::Capture> c;
  if (!unfinished) {
    if (journal_saved_) {
      c = std::make_unique<JournalWriter::Capture>();
      c->clear = true;
      journal_saved_ = false;
    }
    journal_due_ = false;
  } else {
    const std::uint64_t event_seq = events_.last_seq();
    if (event_seq != journal_event_seq_) journal_due_ = true;  // the scan emitted events
    if (now_ - last_journal_t_ >= 1.0 - options_.period / 2) journal_due_ = true;
    if (journal_due_) {
      // Plain values only (a few microseconds); the JSON is built on the writer thread.
      c = std::make_unique<JournalWriter::Capture>();
      Journal& j = c->journal;
      j.saved = store::WallNow();
      j.plant = journal_plant_;
      j.period = options_.period;
      j.scan = scan_;
      j.time = now_;
      j.plant_error = plant_error_;
      if (setup_.sim) {
        j.sim = setup_.sim->Save();
      } else {
        j.field_tags.resize(table_.size());
        for (std::size_t i = 0; i < table_.size(); ++i) {
          plants::SavedTag& t = j.field_tags[i];
          t.name = table_.info(i).name;
          t.value = table_.value(i);
          t.writer = table_.owner(i);
          t.claimant = table_.claimant(i);
        }
      }
      for (auto& r : runs_) {
        if (Terminal(r->instance->state().run_state)) continue;
        j.runs.push_back({r->id, r->chart_id, r->chart_hash, r->mode, r->user, r->from_grade,
                          r->to_grade, r->instance->options().name, r->started, r->started_wall,
                          r->predicted, r->instance->state(), r->change_started, r->held,
                          r->waited});
      }
      j.alarms = alarms_.alarms();
      j.next_alarm = alarms_.next_id();
      j.event_seq = event_seq;
      j.next_run = next_run_;
      journal_saved_ = true;
      journal_due_ = false;
      last_journal_t_ = now_;
      journal_event_seq_ = event_seq;
    }
  }
  if (!c) return;
  // The answers of this scan go with the journal that covers them.
  c->answers.swap(replies_);
  journal_writer_->Hand(std::move(c));
}

void Host::WriteJournal(const JournalWriter::Capture& c) {
  if (c.clear) {
    Record(store::JournalClear{});
    return;
  }
  std::vector<std::string> columns;
  columns.reserve(tag_info_.size());
  for (const auto& info : tag_info_) columns.push_back(info.name);
  Record(store::JournalRecord{JournalToJson(c.journal, setup_.sim.get(), columns)});
}

std::vector<Json> Host::EventsSince(std::uint64_t since, std::size_t limit, const std::string& run,
                                    std::uint64_t* last) const {
  return events_.Since(since, limit, run, last);
}

void Host::SampleTrend() {
  std::vector<double> row;
  row.reserve(table_.size() + 1);
  row.push_back(now_);
  for (std::size_t i = 0; i < table_.size(); ++i) row.push_back(table_.value(i));
  if (options_.recorder) {
    if (Run* run = CurrentRun(); run && !Terminal(run->instance->state().run_state))
      Record(store::TrendRecord{run->id, now_, std::vector<double>(row.begin() + 1, row.end())});
  }
  trend_->Add(std::move(row));
  while (next_trend_ <= now_ + options_.period / 2) next_trend_ += options_.trend_every;
}

void Host::EvaluateAlarms() {
  alarm_events_.clear();
  alarms_.BeginEvaluation();
  auto condition = [&](const std::string& key, const char* kind, const std::string& source,
                       const char* priority, const std::string& message, const std::string& run,
                       std::int64_t engine_alarm) {
    alarms_.Raise(AlarmCondition{key, kind, source, priority, message, run, engine_alarm}, now_,
                  &alarm_events_);
  };
  // With field I/O, a tag's bad quality is an alarm once it has lasted a second of wall-clock
  // time (an on-delay: the first poll after a connect is not an alarm flood), while the device
  // is connected (when it is not, the one connection alarm stands for its tags), and for a
  // written-only tag once something was written to it (before, its value is unknown, not bad).
  const bool field_connected = !setup_.sim && table_.value(connected_tag_) != 0;
  const double on_delay = options_.speed * 1.0;
  for (std::size_t i = 0; i < table_.size(); ++i) {
    const auto& name = table_.info(i).name;
    bool bad = table_.quality(i) == tags::Quality::kBad;
    if (!setup_.sim) {
      // (counted while connected: a reconnect's first poll is not an alarm either)
      if (!bad || !field_connected) bad_since_[i] = kNotBad;
      else if (bad_since_[i] == kNotBad) bad_since_[i] = now_;
      bad = bad_since_[i] != kNotBad && now_ - bad_since_[i] >= on_delay &&
            !(write_only_[i] && table_.owner(i).empty());
    }
    if (bad)
      condition("bad-quality:" + name, "bad-quality", name, "high",
                "tag " + name + " has bad quality", "", 0);
    const bool overflow = name.size() > 9 && name.compare(name.size() - 9, 9, "_overflow") == 0;
    if (overflow && table_.value(i) != 0)
      condition("overflow:" + name, "overflow", name, "high",
                "tank " + name.substr(0, name.size() - 9) + " overflows", "", 0);
  }
  Run* run = CurrentRun();
  const bool running = run && run->instance->state().run_state == RunState::kRunning;
  const std::string owner = run ? run->instance->options().name : std::string();
  // With field I/O, the device's connection is an alarm once it has been down for a second
  // of wall-clock time (the connect at start is not an alarm).
  if (setup_.sim) {
    const auto& dcs = setup_.sim->dcs();
    for (std::size_t k = 0; k < dcs.num_blocks(); ++k) {
      const plants::DcsBlock& b = dcs.block(k);
      if (table_.value(b.alarm_tag()) != 0)
        condition("block:" + b.name(), "controller", b.name(), "high", b.alarm_message(), "", 0);
    }
  } else if (table_.value(connected_tag_) != 0) {
    disconnected_since_ = kNotBad;
  } else if (disconnected_since_ == kNotBad) {
    disconnected_since_ = now_;  // (raised after the on-delay, below)
  }
  if (!setup_.sim && disconnected_since_ != kNotBad && now_ - disconnected_since_ >= options_.speed * 1.0) {
    condition("io:connection", "io", field_device_, "high",
              "no connection to the device (" + field_device_ + "): its tags are bad, conditions that read them hold",
              "", 0);
  }
  for (std::size_t k = 0; k < loop_tags_.size(); ++k) {
    const LoopTags& lt = loop_tags_[k];
    const auto& l = setup_.dcs.loops[k];
    if (lt.alarm && table_.value(*lt.alarm) != 0)
      condition("loop:" + l.name, "loop", l.name, "medium",
                l.name + ": |sp - pv| exceeds the loop's deviation limit", "", 0);
    // (A bad measurement is no deviation: its own alarm, or the connection's, says so.)
    if (running && table_.claimant(lt.sp) == owner && table_.quality(lt.pv) != tags::Quality::kBad) {
      const double sp = table_.value(lt.sp), pv = table_.value(lt.pv);
      if (std::abs(pv - sp) > options_.deviation_band)
        condition("deviation:" + l.pv, "deviation", l.pv, "high",
                  l.pv + " = " + FormatFixed(pv, 2) + " is " + FormatFixed(std::abs(pv - sp), 2) +
                      " from the predicted " + FormatFixed(sp, 2) + " (band " +
                      FormatSignificant(options_.deviation_band, 6) + ")",
                  run->id, 0);
    }
  }
  if (options_.recorder) {
    if (const std::int64_t d = records_dropped_.load(); d != dropped_seen_) {
      dropped_seen_ = d;
      last_drop_t_ = now_;
    }
    const std::int64_t failed = options_.recorder->failed();
    if (failed != failed_seen_) {
      failed_seen_ = failed;
      last_fail_t_ = now_;
      fail_message_ = options_.recorder->last_error();
    }
    // Active for 60 s of plant time after the last loss, and while the records cannot be
    // written (the web server then refuses commands).
    const bool dropping = now_ - last_drop_t_ < 60;
    const bool failing = now_ - last_fail_t_ < 60 || !options_.recorder->healthy();
    if (dropping || failing) {
      std::string m = "durable records are incomplete:";
      if (dropping)
        m += " " + std::to_string(records_dropped_.load()) +
             " record(s) dropped (the recorder's queue was full)";
      if (failing)
        m += std::string(dropping ? ";" : "") + " " + std::to_string(failed) +
             " record(s) not written: " + fail_message_;
      if (!options_.recorder->healthy())
        m += "; commands are refused until the records can be written again";
      condition("records", "records", "store", "high", m, "", 0);
    }
  }
  if (run) {
    const auto& s = run->instance->state();
    for (const auto& a : s.alarms)
      if (!a.acknowledged && s.active[static_cast<std::size_t>(a.step)])
        condition("supervision:" + run->id + ":" + std::to_string(a.seq), "supervision",
                  run->instance->chart().step_id(a.step), a.blocking ? "high" : "medium",
                  "step " + run->instance->chart().step_id(a.step) +
                      " stayed active longer than its max time",
                  run->id, a.seq);
  }
  // Conditions that cleared; shelving that expired.
  alarms_.EndEvaluation(now_, &alarm_events_);
  for (const AlarmEvent& e : alarm_events_) AddEvent(AlarmEventJson(e), e.run);
}


namespace {

/// Compiles a part of a transition's condition against the chart's slots, resolving names as
/// the chart builder does (a step's x, t, n; a named action's q; tags and variables).
std::optional<expr::Program> CompilePart(const charts::Chart& c, const std::string& text) {
  const charts::SlotLayout& L = c.layout();
  expr::Resolver resolver;
  auto by_name = [&c, &L](std::string_view n) -> std::optional<expr::Symbol> {
    for (expr::Slot s = L.tags_begin; s < L.x_begin; ++s)
      if (c.SlotName(s) == n) return expr::Symbol{s, false};
    return std::nullopt;
  };
  resolver.name = by_name;
  resolver.attribute = [&c, &L, &by_name](std::string_view obj,
                                          std::string_view attr) -> std::optional<expr::Symbol> {
    const charts::Index s = c.FindStep(obj);
    if (s == charts::kNone) {
      if (attr == "q")
        if (const std::int32_t a = c.FindAction(obj); a >= 0)
          return expr::Symbol{L.q_begin + static_cast<expr::Slot>(a), false};
      return by_name(std::string(obj) + "." + std::string(attr));
    }
    const auto u = static_cast<expr::Slot>(s);
    if (attr == "x") return expr::Symbol{L.x_begin + u, false};
    if (attr == "t") return expr::Symbol{L.t_begin + u, false};
    if (attr == "n") return expr::Symbol{L.n_begin + u, false};
    return std::nullopt;
  };
  std::vector<expr::Diagnostic> diags;
  return expr::CompileCondition(text, resolver, &diags);
}

}  // namespace

WaitingOn Host::Evaluate(const Run& run, charts::Index t, const double* slots) const {
  const engine::Instance& in = *run.instance;
  const charts::Chart& c = in.chart();
  if (!run.parts_built) {
    run.parts_built = true;
    run.parts.assign(c.num_transitions(), {});
    const LibraryChart* lc = library_.Find(run.chart_id);
    const bool drawn = lc && lc->chart == in.chart_ptr() && lc->condition_parts.size() == c.num_transitions();
    for (std::size_t ti = 0; ti < run.parts.size(); ++ti) {
      auto& ps = run.parts[ti];
      if (drawn)
        for (const auto& source : lc->condition_parts[ti]) ps.push_back({source, std::nullopt});
      if (ps.empty()) ps.push_back({c.def().transitions[ti].condition, std::nullopt});
      for (auto& p : ps) p.program = CompilePart(c, p.source);
    }
  }
  const auto ti = static_cast<std::size_t>(t);
  WaitingOn w{c.transition_id(t), c.transition(t).condition.Test(slots), {}};
  w.parts.reserve(run.parts[ti].size());
  for (const auto& p : run.parts[ti])
    w.parts.push_back({p.source, p.program ? std::optional<bool>(p.program->Test(slots)) : std::nullopt});
  return w;
}

void Host::ReportScan(Run& run) {
  const engine::Instance& in = *run.instance;
  const auto& st = in.state();
  const std::int64_t scan = in.traced_scan();
  if (st.run_state != RunState::kHeld) {  // the report is of a held run
    if (run.last_scan) {
      run.last_scan.reset();
      run.dirty = true;
    }
    return;
  }
  // A scan that ran and ended held: an advance, or the scan a breakpoint stopped.
  if (scan < 0 || scan != st.scan || scan == run.reported_scan || st.run_state != RunState::kHeld) return;
  run.reported_scan = scan;
  const charts::Chart& c = in.chart();
  const double* image = in.scan_image().data();
  ScanReport r;
  r.scan = scan;
  r.time = st.clock;
  for (const auto& e : in.events()) {
    if (e.scan != scan) continue;
    switch (e.type) {
      case engine::EventType::kFired: r.fired.push_back(Evaluate(run, e.element, image)); break;
      case engine::EventType::kActivated: r.activated.push_back(c.step_id(e.element)); break;
      case engine::EventType::kDeactivated:
      case engine::EventType::kAborted: r.deactivated.push_back(c.step_id(e.element)); break;
      default: break;
    }
  }
  for (charts::Index t : st.held_back) r.held_back.push_back(Evaluate(run, t, image));
  if (st.paused_transition != charts::kNone) r.breakpoint = c.transition_id(st.paused_transition);
  if (st.paused_step != charts::kNone) r.breakpoint = c.step_id(st.paused_step);
  run.last_scan = std::move(r);
  run.dirty = true;
}

RunView Host::MakeView(const Run& run) const {
  const engine::Instance& in = *run.instance;
  RunView v;
  v.id = run.id;
  v.chart = run.chart_id;
  v.name = in.chart().name();
  v.started = run.started;
  v.ended = run.ended;
  v.change_started = run.change_started;
  v.held = run.held;
  v.waited = run.waited;
  v.instance = engine::View(in);
  v.valid_commands = in.ValidCommands();
  v.predicted = run.predicted;
  // What each enabled transition waits on, part by part, as the engine sees it: its condition
  // evaluated on the instance's slots (the tag image and step times of its last scan).
  const charts::Chart& c = in.chart();
  const double* slots = in.state().slots.data();
  for (std::size_t ti = 0; ti < c.num_transitions(); ++ti) {
    const auto t = static_cast<charts::Index>(ti);
    if (in.Enabled(t)) v.waiting_on.push_back(Evaluate(run, t, slots));
  }
  v.last_scan = run.last_scan;
  return v;
}

void Host::RefreshView(Run& run) {
  RunView v = MakeView(run);
  if (!run.view || v != *run.view) run.view = std::make_shared<const RunView>(std::move(v));
  run.dirty = false;
}

std::string Host::CurrentGrade() const {
  Eigen::VectorXd x;
  if (setup_.sim) {
    x = setup_.sim->state();
  } else {
    // The device's measurements, when all are good.
    if (state_tags_.empty()) return "";
    x.resize(static_cast<Eigen::Index>(state_tags_.size()));
    for (std::size_t i = 0; i < state_tags_.size(); ++i) {
      if (table_.quality(state_tags_[i]) == tags::Quality::kBad) return "";
      x(static_cast<Eigen::Index>(i)) = table_.value(state_tags_[i]);
    }
  }
  for (const auto& g : grades_) {
    if (g.x.size() != x.size()) continue;
    if ((g.x - x).cwiseAbs().maxCoeff() <= 0.1) return g.name;
  }
  return "";
}

void Host::Publish() {
  auto snap = std::make_shared<Snapshot>();
  snap->time = now_;
  snap->scan = scan_;
  snap->tags.resize(table_.size());
  for (std::size_t i = 0; i < table_.size(); ++i) {
    TagValue& v = snap->tags[i];
    v.value = table_.value(i);
    v.timestamp = table_.timestamp(i);
    v.quality = table_.quality(i);
    v.owner = table_.claimant(i);
    v.writer = table_.owner(i);
    v.writable = table_.read_only(i).empty() && table_.locked_by(i).empty();
  }
  snap->runs.reserve(runs_.size());
  for (auto& r : runs_) {
    if (!r->view || r->dirty) RefreshView(*r);
    snap->runs.push_back(r->view);
  }
  if (alarms_.TakeChanged() || !alarms_view_)
    alarms_view_ = std::make_shared<const std::vector<Alarm>>(alarms_.alarms());
  snap->alarms = alarms_view_;
  snap->loop.p50_us = lateness_->Percentile(0.50);
  snap->loop.p99_us = lateness_->Percentile(0.99);
  snap->loop.max_us = lateness_->max_us;
  snap->loop.work_p50_us = work_time_->Percentile(0.50);
  snap->loop.work_p99_us = work_time_->Percentile(0.99);
  snap->loop.work_max_us = work_time_->max_us;
  snap->loop.scans = lateness_->count;
  snap->loop.overruns = lateness_->overruns;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    snap->queue_length = queue_.size();
  }
  snap->current_grade = CurrentGrade();
  snap->plant_error = plant_error_;
  if (field_client_) {
    const io::ModbusClient::Status st = field_client_->status();
    Snapshot::Field& f = snap->field;
    f.device = field_device_;
    f.connected = st.connected;
    f.connects = st.connects;
    f.polls = st.polls;
    f.failed_polls = st.failed_polls;
    f.writes = st.writes;
    f.refused_writes = st.refused_writes;
    f.last_error = st.last_error.data();
  }
  snap->event_seq = events_.last_seq();
  {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    snap->seq = ++snapshot_seq_;
    snap->published_ns = SteadyNs();
    last_publish_ns_ = snap->published_ns;
    snapshot_ = std::move(snap);
  }
  std::lock_guard<std::mutex> lock(callback_mutex_);
  if (on_publish_) on_publish_();
}

// ------------------------------------------------------------------------------------------
// Recovery journal (host/journal.h, docs/recovery.md)

namespace {

/// "1a2b3c4d5e6f…" for messages.
std::string ShortHash(const std::string& h) { return h.substr(0, 12) + "\u2026"; }

}  // namespace

bool Host::RestoreJournal(const Json& doc, std::vector<std::string>* notes, std::string* why) {
  try {
    Journal j = JournalFromJson(doc, journal_plant_, options_.period, setup_.sim.get());
    // Every run, checked against the library and built before anything changes.
    std::vector<std::unique_ptr<Run>> runs;
    for (JournalRun& jr : j.runs) {
      auto run = std::make_unique<Run>();
      run->id = jr.id;
      run->chart_id = jr.chart_id;
      run->chart_hash = jr.chart_hash;
      const LibraryChart* lc = library_.Find(run->chart_id);
      if (!lc)
        throw std::invalid_argument("run " + run->id + ": chart '" + run->chart_id +
                                    "' is not in the library any more");
      if (lc->hash != run->chart_hash)
        throw std::invalid_argument("run " + run->id + ": chart '" + run->chart_id +
                                    "' has changed since the run started (sha256 " +
                                    ShortHash(run->chart_hash) + " then, " + ShortHash(lc->hash) +
                                    " now)");
      run->mode = jr.mode;
      run->user = jr.user;
      run->from_grade = jr.from;
      run->to_grade = jr.to;
      run->started = jr.started;
      run->started_wall = jr.started_wall;
      run->change_started = jr.change_started;
      run->held = jr.held;
      run->waited = jr.waited;
      run->predicted = jr.predicted;
      engine::Instance::Options io;
      io.name = "chart:" + run->id;
      try {
        run->instance = std::make_unique<engine::Instance>(lc->chart, &table_, io);
        run->instance->Restore(jr.state);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("run " + run->id + " (chart '" + run->chart_id + "'): " + e.what());
      }
      if (Terminal(run->instance->state().run_state))
        throw std::invalid_argument("run " + run->id + ": a finished run in the journal");
      runs.push_back(std::move(run));
    }
    const std::int64_t scan = j.scan;
    const double time = j.time;
    const double saved = j.saved;
    const std::string& plant_error = j.plant_error;
    const std::int64_t next_alarm = j.next_alarm;
    const std::uint64_t event_seq = j.event_seq;
    const std::int64_t next_run = j.next_run;
    std::vector<Alarm> alarms = std::move(j.alarms);
    const plants::SimulatorState& sim = j.sim;

    // The plant last: it checks everything before it changes anything. With field I/O the
    // device has the values: the tags' writers and owners only (the runs' claims).
    if (setup_.sim) {
      setup_.sim->Restore(sim);
    } else {
      std::vector<std::pair<std::size_t, const plants::SavedTag*>> tags;
      for (const plants::SavedTag& t : j.field_tags) {
        const auto i = table_.Find(t.name);
        if (!i) throw std::invalid_argument("journal.field.tags: this map has no tag " + t.name);
        tags.emplace_back(*i, &t);
      }
      for (const auto& [i, t] : tags) {
        table_.Claim(i, t->claimant);
        // A point the device is only written cannot be read back: its value is the journal's
        // (written to the device again at the first scan, the same value).
        if (write_only_[i] && !t->writer.empty() && !std::isnan(t->value)) table_.Write(i, t->value, j.time, t->writer);
      }
    }

    // Commit.
    runs_ = std::move(runs);
    // A change that had begun without its forecast (stopped or lost before it was added) is
    // forecast again, from where it is now, after the first scan.
    for (const auto& r : runs_) {
      if (!r->change_started) continue;
      bool has = false;
      for (const auto& p : *r->predicted) has = has || p.step == "forecast";
      if (!has) forecast_due_ = r->id;
    }
    alarms_.Restore(std::move(alarms), next_alarm);
    next_run_ = std::max(next_run_, next_run);
    scan_ = scan;
    next_scan_ = scan + 1;
    now_ = time;
    plant_error_ = plant_error;
    stepper_->Rebase(scan);
    stepper_->SetProcessFailed(!plant_error.empty());
    // The events of the restored runs, from the store, so that the API lists them as before.
    std::uint64_t last_seq = event_seq;
    std::vector<std::pair<std::string, Json>> old;
    std::vector<std::string> columns;
    for (const auto& names : tag_info_) columns.push_back(names.name);
    for (const auto& r : runs_) {
      std::string error;
      for (const auto& e : options_.store->Events(r->id, 0, options_.event_capacity, &error)) {
        old.emplace_back(r->id, e.event);
        last_seq = std::max(last_seq, static_cast<std::uint64_t>(e.seq));
      }
      if (!error.empty()) notes->push_back("events of run " + r->id + " not reloaded: " + error);
      std::vector<std::string> cols;
      std::vector<store::TrendRecord> samples;
      if (options_.store->Trend(r->id, -1e300, 1e300, &cols, &samples, &error) && cols == columns) {
        for (auto& t : samples) {
          if (t.values.size() != columns.size()) continue;
          std::vector<double> row;
          row.reserve(columns.size() + 1);
          row.push_back(t.time);
          row.insert(row.end(), t.values.begin(), t.values.end());
          trend_->Add(std::move(row));
        }
      }
    }
    events_.Reload(std::move(old), last_seq);
    // Every run restored; one that was running is held: the operator decides to resume.
    const double downtime = std::max(0.0, store::WallNow() - saved);
    for (auto& r : runs_) {
      const RunState before = r->instance->state().run_state;
      const bool hold = before == RunState::kRunning;
      std::string m = "restored after restart: the server was down for " + FormatFixed(downtime, 1) +
                      " s (wall clock); the run was " + engine::RunStateName(before);
      m += hold ? " and is held: the downtime counts as hold; resume to continue" : "";
      AddEvent(Json{{"t", now_}, {"type", "restored"}, {"message", m}, {"downtime", downtime},
                    {"journal_saved", saved}, {"run_state", engine::RunStateName(before)}},
               r->id);
      if (hold) {
        engine::Command c;
        c.kind = CommandKind::kHold;
        c.user = "host";
        c.reason = "restored after restart";
        r->instance->Apply(c, now_);
      }
      DrainEvents(*r);
      r->dirty = true;
      notes->push_back("run " + r->id + " (" + r->chart_id + ") restored " +
                       engine::RunStateName(r->instance->state().run_state) + " at t = " +
                       FormatFixed(now_, 2) + " s after " + FormatFixed(downtime, 1) + " s down");
    }
    journal_saved_ = true;
    journal_due_ = true;
    last_journal_t_ = now_;
    journal_event_seq_ = events_.last_seq();
    return true;
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
}

RecoveryReport Host::Recover(bool discard_unfitting) {
  RecoveryReport rep;
  store::Store* st = options_.store;
  if (!st) return rep;
  std::string error;
  // Run ids are unique per database: continue after the highest recorded.
  store::RunQuery q;
  q.limit = std::numeric_limits<std::size_t>::max();
  for (const auto& r : st->Runs(q, &error)) {
    if (r.id.size() < 2 || r.id[0] != 'r') continue;
    char* end = nullptr;
    const long long n = std::strtoll(r.id.c_str() + 1, &end, 10);
    if (end && *end == '\0' && n >= 1) next_run_ = std::max<std::int64_t>(next_run_, n + 1);
  }
  if (!error.empty()) {
    rep.ok = false;
    rep.messages.push_back("cannot read the runs of the store: " + error);
    return rep;
  }
  // Event sequence numbers continue over the whole life of the store, so that a client
  // resuming with the last seq it saw gets exactly what came after it.
  if (const auto last = st->LastEventSeq(&error)) {
    events_.ContinueAfter(static_cast<std::uint64_t>(*last));
    journal_event_seq_ = events_.last_seq();
  } else {
    rep.ok = false;
    rep.messages.push_back("cannot read the events of the store: " + error);
    return rep;
  }
  const auto journal = st->LoadJournal(&error);
  if (!error.empty()) {
    // A journal that cannot even be read is discarded like one that does not fit.
    const std::string refusal = "cannot read the recovery journal: " + error;
    if (!discard_unfitting) {
      rep.ok = false;
      rep.messages.push_back(refusal);
      rep.messages.push_back("nothing was changed; restore the database from a backup, or give "
                             "--discard-journal to discard the journal (the audit trail records that)");
      return rep;
    }
    return DiscardJournal(Json::object(), refusal, "", rep);
  }
  if (!journal) return rep;
  std::string why;
  std::vector<std::string> notes;
  std::string runs_text;
  if (journal->contains("runs") && (*journal)["runs"].is_array())
    for (const auto& r : (*journal)["runs"])
      if (r.is_object() && r.contains("id") && r.contains("chart"))
        runs_text += (runs_text.empty() ? "" : ", ") + r["id"].dump() + " (" + r["chart"].dump() + ")";
  if (RestoreJournal(*journal, &notes, &why)) {
    rep.restored = true;
    rep.messages = notes;
    store::AuditEntry e;
    e.client = "host";
    e.action = "journal.restore";
    e.target = runs_text;
    e.what = Json{{"saved", (*journal)["saved"]}, {"time", now_}, {"scan", scan_}};
    e.result = "accepted";
    e.message = notes.empty() ? "restored" : notes.front();
    for (std::size_t i = 1; i < notes.size(); ++i) e.message += "; " + notes[i];
    if (!st->Append(&e, &error)) rep.messages.push_back("audit entry not written: " + error);
    return rep;
  }
  const std::string refusal = "the recovery journal does not fit this server: " + why;
  if (!discard_unfitting) {
    rep.ok = false;
    rep.messages.push_back(refusal);
    rep.messages.push_back("nothing was changed; start with the plant, DCS and library it was "
                           "saved with, or give --discard-journal to discard it (the audit trail "
                           "records that)");
    return rep;
  }
  return DiscardJournal(*journal, refusal, runs_text, rep);
}

RecoveryReport Host::DiscardJournal(const Json& journal, const std::string& refusal,
                                    const std::string& runs_text, RecoveryReport rep) {
  // Discarded: its runs end as aborted; the audit trail says who decided it and why.
  store::Store* st = options_.store;
  std::string error;
  std::string ended = runs_text;
  if (journal.contains("runs") && journal["runs"].is_array())
    for (const auto& r : journal["runs"])
      if (r.is_object() && r.contains("id") && r["id"].is_string())
        if (!st->EndRun(r["id"].get<std::string>(), store::WallNow(), "aborted", &error))
          rep.messages.push_back("run " + r["id"].get<std::string>() + " not ended: " + error);
  // Whatever else is recorded as unfinished cannot be continued either (a journal that could
  // not be read names no runs).
  store::RunQuery q;
  q.limit = std::numeric_limits<std::size_t>::max();
  for (const auto& r : st->Runs(q, &error)) {
    if (r.ended != 0) continue;
    if (!st->EndRun(r.id, store::WallNow(), "aborted", &error))
      rep.messages.push_back("run " + r.id + " not ended: " + error);
    else if (ended.find("\"" + r.id + "\"") == std::string::npos)
      ended += (ended.empty() ? "" : ", ") + ("\"" + r.id + "\" (\"" + r.chart_id + "\")");
  }
  if (!st->ClearJournal(&error)) {
    rep.ok = false;
    rep.messages.push_back("cannot clear the recovery journal: " + error);
    return rep;
  }
  store::AuditEntry e;
  e.client = "host";
  e.action = "journal.discard";
  e.target = ended;
  e.what = Json{{"saved", journal.contains("saved") ? journal["saved"] : Json(nullptr)},
                {"option", "--discard-journal"}};
  e.reason = "--discard-journal";
  e.result = "accepted";
  e.message = refusal + "; discarded (--discard-journal)" +
              (ended.empty() ? std::string() : "; runs ended as aborted: " + ended);
  if (!st->Append(&e, &error)) {
    rep.ok = false;
    rep.messages.push_back("cannot record the discarding in the audit trail: " + error);
    return rep;
  }
  rep.discarded = true;
  rep.messages.push_back(e.message);
  return rep;
}

}  // namespace gradeflow::host

#include "host/host.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/json.h"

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

Json Bound(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Error(int status, const std::string& message, const std::string& field = "") {
  Json j;
  j["status"] = status;
  j["error"] = message;
  if (!field.empty()) j["field"] = field;
  return j;
}

std::string Fmt(double v, const char* f = "%.3g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

bool Terminal(RunState s) {
  return s == RunState::kComplete || s == RunState::kStopped || s == RunState::kAborted;
}

std::string RoleOf(const std::string& name, const plants::Simulator& sim) {
  const auto dot = name.find('.');
  if (dot != std::string::npos) {
    const std::string field = name.substr(dot + 1);
    if (field == "pv" || field == "alarm") return "dcs";
    if (field == "out") return "dcs (auto); operator or chart (manual)";
    return "chart or operator";
  }
  const plants::Plant& p = sim.plant();
  if (int j = p.FindInput(name); j >= 0)
    return sim.dcs().driver(j) >= 0 ? "plant (driven by a DCS loop)" : "chart or operator";
  return "plant";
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
  std::unique_ptr<engine::Instance> instance;
  double started{0};
  std::optional<double> ended;
  /// Function tables placed at the clock time their step became active: {tag, step, points}.
  Json predicted = Json::array();
  std::shared_ptr<const Json> json;  ///< last published form
  std::int64_t json_scan{-1};
  bool dirty{true};
};

struct Host::HostAlarm {
  std::int64_t id{0};
  std::string key;     ///< what the alarm is about, unique among the listed alarms
  std::string kind;    ///< supervision, overflow, bad-quality, deviation, loop
  std::string source;  ///< tag or step
  std::string priority;
  std::string message;
  std::string run;
  std::int64_t engine_alarm{0};
  bool active{true};
  bool acked{false};
  bool shelved{false};
  double shelved_until{0};
  double raised{0};
  std::optional<double> cleared;
  bool seen{false};  ///< scratch: condition seen in this evaluation
  std::string State() const {
    if (shelved) return "shelved";
    if (active) return acked ? "ack" : "unack";
    return "rtn-unack";
  }
};

Host::Host(const HostOptions& options) : options_(options), lateness_(std::make_unique<Lateness>()) {}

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
  if (!BuildPlant(options.plant, true, &h->table_, &h->setup_, errors)) return nullptr;
  for (const auto& w : h->setup_.warnings) errors->push_back(w);
  h->catalog_ = h->table_.Catalog();
  for (std::size_t i = 0; i < h->table_.size(); ++i) {
    h->tag_info_.push_back(h->table_.info(i));
    h->tag_role_.push_back(RoleOf(h->table_.info(i).name, *h->setup_.sim));
  }
  const plants::Plant& p = *h->setup_.nominal;
  auto quantities = [](const std::vector<plants::Quantity>& qs) {
    Json a = Json::array();
    for (const auto& q : qs)
      a.push_back({{"name", q.name}, {"unit", q.unit}, {"description", q.description},
                   {"min", Bound(q.min)}, {"max", Bound(q.max)}});
    return a;
  };
  Json& pj = h->plant_json_;
  pj["plant"] = p.name();
  pj["config"] = p.config();
  pj["dcs"] = h->setup_.dcs.name;
  pj["start_grade"] = h->setup_.grade.name;
  pj["period"] = options.period;
  pj["speed"] = options.speed;
  pj["states"] = quantities(p.states());
  pj["inputs"] = quantities(p.inputs());
  pj["outputs"] = quantities(p.outputs());
  try {
    h->grades_ = p.SolveGrades();
  } catch (const std::exception& e) {
    errors->push_back(std::string("grades: ") + e.what());
  }
  Json gs = Json::array();
  for (const auto& g : h->grades_) {
    Json gj;
    gj["name"] = g.name;
    gj["description"] = g.description;
    auto named = [](const std::vector<plants::Quantity>& qs, const Eigen::VectorXd& v) {
      Json o = Json::object();
      for (std::size_t i = 0; i < qs.size(); ++i) o[qs[i].name] = v(static_cast<Eigen::Index>(i));
      return o;
    };
    gj["x"] = named(p.states(), g.x);
    gj["u"] = named(p.inputs(), g.u);
    gj["y"] = named(p.outputs(), g.y);
    tags::TagTable t;
    plants::SimulatorOptions so;
    so.integrator = h->setup_.dcs.integrator;
    try {
      plants::Simulator sim(p, h->setup_.dcs, so, &t);
      sim.Start(0, g);
      Json tv = Json::object();
      for (std::size_t i = 0; i < t.size(); ++i) tv[t.info(i).name] = t.value(i);
      gj["tags"] = tv;
    } catch (const std::exception&) {
      gj["tags"] = nullptr;
    }
    gs.push_back(gj);
  }
  h->grades_json_ = gs;
  return h;
}

double Host::loop_out_min(std::size_t k) const { return setup_.sim->dcs().out_min(k); }
double Host::loop_out_max(std::size_t k) const { return setup_.sim->dcs().out_max(k); }

std::optional<std::size_t> Host::FindTag(const std::string& name) const {
  for (std::size_t i = 0; i < tag_info_.size(); ++i)
    if (tag_info_[i].name == name) return i;
  return std::nullopt;
}

void Host::Start() {
  if (thread_.joinable()) return;
  stop_ = false;
  now_ = 0;
  scan_ = 0;
  SampleTrend();
  EvaluateAlarms();
  Publish();
  thread_ = std::thread([this] { Loop(); });
}

void Host::Stop() {
  if (!thread_.joinable()) return;
  stop_ = true;
  thread_.join();
  std::vector<Request> left;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    left.swap(queue_);
  }
  for (auto& r : left)
    if (r.done) r.done({503, Error(503, "the control loop has stopped")});
}

bool Host::Submit(Request request) {
  std::lock_guard<std::mutex> lock(queue_mutex_);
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
  for (std::int64_t k = 1; !stop_; ++k) {
    const std::int64_t deadline = start + static_cast<std::int64_t>(static_cast<double>(k) * wall_period_ns);
    SleepUntilNs(deadline);
    const std::int64_t woke = SteadyNs();
    lateness_->Add(static_cast<double>(woke - deadline) / 1000.0, wall_period_ns / 1000.0);
    ScanOnce(k);
  }
}

void Host::ScanOnce(std::int64_t k) {
  const double t = static_cast<double>(k) * options_.period;
  // 2. The plant, from the previous scan to this one.
  if (plant_error_.empty()) {
    const auto st = setup_.sim->Advance(t);
    if (!st.ok) {
      plant_error_ = std::string("plant simulation failed at t = ") + Fmt(t, "%.6g") + " s: " + st.message;
      AddEvent(Json{{"t", t}, {"type", "error"}, {"message", plant_error_}}, "");
    }
  }
  scan_ = k;
  now_ = t;
  // 3. Requests.
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    work_.swap(queue_);
  }
  for (auto& r : work_) Handle(r);
  work_.clear();
  // 4. The chart of the current run.
  if (Run* run = CurrentRun()) {
    const int multiple = std::max(1, run->instance->chart().options().scan_multiple);
    if (k % multiple == 0) {
      const RunState before = run->instance->state().run_state;
      run->instance->Scan(t);
      DrainEvents(*run);
      const RunState after = run->instance->state().run_state;
      if (!Terminal(before) && Terminal(after)) run->ended = t;
      run->dirty = true;
    }
  }
  // 5. DCS and plant inputs.
  if (plant_error_.empty()) setup_.sim->Control();
  // 6. Trend, alarms, publication.
  if (t + options_.period / 2 >= next_trend_) SampleTrend();
  if (k % 10 == 0) EvaluateAlarms();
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
    case Request::Op::kResetStats:
      lateness_->Reset();
      reply = {200, Json{{"status", "reset"}}};
      break;
  }
  if (reply.status == 200 && r.next) {
    if (!r.next->done) r.next->done = std::move(r.done);
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back(std::move(*r.next));
    return;
  }
  if (r.done) r.done(std::move(reply));
}

Reply Host::StartRun(const Request& r) {
  const LibraryChart* lc = library_.Find(r.chart);
  if (!lc) return {404, Error(404, "field 'chart': no chart '" + r.chart + "' in the library", "chart")};
  for (const auto& run : runs_) {
    const RunState s = run->instance->state().run_state;
    if (!Terminal(s)) {
      Json e = Error(409, "run " + run->id + " (" + run->chart_id + ") is " +
                              engine::RunStateName(s) +
                              ": one grade change runs per plant unit at a time");
      e["run"] = run->id;
      e["run_state"] = engine::RunStateName(s);
      return {409, e};
    }
  }
  auto run = std::make_unique<Run>();
  run->id = "r" + std::to_string(runs_.size() + 1);
  run->chart_id = lc->id;
  engine::Instance::Options io;
  io.name = "chart:" + run->id;
  try {
    run->instance = std::make_unique<engine::Instance>(lc->chart, &table_, io);
  } catch (const std::invalid_argument& e) {
    return {409, Error(409, std::string("chart '") + lc->id + "' does not fit the plant: " + e.what(), "chart")};
  }
  run->started = now_;
  engine::Command mode;
  mode.kind = CommandKind::kMode;
  mode.mode = r.mode;
  mode.user = r.user;
  run->instance->Apply(mode, now_);
  if (r.start) {
    engine::Command start;
    start.kind = CommandKind::kStart;
    start.user = r.user;
    start.reason = r.reason;
    const auto res = run->instance->Apply(start, now_);
    if (!res.accepted()) {
      Json e = Error(409, "start refused: " + res.message);
      e["valid_commands"] = res.valid;
      return {409, e};
    }
  }
  Run& ref = *run;
  runs_.push_back(std::move(run));
  AddEvent(Json{{"t", now_}, {"type", "run-created"}, {"chart", ref.chart_id},
                {"mode", charts::ModeName(r.mode)}, {"user", r.user}},
           ref.id);
  DrainEvents(ref);
  ref.json = std::make_shared<const Json>(RunJson(ref));
  ref.json_scan = ref.instance->state().scan;
  Publish();
  return {201, *ref.json};
}

Reply Host::Command(const Request& r) {
  Run* run = FindRun(r.run);
  if (!run) return {404, Error(404, "no run '" + r.run + "'")};
  engine::Instance& in = *run->instance;
  const auto& c = in.chart();
  const auto& cmd = r.command;
  if (cmd.kind == CommandKind::kFire && c.FindTransition(cmd.transition) == charts::kNone)
    return {400, Error(400, "field 'transition': no transition '" + cmd.transition + "' in chart '" +
                                run->chart_id + "'", "transition")};
  if (cmd.kind == CommandKind::kStep && c.FindStep(cmd.step) == charts::kNone)
    return {400, Error(400, "field 'step': no step '" + cmd.step + "' in chart '" + run->chart_id + "'", "step")};
  if (cmd.kind == CommandKind::kMode && !cmd.macro.empty()) {
    const charts::Index m = c.FindStep(cmd.macro);
    if (m == charts::kNone || c.step(m).kind != charts::StepKind::kMacro)
      return {400, Error(400, "field 'macro': no macro step '" + cmd.macro + "' in chart '" +
                                  run->chart_id + "'", "macro")};
  }
  if (cmd.kind == CommandKind::kSet) {
    if (!FindTag(cmd.tag)) return {400, Error(400, "field 'tag': no tag '" + cmd.tag + "'", "tag")};
  }
  const RunState before = in.state().run_state;
  const auto res = in.Apply(cmd, now_);
  DrainEvents(*run);
  const RunState after = in.state().run_state;
  if (!Terminal(before) && Terminal(after)) run->ended = now_;
  if (Terminal(before) && !Terminal(after)) run->ended.reset();
  run->dirty = true;
  // Refresh the run's published form at once, so the reply and the next snapshot agree.
  run->json = std::make_shared<const Json>(RunJson(*run));
  run->json_scan = in.state().scan;
  if (res.accepted()) {
    Publish();
    Json j;
    j["status"] = "accepted";
    j["run"] = *run->json;
    return {200, j};
  }
  Json e = Error(409, res.message);
  e["run_state"] = engine::RunStateName(after);
  e["valid_commands"] = in.ValidCommands();
  if (res.status == engine::CommandResult::Status::kNeedsConfirmation) {
    e["needs_confirmation"] = true;
    Json pv = Json::array();
    for (const auto& p : res.preview)
      pv.push_back({{"step", c.step_id(p.step)}, {"tag", p.tag}, {"value", p.value},
                    {"present", p.present}, {"distance", p.distance()}});
    e["preview"] = pv;
  }
  return {409, e};
}

Reply Host::WriteTags(const Request& r) {
  const std::string writer = r.user.empty() ? "operator" : r.user;
  // Check everything first: a refused request writes nothing.
  for (const auto& [name, v] : r.writes) {
    auto i = table_.Find(name);
    if (!i) return {404, Error(404, "no tag '" + name + "'", name)};
    const auto& info = table_.info(*i);
    if (!table_.read_only(*i).empty())
      return {403, Error(403, "tag '" + name + "' " + table_.read_only(*i) + ": it cannot be written", name)};
    if (!table_.locked_by(*i).empty() && table_.locked_by(*i) != writer)
      return {403, Error(403, "tag '" + name + "': " + table_.lock_reason(*i), name)};
    if (!std::isfinite(v)) return {400, Error(400, "tag '" + name + "': the value is not finite", name)};
    if ((info.min && v < *info.min) || (info.max && v > *info.max))
      return {400, Error(400, "tag '" + name + "': " + Fmt(v, "%.6g") + " is outside [" +
                                  (info.min ? Fmt(*info.min, "%.6g") : "-inf") + ", " +
                                  (info.max ? Fmt(*info.max, "%.6g") : "inf") + "]", name)};
    const std::string& owner = table_.claimant(*i);
    if (!owner.empty() && owner != writer && !r.takeover) {
      Json e = Error(409, "tag '" + name + "' is owned by " + owner +
                              "; write with \"takeover\": true to take it over", name);
      e["owner"] = owner;
      return {409, e};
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
      if (!res.accepted()) return {409, Error(409, res.message, name)};
    } else {
      const auto st = table_.CheckedWrite(name, v, now_, writer, r.takeover, &why);
      if (st != tags::TagTable::WriteStatus::kOk) return {409, Error(409, why, name)};
      AddEvent(Json{{"t", now_}, {"type", "set"}, {"tag", name}, {"value", v}, {"user", writer},
                    {"reason", r.reason}},
               "");
    }
  }
  Json j;
  j["status"] = "written";
  Json vals = Json::object();
  for (const auto& [name, v] : r.writes) vals[name] = table_.value(*table_.Find(name));
  j["values"] = vals;
  Publish();
  return {200, j};
}

Reply Host::AlarmAction(const Request& r) {
  HostAlarm* a = nullptr;
  for (auto& x : alarms_)
    if (x->id == r.alarm) a = x.get();
  if (!a) return {404, Error(404, "no alarm " + std::to_string(r.alarm) + " in the alarm list")};
  auto refuse = [&](const std::string& why) {
    Json e = Error(409, "alarm " + std::to_string(a->id) + " is " + a->State() + ": " + why);
    e["alarm"] = AlarmJson(*a);
    return Reply{409, e};
  };
  if (r.action == "acknowledge") {
    if (a->acked || a->shelved) return refuse("nothing to acknowledge");
    a->acked = true;
    if (a->kind == "supervision") {
      if (Run* run = FindRun(a->run); run && !Terminal(run->instance->state().run_state)) {
        engine::Command ack;
        ack.kind = CommandKind::kAcknowledge;
        ack.alarm = a->engine_alarm;
        ack.user = r.user;
        ack.reason = r.reason;
        run->instance->Apply(ack, now_);
        DrainEvents(*run);
        run->dirty = true;
      }
    }
  } else if (r.action == "shelve") {
    if (a->shelved) return refuse("already shelved");
    a->shelved = true;
    a->shelved_until = now_ + r.duration;
  } else if (r.action == "unshelve") {
    if (!a->shelved) return refuse("not shelved");
    a->shelved = false;
  } else {
    return {400, Error(400, "unknown alarm action '" + r.action + "'")};
  }
  AddEvent(Json{{"t", now_}, {"type", "alarm-state"}, {"alarm", a->id}, {"kind", a->kind},
                {"source", a->source}, {"state", a->State()}, {"action", r.action},
                {"user", r.user}, {"reason", r.reason}},
           a->run);
  Json result = AlarmJson(*a);
  // An acknowledged alarm whose condition has cleared leaves the list.
  if (!a->active && a->acked && !a->shelved) {
    alarms_.erase(std::remove_if(alarms_.begin(), alarms_.end(),
                                 [&](const auto& x) { return x.get() == a; }),
                  alarms_.end());
    result["state"] = "normal";
  }
  alarms_dirty_ = true;
  Publish();
  return {200, result};
}

void Host::DrainEvents(Run& run) {
  engine::Instance& in = *run.instance;
  for (const auto& e : in.events()) {
    if (e.type == engine::EventType::kActivated) {
      const auto& def = in.chart().def().steps[static_cast<std::size_t>(e.element)];
      if (def.kind == charts::StepKind::kFunctionTable) {
        Json pts = Json::array();
        for (const auto& p : def.table) pts.push_back(Json::array({e.time + p.t, p.value}));
        run.predicted.push_back({{"tag", def.tag}, {"step", def.id}, {"points", pts}});
      }
    }
    AddEvent(engine::EventToJson(in, e), run.id);
  }
  in.ClearEvents();
}

void Host::AddEvent(Json e, const std::string& run) {
  std::lock_guard<std::mutex> lock(events_mutex_);
  Json j;
  j["seq"] = ++event_seq_;
  if (!run.empty()) j["run"] = run;
  for (auto& [k, v] : e.items()) j[k] = std::move(v);
  events_.emplace_back(run, std::move(j));
  while (events_.size() > options_.event_capacity) events_.pop_front();
}

std::vector<Json> Host::EventsSince(std::uint64_t since, std::size_t limit, const std::string& run,
                                    std::uint64_t* last) const {
  std::vector<Json> out;
  std::lock_guard<std::mutex> lock(events_mutex_);
  *last = event_seq_;
  if (events_.empty()) return out;
  const std::uint64_t first = events_.front().second["seq"].get<std::uint64_t>();
  std::size_t i = since + 1 > first ? static_cast<std::size_t>(since + 1 - first) : 0;
  for (; i < events_.size() && out.size() < limit; ++i)
    if (run.empty() || events_[i].first == run) out.push_back(events_[i].second);
  return out;
}

void Host::SampleTrend() {
  std::vector<double> row;
  row.reserve(table_.size() + 1);
  row.push_back(now_);
  for (std::size_t i = 0; i < table_.size(); ++i) row.push_back(table_.value(i));
  {
    std::lock_guard<std::mutex> lock(trend_mutex_);
    trend_.push_back(std::move(row));
    while (trend_.size() > options_.trend_capacity) trend_.pop_front();
  }
  while (next_trend_ <= now_ + options_.period / 2) next_trend_ += options_.trend_every;
}

Json Host::Trend(double since, double until) const {
  Json t = Json::array();
  std::vector<Json> cols(tag_info_.size(), Json::array());
  {
    std::lock_guard<std::mutex> lock(trend_mutex_);
    for (const auto& row : trend_) {
      if (row[0] < since - 1e-9 || row[0] > until + 1e-9) continue;
      t.push_back(row[0]);
      for (std::size_t i = 0; i < cols.size(); ++i) cols[i].push_back(row[i + 1]);
    }
  }
  Json j;
  j["t"] = std::move(t);
  Json series = Json::object();
  for (std::size_t i = 0; i < cols.size(); ++i) series[tag_info_[i].name] = std::move(cols[i]);
  j["series"] = std::move(series);
  return j;
}

void Host::EvaluateAlarms() {
  for (auto& a : alarms_) a->seen = false;
  auto condition = [&](const std::string& key, const char* kind, const std::string& source,
                       const char* priority, const std::string& message, const std::string& run,
                       std::int64_t engine_alarm) {
    for (auto& a : alarms_) {
      if (a->key != key) continue;
      a->seen = true;
      if (!a->active) {  // returned to normal, unacknowledged, and active again
        a->active = true;
        a->acked = false;
        a->cleared.reset();
        a->raised = now_;
        alarms_dirty_ = true;
      }
      if (a->message != message) a->message = message;
      return;
    }
    auto a = std::make_unique<HostAlarm>();
    a->id = next_alarm_++;
    a->key = key;
    a->kind = kind;
    a->source = source;
    a->priority = priority;
    a->message = message;
    a->run = run;
    a->engine_alarm = engine_alarm;
    a->raised = now_;
    a->seen = true;
    AddEvent(Json{{"t", now_}, {"type", "alarm-state"}, {"alarm", a->id}, {"kind", kind},
                  {"source", source}, {"state", "unack"}, {"message", message}},
             run);
    alarms_.push_back(std::move(a));
    alarms_dirty_ = true;
  };
  for (std::size_t i = 0; i < table_.size(); ++i) {
    const auto& name = table_.info(i).name;
    if (table_.quality(i) == tags::Quality::kBad)
      condition("bad-quality:" + name, "bad-quality", name, "high",
                "tag " + name + " has bad quality", "", 0);
    const bool overflow = name.size() > 9 && name.compare(name.size() - 9, 9, "_overflow") == 0;
    if (overflow && table_.value(i) != 0)
      condition("overflow:" + name, "overflow", name, "high",
                "tank " + name.substr(0, name.size() - 9) + " overflows", "", 0);
  }
  const auto& dcs = setup_.sim->dcs();
  Run* run = CurrentRun();
  const bool running = run && run->instance->state().run_state == RunState::kRunning;
  const std::string owner = run ? run->instance->options().name : std::string();
  for (std::size_t k = 0; k < dcs.num_loops(); ++k) {
    const auto& lt = dcs.tags(k);
    const auto& l = dcs.config().loops[k];
    if (table_.value(lt.alarm) != 0)
      condition("loop:" + l.name, "loop", l.name, "medium",
                l.name + ": |sp - pv| exceeds the loop's deviation limit", "", 0);
    if (running && table_.claimant(lt.sp) == owner) {
      const double sp = table_.value(lt.sp), pv = table_.value(lt.measured);
      if (std::abs(pv - sp) > options_.deviation_band)
        condition("deviation:" + l.pv, "deviation", l.pv, "high",
                  l.pv + " = " + Fmt(pv, "%.2f") + " is " + Fmt(std::abs(pv - sp), "%.2f") +
                      " from the predicted " + Fmt(sp, "%.2f") + " (band " +
                      Fmt(options_.deviation_band, "%g") + ")",
                  run->id, 0);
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
  for (auto it = alarms_.begin(); it != alarms_.end();) {
    HostAlarm& a = **it;
    if (a.shelved && now_ >= a.shelved_until) {
      a.shelved = false;
      alarms_dirty_ = true;
    }
    if (!a.seen && a.active) {
      a.active = false;
      a.cleared = now_;
      alarms_dirty_ = true;
      AddEvent(Json{{"t", now_}, {"type", "alarm-state"}, {"alarm", a.id}, {"kind", a.kind},
                    {"source", a.source}, {"state", a.acked ? "normal" : "rtn-unack"}},
               a.run);
    }
    if (!a.active && a.acked && !a.shelved) {
      it = alarms_.erase(it);
      alarms_dirty_ = true;
    } else {
      ++it;
    }
  }
}

Json Host::AlarmJson(const HostAlarm& a) const {
  Json j;
  j["id"] = a.id;
  j["kind"] = a.kind;
  j["source"] = a.source;
  j["priority"] = a.priority;
  j["message"] = a.message;
  j["state"] = a.State();
  j["active"] = a.active;
  j["acknowledged"] = a.acked;
  j["raised"] = a.raised;
  j["cleared"] = a.cleared ? Json(*a.cleared) : Json(nullptr);
  j["shelved_until"] = a.shelved ? Json(a.shelved_until) : Json(nullptr);
  j["run"] = a.run.empty() ? Json(nullptr) : Json(a.run);
  return j;
}

Json Host::RunJson(const Run& run) const {
  const engine::Instance& in = *run.instance;
  Json s = engine::Snapshot(in);
  Json j;
  j["id"] = run.id;
  j["chart"] = run.chart_id;
  j["name"] = in.chart().name();
  j["started"] = run.started;
  j["ended"] = run.ended ? Json(*run.ended) : Json(nullptr);
  for (auto& [k, v] : s.items())
    if (k != "chart") j[k] = v;
  j["valid_commands"] = in.ValidCommands();
  j["predicted"] = run.predicted;
  return j;
}

std::string Host::CurrentGrade() const {
  const auto& x = setup_.sim->state();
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
  for (auto& r : runs_) {
    if (!r->json || r->dirty) {
      Json j = RunJson(*r);
      if (!r->json || j != *r->json) r->json = std::make_shared<const Json>(std::move(j));
      r->json_scan = r->instance->state().scan;
      r->dirty = false;
    }
    snap->runs.push_back(r->json);
  }
  if (alarms_dirty_ || !alarms_json_) {
    Json a = Json::array();
    for (const auto& x : alarms_) a.push_back(AlarmJson(*x));
    alarms_json_ = std::make_shared<const Json>(std::move(a));
    alarms_dirty_ = false;
  }
  snap->alarms = alarms_json_;
  snap->loop.p50_us = lateness_->Percentile(0.50);
  snap->loop.p99_us = lateness_->Percentile(0.99);
  snap->loop.max_us = lateness_->max_us;
  snap->loop.scans = lateness_->count;
  snap->loop.overruns = lateness_->overruns;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    snap->queue_length = queue_.size();
  }
  const std::string g = CurrentGrade();
  snap->current_grade = g.empty() ? Json(nullptr) : Json(g);
  snap->plant_error = plant_error_;
  {
    std::lock_guard<std::mutex> lock(events_mutex_);
    snap->event_seq = event_seq_;
  }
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

}  // namespace gradeflow::host

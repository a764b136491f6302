#include "web/modbus_gateway.h"

#include <modbus.h>

#include <algorithm>
#include <chrono>
#include <future>
#include <iostream>

#include "base/text.h"
#include "web/auth.h"
#include "web/views_json.h"

namespace gradeflow::web {

using Json = nlohmann::ordered_json;

namespace {

constexpr auto kServeSlice = std::chrono::milliseconds(20);  ///< between two looks at the snapshot

double RunStateCode(engine::RunState s) {
  switch (s) {
    case engine::RunState::kIdle: return 1;
    case engine::RunState::kRunning: return 2;
    case engine::RunState::kHeld: return 3;
    case engine::RunState::kComplete: return 4;
    case engine::RunState::kStopped: return 5;
    case engine::RunState::kAborted: return 6;
  }
  return 0;
}

bool Unfinished(engine::RunState s) {
  return s == engine::RunState::kIdle || s == engine::RunState::kRunning || s == engine::RunState::kHeld;
}

}  // namespace

const std::vector<std::string>& ModbusGateway::StatusTags() {
  static const std::vector<std::string> names = {
      "gradeflow.run_state",       "gradeflow.grade",         "gradeflow.target_grade",
      "gradeflow.pending_requests", "gradeflow.alarms_active", "gradeflow.alarms_unacknowledged",
      "gradeflow.alarms_high",     "gradeflow.heartbeat"};
  return names;
}

std::unique_ptr<ModbusGateway> ModbusGateway::Start(host::Host* host, Options options,
                                                    std::vector<std::string>* errors) {
  std::unique_ptr<ModbusGateway> g(new ModbusGateway);
  g->host_ = host;
  // The mirror: the host's tags as they are declared, then the status points.
  const auto& info = host->tag_info();
  for (std::size_t i = 0; i < info.size(); ++i) {
    g->mirror_.Declare(info[i]);
    if (!host->tag_read_only(i).empty()) g->mirror_.SetReadOnly(i, host->tag_read_only(i));
  }
  g->status0_ = g->mirror_.size();
  static const char* const kWords[] = {
      "the run's state: 0 none, 1 idle, 2 running, 3 held, 4 complete, 5 stopped, 6 aborted",
      "the grade the plant is at (its number; 0 between grades)",
      "the grade the unfinished run changes to (its number; 0 none)",
      "requests waiting for an operator's acknowledgement",
      "active alarms",
      "unacknowledged alarms",
      "active high-priority alarms",
      "the scan count modulo 65536"};
  for (std::size_t k = 0; k < StatusTags().size(); ++k) {
    const bool heartbeat = k == StatusTags().size() - 1;
    const std::size_t i = g->mirror_.Declare({StatusTags()[k], charts::ValueType::kInt, "", kWords[k], 0.0,
                                              heartbeat ? std::optional<double>(65535.0) : std::nullopt, 0});
    g->mirror_.SetReadOnly(i, "is gradeflow's own state");
  }

  // Who the writes are made as: a role that may write tags, when the map lets a client write.
  const io::Point* writable = nullptr;
  for (const auto& p : options.map.points)
    if (io::Writes(p.access) && !writable) writable = &p;
  if (writable) {
    if (!options.map.acts_as) {
      errors->push_back(writable->where +
                        " is writable: the map must name whom a SCADA's writes are made as, "
                        "\"acts_as\": {\"user\": NAME, \"role\": \"operator\"}");
      return nullptr;
    }
    const auto role = store::ParseRole(options.map.acts_as->role);
    if (!role) {
      errors->push_back("acts_as: role \"" + options.map.acts_as->role +
                        "\" is not one of viewer, operator, engineer, admin");
      return nullptr;
    }
    Principal who;
    who.user = options.map.acts_as->user;
    who.role = *role;
    who.via = "modbus";
    const Permission& perm = PermissionFor("tag.write");
    if (!Allowed(perm, who)) {
      errors->push_back(writable->where + " is writable, but acts_as: " +
                        RoleRefusal(perm, who));
      return nullptr;
    }
  }
  g->options_ = std::move(options);
  g->Refresh(*host->snapshot());
  std::string error;
  g->server_ = io::ModbusServer::Listen(g->options_.address, g->options_.port, g->options_.map, &g->mirror_,
                                        g->options_.map.acts_as ? g->options_.map.acts_as->user : "modbus", &error);
  if (!g->server_) {
    errors->push_back(error);
    return nullptr;
  }
  g->port_ = g->server_->port();
  ModbusGateway* self = g.get();
  g->server_->set_write_through(
      [self](const std::vector<std::pair<std::string, double>>& w, const std::string& peer, std::string* why) {
        return self->Write(w, peer, why);
      });
  g->server_->set_on_refusal([self](const std::string&) { ++self->refused_; });
  g->thread_ = std::thread([self] { self->Run(); });
  return g;
}

ModbusGateway::~ModbusGateway() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ModbusGateway::Run() {
  while (!stop_) {
    const auto snap = host_->snapshot();
    if (snap->seq != seen_seq_) {
      Refresh(*snap);
      server_->Publish();
    }
    server_->Serve(std::chrono::steady_clock::now() + kServeSlice, snap->time);
  }
}

void ModbusGateway::Refresh(const host::Snapshot& s) {
  seen_seq_ = s.seq;
  for (std::size_t i = 0; i < s.tags.size() && i < status0_; ++i) {
    const host::TagValue& v = s.tags[i];
    mirror_.Write(i, v.value, v.timestamp, v.writer);
    mirror_.SetQuality(i, v.quality);
    mirror_.Claim(i, v.owner);
    // A tag locked in the host (a loop's output while the loop is in auto) is locked here.
    if (!v.writable && mirror_.read_only(i).empty()) {
      if (mirror_.locked_by(i).empty()) mirror_.Lock(i, "gradeflow", "is locked in gradeflow (a loop's output while the loop is in auto)");
    } else if (!mirror_.locked_by(i).empty()) {
      mirror_.Unlock(i);
    }
  }
  // The status points.
  const host::RunView* run = nullptr;
  for (const auto& r : s.runs)
    if (Unfinished(r->instance.run_state)) run = r.get();
  if (!run && !s.runs.empty()) run = s.runs.back().get();
  auto grade_number = [&](const std::string& name) {
    const auto& gs = host_->grade_views();
    for (std::size_t k = 0; k < gs.size(); ++k)
      if (!name.empty() && gs[k].name == name) return static_cast<double>(k + 1);
    return 0.0;
  };
  double target = 0, pending = 0;
  if (run && Unfinished(run->instance.run_state)) {
    if (const host::LibraryChart* lc = host_->library().Find(run->chart)) {
      const Json& to = lc->info.contains("to") ? lc->info["to"] : Json();
      if (to.is_string()) target = grade_number(to.get<std::string>());
    }
    for (const auto& q : run->instance.requests) pending += q.acknowledged ? 0 : 1;
  }
  double active = 0, unacked = 0, high = 0;
  for (const auto& a : *s.alarms) {
    active += a.active ? 1 : 0;
    unacked += a.acked ? 0 : 1;
    high += a.active && a.priority == "high" ? 1 : 0;
  }
  const double values[] = {run ? RunStateCode(run->instance.run_state) : 0.0,
                           grade_number(s.current_grade),
                           target,
                           pending,
                           active,
                           unacked,
                           high,
                           static_cast<double>(s.scan % 65536)};
  for (std::size_t k = 0; k < StatusTags().size(); ++k) mirror_.Write(status0_ + k, values[k], s.time, "gradeflow");
}

int ModbusGateway::Write(const std::vector<std::pair<std::string, double>>& writes, const std::string& peer,
                         std::string* why) {
  const io::ActsAs& who = *options_.map.acts_as;  // (Start: a writable point needs one)
  if (options_.write_rate > 0) {
    const std::string address = peer.substr(0, peer.rfind(':'));
    const auto now = std::chrono::steady_clock::now();
    if (buckets_.size() > 10000) buckets_.clear();  // (bounded: a flood of addresses starts them over)
    auto [it, fresh] = buckets_.try_emplace(address, Bucket{options_.write_burst, now});
    Bucket& b = it->second;
    if (!fresh) {
      b.tokens = std::min(options_.write_burst,
                          b.tokens + options_.write_rate * std::chrono::duration<double>(now - b.last).count());
      b.last = now;
    }
    if (b.tokens < 1) {
      *why = "more than " + FormatSignificant(options_.write_rate, 6) + " writes per second from " + address +
             ": not applied";
      return MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY;
    }
    b.tokens -= 1;
  }
  store::Recorder* rec = options_.recorder;
  if (rec && !rec->healthy()) {
    *why = "the records cannot be written (" + rec->last_error() + "): no write is accepted";
    return MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE;
  }
  // The audit entry, completed with the host's answer.
  store::AuditEntry entry;
  entry.user = who.user;
  entry.role = who.role;
  entry.client = "modbus " + peer;
  entry.action = "tag.write";
  entry.reason = "Modbus write from " + peer;
  Json what = Json::object(), before = Json::object(), after = Json::object();
  for (const auto& [tag, v] : writes) {
    if (!entry.target.empty()) entry.target += ",";
    entry.target += tag;
    what[tag] = v;
    after[tag] = v;
    if (const auto i = mirror_.Find(tag)) before[tag] = mirror_.value(*i);
  }
  entry.what = Json{{"via", "modbus"}, {"writes", what}};
  entry.old_value = before;
  entry.new_value = after;

  struct Outcome {
    host::Reply reply;
    bool recorded{true};
    std::string record_error;
  };
  auto promise = std::make_shared<std::promise<Outcome>>();
  auto future = promise->get_future();
  host::Request r;
  r.op = host::Request::Op::kWriteTags;
  r.writes = writes;
  r.user = who.user;
  r.reason = entry.reason;
  store::Store* st = options_.store;
  r.done = [promise, entry = std::move(entry), rec, st](host::Reply rep) mutable {
    entry.status = HttpStatus(rep.outcome);
    entry.result = rep.ok() ? "accepted" : "refused";
    if (!rep.ok()) entry.message = rep.refusal.error;
    if (rec) {
      auto shared = std::make_shared<host::Reply>(std::move(rep));
      const bool queued = rec->Push(std::move(entry), [promise, shared, rec](bool committed) {
        promise->set_value({*shared, committed, committed ? "" : rec->last_error()});
      });
      if (!queued) promise->set_value({*shared, false, "the recorder's queue is full"});
      return;
    }
    std::string error;
    const bool ok = !st || st->Append(&entry, &error);
    promise->set_value({std::move(rep), ok, error});
  };
  if (!host_->Submit(std::move(r))) {
    *why = "the control loop's queue is full";
    return MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY;
  }
  if (future.wait_for(std::chrono::duration<double>(options_.reply_timeout)) != std::future_status::ready) {
    // Queued: applied or refused later, and recorded then.
    *why = "no answer from the control loop within " + FormatSignificant(options_.reply_timeout, 3) +
           " s: acknowledged, its outcome is in the audit trail";
    return MODBUS_EXCEPTION_ACKNOWLEDGE;
  }
  const Outcome out = future.get();
  if (!out.recorded) {
    // Fail closed: what is not recorded is not answered as done.
    *why = std::string(out.reply.ok() ? "carried out, but " : "refused, and ") +
           "its audit entry could not be written: " + out.record_error;
    return MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE;
  }
  if (!out.reply.ok()) {
    *why = out.reply.refusal.error;
    switch (out.reply.outcome) {
      case host::Outcome::kNotFound: return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
      case host::Outcome::kUnavailable: return MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE;
      default: return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    }
  }
  ++writes_;
  return 0;
}

}  // namespace gradeflow::web

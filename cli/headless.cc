#include "cli/headless.h"

#include "base/text.h"
#include "base/file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "engine/json.h"
#include "engine/runtime.h"

namespace gradeflow::cli {

using engine::Command;
using engine::CommandKind;
using engine::Event;
using engine::EventType;
using engine::Instance;
using engine::RunState;

bool ParseScript(const std::string& text, const std::string& file, std::vector<Command>* out,
                 std::vector<std::string>* errors) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  std::size_t before = errors->size();
  while (std::getline(in, line)) {
    ++n;
    auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::string err;
    auto c = engine::ParseCommand(line, &err);
    if (!c) {
      errors->push_back(file + ":" + std::to_string(n) + ": " + err);
      continue;
    }
    if (!c->at) c->at = 0.0;
    out->push_back(std::move(*c));
  }
  std::stable_sort(out->begin(), out->end(),
                   [](const Command& a, const Command& b) { return *a.at < *b.at; });
  return errors->size() == before;
}

bool LoadScript(const std::string& path, std::vector<Command>* out,
                std::vector<std::string>* errors) {
  std::string text;
  std::string why;
  if (!ReadTextFile(path, &text, &why)) {
    errors->push_back(path + ": " + why);
    return false;
  }
  return ParseScript(text, path, out, errors);
}

std::string FormatEvent(const Instance& in, const Event& e) {
  const auto& c = in.chart();
  char head[64];
  std::snprintf(head, sizeof head, "%10.3f s  #%-7lld ", e.time, static_cast<long long>(e.scan));
  std::string s = head;
  auto step = [&](charts::Index i) { return i == charts::kNone ? std::string("-") : c.step_id(i); };
  auto tr = [&](charts::Index i) { return i == charts::kNone ? std::string("-") : c.transition_id(i); };
  switch (e.type) {
    case EventType::kActivated: return s + "activate    " + step(e.element);
    case EventType::kDeactivated: return s + "deactivate  " + step(e.element);
    case EventType::kAborted: return s + "abort       " + step(e.element);
    case EventType::kFired:
      return s + "fire        " + tr(e.element) +
             (e.seq > 0 ? " (answers request " + std::to_string(e.seq) + ")" : std::string());
    case EventType::kRequest:
      return s + "request     " + std::to_string(e.seq) + " " + tr(e.element) + ": " +
             in.Describe(e.element);
    case EventType::kWithdrawn:
      return s + "withdraw    " + std::to_string(e.seq) + " " + tr(e.element) + ": " +
             engine::WithdrawReasonText(static_cast<engine::WithdrawReason>(e.code));
    case EventType::kAcknowledged:
      return s + "acknowledge " + std::to_string(e.seq) + " " + tr(e.element);
    case EventType::kAlarm: {
      char buf[128];
      std::snprintf(buf, sizeof buf, "alarm       %lld %s: active longer than %g s%s",
                    static_cast<long long>(e.seq), step(e.element).c_str(), e.value,
                    e.code ? " (path blocked until acknowledged)" : "");
      return s + buf;
    }
    case EventType::kAlarmAcknowledged:
      return s + "alarm ack   " + std::to_string(e.seq) + " " + step(e.element);
    case EventType::kCommand: return s + "command     " + e.text;
    case EventType::kRefused: return s + "refused     " + e.text + ": " + e.detail;
    case EventType::kRunState:
      return s + "state       " + engine::RunStateName(static_cast<RunState>(e.code));
    case EventType::kMode:
      return s + "mode        " +
             (e.code == 255 ? std::string("inherit")
                            : std::string(charts::ModeName(static_cast<charts::Mode>(e.code)))) +
             (e.element != charts::kNone ? " in " + step(e.element) : std::string());
    case EventType::kWarning:
      if (e.code == static_cast<std::uint8_t>(engine::WarningKind::kAlternatives))
        return s + "warning     non-exclusive alternatives fired together: " + tr(e.element) +
               ", " + tr(e.other);
      return s + "warning     " + engine::WarningMessage(in, e);
    case EventType::kLapsed: {
      const auto j = engine::EventToJson(in, e);
      return s + "lapse       " + j.at("command").get<std::string>() + " " +
             (j.contains("transition") ? j.at("transition").get<std::string>()
                                       : j.at("step").get<std::string>() +
                                             (j.at("on").get<bool>() ? " on" : " off")) +
             ": " + j.at("reason").get<std::string>();
    }
    case EventType::kBreak:
      if (e.code == 0) return s + "breakpoint  held before " + tr(e.element) + " fires";
      if (e.code == 1) return s + "breakpoint  held at " + step(e.element);
      return s + "breakpoint  advanced " + std::to_string(e.seq) + (e.seq == 1 ? " scan" : " scans") +
             ": held";
    case EventType::kError: return s + "error       " + e.text;
    case EventType::kTakeover: return s + "takeover    " + e.text + ": " + e.detail;
    case EventType::kQuality:
      return s + "quality     " + tr(e.element) +
             (e.code ? ": condition true but reads bad-quality tag " +
                           (e.seq >= 0 ? in.chart().tags()[static_cast<std::size_t>(e.seq)].name
                                       : std::string("?")) + "; not fired"
                     : std::string(": quality restored"));
  }
  return s;
}

PacedClock::PacedClock(double period, double speedup)
    : period_(period), speedup_(speedup), start_(std::chrono::steady_clock::now()) {}

void PacedClock::WaitForScan(std::int64_t k) {
  auto due = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(static_cast<double>(k) * period_ / speedup_));
  std::this_thread::sleep_until(due);
}

HeadlessResult RunHeadless(Instance* in, const HeadlessOptions& o, const HeadlessSinks& sinks) {
  HeadlessResult res;
  std::optional<PacedClock> pacer;
  if (o.speedup > 0) pacer.emplace(o.period, o.speedup);
  live::Stepper stepper(o.period, sinks.process, 0);
  stepper.AddChart(in);
  auto drain = [&] {
    for (const auto& e : in->events()) {
      if (sinks.event) sinks.event(*in, e);
      ++res.events;
    }
    in->ClearEvents();
  };
  live::ChartStart how;
  how.mode = o.mode;
  how.start = o.start;
  const auto started = live::StartChart(in, how, 0.0);
  if (!started.accepted()) {
    drain();
    res.exit_code = kExitRuntimeError;
    res.reason = "start refused: " + started.message;
    return res;
  }
  drain();
  std::size_t next_cmd = 0;
  const double end = o.until ? *o.until : o.limit;
  // Trend samples are due at k * every; compare with a tolerance of half a scan.
  std::int64_t next_sample = 0;
  double last_sample = -1;
  const double half = o.period / 2;
  for (std::int64_t k = 0;; ++k) {
    const double now = stepper.TimeOfScan(k);
    if (now > end + half) break;
    if (pacer) pacer->WaitForScan(k);
    // 1. The process moves from the previous scan to this one: its measurements are stamped now.
    if (!stepper.Begin(k)) {
      res.exit_code = kExitRuntimeError;
      res.reason = std::string("plant: ") + stepper.failure();
      res.end_time = now - o.period;
      break;
    }
    // 2. The script's commands of this scan.
    while (next_cmd < o.script.size() && *o.script[next_cmd].at <= now + half) {
      in->Apply(o.script[next_cmd], now);
      ++next_cmd;
    }
    // 3. The chart, 4. the DCS.
    stepper.ScanCharts();
    ++res.base_scans;
    drain();
    stepper.End();
    if (sinks.scanned) sinks.scanned(now);
    if (sinks.trend && o.trend_every &&
        now + half >= static_cast<double>(next_sample) * *o.trend_every) {
      sinks.trend(now, in->table());
      last_sample = now;
      while (static_cast<double>(next_sample) * *o.trend_every <= now + half) ++next_sample;
    }
    res.end_time = now;
    if (in->state().error) {
      res.exit_code = kExitRuntimeError;
      res.reason = "runtime error";
      break;
    }
    const RunState rs = in->state().run_state;
    if (!o.until && next_cmd >= o.script.size()) {
      if (rs == RunState::kComplete) {
        res.reason = "chart completed";
        break;
      }
      if (rs == RunState::kStopped || rs == RunState::kAborted) {
        res.exit_code = kExitNotCompleted;
        res.reason = std::string("chart ") + engine::RunStateName(rs);
        break;
      }
    }
  }
  if (res.reason.empty()) {
    if (o.until) {
      res.reason = "reached --until";
    } else {
      res.exit_code = kExitTimeLimit;
      char buf[96];
      std::snprintf(buf, sizeof buf, "time limit of %g s reached before the chart completed", o.limit);
      res.reason = buf;
    }
  }
  if (sinks.trend && o.trend_every && last_sample != res.end_time)
    sinks.trend(res.end_time, in->table());
  return res;
}

}  // namespace gradeflow::cli

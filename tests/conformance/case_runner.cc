#include "tests/conformance/case_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "charts/xml.h"
#include "live/stepper.h"

namespace gradeflow::conformance {

using engine::Command;
using engine::CommandKind;
using engine::Event;
using engine::EventType;
using engine::Instance;

std::string SuiteDir() { return std::string(GRADEFLOW_SOURCE_DIR) + "/tests/conformance"; }

namespace {

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> Split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

std::string Join(const std::vector<std::string>& v, std::size_t from = 0) {
  std::string s;
  for (std::size_t i = from; i < v.size(); ++i) s += (s.empty() ? "" : " ") + v[i];
  return s;
}

bool ParseNumber(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(*out);
}

bool ParseInt(const std::string& s, std::int64_t* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  long long v = std::strtoll(s.c_str(), &end, 10);
  if (!end || *end != '\0') return false;
  *out = v;
  return true;
}

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Short(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

// The event types the trace compares (README.md); everything else is omitted.
const std::set<std::string> kEventWords{"activation", "deactivation", "abort", "firing",
                                        "request", "withdrawal", "acknowledgement", "alarm",
                                        "alarm-acknowledgement", "warning", "error", "run-state",
                                        "refusal", "lapse", "needs-confirmation", "breakpoint"};

}  // namespace

bool ParseCase(const std::string& path, Case* out, std::vector<std::string>* errors) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    errors->push_back(path + ": cannot open file");
    return false;
  }
  const std::size_t before = errors->size();
  out->file = path;
  std::string raw;
  int n = 0;
  bool in_expect = false;
  bool have_chart = false;
  auto err = [&](const std::string& m) {
    errors->push_back(path + ":" + std::to_string(n) + ": " + m);
  };
  while (std::getline(in, raw)) {
    ++n;
    std::string line = Trim(raw);
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::string body = Trim(line.substr(1));
      if (body.rfind("cites:", 0) == 0) out->cites += Trim(body.substr(6)) + " ";
      if (body.rfind("checks:", 0) == 0) out->checks_what += Trim(body.substr(7)) + " ";
      continue;
    }
    // Inline comments: " # ..." (never inside JSON commands, which come before expect:).
    if (in_expect) {
      auto hash = line.find(" #");
      if (hash != std::string::npos) line = Trim(line.substr(0, hash));
    }
    if (line == "expect:") {
      in_expect = true;
      continue;
    }
    if (line.rfind("check ", 0) == 0) {
      if (!in_expect) {
        err("check lines belong after expect:");
        continue;
      }
      auto colon = line.find(':');
      std::int64_t scan = 0;
      if (colon == std::string::npos || !ParseInt(Trim(line.substr(6, colon - 6)), &scan) ||
          scan < 0) {
        err("malformed check line (check N: ...): " + line);
        continue;
      }
      out->checks.push_back({scan, Trim(line.substr(colon + 1)), n});
      continue;
    }
    if (in_expect) {
      auto w = Split(line);
      std::int64_t scan = 0;
      if (w.size() < 2 || !ParseInt(w[0], &scan) || !kEventWords.count(w[1])) {
        err("malformed expected event (<scan> <type> <element...>): " + line);
        continue;
      }
      out->expected.push_back(Join(w));
      continue;
    }
    if (line.rfind("at ", 0) == 0) {
      auto colon = line.find(':');
      double at = 0;
      if (colon == std::string::npos || !ParseNumber(Trim(line.substr(3, colon - 3)), &at) ||
          at < 0) {
        err("malformed timed command (at T: JSON): " + line);
        continue;
      }
      std::string rest = Trim(line.substr(colon + 1));
      if (rest.rfind("poke ", 0) == 0) {
        auto eq = rest.find('=');
        double v = 0;
        if (eq == std::string::npos || !ParseNumber(Trim(rest.substr(eq + 1)), &v)) {
          err("malformed poke (at T: poke TAG=VALUE): " + line);
          continue;
        }
        TimedCommand tc;
        tc.at = at;
        tc.line = n;
        tc.poke_tag = Trim(rest.substr(5, eq - 5));
        tc.command.kind = engine::CommandKind::kSet;
        tc.command.value = v;
        out->commands.push_back(std::move(tc));
        continue;
      }
      std::string e;
      auto c = engine::ParseCommand(rest, &e);
      if (!c) {
        err("bad command: " + e);
        continue;
      }
      if (c->at) {
        err("the time of a command is written after 'at', not as \"t\"");
        continue;
      }
      c->at = at;
      out->commands.push_back({at, std::move(*c), n, {}});
      continue;
    }
    auto colon = line.find(':');
    if (colon == std::string::npos) {
      err("unknown line: " + line);
      continue;
    }
    const std::string key = Trim(line.substr(0, colon));
    const std::string value = Trim(line.substr(colon + 1));
    if (key == "chart") {
      out->chart = value;
      have_chart = true;
    } else if (key == "policy") {
      for (const auto& kv : Split(value)) {
        auto eq = kv.find('=');
        if (eq == std::string::npos) {
          err("policy entries are key=value: " + kv);
          continue;
        }
        out->policy.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
      }
    } else if (key == "period") {
      if (!ParseNumber(value, &out->period) || !(out->period > 0)) err("bad period: " + value);
    } else if (key == "until") {
      if (!ParseNumber(value, &out->until) || out->until < 0) err("bad until: " + value);
    } else if (key == "mode") {
      auto m = charts::ParseMode(value);
      if (!m) err("bad mode: " + value);
      else out->mode = *m;
    } else if (key == "start") {
      if (value == "auto") out->start = true;
      else if (value == "none") out->start = false;
      else err("start: is 'auto' (default) or 'none'");
    } else if (key == "tags") {
      for (const auto& kv : Split(value)) {
        auto eq = kv.find('=');
        InitialTag t;
        if (eq == std::string::npos || !ParseNumber(kv.substr(eq + 1), &t.value)) {
          err("tags entries are name[:type]=value: " + kv);
          continue;
        }
        t.name = kv.substr(0, eq);
        auto c2 = t.name.find(':');
        if (c2 != std::string::npos) {
          std::string type = t.name.substr(c2 + 1);
          t.name = t.name.substr(0, c2);
          if (type == "real") t.type = charts::ValueType::kReal;
          else if (type == "int") t.type = charts::ValueType::kInt;
          else if (type == "bool") t.type = charts::ValueType::kBool;
          else err("tag type is real, int or bool: " + type);
        }
        out->tags.push_back(t);
      }
    } else {
      err("unknown key '" + key + "'");
    }
  }
  n = 0;
  if (!have_chart) err("no chart: line");
  if (Trim(out->cites).empty()) err("a case must cite what it checks (# cites: ...)");
  if (Trim(out->checks_what).empty()) err("a case must say what it checks (# checks: ...)");
  std::stable_sort(out->commands.begin(), out->commands.end(),
                   [](const TimedCommand& a, const TimedCommand& b) { return a.at < b.at; });
  return errors->size() == before;
}

std::shared_ptr<const charts::Chart> LoadSuiteChart(
    const std::string& file, const std::vector<std::pair<std::string, std::string>>& policy,
    std::vector<std::string>* errors) {
  const std::string path = SuiteDir() + "/" + file;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    errors->push_back(path + ": cannot open chart");
    return nullptr;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  std::vector<charts::Problem> problems;
  auto def = charts::ParseChartXml(ss.str(), file, &problems);
  auto report = [&] {
    for (const auto& p : problems)
      if (p.severity == charts::Problem::Severity::kError) errors->push_back(p.ToString());
  };
  if (!def) {
    report();
    return nullptr;
  }
  for (const auto& [key, value] : policy) {
    auto& o = def->options;
    if (key == "alternatives") {
      if (value == "fire-all") o.alternatives = charts::AlternativePolicy::kFireAll;
      else if (value == "left-to-right") o.alternatives = charts::AlternativePolicy::kLeftToRight;
      else if (value == "priority") o.alternatives = charts::AlternativePolicy::kPriority;
      else errors->push_back("bad alternatives policy: " + value);
    } else if (key == "evolution") {
      if (value == "one-hop") o.evolution = charts::EvolutionPolicy::kOneHop;
      else if (value == "until-stable") o.evolution = charts::EvolutionPolicy::kUntilStable;
      else errors->push_back("bad evolution policy: " + value);
    } else if (key == "max-iterations") {
      std::int64_t v = 0;
      if (!ParseInt(value, &v) || v < 1) errors->push_back("bad max-iterations: " + value);
      else o.max_iterations = static_cast<int>(v);
    } else if (key == "scan-multiple") {
      std::int64_t v = 0;
      if (!ParseInt(value, &v) || v < 1) errors->push_back("bad scan-multiple: " + value);
      else o.scan_multiple = static_cast<int>(v);
    } else if (key != "max-markings") {  // a builder option, applied below
      errors->push_back("unknown policy '" + key + "'");
    }
  }
  charts::ChartBuilder::Options bo;
  bo.file = file;
  for (const auto& [key, value] : policy)
    if (key == "max-markings") {
      std::int64_t v = 0;
      if (!ParseInt(value, &v) || v < 1) errors->push_back("bad max-markings: " + value);
      else bo.max_markings = static_cast<std::size_t>(v);
    }
  auto chart = charts::ChartBuilder(std::move(*def)).Build(bo, &problems);
  if (!chart) report();
  return chart;
}

void MakeTags(const charts::Chart& chart, const std::vector<InitialTag>& init,
              tags::TagTable* table) {
  for (const auto& t : init) {
    tags::TagInfo info;
    info.name = t.name;
    info.type = t.type;
    info.initial = t.value;
    table->Declare(std::move(info));
  }
  for (const auto& t : chart.tags()) {
    if (table->Find(t.name)) continue;
    tags::TagInfo info;
    info.name = t.name;
    table->Declare(std::move(info));
  }
}

std::string NormaliseEvent(const Instance& in, const Event& e) {
  const auto& c = in.chart();
  const std::string head = std::to_string(e.scan) + " " + engine::EventTypeName(e.type);
  auto step = [&](charts::Index i) { return i == charts::kNone ? std::string("-") : c.step_id(i); };
  auto tr = [&](charts::Index i) {
    return i == charts::kNone ? std::string("-") : c.transition_id(i);
  };
  switch (e.type) {
    case EventType::kActivated:
    case EventType::kDeactivated:
    case EventType::kAborted: return head + " " + step(e.element);
    case EventType::kFired: return head + " " + tr(e.element);
    case EventType::kBreak:
      if (e.code == 0) return head + " " + tr(e.element);
      if (e.code == 1) return head + " " + step(e.element);
      return head + " advanced " + std::to_string(e.seq);
    case EventType::kRequest:
    case EventType::kWithdrawn:
    case EventType::kAcknowledged: return head + " " + std::to_string(e.seq) + " " + tr(e.element);
    case EventType::kAlarm:
    case EventType::kAlarmAcknowledged:
      return head + " " + std::to_string(e.seq) + " " + step(e.element);
    case EventType::kWarning: {
      switch (static_cast<engine::WarningKind>(e.code)) {
        case engine::WarningKind::kAlternatives: break;
        case engine::WarningKind::kWriteDropped: return head + " dropped " + e.text;
        case engine::WarningKind::kTokenMerged:
          return head + " merged " + step(e.element) +
                 (e.seq > 0 ? " " + tr(static_cast<charts::Index>(e.seq - 1)) : std::string()) +
                 " " + tr(e.other);
        case engine::WarningKind::kEmptyMarking: return head + " empty";
        case engine::WarningKind::kFallbackEnd: return head + " no-final " + step(e.element);
      }
      // The docs do not order the two transitions: print them in document order.
      charts::Index a = e.element, b = e.other;
      if (b != charts::kNone && (a == charts::kNone || b < a)) std::swap(a, b);
      return head + " " + tr(a) + " " + tr(b);
    }
    case EventType::kError: return head;
    case EventType::kTakeover: return head + " " + e.text;
    case EventType::kQuality:
      return head + " " + tr(e.element) + (e.code ? " blocked" : " cleared");
    case EventType::kRunState:
      return head + " " + engine::RunStateName(static_cast<engine::RunState>(e.code));
    case EventType::kRefused: {
      std::string cmd = "?";
      try {
        auto j = nlohmann::json::parse(e.text);
        cmd = j.at("cmd").get<std::string>();
      } catch (const std::exception&) {
      }
      return head + " " + cmd;
    }
    case EventType::kLapsed:
      return head + " " +
             (static_cast<CommandKind>(e.seq) == CommandKind::kFire
                  ? "fire " + tr(e.element)
                  : std::string("step ") + step(e.element) + (e.value != 0 ? " on" : " off"));
    case EventType::kCommand:
    case EventType::kMode: return "";
  }
  return "";
}

namespace {

class Runner {
 public:
  Runner(const Case& c, CaseResult* r) : c_(c), r_(r) {}

  void Run() {
    std::vector<std::string> errors;
    chart_ = LoadSuiteChart(c_.chart, c_.policy, &errors);
    if (!chart_) {
      for (auto& e : errors) r_->failures.push_back("chart: " + e);
      return;
    }
    for (auto& e : errors) r_->failures.push_back("policy: " + e);
    MakeTags(*chart_, c_.tags, &table_);
    Instance::Options io;
    io.name = "conformance";
    in_ = std::make_unique<Instance>(chart_, &table_, io);
    live::Stepper stepper(c_.period, nullptr, 0);  // the live core's scan, without a process
    stepper.AddChart(in_.get());
    if (c_.mode) {
      Command m;
      m.kind = CommandKind::kMode;
      m.mode = *c_.mode;
      m.confirm = true;
      in_->Apply(m, 0.0);
    }
    if (c_.start) {
      Command s;
      s.kind = CommandKind::kStart;
      s.at = 0.0;
      in_->Apply(s, 0.0);
    }
    Drain();
    std::size_t next = 0;
    const double half = c_.period / 2;
    bool first = true;
    for (std::int64_t k = 0;; ++k) {
      const double now = stepper.TimeOfScan(k);
      if (now > c_.until + half) break;
      stepper.Begin(k);
      while (next < c_.commands.size() && c_.commands[next].at <= now + half) {
        if (!c_.commands[next].poke_tag.empty()) {
          auto idx = table_.Find(c_.commands[next].poke_tag);
          if (!idx)
            r_->failures.push_back("line " + std::to_string(c_.commands[next].line) +
                                   ": poke of unknown tag " + c_.commands[next].poke_tag);
          else
            table_.Write(*idx, c_.commands[next].command.value, now, "poke");
          ++next;
          continue;
        }
        auto res = in_->Apply(c_.commands[next].command, now);
        if (res.status == engine::CommandResult::Status::kNeedsConfirmation) {
          std::string s = std::to_string(in_->state().scan) + " needs-confirmation " +
                          engine::CommandName(c_.commands[next].command.kind);
          for (const auto& p : res.preview) s += " " + p.tag + "=" + Short(p.value);
          r_->actual.push_back(s);
        }
        Drain();
        ++next;
      }
      if (first) {
        RunChecks(0);
        first = false;
      }
      const std::int64_t before = in_->state().scan;
      stepper.ScanCharts();
      stepper.End();
      Drain();
      if (in_->state().scan != before) RunChecks(in_->state().scan);
    }
    for (const auto& ch : c_.checks)
      if (!done_.count(&ch))
        r_->failures.push_back("line " + std::to_string(ch.line) + ": check " +
                               std::to_string(ch.scan) + ": scan never reached (until " +
                               Short(c_.until) + ")");
    if (next < c_.commands.size())
      r_->failures.push_back("line " + std::to_string(c_.commands[next].line) +
                             ": command after the end of the run (until " + Short(c_.until) + ")");
    for (const auto& q : in_->state().requests) open_requests_.erase(q.seq);
    for (std::int64_t seq : open_requests_)
      r_->failures.push_back("request " + std::to_string(seq) +
                             " is no longer pending but no event closed it");
  }

 private:
  void Drain() {
    for (const auto& e : in_->events()) {
      // Every request ends with exactly one closing event (docs/semantics.md "Modes"): a
      // withdrawal, or the firing that answers it. Checked in every case.
      if (e.type == EventType::kRequest) open_requests_.insert(e.seq);
      const bool closes = e.type == EventType::kWithdrawn || (e.type == EventType::kFired && e.seq > 0);
      if (closes && !open_requests_.erase(e.seq))
        r_->failures.push_back("scan " + std::to_string(e.scan) + ": request " +
                               std::to_string(e.seq) + " closed by " +
                               engine::EventTypeName(e.type) + " but it is not open");
      std::string s = NormaliseEvent(*in_, e);
      if (!s.empty()) r_->actual.push_back(std::move(s));
    }
    in_->ClearEvents();
  }

  void RunChecks(std::int64_t scan) {
    for (const auto& ch : c_.checks) {
      if (ch.scan != scan) continue;
      done_.insert(&ch);
      std::string why = Evaluate(ch.text);
      if (!why.empty())
        r_->failures.push_back("line " + std::to_string(ch.line) + ": check " +
                               std::to_string(scan) + ": " + ch.text + ": " + why);
    }
  }

  // Compares a value: "= V" or "= V exact" in w[from..].
  static std::string Compare(double actual, const std::vector<std::string>& w, std::size_t from) {
    double want = 0;
    if (w.size() < from + 2 || w[from] != "=" || !ParseNumber(w[from + 1], &want) ||
        w.size() > from + 3 || (w.size() == from + 3 && w[from + 2] != "exact"))
      return "malformed check: expected '= VALUE' or '= VALUE exact'";
    const bool exact = w.size() == from + 3;
    const bool ok = exact ? actual == want : std::fabs(actual - want) <= 1e-12;
    if (ok) return "";
    return "actual " + Num(actual) + (exact ? " (exact comparison)" : "");
  }

  std::string Evaluate(const std::string& text) {
    const auto w = Split(text);
    if (w.empty()) return "empty check";
    const auto& s = in_->state();
    const auto& L = chart_->layout();
    const std::string& what = w[0];
    if (what == "active") {
      std::set<std::string> want(w.begin() + 1, w.end());
      std::set<std::string> got;
      std::string list;
      for (charts::Index a : s.active_list) {
        got.insert(chart_->step_id(a));
        list += (list.empty() ? "" : " ") + chart_->step_id(a);
      }
      if (want == got) return "";
      return "actual active: {" + list + "}";
    }
    if (what == "tag") {
      if (w.size() < 2) return "malformed check";
      auto i = table_.Find(w[1]);
      if (!i) return "no tag '" + w[1] + "'";
      return Compare(table_.value(*i), w, 2);
    }
    if (what == "var") {
      if (w.size() < 2) return "malformed check";
      const auto& vars = chart_->def().variables;
      for (std::size_t i = 0; i < vars.size(); ++i)
        if (vars[i].name == w[1]) return Compare(s.slots[L.variables_begin + i], w, 2);
      return "no variable '" + w[1] + "'";
    }
    if (what == "attr") {
      if (w.size() < 2) return "malformed check";
      auto dot = w[1].find('.');
      if (dot == std::string::npos) return "attr is STEP.x, STEP.t or STEP.n";
      charts::Index st = chart_->FindStep(w[1].substr(0, dot));
      if (st == charts::kNone) return "no step '" + w[1].substr(0, dot) + "'";
      const std::string q = w[1].substr(dot + 1);
      std::uint32_t base = q == "x" ? L.x_begin : q == "t" ? L.t_begin : q == "n" ? L.n_begin : 0;
      if (q != "x" && q != "t" && q != "n") return "attr is STEP.x, STEP.t or STEP.n";
      return Compare(s.slots[base + static_cast<std::uint32_t>(st)], w, 2);
    }
    if (what == "action") {
      // IEC charts: "action NAME.q = V" (the action flag) or "action NAME.a = V" (the body ran).
      if (w.size() < 2) return "malformed check";
      auto dot = w[1].find('.');
      const std::string f = dot == std::string::npos ? "" : w[1].substr(dot + 1);
      if (f != "q" && f != "a") return "action is NAME.q or NAME.a";
      const std::int32_t ai = chart_->FindAction(w[1].substr(0, dot));
      if (ai < 0) return "no named action '" + w[1].substr(0, dot) + "'";
      const auto& ac = s.actions[static_cast<std::size_t>(ai)];
      return Compare((f == "q" ? ac.q : ac.a) ? 1.0 : 0.0, w, 2);
    }
    if (what == "state") {
      if (w.size() != 2) return "malformed check: state NAME";
      if (w[1] == engine::RunStateName(s.run_state)) return "";
      return std::string("actual state ") + engine::RunStateName(s.run_state);
    }
    if (what == "mode") {
      if (w.size() != 2) return "malformed check: mode NAME";
      if (w[1] == charts::ModeName(s.mode)) return "";
      return std::string("actual mode ") + charts::ModeName(s.mode);
    }
    if (what == "alarms" || what == "requests") {
      std::vector<std::string> got;
      if (what == "alarms")
        for (const auto& a : s.alarms) got.push_back(std::to_string(a.seq));
      else
        for (const auto& q : s.requests) got.push_back(std::to_string(q.seq));
      std::vector<std::string> want(w.begin() + 1, w.end());
      if (got == want) return "";
      return "actual " + what + ": [" + Join(got) + "]";
    }
    if (what == "suggestion") {
      if (w.size() < 3) return "malformed check: suggestion TAG = V | suggestion TAG none";
      auto list = in_->Suggestions();
      const engine::WritePreview* found = nullptr;
      for (const auto& p : list)
        if (p.tag == w[1]) found = &p;
      if (w[2] == "none") return found ? "actual suggestion " + Num(found->value) : "";
      if (!found) return "no suggestion for '" + w[1] + "'";
      return Compare(found->value, w, 2);
    }
    return "unknown check '" + what + "'";
  }

  const Case& c_;
  CaseResult* r_;
  std::shared_ptr<const charts::Chart> chart_;
  tags::TagTable table_;
  std::unique_ptr<Instance> in_;
  std::set<const Check*> done_;
  std::set<std::int64_t> open_requests_;  ///< requests made and not yet closed by an event
};

}  // namespace

CaseResult RunCase(const Case& c) {
  CaseResult r;
  Runner(c, &r).Run();
  return r;
}

}  // namespace gradeflow::conformance

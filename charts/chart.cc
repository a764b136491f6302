#include "charts/chart.h"

#include "base/text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace gradeflow::charts {

const char* QualifierName(Qualifier q) {
  switch (q) {
    case Qualifier::kS: return "S";
    case Qualifier::kX: return "X";
    case Qualifier::kP: return "P";
    case Qualifier::kN: return "N";
    case Qualifier::kA: return "A";
    case Qualifier::kP1: return "P1";
    case Qualifier::kP0: return "P0";
    case Qualifier::kR: return "R";
    case Qualifier::kL: return "L";
    case Qualifier::kD: return "D";
    case Qualifier::kSD: return "SD";
    case Qualifier::kDS: return "DS";
    case Qualifier::kSL: return "SL";
  }
  return "?";
}

std::optional<Qualifier> ParseQualifier(std::string_view s) {
  for (int k = 0; k <= static_cast<int>(Qualifier::kSL); ++k)
    if (s == QualifierName(static_cast<Qualifier>(k))) return static_cast<Qualifier>(k);
  return std::nullopt;
}

bool IsTimeQualifier(Qualifier q) {
  return q == Qualifier::kL || q == Qualifier::kD || q == Qualifier::kSD || q == Qualifier::kDS ||
         q == Qualifier::kSL;
}

bool IsIecOnlyQualifier(Qualifier q) {
  return q == Qualifier::kP1 || q == Qualifier::kP0 || q == Qualifier::kR || IsTimeQualifier(q);
}

const char* ActionSemanticsName(ActionSemantics a) {
  switch (a) {
    case ActionSemantics::kGrafchart: return "grafchart";
    case ActionSemantics::kIec: return "iec";
  }
  return "?";
}

const char* StepKindName(StepKind k) {
  switch (k) {
    case StepKind::kStep: return "step";
    case StepKind::kStepChange: return "stepchange";
    case StepKind::kRamp: return "ramp";
    case StepKind::kFunctionTable: return "functiontable";
    case StepKind::kMacro: return "macrostep";
  }
  return "?";
}

const char* ModeName(Mode m) {
  switch (m) {
    case Mode::kAuto: return "auto";
    case Mode::kSemi: return "semi";
    case Mode::kManual: return "manual";
  }
  return "?";
}

std::optional<Mode> ParseMode(std::string_view s) {
  if (s == "auto") return Mode::kAuto;
  if (s == "semi") return Mode::kSemi;
  if (s == "manual") return Mode::kManual;
  return std::nullopt;
}

const char* AlternativePolicyName(AlternativePolicy p) {
  switch (p) {
    case AlternativePolicy::kFireAll: return "fire-all";
    case AlternativePolicy::kLeftToRight: return "left-to-right";
    case AlternativePolicy::kPriority: return "priority";
  }
  return "?";
}

const char* EvolutionPolicyName(EvolutionPolicy p) {
  switch (p) {
    case EvolutionPolicy::kOneHop: return "one-hop";
    case EvolutionPolicy::kUntilStable: return "until-stable";
  }
  return "?";
}

std::string Problem::ToString() const {
  std::string s = file.empty() ? std::string("<chart>") : file;
  if (line > 0) s += ":" + std::to_string(line);
  s += severity == Severity::kError ? ": error: " : ": warning: ";
  if (!element.empty()) s += "[" + element + "] ";
  s += message;
  return s;
}

namespace {

Index Lookup(const std::vector<std::pair<std::string, Index>>& index, std::string_view id) {
  auto it = std::lower_bound(index.begin(), index.end(), id,
                             [](const auto& p, std::string_view v) { return p.first < v; });
  if (it != index.end() && it->first == id) return it->second;
  return kNone;
}

bool IsStepAttribute(std::string_view a) { return a == "x" || a == "t" || a == "n"; }

}  // namespace

Index Chart::FindStep(std::string_view id) const { return Lookup(step_index_, id); }
Index Chart::FindTransition(std::string_view id) const { return Lookup(transition_index_, id); }

std::int32_t Chart::FindAction(std::string_view name) const {
  if (def_.options.actions != ActionSemantics::kIec) return -1;
  for (std::size_t i = 0; i < def_.named_actions.size(); ++i)
    if (def_.named_actions[i].name == name) return static_cast<std::int32_t>(i);
  return -1;
}

std::string Chart::ActionName(std::int32_t action) const {
  const IecAction& a = iec_actions_[static_cast<std::size_t>(action)];
  if (a.named >= 0) return def_.named_actions[static_cast<std::size_t>(a.named)].name;
  return step_id(a.step) + " action " + std::to_string(a.block + 1);
}

std::string Chart::SlotName(expr::Slot s) const {
  if (s < layout_.variables_begin) return tags_[s - layout_.tags_begin].name;
  if (s < layout_.x_begin) return def_.variables[s - layout_.variables_begin].name;
  if (s < layout_.t_begin) return def_.steps[s - layout_.x_begin].id + ".x";
  if (s < layout_.n_begin) return def_.steps[s - layout_.t_begin].id + ".t";
  if (s < layout_.q_begin) return def_.steps[s - layout_.n_begin].id + ".n";
  return ActionName(static_cast<std::int32_t>(s - layout_.q_begin)) + ".q";
}

namespace {

/// Collects problems with the file name filled in.
class Reporter {
 public:
  Reporter(std::string file, std::vector<Problem>* out) : file_(std::move(file)), out_(out) {}
  void Error(int line, const std::string& element, std::string message) {
    out_->push_back({Problem::Severity::kError, file_, line, element, std::move(message)});
    ++errors_;
  }
  void Warning(int line, const std::string& element, std::string message) {
    out_->push_back({Problem::Severity::kWarning, file_, line, element, std::move(message)});
  }
  int errors() const { return errors_; }

 private:
  std::string file_;
  std::vector<Problem>* out_;
  int errors_{0};
};

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string Join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += sep;
    s += v[i];
  }
  return s;
}

}  // namespace

/// What Build's phases share: the chart being built, its definition, the problems, and what
/// one phase finds for the next.
struct ChartBuilder::Building {
  Chart& c;
  ChartDef& d;
  Reporter& report;
  const Options& options;
  std::size_t ns, nt;  ///< steps, transitions
  bool iec{false};     ///< IEC 61131-3 action semantics
  std::int64_t minor{-1};  ///< the chart format's minor version (-1: not a 1.x version)
  std::unordered_map<std::string, std::size_t> variable_index{};  ///< name → variable
  std::unordered_map<std::string, std::size_t> action_index{};    ///< name → IEC named action
  std::vector<char> reached{};  ///< per step: reachable from the initial (or enter) steps

  bool is_action(std::string_view n) const { return iec && action_index.count(std::string(n)) != 0; }
  bool is_body_action(std::string_view n) const {
    auto it = iec ? action_index.find(std::string(n)) : action_index.end();
    return it != action_index.end() && !Trim(d.named_actions[it->second].body).empty();
  }
};

void ChartBuilder::CheckOptions(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  // ---- Chart options -----------------------------------------------------------------------
  if (d.name.empty()) report.Error(1, "", "the chart has no name");
  if (d.options.max_iterations < 1 || d.options.max_iterations > 10000)
    report.Error(1, "", "max-iterations must be between 1 and 10000");
  if (d.options.scan_multiple < 1) report.Error(1, "", "scan-multiple must be at least 1");
  bd.iec = d.options.actions == ActionSemantics::kIec;
  const bool iec = bd.iec;
  // The minor version the chart says (-1: not a 1.x version), for features of later minors.
  std::int64_t& minor = bd.minor;
  if (d.version.rfind("1.", 0) == 0 && d.version.size() > 2 &&
      d.version.find_first_not_of("0123456789", 2) == std::string::npos)
    minor = d.version.size() > 6 ? 1000000 : std::stoll(d.version.substr(2));
  if (iec) {
    // IEC actions are chart format 1.1: a 1.0 chart cannot use them (docs/chart-format.md).
    // A warning, not an error: the chart is unambiguous here, but a 1.0 reader refuses it.
    if (minor < 1)
      report.Warning(1, "", "actions=\"iec\" (IEC 61131-3 actions) is a feature of chart format "
                            "1.1, but the chart says version \"" + d.version +
                            "\" (a reader of format 1.0 refuses it): write version=\"1.1\"");
  } else if (!d.named_actions.empty()) {
    report.Error(d.named_actions.front().where.line ? d.named_actions.front().where.line : 1,
                 d.named_actions.front().name,
                 "named actions (<actions>) need IEC 61131-3 action semantics: write "
                 "actions=\"iec\" on <chart>");
  }
  // Final steps are chart format 1.2: a reader of 1.0 or 1.1 refuses the attribute.
  if (minor < 2 &&
      std::any_of(d.steps.begin(), d.steps.end(), [](const StepDef& st) { return st.final; }))
    report.Warning(1, "", "final=\"true\" (final steps) is a feature of chart format 1.2, but "
                          "the chart says version \"" + d.version +
                          "\" (a reader of an older format refuses it): write version=\"1.2\"");
}

void ChartBuilder::ClaimIds(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  // ---- Ids ---------------------------------------------------------------------------------
  const std::size_t ns = bd.ns, nt = bd.nt;
  std::map<std::string, int> first_line;  // id -> line of first definition
  auto claim_id = [&](const std::string& id, int line, const char* what) {
    if (!IsIdentifier(id)) {
      report.Error(line, id, std::string("invalid ") + what + " id '" + id +
                                 "': use letters, digits and '_', not starting with a digit");
      return;
    }
    if (expr::IsReserved(id)) {
      report.Error(line, id, "'" + id + "' is a reserved word and cannot be an id");
      return;
    }
    auto [it, fresh] = first_line.emplace(id, line);
    if (!fresh)
      report.Error(line, id,
                   "duplicate id '" + id + "' (first defined on line " +
                       std::to_string(it->second) + ")");
  };
  {
    // In document order, so that a duplicate is reported where it is, pointing at the first.
    struct Claim {
      int line;
      std::size_t order;
      const std::string* id;
      const char* what;
    };
    std::vector<Claim> claims;
    for (const auto& s : d.steps) claims.push_back({s.where.line, claims.size(), &s.id, "step"});
    for (const auto& t : d.transitions)
      claims.push_back({t.where.line, claims.size(), &t.id, "transition"});
    std::stable_sort(claims.begin(), claims.end(),
                     [](const Claim& a, const Claim& b) { return a.line < b.line; });
    for (const auto& cl : claims)
      if (!cl.id->empty()) claim_id(*cl.id, cl.line, cl.what);  // a missing id is reported by the reader
  }

  for (std::size_t i = 0; i < ns; ++i)
    c.step_index_.emplace_back(d.steps[i].id, static_cast<Index>(i));
  for (std::size_t i = 0; i < nt; ++i)
    c.transition_index_.emplace_back(d.transitions[i].id, static_cast<Index>(i));
  auto by_id = [](const auto& a, const auto& b) {
    return a.first < b.first || (a.first == b.first && a.second < b.second);
  };
  std::sort(c.step_index_.begin(), c.step_index_.end(), by_id);
  std::sort(c.transition_index_.begin(), c.transition_index_.end(), by_id);
}

void ChartBuilder::IndexVariables(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  // ---- Variables ---------------------------------------------------------------------------
  auto& variable_index = bd.variable_index;
  const Options& options = bd.options;
  for (std::size_t i = 0; i < d.variables.size(); ++i) {
    const auto& v = d.variables[i];
    if (!IsIdentifier(v.name) || expr::IsReserved(v.name)) {
      report.Error(v.where.line, v.name, "invalid variable name '" + v.name + "'");
      continue;
    }
    if (!variable_index.emplace(v.name, i).second)
      report.Error(v.where.line, v.name, "duplicate variable '" + v.name + "'");
    if (options.catalog && options.catalog->Find(v.name))
      report.Error(v.where.line, v.name,
                   "variable '" + v.name + "' has the name of a tag of the tag table");
  }
}

void ChartBuilder::IndexNamedActions(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  // ---- IEC named actions: names ------------------------------------------------------------
  auto& action_index = bd.action_index;
  const auto& variable_index = bd.variable_index;
  const Options& options = bd.options;
  const bool iec = bd.iec;
  if (iec) {
    for (std::size_t i = 0; i < d.named_actions.size(); ++i) {
      const auto& na = d.named_actions[i];
      const int line = na.where.line ? na.where.line : 1;
      if (!IsIdentifier(na.name) || expr::IsReserved(na.name)) {
        report.Error(line, na.name,
                     "invalid action name '" + na.name +
                         "': use letters, digits and '_', not starting with a digit, not a "
                         "reserved word");
        continue;
      }
      if (!action_index.emplace(na.name, i).second) {
        report.Error(line, na.name, "duplicate action '" + na.name + "'");
        continue;
      }
      const bool boolean = Trim(na.body).empty();
      const char* what = boolean ? "boolean action" : "action";
      if (c.FindStep(na.name) != kNone || c.FindTransition(na.name) != kNone)
        report.Error(line, na.name,
                     std::string(what) + " '" + na.name + "' has the name of a " +
                         (c.FindStep(na.name) != kNone ? "step" : "transition"));
      else if (!boolean && variable_index.count(na.name))
        report.Error(line, na.name,
                     "action '" + na.name + "' has a body and the name of a chart variable (a "
                     "named action without a body is the boolean variable of that name)");
      else if (!boolean && options.catalog && options.catalog->Find(na.name))
        report.Error(line, na.name,
                     "action '" + na.name + "' has a body and the name of a tag of the tag table "
                     "(a named action without a body is the boolean tag of that name)");
    }
  }
}

void ChartBuilder::StepHierarchy(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  const std::size_t ns = bd.ns;
  // ---- Steps: hierarchy --------------------------------------------------------------------
  c.steps_.resize(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    const StepDef& sd = d.steps[i];
    Step& s = c.steps_[i];
    s.kind = sd.kind;
    s.initial = sd.initial;
    s.final = sd.final;
    s.mode = sd.mode;
    s.max_time = sd.max_time;
    s.on_timeout = sd.on_timeout;
    s.table = sd.table;
    if (!sd.parent.empty()) {
      Index p = c.FindStep(sd.parent);
      if (p == kNone || d.steps[static_cast<std::size_t>(p)].kind != StepKind::kMacro) {
        report.Error(sd.where.line, sd.id, "enclosing macro step '" + sd.parent + "' not found");
      } else if (p >= static_cast<Index>(i)) {
        report.Error(sd.where.line, sd.id, "a step must come after its enclosing macro step");
      } else {
        s.parent = p;
        s.depth = c.steps_[static_cast<std::size_t>(p)].depth + 1;
      }
    }
    if (sd.initial && !sd.parent.empty())
      report.Error(sd.where.line, sd.id,
                   "initial step inside macro step '" + sd.parent +
                       "': a macro step starts at its enter step");
    if (sd.final && !sd.parent.empty())
      report.Error(sd.where.line, sd.id,
                   "final step inside macro step '" + sd.parent +
                       "': a macro step ends at its exit step; final marks the end of the chart");
    if ((sd.enter || sd.exit) && sd.parent.empty())
      report.Error(sd.where.line, sd.id,
                   std::string(sd.enter ? "enter" : "exit") + " step outside any macro step");
    if (sd.max_time && !(std::isfinite(*sd.max_time) && *sd.max_time > 0))
      report.Error(sd.where.line, sd.id, "max-time must be a positive number of seconds");
  }
}

void ChartBuilder::MacroContents(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  const std::size_t ns = bd.ns;
  // Macro contents: contiguous after the macro step (document order, depth first).
  for (std::size_t i = 0; i < ns; ++i) {
    Step& m = c.steps_[i];
    if (m.kind != StepKind::kMacro) continue;
    std::size_t end = i + 1;
    auto inside = [&](std::size_t j) {
      for (Index p = c.steps_[j].parent; p != kNone; p = c.steps_[static_cast<std::size_t>(p)].parent)
        if (p == static_cast<Index>(i)) return true;
      return false;
    };
    while (end < ns && inside(end)) ++end;
    m.inside_end = static_cast<Index>(end);
    for (std::size_t j = end; j < ns; ++j)
      if (inside(j))
        report.Error(d.steps[j].where.line, d.steps[j].id,
                     "steps of macro step '" + d.steps[i].id + "' must follow it in order");
    std::vector<std::string> enters, exits;
    for (std::size_t j = i + 1; j < end; ++j) {
      if (c.steps_[j].parent != static_cast<Index>(i)) continue;
      if (d.steps[j].enter) {
        enters.push_back(d.steps[j].id);
        m.enter = static_cast<Index>(j);
      }
      if (d.steps[j].exit) {
        exits.push_back(d.steps[j].id);
        m.exit = static_cast<Index>(j);
      }
    }
    const auto& md = d.steps[i];
    if (enters.size() != 1)
      report.Error(md.where.line, md.id,
                   enters.empty() ? "macro step has no enter step"
                                  : "macro step has several enter steps: " + Join(enters, ", "));
    if (exits.size() != 1)
      report.Error(md.where.line, md.id,
                   exits.empty() ? "macro step has no exit step"
                                 : "macro step has several exit steps: " + Join(exits, ", "));
    if (enters.size() == 1 && exits.size() == 1 && m.enter == m.exit)
      report.Error(md.where.line, md.id,
                   "step '" + enters.front() +
                       "' is both the enter and the exit step of the macro step: a macro step "
                       "needs a transition from its enter step towards its exit step (use a "
                       "plain step for a single step)");
  }
}

void ChartBuilder::TransitionStructure(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  const std::size_t nt = bd.nt;
  // ---- Transitions: structure --------------------------------------------------------------
  c.transitions_.resize(nt);
  for (std::size_t i = 0; i < nt; ++i) {
    const TransitionDef& td = d.transitions[i];
    Transition& t = c.transitions_[i];
    t.exception = td.exception;
    t.confirm = td.confirm;
    if (td.priority) {
      t.priority = *td.priority;
      t.has_priority = true;
      if (*td.priority < 0) report.Error(td.where.line, td.id, "priority must be 0 or more");
    }
    Index parent = kNone;
    if (!td.parent.empty()) {
      parent = c.FindStep(td.parent);
      if (parent == kNone) report.Error(td.where.line, td.id, "enclosing macro step not found");
    }
    t.parent = parent;
    if (td.from.empty())
      report.Error(td.where.line, td.id, "transition has no preceding step (from is empty)");
    if (td.to.empty())
      report.Error(td.where.line, td.id, "transition has no succeeding step (to is empty)");
    auto resolve = [&](const std::vector<std::string>& ids, std::vector<Index>* out,
                       const char* role) {
      std::set<std::string> seen;
      for (const auto& id : ids) {
        if (!seen.insert(id).second) {
          report.Error(td.where.line, td.id, std::string("step '") + id + "' listed twice in " + role);
          continue;
        }
        Index s = c.FindStep(id);
        if (s == kNone) {
          if (c.FindTransition(id) != kNone)
            report.Error(td.where.line, td.id,
                         std::string(role) + " names '" + id + "', which is a transition, not a step");
          else
            report.Error(td.where.line, td.id,
                         std::string(role) + " names unknown step '" + id + "'");
          continue;
        }
        if (c.steps_[static_cast<std::size_t>(s)].parent != parent) {
          report.Error(td.where.line, td.id,
                       std::string(role) + " step '" + id +
                           "' is at another macro level than the transition (" +
                           (td.parent.empty() ? std::string("top level") : "inside " + td.parent) +
                           ")");
          continue;
        }
        out->push_back(s);
      }
    };
    resolve(td.from, &t.from, "from");
    resolve(td.to, &t.to, "to");
    if (td.exception) {
      if (t.from.size() != 1 ||
          c.steps_[static_cast<std::size_t>(t.from[0])].kind != StepKind::kMacro)
        report.Error(td.where.line, td.id,
                     "an exception transition must come from exactly one macro step");
    }
    for (Index s : t.from) {
      Step& st = c.steps_[static_cast<std::size_t>(s)];
      if (td.exception)
        st.exceptions.push_back(static_cast<Index>(i));
      else
        st.out.push_back(static_cast<Index>(i));
      if (d.steps[static_cast<std::size_t>(s)].exit && !td.exception)
        report.Error(td.where.line, td.id,
                     "exit step '" + d.steps[static_cast<std::size_t>(s)].id +
                         "' cannot have outgoing transitions: the transition after its macro "
                         "step leaves it");
      if (d.steps[static_cast<std::size_t>(s)].final)
        report.Error(td.where.line, td.id,
                     "final step '" + d.steps[static_cast<std::size_t>(s)].id +
                         "' cannot have outgoing transitions: the sequence ends there");
    }
    for (Index s : t.to) c.steps_[static_cast<std::size_t>(s)].in.push_back(static_cast<Index>(i));
  }
}

void ChartBuilder::FinalSteps(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  const std::size_t ns = bd.ns;
  // ---- Final steps -------------------------------------------------------------------------
  for (std::size_t i = 0; i < ns; ++i) c.has_final_ |= c.steps_[i].final && c.steps_[i].parent == kNone;
  if (c.has_final_) {
    // A dead end that is not final: a run that reaches it neither goes on nor completes.
    for (std::size_t i = 0; i < ns; ++i) {
      const Step& st = c.steps_[i];
      if (st.parent == kNone && !st.final && st.out.empty() && st.exceptions.empty())
        report.Warning(d.steps[i].where.line, d.steps[i].id,
                       "step '" + d.steps[i].id +
                           "' has no outgoing transition and is not final: a run that reaches "
                           "it does not complete (mark it final=\"true\" if the sequence ends there)");
    }
  }
}

void ChartBuilder::Reachability(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  const std::size_t ns = bd.ns;
  // ---- Initial steps and reachability ------------------------------------------------------
  for (std::size_t i = 0; i < ns; ++i)
    if (d.steps[i].initial && c.steps_[i].parent == kNone) c.initial_.push_back(static_cast<Index>(i));
  if (c.initial_.empty()) report.Error(1, "", "the chart has no initial step");
  std::vector<char>& reached = bd.reached;
  reached.assign(ns, 0);
  {
    std::deque<Index> work(c.initial_.begin(), c.initial_.end());
    for (Index s : c.initial_) reached[static_cast<std::size_t>(s)] = 1;
    while (!work.empty()) {
      Index s = work.front();
      work.pop_front();
      const Step& st = c.steps_[static_cast<std::size_t>(s)];
      auto visit = [&](Index n) {
        if (n != kNone && !reached[static_cast<std::size_t>(n)]) {
          reached[static_cast<std::size_t>(n)] = 1;
          work.push_back(n);
        }
      };
      if (st.kind == StepKind::kMacro) visit(st.enter);
      for (Index t : st.out)
        for (Index n : c.transitions_[static_cast<std::size_t>(t)].to) visit(n);
      for (Index t : st.exceptions)
        for (Index n : c.transitions_[static_cast<std::size_t>(t)].to) visit(n);
    }
  }
  if (!c.initial_.empty())
    for (std::size_t i = 0; i < ns; ++i)
      if (!reached[i])
        report.Error(d.steps[i].where.line, d.steps[i].id,
                     c.steps_[i].parent == kNone
                         ? "step is unreachable from the initial steps"
                         : "step is unreachable from the enter step of macro step '" +
                               d.steps[i].parent + "'");
}

/// The compilation of names and texts (Build's phase CompileNames): which names are tags, the
/// slot layout, then every action, chart element and condition compiled against the slots,
/// each problem explained more precisely than the expression compiler could.
class ChartBuilder::Names {
 public:
  explicit Names(Building& bd)
      : bd_(bd), c(bd.c), d(bd.d), report(bd.report), options(bd.options), iec(bd.iec),
        variable_index(bd.variable_index), action_index(bd.action_index) {
    resolver_.name = [this](std::string_view n) { return ResolveName(n); };
    resolver_.attribute = [this](std::string_view obj, std::string_view attr) {
      return ResolveAttribute(obj, attr);
    };
  }
  Names(const Names&) = delete;
  Names& operator=(const Names&) = delete;

  /// First pass: which names are tags, so that the slots can be laid out before compiling.
  void CollectTags();
  /// Tags, variables, step x/t/n, action q (the named actions' first; L.size grows with the
  /// inline bodies).
  void LayOutSlots();
  /// IEC named actions, compiled first so that they take the first action indices (q slots).
  void CompileNamedActions();
  /// Each step's actions and, for a chart element, its tag, value, duration or table.
  void CompileSteps();
  /// IEC: the final slot count; named actions associated with no step, or to no effect.
  void CheckNamedActionUse();
  /// Each transition's condition.
  void CompileConditions();

 private:
  bool is_action(std::string_view n) const { return bd_.is_action(n); }
  bool is_body_action(std::string_view n) const { return bd_.is_body_action(n); }
  bool is_step(std::string_view n) const { return c.FindStep(n) != kNone; }
  std::uint32_t AddTag(const std::string& n);
  void Consider(const std::string& n);
  void ConsiderText(const std::string& text);
  std::optional<expr::Symbol> ResolveName(std::string_view n) const;
  std::optional<expr::Symbol> ResolveAttribute(std::string_view obj, std::string_view attr) const;
  /// A chart may not write a tag its source computes (a measurement, a loop's input).
  void MarkWritten(std::uint32_t slot, int line, const std::string& id);
  /// Names the compiler will reject, with a precise reason.
  void ExplainNames(int line, const std::string& id, const std::string& what,
                    const std::string& text);
  /// Compiles one text: names are explained first, then the compiler's diagnostics are
  /// reported, less those about names already explained.
  template <class Compiler>
  auto Compile(int line, const std::string& id, const std::string& what, const std::string& text,
               Compiler&& compiler);
  void CompileValue(int line, const std::string& id, const std::string& what,
                    const std::string& text, expr::Program* out);
  /// One IEC action block of step si (block k of its ActionDefs): an association with a named
  /// action or with an inline body (an anonymous action of its own).
  void CompileIecBlock(Index si, std::size_t k, int line);
  /// Action k of step i in a chart with gradeflow's action semantics (S, X, P, N, A).
  void CompileAction(std::size_t i, std::size_t k);
  /// A step change, ramp or function table: its tag, value or target, duration, points.
  void CompileElement(std::size_t i);

  Building& bd_;
  Chart& c;
  ChartDef& d;
  Reporter& report;
  const Options& options;
  const bool iec;
  const std::unordered_map<std::string, std::size_t>& variable_index;
  const std::unordered_map<std::string, std::size_t>& action_index;
  std::unordered_map<std::string, std::uint32_t> tag_index_;
  std::vector<bool> write_reported_;
  expr::Resolver resolver_;
};

std::uint32_t ChartBuilder::Names::AddTag(const std::string& n) {
  auto it = tag_index_.find(n);
  if (it != tag_index_.end()) return it->second;
  auto k = static_cast<std::uint32_t>(c.tags_.size());
  tag_index_.emplace(n, k);
  c.tags_.push_back({n, false});
  return k;
}

void ChartBuilder::Names::Consider(const std::string& n) {
  if (n.empty() || variable_index.count(n) || expr::IsReserved(n) || is_body_action(n)) return;
  if (options.catalog) {
    if (options.catalog->Find(n)) AddTag(n);
  } else if (!is_step(n) && IsTagName(n)) {
    AddTag(n);
  }
}

void ChartBuilder::Names::ConsiderText(const std::string& text) {
  for (const auto& u : expr::ScanNames(text)) {
    if (u.attribute.empty()) {
      Consider(u.name);
    } else if (!is_step(u.name) && !(u.attribute == "q" && is_action(u.name))) {
      // `LC1.sp` names a tag unless LC1 is a step (or `Fill.q` an action's flag); without a tag table, `X.x`, `X.t` and
      // `X.n` of an unknown X stay errors (a misspelt step), other dotted names are tags.
      if (options.catalog || !IsStepAttribute(u.attribute)) Consider(u.name + "." + u.attribute);
    }
  }
}

void ChartBuilder::Names::CollectTags() {
  for (const auto& na : d.named_actions) {
    if (!iec) break;
    if (Trim(na.body).empty())
      Consider(na.name);
    else
      ConsiderText(na.body);
  }
  for (const auto& sd : d.steps) {
    for (const auto& a : sd.actions) {
      if (a.qualifier == Qualifier::kN && !iec)
        Consider(Trim(a.text));
      else
        ConsiderText(a.text);
      if (iec) ConsiderText(a.duration);
    }
    if (!sd.tag.empty()) Consider(sd.tag);
    ConsiderText(sd.value);
    ConsiderText(sd.duration);
  }
  for (const auto& td : d.transitions) ConsiderText(td.condition);
}

void ChartBuilder::Names::LayOutSlots() {
  const std::size_t ns = bd_.ns;
  SlotLayout& L = c.layout_;
  L.tags_begin = 0;
  L.variables_begin = static_cast<std::uint32_t>(c.tags_.size());
  L.x_begin = L.variables_begin + static_cast<std::uint32_t>(d.variables.size());
  L.t_begin = L.x_begin + static_cast<std::uint32_t>(ns);
  L.n_begin = L.t_begin + static_cast<std::uint32_t>(ns);
  L.q_begin = L.n_begin + static_cast<std::uint32_t>(ns);
  // Named actions take the first q slots; inline bodies follow (L.size is set once they are known).
  L.size = L.q_begin + static_cast<std::uint32_t>(iec ? d.named_actions.size() : 0);
  write_reported_.assign(c.tags_.size(), false);
}

void ChartBuilder::Names::MarkWritten(std::uint32_t slot, int line, const std::string& id) {
  c.tags_[slot].written = true;
  if (!options.catalog || write_reported_[slot]) return;
  const TagCatalog::Entry* e = options.catalog->Find(c.tags_[slot].name);
  if (!e || !e->read_only) return;
  write_reported_[slot] = true;
  report.Error(line, id, "writes '" + e->name + "', which " +
                             (e->writer.empty() ? std::string("is read-only") : e->writer) +
                             "; a chart cannot write it");
}

std::optional<expr::Symbol> ChartBuilder::Names::ResolveName(std::string_view n) const {
  const SlotLayout& L = c.layout_;
  std::string key(n);
  if (auto it = variable_index.find(key); it != variable_index.end())
    return expr::Symbol{L.variables_begin + static_cast<std::uint32_t>(it->second), true};
  if (auto it = tag_index_.find(key); it != tag_index_.end())
    return expr::Symbol{L.tags_begin + it->second, true};
  return std::nullopt;
}

std::optional<expr::Symbol> ChartBuilder::Names::ResolveAttribute(std::string_view obj,
                                                                  std::string_view attr) const {
  const SlotLayout& L = c.layout_;
  Index s = c.FindStep(obj);
  if (s == kNone && attr == "q" && is_action(obj))
    return expr::Symbol{L.q_begin + static_cast<std::uint32_t>(action_index.at(std::string(obj))),
                        false};
  if (s == kNone) {
    auto it = tag_index_.find(std::string(obj) + "." + std::string(attr));
    if (it != tag_index_.end()) return expr::Symbol{L.tags_begin + it->second, true};
    return std::nullopt;
  }
  auto u = static_cast<std::uint32_t>(s);
  if (attr == "x") return expr::Symbol{L.x_begin + u, false};
  if (attr == "t") return expr::Symbol{L.t_begin + u, false};
  if (attr == "n") return expr::Symbol{L.n_begin + u, false};
  return std::nullopt;
}

void ChartBuilder::Names::ExplainNames(int line, const std::string& id, const std::string& what,
                                       const std::string& text) {
  for (const auto& u : expr::ScanNames(text)) {
    if (!u.attribute.empty()) {
      const std::string dotted = u.name + "." + u.attribute;
      if (!is_step(u.name) && tag_index_.count(dotted)) continue;
      if (!is_step(u.name) && is_action(u.name)) {
        if (u.attribute != "q")
          report.Error(line, id, what + ": action attribute '" + dotted +
                                     "' does not exist (use " + u.name + ".q, the action's flag)");
        continue;
      }
      if (!is_step(u.name) && options.catalog)
        report.Error(line, id, what + ": unknown tag '" + dotted + "' (not in the tag table" +
                                   (IsStepAttribute(u.attribute) ? ", and '" + u.name +
                                                                       "' is not a step)"
                                                                 : std::string(")")));
      else if (!is_step(u.name))
        report.Error(line, id, what + ": '" + dotted + "': '" + u.name + "' is not a step");
      else if (u.attribute != "x" && u.attribute != "t" && u.attribute != "n")
        report.Error(line, id, what + ": step attribute '" + u.name + "." + u.attribute +
                                   "' does not exist (use .x, .t or .n)");
      continue;
    }
    if (variable_index.count(u.name) || tag_index_.count(u.name)) continue;
    if (is_action(u.name) && !is_step(u.name))
      report.Error(line, id, what + ": '" + u.name + "' is an action; write " + u.name +
                                 ".q for its flag");
    else if (is_step(u.name))
      report.Error(line, id, what + ": '" + u.name + "' is a step; write " + u.name +
                                 ".x for its activity or " + u.name + ".t for its time");
    else if (options.catalog)
      report.Error(line, id, what + ": unknown tag '" + u.name + "' (not in the tag table)");
  }
}

template <class Compiler>
auto ChartBuilder::Names::Compile(int line, const std::string& id, const std::string& what,
                                  const std::string& text, Compiler&& compiler) {
  std::vector<expr::Diagnostic> diags;
  const int before = report.errors();
  ExplainNames(line, id, what, text);
  auto result = compiler(text, resolver_, &diags);
  if (!result) {
    const bool explained = report.errors() != before;
    for (auto& dg : diags)
      if (!explained || (dg.message.rfind("unknown name", 0) != 0 &&
                         dg.message.rfind("unknown attribute", 0) != 0))
        report.Error(line, id, what + ", column " + std::to_string(dg.column) + ": " + dg.message +
                                   "  in: " + text);
  }
  return result;
}

void ChartBuilder::Names::CompileValue(int line, const std::string& id, const std::string& what,
                                       const std::string& text, expr::Program* out) {
  if (auto p = Compile(line, id, what, text, expr::CompileValue)) *out = std::move(*p);
}

void ChartBuilder::Names::CompileIecBlock(Index si, std::size_t k, int line) {
  const SlotLayout& L = c.layout_;
  const StepDef& sd = d.steps[static_cast<std::size_t>(si)];
  const ActionDef& a = sd.actions[k];
  const char* qn = QualifierName(a.qualifier);
  const std::string where = std::string("step '") + sd.id + "': action " + qn;
  if (a.qualifier == Qualifier::kX || a.qualifier == Qualifier::kA) {
    report.Error(line, sd.id,
                 where + (a.qualifier == Qualifier::kX
                              ? " (JGrafchart's exit action) does not exist in an "
                                "actions=\"iec\" chart; use P0, the pulse on deactivation"
                              : " (JGrafchart's abort action) does not exist in an "
                                "actions=\"iec\" chart") +
                     "; the qualifiers are N, R, S, L, D, P, P1, P0, SD, DS and SL");
    return;
  }
  IecAssociation as;
  as.step = si;
  as.qualifier = a.qualifier;
  const bool timed = IsTimeQualifier(a.qualifier);
  bool ok = true;
  if (timed && Trim(a.duration).empty()) {
    report.Error(line, sd.id, where + " needs a duration (seconds): duration=\"...\"");
    ok = false;
  } else if (!timed && !a.duration.empty()) {
    report.Error(line, sd.id,
                 where + " takes no duration (only L, D, SD, DS and SL do)");
    ok = false;
  } else if (timed) {
    const int before = report.errors();
    CompileValue(line, sd.id, where + " duration", a.duration, &as.duration);
    ok = report.errors() == before;
  }
  if (!a.action.empty()) {
    auto it = action_index.find(a.action);
    if (!Trim(a.text).empty()) {
      report.Error(line, sd.id,
                   where + " names action '" + a.action +
                       "' and has a body too: write action=\"...\" or a body, not both");
      return;
    }
    if (it == action_index.end()) {
      report.Error(line, sd.id,
                   where + " names unknown action '" + a.action +
                       "' (declare it in <actions>: <action name=\"" + a.action + "\">)");
      return;
    }
    as.action = static_cast<std::int32_t>(it->second);
  } else {
    if (a.qualifier == Qualifier::kR) {
      report.Error(line, sd.id,
                   where + " resets a named action: name it with action=\"...\" (an inline "
                           "body has no name to reset)");
      return;
    }
    const std::string t = Trim(a.text);
    if (a.qualifier == Qualifier::kN && IsTagName(t) && !t.empty()) {
      report.Error(line, sd.id,
                   where + ": in an actions=\"iec\" chart an inline N action is a body of "
                           "statements, not a name; to drive the boolean '" + t +
                           "', declare <action name=\"" + t +
                           "\"/> in <actions> and write <action qualifier=\"N\" action=\"" + t +
                           "\"/>");
      return;
    }
    auto stmts = Compile(line, sd.id, where, a.text, expr::CompileStatements);
    if (!stmts) return;
    for (const auto& st : *stmts)
      if (st.target < L.variables_begin) MarkWritten(st.target, line, sd.id);
    IecAction ia;
    ia.step = si;
    ia.block = static_cast<std::int32_t>(k);
    ia.body = std::move(*stmts);
    as.action = static_cast<std::int32_t>(c.iec_actions_.size());
    c.iec_actions_.push_back(std::move(ia));
  }
  if (!ok) return;
  const auto ai = static_cast<std::int32_t>(c.associations_.size());
  c.iec_actions_[static_cast<std::size_t>(as.action)].associations.push_back(ai);
  c.steps_[static_cast<std::size_t>(si)].associations.push_back(ai);
  c.associations_.push_back(std::move(as));
}

void ChartBuilder::Names::CompileNamedActions() {
  if (!iec) return;
  const SlotLayout& L = c.layout_;
  for (std::size_t j = 0; j < d.named_actions.size(); ++j) {
    const auto& na = d.named_actions[j];
    const int line = na.where.line ? na.where.line : 1;
    IecAction ia;
    ia.named = static_cast<std::int32_t>(j);
    if (Trim(na.body).empty()) {
      ia.boolean = true;
      auto sym = IsTagName(na.name) ? resolver_.name(na.name) : std::nullopt;
      if (!sym) {
        report.Error(line, na.name,
                     "boolean action '" + na.name + "' (an action without a body) must be a "
                     "boolean chart variable or a tag" +
                         (options.catalog ? std::string(" of the tag table") : std::string()) +
                         "; there is none of that name");
      } else if (sym->slot >= L.variables_begin) {
        const auto& v = d.variables[sym->slot - L.variables_begin];
        if (v.type != ValueType::kBool)
          report.Error(line, na.name,
                       "boolean action '" + na.name + "': chart variable '" + v.name +
                           "' is " + ValueTypeName(v.type) +
                           "; a boolean action needs a bool variable (or give the action a body)");
        ia.target = sym->slot;
      } else {
        const TagCatalog::Entry* e = options.catalog ? options.catalog->Find(na.name) : nullptr;
        if (e && e->type != ValueType::kBool)
          report.Error(line, na.name,
                       "boolean action '" + na.name + "': tag '" + na.name + "' is " +
                           ValueTypeName(e->type) + "; a boolean action needs a bool tag");
        ia.target = sym->slot;
        MarkWritten(sym->slot, line, na.name);
      }
    } else if (auto stmts = Compile(line, na.name, "action " + na.name, na.body,
                                    expr::CompileStatements)) {
      for (const auto& st : *stmts)
        if (st.target < L.variables_begin) MarkWritten(st.target, line, na.name);
      ia.body = std::move(*stmts);
    }
    c.iec_actions_.push_back(std::move(ia));
  }
}

void ChartBuilder::Names::CompileSteps() {
  for (std::size_t i = 0; i < bd_.ns; ++i) {
    const StepDef& sd = d.steps[i];
    for (std::size_t k = 0; k < sd.actions.size(); ++k) {
      const int line = sd.actions[k].where.line ? sd.actions[k].where.line : sd.where.line;
      if (iec)
        CompileIecBlock(static_cast<Index>(i), k, line);
      else
        CompileAction(i, k);
    }
    CompileElement(i);
  }
}

void ChartBuilder::Names::CompileAction(std::size_t i, std::size_t k) {
  const SlotLayout& L = c.layout_;
  const StepDef& sd = d.steps[i];
  Step& s = c.steps_[i];
  const ActionDef& a = sd.actions[k];
  std::string what = std::string("action ") + QualifierName(a.qualifier);
  int line = a.where.line ? a.where.line : sd.where.line;
  if (IsIecOnlyQualifier(a.qualifier)) {
    report.Error(line, sd.id,
                 std::string("qualifier '") + QualifierName(a.qualifier) +
                     "' is an IEC 61131-3 qualifier, not part of chart format 1.0 (step '" +
                     sd.id +
                     "'): actions=\"iec\" on <chart> (format 1.1) enables P1, P0, R, L, D, "
                     "SD, DS and SL; without it the qualifiers are S, X, P, N and A");
    return;
  }
  if (!a.action.empty() || !a.duration.empty()) {
    report.Error(line, sd.id,
                 std::string("step '") + sd.id + "': action " + QualifierName(a.qualifier) +
                     " has " + (!a.action.empty() ? "an action" : "a duration") +
                     " attribute, which needs actions=\"iec\" on <chart> (IEC 61131-3 "
                     "action blocks)");
    return;
  }
  CompiledAction ca;
  ca.qualifier = a.qualifier;
  if (a.qualifier == Qualifier::kN) {
    const std::string n = Trim(a.text);
    auto sym = IsTagName(n) ? resolver_.name(n) : std::nullopt;
    if (!sym) {
      if (!IsTagName(n))
        report.Error(line, sd.id, "action N must name one boolean tag or variable, not '" +
                                      a.text + "'");
      else
        report.Error(line, sd.id, "action N: unknown tag or variable '" + n + "'");
      return;
    }
    s.n_targets.push_back(sym->slot);
    if (sym->slot < L.variables_begin) MarkWritten(sym->slot, line, sd.id);
    return;
  }
  auto stmts = Compile(line, sd.id, what, a.text, expr::CompileStatements);
  if (!stmts) return;
  for (const auto& st : *stmts)
    if (st.target < L.variables_begin) MarkWritten(st.target, line, sd.id);
  ca.statements = std::move(*stmts);
  switch (a.qualifier) {
    case Qualifier::kS: s.on_enter.push_back(std::move(ca)); break;
    case Qualifier::kX: s.on_exit.push_back(std::move(ca)); break;
    case Qualifier::kP: s.periodic.push_back(std::move(ca)); break;
    case Qualifier::kA: s.on_abort.push_back(std::move(ca)); break;
    case Qualifier::kN: break;
    case Qualifier::kP1: case Qualifier::kP0: case Qualifier::kR: case Qualifier::kL:
    case Qualifier::kD: case Qualifier::kSD: case Qualifier::kDS: case Qualifier::kSL:
      break;  // IEC qualifiers: the reader refuses them in gradeflow-semantics charts
  }
}

void ChartBuilder::Names::CompileElement(std::size_t i) {
  const SlotLayout& L = c.layout_;
  const StepDef& sd = d.steps[i];
  Step& s = c.steps_[i];
  const bool element = sd.kind == StepKind::kStepChange || sd.kind == StepKind::kRamp ||
                       sd.kind == StepKind::kFunctionTable;
  if (element) {
    const char* kind = StepKindName(sd.kind);
    if (sd.tag.empty()) {
      report.Error(sd.where.line, sd.id, std::string(kind) + " has no tag");
    } else {
      auto sym = IsTagName(sd.tag) ? resolver_.name(sd.tag) : std::nullopt;
      if (!sym || sym->slot >= L.variables_begin) {
        report.Error(sd.where.line, sd.id,
                     std::string(kind) + ": " +
                         (variable_index.count(sd.tag)
                              ? "'" + sd.tag + "' is a chart variable; a " + kind +
                                    " drives a tag"
                              : "unknown tag '" + sd.tag + "'" +
                                    (options.catalog ? " (not in the tag table)" : "")));
      } else {
        s.tag = sym->slot;
        MarkWritten(sym->slot, sd.where.line, sd.id);
      }
    }
  }
  if (sd.kind == StepKind::kStepChange || sd.kind == StepKind::kRamp) {
    const char* what = sd.kind == StepKind::kRamp ? "target" : "value";
    if (sd.value.empty())
      report.Error(sd.where.line, sd.id, std::string(StepKindName(sd.kind)) + " has no " + what);
    else
      CompileValue(sd.where.line, sd.id, what, sd.value, &s.value);
  }
  if (sd.kind == StepKind::kRamp) {
    if (sd.duration.empty())
      report.Error(sd.where.line, sd.id, "ramp has no duration");
    else
      CompileValue(sd.where.line, sd.id, "duration", sd.duration, &s.duration);
    if (s.duration.is_constant() && s.duration.Evaluate(nullptr) < 0)
      report.Error(sd.where.line, sd.id,
                   "ramp duration '" + sd.duration + "' is negative: a ramp lasts 0 s or more");
  }
  if (sd.kind == StepKind::kFunctionTable) {
    if (sd.table.empty()) report.Error(sd.where.line, sd.id, "function table has no points");
    for (std::size_t k = 0; k < sd.table.size(); ++k) {
      const auto& p = sd.table[k];
      if (!std::isfinite(p.t) || !std::isfinite(p.value) || p.t < 0)
        report.Error(sd.where.line, sd.id,
                     "function table point " + std::to_string(k + 1) +
                         ": t must be a finite number >= 0 and value finite");
      else if (k > 0 && p.t < sd.table[k - 1].t)
        report.Error(sd.where.line, sd.id,
                     "function table point " + std::to_string(k + 1) +
                         ": times must increase");
      else if (k > 0 && p.t == sd.table[k - 1].t)
        report.Error(sd.where.line, sd.id,
                     "function table points " + std::to_string(k) + " and " +
                         std::to_string(k + 1) + " have the same time t=" + ShortNumber(p.t) +
                         ": times must increase (write a jump as a short steep segment)");
    }
  } else if (!sd.table.empty()) {
    report.Error(sd.where.line, sd.id, "only a functiontable has points");
  }
}

void ChartBuilder::Names::CheckNamedActionUse() {
  if (!iec) return;
  SlotLayout& L = c.layout_;
  L.size = L.q_begin + static_cast<std::uint32_t>(c.iec_actions_.size());
  for (std::size_t j = 0; j < d.named_actions.size() && j < c.iec_actions_.size(); ++j) {
    const IecAction& ia = c.iec_actions_[j];
    const auto& na = d.named_actions[j];
    if (ia.associations.empty() && action_index.count(na.name) &&
        action_index.at(na.name) == j)
      report.Warning(na.where.line ? na.where.line : 1, na.name,
                     "action '" + na.name + "' is associated with no step");
    if (!ia.boolean) continue;
    for (std::int32_t ai : ia.associations) {
      const IecAssociation& as = c.associations_[static_cast<std::size_t>(ai)];
      if (as.qualifier != Qualifier::kP1 && as.qualifier != Qualifier::kP0) continue;
      const StepDef& sd = d.steps[static_cast<std::size_t>(as.step)];
      report.Warning(sd.where.line, sd.id,
                     std::string("step '") + sd.id + "': action " + QualifierName(as.qualifier) +
                         " of boolean action '" + na.name +
                         "' has no effect: a boolean action follows Q, and P1 and P0 run an "
                         "action's body without setting Q (use P for a one-scan pulse)");
    }
  }
}

void ChartBuilder::Names::CompileConditions() {
  for (std::size_t i = 0; i < bd_.nt; ++i) {
    const TransitionDef& td = d.transitions[i];
    Transition& t = c.transitions_[i];
    if (auto p = Compile(td.where.line, td.id, "condition", td.condition, expr::CompileCondition)) {
      t.condition = std::move(*p);
      t.condition_constant_true = t.condition.is_constant() && t.condition.Test(nullptr);
    }
  }
}

void ChartBuilder::CompileNames(Building& bd) {
  Names names(bd);
  names.CollectTags();
  names.LayOutSlots();
  names.CompileNamedActions();
  names.CompileSteps();
  names.CheckNamedActionUse();
  names.CompileConditions();
}

void ChartBuilder::NonExclusiveAlternatives(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  const std::size_t ns = bd.ns;
  // ---- Alternatives that cannot be exclusive -------------------------------------------------
  if (d.options.alternatives == AlternativePolicy::kFireAll) {
    for (std::size_t i = 0; i < ns; ++i) {
      const auto& out = c.steps_[i].out;
      for (std::size_t a = 0; a < out.size(); ++a)
        for (std::size_t b = a + 1; b < out.size(); ++b) {
          const auto& ta = d.transitions[static_cast<std::size_t>(out[a])];
          const auto& tb = d.transitions[static_cast<std::size_t>(out[b])];
          bool both_true = c.transitions_[static_cast<std::size_t>(out[a])].condition_constant_true &&
                           c.transitions_[static_cast<std::size_t>(out[b])].condition_constant_true;
          if (both_true || ta.condition == tb.condition)
            report.Warning(tb.where.line, tb.id,
                           "non-exclusive alternatives: '" + ta.id + "' and '" + tb.id +
                               "' leave step '" + d.steps[i].id +
                               "' on the same condition; under fire-all both fire");
        }
    }
  }
}

void ChartBuilder::UnsafeStructures(Building& bd) {
  [[maybe_unused]] Chart& c = bd.c;
  [[maybe_unused]] ChartDef& d = bd.d;
  [[maybe_unused]] Reporter& report = bd.report;
  const std::size_t ns = bd.ns, nt = bd.nt;
  const Options& options = bd.options;
  const std::vector<char>& reached = bd.reached;
  // ---- Unsafe and unreachable structures (bounded state-space exploration per level) -------
  if (report.errors() == 0) {
    // Levels: kNone (top) and each macro step.
    std::vector<Index> levels{kNone};
    for (std::size_t i = 0; i < ns; ++i)
      if (c.steps_[i].kind == StepKind::kMacro) levels.push_back(static_cast<Index>(i));
    for (Index level : levels) {
      std::vector<Index> start;
      if (level == kNone)
        start = c.initial_;
      else
        start = {c.steps_[static_cast<std::size_t>(level)].enter};
      std::sort(start.begin(), start.end());
      std::set<std::vector<Index>> seen{start};
      std::deque<std::vector<Index>> work{start};
      std::vector<char> enabled_ever(nt, 0);
      std::set<std::pair<Index, Index>> unsafe_reported;
      bool complete = true;
      while (!work.empty()) {
        if (seen.size() > options.max_markings) {
          complete = false;
          break;
        }
        std::vector<Index> m = std::move(work.front());
        work.pop_front();
        auto active = [&](Index s) { return std::binary_search(m.begin(), m.end(), s); };
        for (Index s : m) {
          const Step& st = c.steps_[static_cast<std::size_t>(s)];
          for (const auto* list : {&st.out, &st.exceptions})
            for (Index ti : *list) {
              const Transition& t = c.transitions_[static_cast<std::size_t>(ti)];
              if (t.from.empty() || t.from[0] != s) continue;
              if (!std::all_of(t.from.begin(), t.from.end(), active)) continue;
              enabled_ever[static_cast<std::size_t>(ti)] = 1;
              std::vector<Index> next;
              for (Index a : m)
                if (std::find(t.from.begin(), t.from.end(), a) == t.from.end()) next.push_back(a);
              for (Index to : t.to) {
                if (std::binary_search(next.begin(), next.end(), to)) {
                  if (unsafe_reported.insert({ti, to}).second)
                    report.Error(
                        d.transitions[static_cast<std::size_t>(ti)].where.line,
                        d.transitions[static_cast<std::size_t>(ti)].id,
                        "unsafe structure: firing this transition can activate step '" +
                            d.steps[static_cast<std::size_t>(to)].id +
                            "' while it is already active (parallel branches closed by an "
                            "alternative join, or a jump out of a parallel branch)");
                  continue;
                }
                next.insert(std::upper_bound(next.begin(), next.end(), to), to);
              }
              if (seen.insert(next).second) work.push_back(std::move(next));
            }
        }
      }
      if (!complete) {
        report.Warning(level == kNone ? 1 : d.steps[static_cast<std::size_t>(level)].where.line,
                       level == kNone ? "" : d.steps[static_cast<std::size_t>(level)].id,
                       "structure check stopped after " + std::to_string(options.max_markings) +
                           " reachable situations; unreachable joins not checked at this level");
        continue;
      }
      for (std::size_t ti = 0; ti < nt; ++ti) {
        const Transition& t = c.transitions_[ti];
        if (t.parent != level || enabled_ever[ti] || t.from.empty()) continue;
        bool from_reached = std::all_of(t.from.begin(), t.from.end(), [&](Index s) {
          return reached[static_cast<std::size_t>(s)] != 0;
        });
        if (!from_reached) continue;  // already reported as unreachable steps
        std::vector<std::string> names;
        for (Index s : t.from) names.push_back(d.steps[static_cast<std::size_t>(s)].id);
        report.Error(d.transitions[ti].where.line, d.transitions[ti].id,
                     "unreachable structure: the transition can never be enabled, its steps " +
                         Join(names, ", ") +
                         " are never active together (alternative branches closed by a "
                         "parallel join)");
      }
    }
  }
}

std::shared_ptr<const Chart> ChartBuilder::Build(const Options& options,
                                                  std::vector<Problem>* problems) {
  if (used_) throw std::logic_error("ChartBuilder::Build may be called only once");
  used_ = true;
  Reporter report(options.file, problems);
  std::shared_ptr<Chart> chart(new Chart());
  Chart& c = *chart;
  c.def_ = std::move(def_);
  ChartDef& d = c.def_;

  Building b{c, d, report, options, d.steps.size(), d.transitions.size()};
  CheckOptions(b);
  ClaimIds(b);
  IndexVariables(b);
  IndexNamedActions(b);
  StepHierarchy(b);
  MacroContents(b);
  TransitionStructure(b);
  FinalSteps(b);
  Reachability(b);
  CompileNames(b);
  NonExclusiveAlternatives(b);
  UnsafeStructures(b);
  if (report.errors() > 0) return nullptr;
  return chart;
}

}  // namespace gradeflow::charts

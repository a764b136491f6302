#include "charts/sequence.h"

#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "base/text.h"

namespace gradeflow::charts {
namespace {

/// Relative tolerance on times: segments are contiguous and end at the horizon to this.
constexpr double kTimeTol = 1e-9;

/// Shortest text that reads back as the same double (expression and value text).
std::string Exact(double v) {
  if (v == 0) v = 0;  // no "-0"
  return FormatExact(v);
}

/// A number for people: up to 5 significant digits, no trailing zeros.
std::string Short(double v) {
  if (std::abs(v) < 5e-6) v = 0;
  return FormatSignificant(v, 5);
}

std::string WithUnit(double v, const std::string& unit) {
  return unit.empty() ? Short(v) : Short(v) + " " + unit;
}

/// `tag - value`, written readably for negative values.
std::string Minus(const std::string& tag, double value) {
  if (value < 0) return tag + " + " + Exact(-value);
  return tag + " - " + Exact(value);
}

/// "LC1.mode" -> "LC1_mode": a tag name as part of an id.
std::string IdPart(const std::string& tag) {
  std::string s = tag;
  std::replace(s.begin(), s.end(), '.', '_');
  return s;
}

bool Near(double a, double b, double scale) {
  return std::abs(a - b) <= kTimeTol * std::max(1.0, std::abs(scale));
}

class Checker {
 public:
  explicit Checker(std::vector<Problem>* out) : out_(out) {}
  void Error(const std::string& element, const std::string& message) {
    Problem p;
    p.file = "sequence";
    p.element = element;
    p.message = message;
    out_->push_back(std::move(p));
  }

 private:
  std::vector<Problem>* out_;
};

std::string Where(const char* list, std::size_t i, const std::string& name) {
  std::string s = std::string(list) + "[" + std::to_string(i) + "]";
  if (!name.empty()) s += " (" + name + ")";
  return s;
}

}  // namespace

double ControlValueAt(const ControlTrack& c, double t) {
  if (c.segments.empty()) return std::numeric_limits<double>::quiet_NaN();
  const SequenceSegment* seg = &c.segments.front();
  for (const auto& s : c.segments)
    if (t >= s.start) seg = &s;
  if (t < seg->start) return seg->start_value;
  if (seg->order == 0) return seg->start_value;
  const double tau = std::min(t - seg->start, seg->duration);
  return seg->start_value + (seg->end_value - seg->start_value) * (tau / seg->duration);
}

std::vector<Problem> CheckSequence(const Sequence& s) {
  std::vector<Problem> problems;
  Checker ck(&problems);
  if (!IsIdentifier(s.from_grade)) ck.Error("from_grade", "the from-grade '" + s.from_grade + "' is not an identifier");
  if (!IsIdentifier(s.to_grade)) ck.Error("to_grade", "the to-grade '" + s.to_grade + "' is not an identifier");
  if (s.from_grade == s.to_grade && !s.from_grade.empty())
    ck.Error("to_grade", "from-grade and to-grade are the same ('" + s.from_grade + "')");
  if (!(std::isfinite(s.horizon) && s.horizon > 0))
    ck.Error("horizon", "the horizon must be a finite number > 0 s, not " + Exact(s.horizon));
  if (s.controls.empty() && s.references.empty())
    ck.Error("controls", "the sequence drives nothing: no controls and no reference tracks");

  std::set<std::string> names, driven;
  auto check_name = [&](const std::string& where, const std::string& name, const std::string& tag) {
    if (!IsIdentifier(name)) ck.Error(where, "name '" + name + "' is not an identifier");
    else if (!names.insert(name).second) ck.Error(where, "name '" + name + "' is used twice");
    if (!IsTagName(tag)) ck.Error(where, "tag '" + tag + "' is not a tag name");
    else if (!driven.insert(tag).second) ck.Error(where, "tag '" + tag + "' is driven twice");
  };
  for (std::size_t i = 0; i < s.controls.size(); ++i) {
    const auto& c = s.controls[i];
    const std::string where = Where("controls", i, c.name);
    check_name(where, c.name, c.tag);
    if (c.segments.empty()) ck.Error(where, "no segments");
    double t = 0;
    for (std::size_t k = 0; k < c.segments.size(); ++k) {
      const auto& g = c.segments[k];
      const std::string at = where + ": segment " + std::to_string(k + 1);
      if (g.order != 0 && g.order != 1)
        ck.Error(at, "order must be 0 (step) or 1 (ramp), not " + std::to_string(g.order));
      if (!std::isfinite(g.start) || !std::isfinite(g.duration) || !std::isfinite(g.start_value) ||
          !std::isfinite(g.end_value)) {
        ck.Error(at, "a start, duration or value is not finite");
        continue;
      }
      if (!(g.duration > 0)) ck.Error(at, "duration must be > 0 s, not " + Exact(g.duration));
      if (!Near(g.start, t, s.horizon))
        ck.Error(at, "starts at " + Exact(g.start) + " s, but the previous segment ends at " +
                         Exact(t) + " s (segments must be contiguous from 0)");
      t = g.start + g.duration;
    }
    if (!c.segments.empty() && std::isfinite(t) && t > s.horizon + kTimeTol * std::max(1.0, s.horizon))
      ck.Error(where, "the segments end at " + Exact(t) + " s, after the horizon " + Exact(s.horizon) + " s");
  }
  for (std::size_t i = 0; i < s.references.size(); ++i) {
    const auto& r = s.references[i];
    const std::string where = Where("references", i, r.name);
    check_name(where, r.name, r.tag);
    if (r.points.empty()) ck.Error(where, "no points");
    double t = 0;
    for (std::size_t k = 0; k < r.points.size(); ++k) {
      const auto& p = r.points[k];
      const std::string at = where + ": point " + std::to_string(k + 1);
      if (!std::isfinite(p.t) || !std::isfinite(p.value)) ck.Error(at, "t or value is not finite");
      else if (p.t < t) ck.Error(at, "t = " + Exact(p.t) + " s is before the previous point (" + Exact(t) + " s)");
      else if (k > 0 && p.t == t)
        ck.Error(at, "t = " + Exact(p.t) + " s is the time of the previous point (a function table's times increase)");
      else t = p.t;
    }
  }
  for (std::size_t i = 0; i < s.start_check.values.size(); ++i) {
    const auto& e = s.start_check.values[i];
    const std::string where = Where("start_check.values", i, e.tag);
    if (!IsTagName(e.tag)) ck.Error(where, "tag '" + e.tag + "' is not a tag name");
    if (!std::isfinite(e.value)) ck.Error(where, "the expected value is not finite");
    if (!(std::isfinite(e.tolerance) && e.tolerance > 0))
      ck.Error(where, "the tolerance must be a finite number > 0, not " + Exact(e.tolerance));
  }
  for (std::size_t i = 0; i < s.start_check.modes.size(); ++i) {
    const auto& m = s.start_check.modes[i];
    if (!IsTagName(m.loop)) ck.Error(Where("start_check.modes", i, m.loop), "loop '" + m.loop + "' is not a tag name");
  }
  if (!(std::isfinite(s.start_check.delay) && s.start_check.delay >= 0))
    ck.Error("start_check.delay", "the delay must be a finite number >= 0 s");
  for (std::size_t i = 0; i < s.hand_over.values.size(); ++i) {
    const auto& v = s.hand_over.values[i];
    if (!IsTagName(v.tag)) ck.Error(Where("hand_over.values", i, v.tag), "tag '" + v.tag + "' is not a tag name");
    if (!std::isfinite(v.value)) ck.Error(Where("hand_over.values", i, v.tag), "the value is not finite");
  }
  for (std::size_t i = 0; i < s.abort.hold.size(); ++i)
    if (!IsTagName(s.abort.hold[i])) ck.Error(Where("abort.hold", i, s.abort.hold[i]), "not a tag name");
  for (std::size_t i = 0; i < s.abort.set.size(); ++i) {
    const auto& v = s.abort.set[i];
    if (!IsTagName(v.tag)) ck.Error(Where("abort.set", i, v.tag), "tag '" + v.tag + "' is not a tag name");
    if (!std::isfinite(v.value)) ck.Error(Where("abort.set", i, v.tag), "the value is not finite");
  }
  return problems;
}

namespace {

/// Canonical text of metadata (what the XML reader produces), or nullopt if not well formed.
std::optional<std::string> CanonicalMetadata(const std::string& inner) {
  tinyxml2::XMLDocument doc;
  const std::string wrapped = "<metadata>" + inner + "</metadata>";
  if (doc.Parse(wrapped.c_str(), wrapped.size()) != tinyxml2::XML_SUCCESS) return std::nullopt;
  tinyxml2::XMLPrinter printer(nullptr, true);
  for (const tinyxml2::XMLNode* n = doc.RootElement()->FirstChild(); n; n = n->NextSibling())
    n->Accept(&printer);
  return std::string(printer.CStr());
}

std::string ModeTag(const ExpectedMode& m) { return m.loop + ".mode"; }
std::string ModeCondition(const ExpectedMode& m) {
  return m.automatic ? ModeTag(m) + " >= 0.5" : ModeTag(m) + " < 0.5";
}
std::string ValueCondition(const ExpectedValue& e) {
  return "abs(" + Minus(e.tag, e.value) + ") <= " + Exact(e.tolerance);
}

std::string Statements(const std::vector<TagValue>& values) {
  std::string s;
  for (const auto& v : values) s += (s.empty() ? "" : "; ") + v.tag + " = " + Exact(v.value);
  return s;
}

ActionDef Action(Qualifier q, std::string text) {
  ActionDef a;
  a.qualifier = q;
  a.text = std::move(text);
  return a;
}

StepDef MakeStep(std::string id, StepKind kind, std::string label, double x, double y,
                 std::string parent) {
  StepDef s;
  s.id = std::move(id);
  s.kind = kind;
  s.label = std::move(label);
  s.layout.x = x;
  s.layout.y = y;
  s.parent = std::move(parent);
  return s;
}

TransitionDef MakeTransition(std::string id, std::vector<std::string> from,
                             std::vector<std::string> to, std::string condition,
                             std::string label, double x, double y, std::string parent) {
  TransitionDef t;
  t.id = std::move(id);
  t.from = std::move(from);
  t.to = std::move(to);
  t.condition = std::move(condition);
  t.label = std::move(label);
  t.layout.x = x;
  t.layout.y = y;
  t.parent = std::move(parent);
  return t;
}

const TagValue* FindValue(const std::vector<TagValue>& values, const std::string& tag) {
  for (const auto& v : values)
    if (v.tag == tag) return &v;
  return nullptr;
}

}  // namespace

namespace {

// ---- SequenceToChartDef's parts, in document order ----

/// The names and the grid every part of a sequence's chart uses.
struct SequenceGrid {
  const Sequence& s;
  double col, row;
  std::string from_id, to_id, macro;
};

/// The chart's metadata: the provenance record, then the sequence's own metadata XML.
bool AddMetadata(const Sequence& s, ChartDef* def, std::vector<Problem>* problems) {
  Provenance prov = s.provenance;
  prov.from_grade = s.from_grade;
  prov.to_grade = s.to_grade;
  if (prov.generator.empty()) prov.generator = "gradeflow sequence";
  if (prov.plant.empty()) {
    prov.plant = s.plant;
    prov.plant_config = s.plant_config;
  }
  if (!prov.horizon) prov.horizon = s.horizon;
  const std::string md = ProvenanceXml(prov) + s.metadata_xml;
  auto canon = CanonicalMetadata(md);
  if (!canon) {
    Problem p;
    p.file = "sequence";
    p.element = "metadata_xml";
    p.message = "the metadata XML is not well formed";
    problems->push_back(std::move(p));
    return false;
  }
  def->metadata = *canon;
  return true;
}

/// The from-grade's step, the start check into the macro step, and one refusal per check,
/// each into its own final step whose label is the reason.
void AddStartCheck(const SequenceGrid& g, ChartDef* def) {
  const Sequence& s = g.s;
  StepDef grade_from = MakeStep(g.from_id, StepKind::kStep, "Grade " + s.from_grade + " in production", 0, 0, "");
  grade_from.initial = true;
  def->steps.push_back(grade_from);

  std::vector<std::string> conds, what;
  const std::string delay = s.start_check.delay > 0 ? g.from_id + ".t >= " + Exact(s.start_check.delay) : "";
  if (!delay.empty()) conds.push_back(delay);
  for (const auto& e : s.start_check.values) {
    conds.push_back(ValueCondition(e));
    what.push_back(e.tag + " = " + WithUnit(e.value, e.unit) + " ± " + WithUnit(e.tolerance, e.unit));
  }
  for (const auto& m : s.start_check.modes) {
    conds.push_back(ModeCondition(m));
    what.push_back(m.loop + (m.automatic ? " in auto" : " in manual"));
  }
  std::string check;
  for (const auto& c : conds) check += (check.empty() ? "" : " and ") + c;
  std::string start_label = "start the change " + s.from_grade + " to " + s.to_grade;
  if (!what.empty()) {
    start_label += ": plant at grade " + s.from_grade + " (";
    for (std::size_t i = 0; i < what.size(); ++i) start_label += (i ? ", " : "") + what[i];
    start_label += ")";
  }
  TransitionDef start = MakeTransition("Start", {g.from_id}, {g.macro}, check.empty() ? "true" : check,
                                       start_label, 0, g.row / 2, "");
  start.priority = 0;
  def->transitions.push_back(start);

  std::int64_t prio = 1;
  auto refuse = [&](const std::string& part, const std::string& failing, const std::string& reason) {
    const double x = g.col * static_cast<double>(prio);
    const std::string cond = (delay.empty() ? "" : delay + " and ") + "not (" + failing + ")";
    TransitionDef t = MakeTransition("Refuse_" + part, {g.from_id}, {"Refused_" + part}, cond,
                                     "refuse the start: " + reason, x, g.row / 2, "");
    t.priority = prio++;
    t.confirm = false;
    def->transitions.push_back(t);
    StepDef refused = MakeStep("Refused_" + part, StepKind::kStep, "start refused: " + reason, x, g.row, "");
    refused.final = true;  // the sequence ends here: the change was not started
    def->steps.push_back(refused);
  };
  for (const auto& e : s.start_check.values)
    refuse(IdPart(e.tag), ValueCondition(e),
           e.tag + " is not within " + WithUnit(e.tolerance, e.unit) + " of grade " + s.from_grade + "'s " +
               WithUnit(e.value, e.unit));
  for (const auto& m : s.start_check.modes)
    refuse(IdPart(ModeTag(m)), ModeCondition(m),
           "loop " + m.loop + " is not in " + (m.automatic ? "automatic" : "manual") + " mode");
}

/// The parallel branches inside the macro step, as they are made (their steps and transitions
/// go into the chart after the split).
struct Branches {
  std::vector<std::string> firsts, lasts;  ///< each branch's first and last step
  std::vector<StepDef> steps;
  std::vector<TransitionDef> transitions;
  std::size_t max_rows{0};
};

/// A control's branch: a step change or a ramp per segment, then its end step.
void AddControlBranch(const SequenceGrid& g, const ControlTrack& c, double x, Branches* b) {
  const Sequence& s = g.s;
  const double row = g.row;
  const std::string what_c = c.label.empty() ? c.name : c.label;
  double prev_end = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < c.segments.size(); ++k) {
    const auto& sg = c.segments[k];
    const std::string id = c.name + "_" + std::to_string(k + 1);
    const double y = row * static_cast<double>(k + 1);
    const bool jump = k == 0 || sg.start_value != prev_end;
    StepDef st;
    if (sg.order == 0) {
      st = MakeStep(id, StepKind::kStepChange,
                    "step " + c.name + " to " + WithUnit(sg.start_value, c.unit) + " for " + Short(sg.duration) + " s",
                    x, y, g.macro);
      st.value = Exact(sg.start_value);
      prev_end = sg.start_value;
    } else {
      // A ramp from the tag's present value; a jump to its start value (u(0) free, or a
      // discontinuous piecewise-linear control) is the S action, which runs before the ramp
      // records its start.
      std::string label = jump ? c.name + " to " + WithUnit(sg.start_value, c.unit) + ", then ramp to "
                               : "ramp " + c.name + " to ";
      label += WithUnit(sg.end_value, c.unit) + " in " + Short(sg.duration) + " s";
      st = MakeStep(id, StepKind::kRamp, label, x, y, g.macro);
      st.value = Exact(sg.end_value);
      st.duration = Exact(sg.duration);
      if (jump) st.actions.push_back(Action(Qualifier::kS, c.tag + " = " + Exact(sg.start_value)));
      prev_end = sg.end_value;
    }
    st.tag = c.tag;
    if (k == 0) b->firsts.push_back(id);
    b->steps.push_back(st);
    const bool last = k + 1 == c.segments.size();
    const std::string next = last ? c.name + "_end" : c.name + "_" + std::to_string(k + 2);
    TransitionDef t = MakeTransition(id + "_done", {id}, {next}, id + ".t >= " + Exact(sg.duration),
                                     "after " + Short(sg.duration) + " s (t = " + Short(sg.start + sg.duration) + " s)",
                                     x, y + row / 2, g.macro);
    t.confirm = false;
    b->transitions.push_back(t);
  }
  // End of the branch: the new grade's value when the hand-over has one (so that nothing waits
  // on the join with the end-of-trajectory value), else hold.
  const double y = row * static_cast<double>(c.segments.size() + 1);
  const TagValue* hv = FindValue(s.hand_over.values, c.tag);
  StepDef end;
  if (hv) {
    end = MakeStep(c.name + "_end", StepKind::kStepChange,
                   what_c + " at grade " + s.to_grade + "'s " + WithUnit(hv->value, c.unit), x, y, g.macro);
    end.tag = c.tag;
    end.value = Exact(hv->value);
  } else {
    end = MakeStep(c.name + "_end", StepKind::kStep, what_c + " done", x, y, g.macro);
  }
  b->steps.push_back(end);
  b->lasts.push_back(end.id);
  b->max_rows = std::max(b->max_rows, c.segments.size() + 1);
}

/// A reference track's branch: its function table, then its end step.
void AddReferenceBranch(const SequenceGrid& g, const ReferenceTrack& r, double x, Branches* b) {
  const double row = g.row;
  const std::string id = "SP_" + r.name;
  const double tf = std::max(r.points.back().t, g.s.horizon);
  StepDef st = MakeStep(id, StepKind::kFunctionTable,
                        (r.label.empty() ? r.tag : r.label) + " from " + WithUnit(r.points.front().value, r.unit) +
                            " to " + WithUnit(r.points.back().value, r.unit) + " (" +
                            std::to_string(r.points.size()) + " points)",
                        x, row, g.macro);
  st.tag = r.tag;
  st.table = r.points;
  b->steps.push_back(st);
  b->firsts.push_back(id);
  TransitionDef t = MakeTransition(id + "_done", {id}, {id + "_end"}, id + ".t >= " + Exact(tf),
                                   "after " + Short(tf) + " s", x, row * 1.5, g.macro);
  t.confirm = false;
  b->transitions.push_back(t);
  b->steps.push_back(MakeStep(id + "_end", StepKind::kStep, r.tag + " at " + WithUnit(r.points.back().value, r.unit),
                              x, row * 2, g.macro));
  b->lasts.push_back(id + "_end");
  b->max_rows = std::max<std::size_t>(b->max_rows, 2);
}

/// The macro step of the change (with the abort's A action): one parallel branch per control
/// and per reference track, between its enter and exit steps.
void AddChange(const SequenceGrid& g, ChartDef* def) {
  const Sequence& s = g.s;
  const double row = g.row;
  StepDef change = MakeStep(g.macro, StepKind::kMacro,
                            "change " + s.from_grade + " to " + s.to_grade + " (" + Short(s.horizon) + " s)", 0, row, "");
  {
    std::string abort_text;
    for (const auto& tag : s.abort.hold) abort_text += (abort_text.empty() ? "" : "; ") + tag + " = " + tag;
    const std::string set = Statements(s.abort.set);
    if (!set.empty()) abort_text += (abort_text.empty() ? "" : "; ") + set;
    if (!abort_text.empty()) change.actions.push_back(Action(Qualifier::kA, abort_text));
  }
  def->steps.push_back(change);

  const std::size_t branches = s.controls.size() + s.references.size();
  auto column_x = [&](std::size_t i) {
    return (static_cast<double>(i) - static_cast<double>(branches - 1) / 2.0) * g.col;
  };
  StepDef enter = MakeStep(g.macro + "_enter", StepKind::kStep, "begin the change", 0, 0, g.macro);
  enter.enter = true;
  def->steps.push_back(enter);

  Branches b;
  for (std::size_t i = 0; i < s.controls.size(); ++i) AddControlBranch(g, s.controls[i], column_x(i), &b);
  for (std::size_t j = 0; j < s.references.size(); ++j)
    AddReferenceBranch(g, s.references[j], column_x(s.controls.size() + j), &b);
  TransitionDef split = MakeTransition(g.macro + "_split", {g.macro + "_enter"}, b.firsts, "true",
                                       "start every control and setpoint track", 0, row / 2, g.macro);
  split.confirm = false;
  def->transitions.push_back(split);
  for (auto& st : b.steps) def->steps.push_back(std::move(st));
  for (auto& t : b.transitions) def->transitions.push_back(std::move(t));
  const double join_y = row * static_cast<double>(b.max_rows) + row / 2;
  TransitionDef join = MakeTransition(g.macro + "_join", b.lasts, {g.macro + "_exit"}, "true",
                                      "every track is done", 0, join_y, g.macro);
  join.confirm = false;
  def->transitions.push_back(join);
  StepDef exit = MakeStep(g.macro + "_exit", StepKind::kStep, "trajectory done (t = " + Short(s.horizon) + " s)", 0,
                          join_y + row / 2, g.macro);
  exit.exit = true;
  def->steps.push_back(exit);
}

/// The hand-over to the new grade's final step, and the abort into its own.
void AddHandOverAndAbort(const SequenceGrid& g, ChartDef* def) {
  const Sequence& s = g.s;
  const double row = g.row;
  TransitionDef hand = MakeTransition(
      "Hand_over", {g.macro}, {g.to_id}, s.hand_over.condition.empty() ? "true" : s.hand_over.condition,
      "hand over to grade " + s.to_grade + (s.hand_over.condition.empty() ? "" : " when " + s.hand_over.condition), 0,
      row * 1.5, "");
  def->transitions.push_back(hand);
  StepDef grade_to = MakeStep(g.to_id, StepKind::kStep, "Grade " + s.to_grade + " in production", 0, row * 2, "");
  grade_to.final = true;  // the sequence ends at the new grade
  if (!s.hand_over.values.empty()) grade_to.actions.push_back(Action(Qualifier::kS, Statements(s.hand_over.values)));
  def->steps.push_back(grade_to);
  if (s.abort.condition.empty()) return;
  TransitionDef ab = MakeTransition("Abort", {g.macro}, {"Aborted"}, s.abort.condition,
                                    "abort the change when " + s.abort.condition, -g.col, row * 1.5, "");
  ab.exception = true;
  ab.confirm = false;
  def->transitions.push_back(ab);
  StepDef aborted = MakeStep("Aborted", StepKind::kStep,
                             "change aborted: present values held, loops in stationary control", -g.col, row * 2, "");
  aborted.final = true;
  def->steps.push_back(aborted);
}

}  // namespace

std::optional<ChartDef> SequenceToChartDef(const Sequence& s, const SequenceChartOptions& L,
                                           std::vector<Problem>* problems) {
  auto found = CheckSequence(s);
  if (!found.empty()) {
    problems->insert(problems->end(), found.begin(), found.end());
    return std::nullopt;
  }
  ChartDef def;
  def.version = "1.2";  // final steps (chart format 1.2)
  def.name = !s.name.empty() ? s.name
                             : (s.plant.empty() ? std::string() : s.plant + ": ") + "grade " + s.from_grade +
                                   " to grade " + s.to_grade;
  def.options.alternatives = AlternativePolicy::kPriority;  // the start check, then refusals
  if (!AddMetadata(s, &def, problems)) return std::nullopt;
  const SequenceGrid g{s, L.column, L.row, "Grade_" + s.from_grade, "Grade_" + s.to_grade, "Change"};
  // Document order: depth first (a macro step, then its inside).
  AddStartCheck(g, &def);
  AddChange(g, &def);
  AddHandOverAndAbort(g, &def);
  return def;
}

std::shared_ptr<const Chart> BuildSequenceChart(const Sequence& sequence,
                                                const ChartBuilder::Options& options,
                                                std::vector<Problem>* problems,
                                                const SequenceChartOptions& layout) {
  auto def = SequenceToChartDef(sequence, layout, problems);
  if (!def) return nullptr;
  ChartBuilder b(std::move(*def));
  return b.Build(options, problems);
}

}  // namespace gradeflow::charts

// PLCopen TC6 XML import and export of SFC POUs (charts/plcopen.h, docs/interop.md).

#include "charts/plcopen.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <map>
#include <memory>
#include <set>

#include "charts/st.h"

namespace gradeflow::charts::plcopen {
namespace {

using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

// ---- small XML helpers ---------------------------------------------------------------------

std::string_view LocalName(const XMLElement* e) {
  std::string_view n = e->Name();
  auto c = n.find(':');
  return c == std::string_view::npos ? n : n.substr(c + 1);
}

const XMLElement* Child(const XMLElement* e, std::string_view local) {
  if (!e) return nullptr;
  for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
    if (LocalName(c) == local) return c;
  return nullptr;
}

std::vector<const XMLElement*> Children(const XMLElement* e, std::string_view local) {
  std::vector<const XMLElement*> r;
  if (!e) return r;
  for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
    if (local.empty() || LocalName(c) == local) r.push_back(c);
  return r;
}

std::string Attr(const XMLElement* e, const char* name) {
  const char* v = e ? e->Attribute(name) : nullptr;
  return v ? v : "";
}
bool HasAttr(const XMLElement* e, const char* name) { return e && e->Attribute(name); }

/// All text below an element (ST bodies: text or CDATA, possibly inside xhtml:p).
void CollectText(const XMLNode* n, std::string* out) {
  for (const XMLNode* c = n->FirstChild(); c; c = c->NextSibling()) {
    if (const auto* t = c->ToText()) {
      *out += t->Value();
    } else if (c->ToElement()) {
      CollectText(c, out);
    }
  }
}
std::string TextOf(const XMLElement* e) {
  std::string s;
  if (e) CollectText(e, &s);
  return s;
}

std::optional<double> Number(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  if (s.empty()) return std::nullopt;
  const char* b = s.data();
  if (*b == '+') ++b;
  double v = 0;
  auto r = std::from_chars(b, s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

bool IsIdentifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::string Lower(std::string_view s) {
  std::string r(s);
  for (auto& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

/// The gradeflow element of an element's addData (data name = kTc6DataNamespace).
const XMLElement* GfData(const XMLElement* e, std::string_view local) {
  const XMLElement* add = Child(e, "addData");
  for (const XMLElement* d : Children(add, "data")) {
    if (Attr(d, "name") != kTc6DataNamespace) continue;
    for (const XMLElement* c = d->FirstChildElement(); c; c = c->NextSiblingElement())
      if (LocalName(c) == local) return c;
  }
  return nullptr;
}

std::optional<Qualifier> ParseTc6Qualifier(std::string_view q) {
  static const std::pair<const char*, Qualifier> kMap[] = {
      {"N", Qualifier::kN},   {"S", Qualifier::kS},   {"P", Qualifier::kP},
      {"P1", Qualifier::kP1}, {"P0", Qualifier::kP0}, {"R", Qualifier::kR},
      {"L", Qualifier::kL},   {"D", Qualifier::kD},   {"SD", Qualifier::kSD},
      {"DS", Qualifier::kDS}, {"SL", Qualifier::kSL}};
  for (const auto& [n, v] : kMap)
    if (q == n) return v;
  return std::nullopt;
}

std::optional<Qualifier> ParseGfQualifier(std::string_view q) {
  if (q == "X") return Qualifier::kX;
  if (q == "A") return Qualifier::kA;
  return ParseTc6Qualifier(q);
}

bool Timed(Qualifier q) {
  return q == Qualifier::kL || q == Qualifier::kD || q == Qualifier::kSD || q == Qualifier::kDS ||
         q == Qualifier::kSL;
}

// ---- import --------------------------------------------------------------------------------

struct Conn {
  std::int64_t ref{0};
  std::string formal;
  bool has_point{false};
  double px{0}, py{0};  ///< last point of the polyline (the producer's end)
};

struct OutPoint {
  std::string formal;
  bool has_pos{false};
  double x{0}, y{0};  ///< absolute
};

struct Elem {
  const XMLElement* e{nullptr};
  std::string kind;
  std::int64_t id{0};
  double x{0}, y{0};
  std::vector<Conn> ins;
  double in_x{0};  ///< absolute x of the (first) connectionPointIn
  std::vector<OutPoint> outs;
  std::string gid;  ///< gradeflow id (steps, macro steps, transitions)
};

const char* const kSfcKinds[] = {"step", "macroStep", "jumpStep", "transition",
                                 "selectionDivergence", "selectionConvergence",
                                 "simultaneousDivergence", "simultaneousConvergence",
                                 "actionBlock"};

class Importer {
 public:
  Importer(const ImportOptions& o, std::vector<Problem>* p) : opt_(o), problems_(p) {}

  bool errors() const { return errors_; }

  void Error(int line, const std::string& element, std::string msg) {
    problems_->push_back({Problem::Severity::kError, opt_.file, line, element, std::move(msg)});
    errors_ = true;
  }
  void Warn(int line, const std::string& element, std::string msg) {
    problems_->push_back({Problem::Severity::kWarning, opt_.file, line, element, std::move(msg)});
  }
  /// What cannot be translated: an error, or with --partial a warning.
  void Untranslatable(int line, const std::string& element, const std::string& msg,
                      const char* partial_effect) {
    if (opt_.partial)
      Warn(line, element, msg + " (" + partial_effect + ")");
    else
      Error(line, element, msg + " (use --partial to import the rest)");
  }

  static std::string ElemName(const XMLElement* e) {
    if (HasAttr(e, "localId")) return "localId " + Attr(e, "localId");
    if (HasAttr(e, "name")) return Attr(e, "name");
    return std::string(LocalName(e));
  }

  std::optional<ChartDef> Pou(const XMLElement* pou, const XMLElement* sfc) {
    def_ = ChartDef{};
    names_ = st::Names{};
    named_transitions_.clear();
    pou_actions_.clear();
    ids_.clear();
    groups_.clear();
    gf_steps_.clear();
    pou_name_ = Attr(pou, "name");
    gf_chart_ = GfData(pou, "chart");
    def_.name = gf_chart_ && HasAttr(gf_chart_, "name") ? Attr(gf_chart_, "name") : pou_name_;
    def_.options.actions = ActionSemantics::kIec;
    def_.version = "1.1";  // actions="iec" is a chart format 1.1 feature
    Variables(pou);
    CollectSteps(sfc);
    NamedBodies(pou);
    any_priority_ = false;
    Body(sfc, "");
    // Left-to-right order of the branches of each selection divergence (plain TC6 only).
    if (!gf_chart_) {
      for (auto& [key, members] : groups_) {
        std::vector<std::size_t> slots;
        for (const auto& m : members) slots.push_back(m.second);
        std::sort(slots.begin(), slots.end());
        auto sorted = members;
        std::stable_sort(sorted.begin(), sorted.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        std::vector<TransitionDef> moved;
        for (const auto& m : sorted) moved.push_back(def_.transitions[m.second]);
        for (std::size_t k = 0; k < slots.size(); ++k) def_.transitions[slots[k]] = moved[k];
      }
      def_.options.alternatives =
          any_priority_ ? AlternativePolicy::kPriority : AlternativePolicy::kLeftToRight;
    }
    NamedActions();
    if (gf_chart_) ChartData();
    return def_;
  }

 private:
  // -- variables --
  void Variables(const XMLElement* pou) {
    const XMLElement* iface = Child(pou, "interface");
    for (const XMLElement* list : Children(iface, "")) {
      const std::string_view kind = LocalName(list);
      const bool chart_var = kind == "localVars" || kind == "tempVars" || kind == "outputVars";
      const bool tag_list = kind == "inputVars" || kind == "inOutVars" ||
                            kind == "externalVars" || kind == "globalVars";
      if (!chart_var && !tag_list) continue;
      for (const XMLElement* v : Children(list, "variable")) {
        // Inputs of the POU and variables located at a PLC input (%I...) are the process's:
        // tags. The rest belong to the chart instance.
        const std::string address = Attr(v, "address");
        const bool tag = tag_list || address.rfind("%I", 0) == 0;
        const std::string st_name = Attr(v, "name");
        const int line = v->GetLineNum();
        if (!IsIdentifier(st_name)) {
          Error(line, st_name, "variable name '" + st_name + "' is not an identifier");
          continue;
        }
        const std::string name = st::GradeflowName(st_name);
        if (name != st_name)
          Warn(line, st_name, "variable '" + st_name + "' is a gradeflow reserved word; imported as '" + name + "'");
        if (const XMLElement* gf = GfData(v, "helper"); gf) continue;  // exported ST helper
        const XMLElement* type = Child(v, "type");
        const XMLElement* t = type ? type->FirstChildElement() : nullptr;
        const std::string tn = t ? std::string(LocalName(t)) : "";
        std::optional<ValueType> vt;
        st::Type stt = st::Type::kUnknown;
        static const char* kInts[] = {"SINT", "INT", "DINT", "LINT", "USINT", "UINT", "UDINT",
                                      "ULINT", "BYTE", "WORD", "DWORD", "LWORD"};
        for (const char* i : kInts)
          if (tn == i) vt = ValueType::kInt, stt = st::Type::kInt;
        if (tn == "REAL" || tn == "LREAL") vt = ValueType::kReal, stt = st::Type::kReal;
        if (tn == "BOOL") vt = ValueType::kBool, stt = st::Type::kBool;
        if (tn == "TIME" || tn == "LTIME") vt = ValueType::kReal, stt = st::Type::kTime;
        names_.AddVariable(st_name, name, stt);
        if (!vt && tag && tn == "derived") {  // a structure outside the chart: dotted tags
          names_.AddTagGroup(st_name, name);
          continue;
        }
        if (!vt) {
          std::string what = tn;
          if (tn == "derived") what = "derived type " + Attr(t, "name");
          Untranslatable(line, st_name,
                         "variable '" + st_name + "' has type " + (what.empty() ? "?" : what) +
                             ", which has no gradeflow equivalent (real, int, bool)",
                         "the variable is left out");
          continue;
        }
        double initial = 0;
        if (const XMLElement* iv = Child(v, "initialValue")) {
          const XMLElement* sv = Child(iv, "simpleValue");
          auto val = sv ? st::ParseSimpleValue(Attr(sv, "value")) : std::nullopt;
          if (!val) {
            Untranslatable(line, st_name, "initial value of '" + st_name + "' cannot be read",
                           "0 is used");
          } else {
            initial = *val;
          }
        }
        if (tag) {
          if (initial != 0)
            Warn(line, st_name, "'" + st_name + "' is imported as a tag (" +
                                    (tag_list ? std::string(kind) : "located at " + address) +
                                    "); its initial value is not kept");
          continue;
        }
        if (stt == st::Type::kTime)
          Warn(line, st_name, "TIME variable '" + st_name + "' is imported as a real (seconds)");
        def_.variables.push_back({name, *vt, initial, {line}});
      }
    }
  }

  // -- names of steps (all levels), for S.X / S.T and jump targets --
  void CollectSteps(const XMLElement* sfc) {
    for (const XMLElement* c = sfc->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string_view k = LocalName(c);
      if (k == "step" || k == "macroStep") {
        const std::string n = Attr(c, "name");
        if (!n.empty()) names_.AddStep(n, st::GradeflowName(n));
      }
      if (k == "macroStep")
        if (const XMLElement* b = Child(Child(c, "body"), "SFC")) CollectSteps(b);
    }
  }

  // -- POU actions and transitions --
  struct NamedBody {
    const XMLElement* e{nullptr};
    std::string name;
  };
  void NamedBodies(const XMLElement* pou) {
    for (const XMLElement* a : Children(Child(pou, "actions"), "action")) {
      pou_actions_.push_back({a, Attr(a, "name")});
      names_.AddAction(Attr(a, "name"), st::GradeflowName(Attr(a, "name")));
      ids_.insert(st::GradeflowName(Attr(a, "name")));  // one id space with steps, transitions
    }
    for (const XMLElement* t : Children(Child(pou, "transitions"), "transition"))
      named_transitions_[Lower(Attr(t, "name"))] = {t, Attr(t, "name")};
  }

  std::string ActionName(const std::string& st_name) {
    for (const auto& a : pou_actions_)
      if (Lower(a.name) == Lower(st_name)) return st::GradeflowName(a.name);
    if (const st::NameInfo* v = names_.FindVariable(st_name)) return v->name;
    return st::GradeflowName(st_name);
  }

  void NamedActions() {
    std::vector<std::string> referenced;  // in order of first reference
    std::map<std::string, int> first_line;
    for (const auto& s : def_.steps)
      for (const auto& a : s.actions)
        if (!a.action.empty() &&
            std::find(referenced.begin(), referenced.end(), a.action) == referenced.end()) {
          referenced.push_back(a.action);
          first_line[a.action] = a.where.line;
        }
    std::vector<NamedActionDef> out;
    for (const auto& a : pou_actions_) {
      NamedActionDef n;
      n.name = st::GradeflowName(a.name);
      n.where.line = a.e->GetLineNum();
      const std::string elem = "action " + a.name;
      if (const XMLElement* gf = GfData(a.e, "body")) {
        n.body = TextOf(gf);
      } else {
        const XMLElement* body = Child(a.e, "body");
        const XMLElement* lang = body ? body->FirstChildElement() : nullptr;
        if (lang && LocalName(lang) == "ST") {
          st::Error err;
          auto s = st::TranslateStatements(TextOf(lang), names_, &err);
          if (s) {
            n.body = *s;
          } else {
            Untranslatable(lang->GetLineNum() + err.line - 1, elem,
                           "body of action '" + a.name + "': " + err.ToString(),
                           "the action has no body: its name is a boolean flag");
          }
        } else {
          Untranslatable(n.where.line, elem,
                         "body of action '" + a.name + "' is in " +
                             (lang ? std::string(LocalName(lang)) : std::string("no language")) +
                             "; only ST bodies are translated",
                         "the action has no body: its name is a boolean flag");
        }
      }
      out.push_back(std::move(n));
    }
    for (const auto& r : referenced) {
      bool found = false;
      for (const auto& n : out) found |= n.name == r;
      if (found) continue;
      NamedActionDef n;
      n.name = r;  // a boolean variable (or tag)
      bool declared = false;
      for (const auto& v : def_.variables) declared |= v.name == r;
      if (!declared && !names_.FindVariable(r))
        Warn(first_line[r], r, "action '" + r + "' is neither an action of the POU nor a declared variable; it becomes a boolean tag");
      out.push_back(std::move(n));
    }
    def_.named_actions = std::move(out);
  }

  void ChartData() {
    const XMLElement* g = gf_chart_;
    if (HasAttr(g, "version")) def_.version = Attr(g, "version");
    auto& o = def_.options;
    const std::string alt = Attr(g, "alternatives");
    if (alt == "fire-all") o.alternatives = AlternativePolicy::kFireAll;
    if (alt == "left-to-right") o.alternatives = AlternativePolicy::kLeftToRight;
    if (alt == "priority") o.alternatives = AlternativePolicy::kPriority;
    const std::string ev = Attr(g, "evolution");
    if (ev == "one-hop") o.evolution = EvolutionPolicy::kOneHop;
    if (ev == "until-stable") o.evolution = EvolutionPolicy::kUntilStable;
    o.max_iterations = g->IntAttribute("max-iterations", o.max_iterations);
    o.scan_multiple = g->IntAttribute("scan-multiple", o.scan_multiple);
    const std::string ac = Attr(g, "actions");
    o.actions = ac == "grafchart" ? ActionSemantics::kGrafchart : ActionSemantics::kIec;
    if (const XMLElement* m = Child(g, "metadata")) def_.metadata = TextOf(m);
    for (const XMLElement* ns : Children(g, "namespace"))
      def_.namespaces.push_back({Attr(ns, "prefix"), Attr(ns, "uri")});
    // Document order of steps, transitions and named actions as in the chart.
    auto reorder = [&](auto* vec, const char* child, auto key) {
      std::vector<std::string> order;
      for (const XMLElement* e : Children(g, child)) order.push_back(Attr(e, "id"));
      if (order.size() != vec->size()) return;
      auto copy = *vec;
      std::vector<bool> used(copy.size(), false);
      for (std::size_t k = 0; k < order.size(); ++k) {
        bool found = false;
        for (std::size_t j = 0; j < copy.size() && !found; ++j)
          if (!used[j] && key(copy[j]) == order[k]) {
            (*vec)[k] = copy[j];
            used[j] = found = true;
          }
        if (!found) {
          *vec = copy;
          return;
        }
      }
    };
    reorder(&def_.steps, "step-order", [](const StepDef& s) { return s.id; });
    reorder(&def_.transitions, "transition-order", [](const TransitionDef& t) { return t.id; });
    reorder(&def_.named_actions, "action-order", [](const NamedActionDef& a) { return a.name; });
  }

  std::string UniqueId(std::string id) {
    while (ids_.count(id)) id += "_";
    ids_.insert(id);
    return id;
  }

  // -- one SFC body (the POU's or a macro step's) --
  void Body(const XMLElement* sfc, const std::string& parent) {
    std::map<std::int64_t, Elem> elems;
    std::vector<std::int64_t> order;
    std::map<std::int64_t, std::vector<std::int64_t>> consumers;
    std::map<std::int64_t, std::size_t> step_index;  // localId -> index in def_.steps
    for (const XMLElement* c = sfc->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string_view k = LocalName(c);
      bool known = false;
      for (const char* s : kSfcKinds) known |= k == s;
      if (!known) continue;
      Elem el;
      el.e = c;
      el.kind = std::string(k);
      el.id = c->Int64Attribute("localId", -1);
      if (el.id < 0 || elems.count(el.id)) {
        Error(c->GetLineNum(), ElemName(c), std::string(k) + " has a missing or duplicate localId");
        continue;
      }
      if (const XMLElement* p = Child(c, "position")) {
        el.x = p->DoubleAttribute("x");
        el.y = p->DoubleAttribute("y");
      }
      bool first_in = true;
      for (const XMLElement* in : Children(c, "connectionPointIn")) {
        if (first_in)
          if (const XMLElement* rp = Child(in, "relPosition"))
            el.in_x = el.x + rp->DoubleAttribute("x");
        first_in = false;
        for (const XMLElement* cn : Children(in, "connection")) {
          Conn co;
          co.ref = cn->Int64Attribute("refLocalId", -1);
          co.formal = Attr(cn, "formalParameter");
          auto pts = Children(cn, "position");
          if (!pts.empty()) {
            co.has_point = true;
            co.px = pts.back()->DoubleAttribute("x");
            co.py = pts.back()->DoubleAttribute("y");
          }
          el.ins.push_back(co);
          consumers[co.ref].push_back(el.id);
        }
      }
      for (const XMLElement* out : Children(c, "connectionPointOut")) {
        OutPoint op;
        op.formal = Attr(out, "formalParameter");
        if (const XMLElement* rp = Child(out, "relPosition")) {
          op.has_pos = true;
          op.x = el.x + rp->DoubleAttribute("x");
          op.y = el.y + rp->DoubleAttribute("y");
        }
        el.outs.push_back(op);
      }
      order.push_back(el.id);
      elems[el.id] = el;
    }

    // Steps (and macro steps, with their insides), in document order.
    std::map<std::string, std::string> step_by_lower;  // this level's step ids
    for (auto id : order) {
      Elem& el = elems[id];
      if (el.kind != "step" && el.kind != "macroStep") continue;
      const XMLElement* e = el.e;
      std::string name = Attr(e, "name");
      if (name.empty() && el.kind == "macroStep") name = "M" + std::to_string(el.id);
      if (!IsIdentifier(name)) {
        Error(e->GetLineNum(), ElemName(e), "step name '" + name + "' is not an identifier");
        continue;
      }
      StepDef s;
      s.id = st::GradeflowName(name);
      if (ids_.count(s.id)) {
        Error(e->GetLineNum(), ElemName(e), "duplicate step name '" + name + "'");
        continue;
      }
      ids_.insert(s.id);
      el.gid = s.id;
      step_by_lower[Lower(name)] = s.id;
      s.kind = el.kind == "macroStep" ? StepKind::kMacro : StepKind::kStep;
      s.parent = parent;
      s.where.line = e->GetLineNum();
      const bool initial = e->BoolAttribute("initialStep", false);
      if (parent.empty()) s.initial = initial;
      else s.enter = initial;
      if (Child(e, "position")) s.layout = {el.x, el.y};
      const XMLElement* gf = GfData(e, "step");
      if (gf) StepData(gf, &s);
      step_index[el.id] = def_.steps.size();
      def_.steps.push_back(s);
      if (el.kind == "macroStep") {
        const XMLElement* body = Child(Child(e, "body"), "SFC");
        if (!body) {
          Error(e->GetLineNum(), ElemName(e), "macro step '" + name + "' has no SFC body");
          continue;
        }
        const std::size_t first_inner = def_.steps.size();
        Body(body, s.id);
        MacroEnterExit(first_inner, s.id, e);
      }
    }

    auto step_of = [&](std::int64_t ref) -> const Elem* {
      auto it = elems.find(ref);
      return it == elems.end() ? nullptr : &it->second;
    };

    // Transitions.
    for (auto id : order) {
      Elem& el = elems[id];
      if (el.kind != "transition") continue;
      const XMLElement* e = el.e;
      const int line = e->GetLineNum();
      const std::string en = ElemName(e);
      const XMLElement* gf = GfData(e, "transition");
      TransitionDef t;
      t.id = UniqueId(gf && HasAttr(gf, "id") ? Attr(gf, "id")
                                               : (parent.empty() ? "" : parent + "_") + "T" +
                                                     std::to_string(el.id));
      t.parent = parent;
      t.where.line = line;
      if (Child(e, "position")) t.layout = {el.x, el.y};
      if (HasAttr(e, "priority")) {
        t.priority = e->Int64Attribute("priority");
        any_priority_ = true;
      }
      // Predecessors.
      std::set<std::string> from_seen;
      std::function<bool(std::int64_t, int)> up = [&](std::int64_t ref, int depth) -> bool {
        const Elem* p = step_of(ref);
        if (!p || depth > 1000) {
          Error(line, en, "connection to unknown localId " + std::to_string(ref));
          return false;
        }
        if (p->kind == "step" || p->kind == "macroStep") {
          if (!p->gid.empty() && from_seen.insert(p->gid).second) t.from.push_back(p->gid);
          return true;
        }
        if (p->kind == "selectionDivergence" || p->kind == "simultaneousConvergence") {
          bool ok = !p->ins.empty();
          for (const auto& c : p->ins) ok &= up(c.ref, depth + 1);
          return ok;
        }
        Error(line, en, "a transition cannot follow a " + p->kind + " (localId " +
                            std::to_string(p->id) + ")");
        return false;
      };
      for (const auto& c : el.ins) up(c.ref, 0);
      // Successors.
      std::set<std::string> to_seen;
      std::function<void(std::int64_t, int)> down = [&](std::int64_t from, int depth) {
        if (depth > 1000) return;
        for (auto cid : consumers[from]) {
          const Elem& c = elems[cid];
          std::string target;
          if (c.kind == "step" || c.kind == "macroStep") {
            target = c.gid;
          } else if (c.kind == "jumpStep") {
            const std::string tn = Attr(c.e, "targetName");
            auto it = step_by_lower.find(Lower(tn));
            if (it == step_by_lower.end()) {
              Error(c.e->GetLineNum(), ElemName(c.e),
                    "jump target '" + tn + "' is not a step at this level");
              continue;
            }
            target = it->second;
          } else if (c.kind == "simultaneousDivergence" || c.kind == "selectionConvergence") {
            down(c.id, depth + 1);
            continue;
          } else {
            continue;  // transitions after a transition: reported by their own up()
          }
          if (!target.empty() && to_seen.insert(target).second) t.to.push_back(target);
        }
      };
      down(el.id, 0);
      if (t.from.empty()) Error(line, en, "transition has no preceding step");
      if (t.to.empty()) Error(line, en, "transition has no following step");
      t.condition = Condition(e, en);
      if (gf) TransitionData(gf, &t);
      // Branch rank within a selection divergence.
      if (!el.ins.empty()) {
        const Elem* p = step_of(el.ins[0].ref);
        if (p && p->kind == "selectionDivergence") {
          const Conn& c = el.ins[0];
          int branch = -1;
          if (!c.formal.empty())
            for (std::size_t k = 0; k < p->outs.size(); ++k)
              if (p->outs[k].formal == c.formal) branch = static_cast<int>(k);
          const double px = c.has_point ? c.px : el.in_x;
          if (branch < 0) {
            double best = 1e300;
            for (std::size_t k = 0; k < p->outs.size(); ++k)
              if (p->outs[k].has_pos && std::abs(p->outs[k].x - px) < best) {
                best = std::abs(p->outs[k].x - px);
                branch = static_cast<int>(k);
              }
          }
          double rank = branch >= 0 && p->outs[static_cast<std::size_t>(branch)].has_pos
                            ? p->outs[static_cast<std::size_t>(branch)].x
                            : (branch >= 0 ? branch : px);
          groups_[parent + "#" + std::to_string(p->id)].push_back({rank, def_.transitions.size()});
        }
      }
      def_.transitions.push_back(std::move(t));
    }

    // Action blocks.
    for (auto id : order) {
      const Elem& el = elems[id];
      if (el.kind != "actionBlock") continue;
      const XMLElement* e = el.e;
      const std::string en = ElemName(e);
      if (el.ins.size() != 1 || !step_index.count(el.ins[0].ref)) {
        Error(e->GetLineNum(), en, "action block is not connected to a step");
        continue;
      }
      StepDef& s = def_.steps[step_index[el.ins[0].ref]];
      if (gf_steps_.count(s.id)) continue;  // its actions come from the gradeflow data
      if (e->BoolAttribute("negated", false))
        Untranslatable(e->GetLineNum(), en, "negated action block", "the negation is ignored");
      for (const XMLElement* a : Children(e, "action")) ActionOf(a, en, &s);
    }
  }

  void ActionOf(const XMLElement* a, const std::string& block, StepDef* s) {
    const int line = a->GetLineNum();
    const std::string en = block + " action " + std::to_string(s->actions.size() + 1);
    ActionDef ad;
    ad.where.line = line;
    const std::string q = HasAttr(a, "qualifier") ? Attr(a, "qualifier") : "N";
    auto qq = ParseTc6Qualifier(q);
    if (!qq) {
      Untranslatable(line, en, "qualifier '" + q + "' is not supported", "the action is left out");
      return;
    }
    ad.qualifier = *qq;
    if (HasAttr(a, "indicator"))
      Warn(line, en, "indicator variable '" + Attr(a, "indicator") + "' is ignored");
    if (Timed(ad.qualifier)) {
      const std::string d = Attr(a, "duration");
      if (d.empty()) {
        Error(line, en, "qualifier " + q + " needs a duration");
        return;
      }
      if (auto secs = st::ParseTimeLiteral(d)) {
        ad.duration = st::FormatNumber(*secs);
      } else {
        st::Error err;
        auto x = st::TranslateExpression(d, names_, &err);
        if (!x) {
          Untranslatable(line, en, "duration '" + d + "': " + err.ToString(), "the action is left out");
          return;
        }
        ad.duration = *x;
      }
    }
    if (const XMLElement* r = Child(a, "reference")) {
      ad.action = ActionName(Attr(r, "name"));
    } else if (const XMLElement* in = Child(a, "inline")) {
      const XMLElement* lang = in->FirstChildElement();
      if (!lang || LocalName(lang) != "ST") {
        Untranslatable(line, en,
                       "inline action body in " +
                           (lang ? std::string(LocalName(lang)) : std::string("no language")) +
                           "; only ST is translated",
                       "the action is left out");
        return;
      }
      st::Error err;
      auto stmts = st::TranslateStatements(TextOf(lang), names_, &err);
      if (!stmts) {
        Untranslatable(lang->GetLineNum() + err.line - 1, en, "inline ST: " + err.ToString(),
                       "the action is left out");
        return;
      }
      ad.text = *stmts;
    } else {
      Error(line, en, "action has neither a reference nor an inline body");
      return;
    }
    s->actions.push_back(std::move(ad));
  }

  std::string Condition(const XMLElement* tr, const std::string& en) {
    const XMLElement* c = Child(tr, "condition");
    if (!c) return "true";
    const bool negated = c->BoolAttribute("negated", false);
    std::optional<std::string> out;
    const int line = c->GetLineNum();
    if (const XMLElement* in = Child(c, "inline")) {
      const XMLElement* lang = in->FirstChildElement();
      if (lang && LocalName(lang) == "ST") {
        st::Error err;
        out = st::TranslateExpression(TextOf(lang), names_, &err);
        if (!out)
          Untranslatable(lang->GetLineNum() + err.line - 1, en, "condition: " + err.ToString(),
                         "the condition is false");
      } else {
        Untranslatable(line, en,
                       "inline condition in " +
                           (lang ? std::string(LocalName(lang)) : std::string("no language")) +
                           "; only ST is translated",
                       "the condition is false");
      }
    } else if (const XMLElement* r = Child(c, "reference")) {
      const std::string name = Attr(r, "name");
      auto it = named_transitions_.find(Lower(name));
      if (it == named_transitions_.end()) {
        Error(line, en, "condition refers to transition '" + name + "', which the POU does not define");
      } else {
        const XMLElement* body = Child(it->second.e, "body");
        const XMLElement* lang = body ? body->FirstChildElement() : nullptr;
        if (lang && LocalName(lang) == "ST") {
          st::Error err;
          out = st::TranslateTransitionBody(TextOf(lang), name, names_, &err);
          if (!out)
            Untranslatable(lang->GetLineNum() + err.line - 1, en,
                           "transition '" + name + "': " + err.ToString(), "the condition is false");
        } else {
          Untranslatable(line, en,
                         "condition refers to transition '" + name + "', whose body is in " +
                             (lang ? std::string(LocalName(lang)) : std::string("no language")) +
                             "; only ST is translated",
                         "the condition is false");
        }
      }
    } else if (Child(c, "connectionPointIn")) {
      Untranslatable(line, en, "graphical (FBD/LD) condition is not translated",
                     "the condition is false");
    } else {
      Error(line, en, "empty condition");
    }
    if (!out) return "false";
    return negated ? "not (" + *out + ")" : *out;
  }

  void MacroEnterExit(std::size_t first_inner, const std::string& macro, const XMLElement* e) {
    std::vector<std::size_t> inner;
    for (std::size_t k = first_inner; k < def_.steps.size(); ++k)
      if (def_.steps[k].parent == macro) inner.push_back(k);
    if (inner.empty()) return;
    bool any_enter = false, any_exit = false;
    for (auto k : inner) any_enter |= def_.steps[k].enter, any_exit |= def_.steps[k].exit;
    if (!any_enter) def_.steps[inner[0]].enter = true;
    if (!any_exit) {  // the step without outgoing transitions
      std::vector<std::size_t> sinks;
      for (auto k : inner) {
        bool has_out = false;
        for (const auto& t : def_.transitions)
          if (t.parent == macro && !t.exception)
            for (const auto& f : t.from) has_out |= f == def_.steps[k].id;
        if (!has_out) sinks.push_back(k);
      }
      if (sinks.size() == 1)
        def_.steps[sinks[0]].exit = true;
      else
        Error(e->GetLineNum(), ElemName(e),
              "macro step body has " + std::to_string(sinks.size()) +
                  " steps without outgoing transitions; its exit step is ambiguous");
    }
  }

  // -- gradeflow data --
  static std::optional<double> OptNumber(const XMLElement* e, const char* a) {
    return HasAttr(e, a) ? Number(Attr(e, a)) : std::nullopt;
  }
  static Layout GfLayout(const XMLElement* gf) {
    Layout l;
    l.x = OptNumber(gf, "x");
    l.y = OptNumber(gf, "y");
    return l;
  }

  void StepData(const XMLElement* gf, StepDef* s) {
    const std::string kind = Attr(gf, "kind");
    if (kind == "stepchange") s->kind = StepKind::kStepChange;
    if (kind == "ramp") s->kind = StepKind::kRamp;
    if (kind == "functiontable") s->kind = StepKind::kFunctionTable;
    if (kind == "macrostep") s->kind = StepKind::kMacro;
    s->enter = gf->BoolAttribute("enter", false);
    s->exit = gf->BoolAttribute("exit", false);
    s->final = gf->BoolAttribute("final", false);
    s->label = Attr(gf, "label");
    s->layout = GfLayout(gf);
    s->max_time = OptNumber(gf, "max-time");
    s->on_timeout = Attr(gf, "on-timeout") == "block" ? TimeoutAction::kBlock : TimeoutAction::kAlarm;
    s->tag = Attr(gf, "tag");
    if (HasAttr(gf, "mode")) s->mode = ParseMode(Attr(gf, "mode"));
    if (const XMLElement* v = Child(gf, "value")) s->value = TextOf(v);
    if (const XMLElement* d = Child(gf, "duration")) s->duration = TextOf(d);
    for (const XMLElement* p : Children(gf, "point"))
      s->table.push_back({OptNumber(p, "t").value_or(0), OptNumber(p, "value").value_or(0)});
    for (const XMLElement* a : Children(gf, "action")) {
      ActionDef ad;
      ad.qualifier = ParseGfQualifier(Attr(a, "qualifier")).value_or(Qualifier::kS);
      ad.action = Attr(a, "action");
      if (const XMLElement* t = Child(a, "text")) ad.text = TextOf(t);
      if (const XMLElement* d = Child(a, "duration")) ad.duration = TextOf(d);
      ad.where.line = a->GetLineNum();
      s->actions.push_back(std::move(ad));
    }
    gf_steps_.insert(s->id);
  }

  void TransitionData(const XMLElement* gf, TransitionDef* t) {
    t->label = Attr(gf, "label");
    t->layout = GfLayout(gf);
    t->exception = gf->BoolAttribute("exception", false);
    t->confirm = gf->BoolAttribute("confirm", true);
    if (HasAttr(gf, "priority")) t->priority = gf->Int64Attribute("priority");
    else t->priority.reset();
    if (const XMLElement* c = Child(gf, "condition")) t->condition = TextOf(c);
  }

 public:
  std::set<std::string> gf_steps_;  ///< steps whose actions come from gradeflow data

 private:
  ImportOptions opt_;
  std::vector<Problem>* problems_;
  bool errors_{false};
  ChartDef def_;
  st::Names names_;
  std::string pou_name_;
  const XMLElement* gf_chart_{nullptr};
  std::vector<NamedBody> pou_actions_;
  std::map<std::string, NamedBody> named_transitions_;
  std::set<std::string> ids_;
  std::map<std::string, std::vector<std::pair<double, std::size_t>>> groups_;
  bool any_priority_{false};
};

// ---- export --------------------------------------------------------------------------------

std::string Decimal(double v) {
  std::string s = st::FormatNumber(v);
  if (s.find_first_of("eE") == std::string::npos && s != "-0") return s;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

const char* Tc6Qualifier(Qualifier q, ActionSemantics sem) {
  if (sem == ActionSemantics::kGrafchart) {
    switch (q) {
      case Qualifier::kS: return "P1";
      case Qualifier::kX: return "P0";
      case Qualifier::kP: return "N";
      case Qualifier::kN: return "N";
      default: return nullptr;
    }
  }
  switch (q) {
    case Qualifier::kX: case Qualifier::kA: return nullptr;
    default: return QualifierName(q);
  }
}

class Exporter {
 public:
  Exporter(const ChartDef& d, const Chart& chart, const ExportOptions& o, std::vector<Problem>* p)
      : d_(d), chart_(chart), opt_(o), problems_(p) {}

  std::string Run() {
    doc_.InsertFirstChild(doc_.NewDeclaration());
    XMLElement* project = El(&doc_, "project");
    project->SetAttribute("xmlns", kTc6Namespace);
    project->SetAttribute("xmlns:xhtml", "http://www.w3.org/1999/xhtml");
    project->SetAttribute("xmlns:gf", kTc6DataNamespace);
    XMLElement* fh = El(project, "fileHeader");
    fh->SetAttribute("companyName", "gradeflow");
    fh->SetAttribute("productName", "gradeflow");
    fh->SetAttribute("productVersion", "0.1.0");
    fh->SetAttribute("creationDateTime", CreationTime().c_str());
    XMLElement* ch = El(project, "contentHeader");
    ch->SetAttribute("name", d_.name.c_str());
    XMLElement* ci = El(ch, "coordinateInfo");
    for (const char* k : {"fbd", "ld", "sfc"}) {
      XMLElement* sc = El(El(ci, k), "scaling");
      sc->SetAttribute("x", "1");
      sc->SetAttribute("y", "1");
    }
    XMLElement* types = El(project, "types");
    El(types, "dataTypes");
    XMLElement* pou = El(El(types, "pous"), "pou");
    pou->SetAttribute("name", PouName().c_str());
    pou->SetAttribute("pouType", "program");
    XMLElement* iface = El(pou, "interface");
    // Body first (it adds helper variables), then move the interface content in order.
    XMLElement* sfc_body = doc_.NewElement("body");
    XMLElement* sfc = El(sfc_body, "SFC");
    Level(sfc, "");
    Interface(iface);
    Actions(pou);
    pou->InsertEndChild(sfc_body);
    ChartData(pou);
    XMLElement* inst = El(project, "instances");
    El(inst, "configurations");
    tinyxml2::XMLPrinter pr;
    doc_.Print(&pr);
    return pr.CStr();
  }

 private:
  XMLElement* El(XMLNode* parent, const char* name) {
    XMLElement* e = doc_.NewElement(name);
    parent->InsertEndChild(e);
    return e;
  }
  void Warn(int line, const std::string& element, std::string msg) {
    problems_->push_back({Problem::Severity::kWarning, opt_.file, line, element, std::move(msg)});
  }
  std::string CreationTime() const {
    if (!opt_.creation_time.empty()) return opt_.creation_time;
    std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
    return buf;
  }
  std::string PouName() const {
    std::string n;
    for (char c : d_.name) n += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
    if (n.empty() || std::isdigit(static_cast<unsigned char>(n[0]))) n = "chart_" + n;
    return n;
  }
  /// gf data element under e's addData.
  XMLElement* Gf(XMLElement* e, const char* local) {
    XMLElement* data = El(El(e, "addData"), "data");
    data->SetAttribute("name", kTc6DataNamespace);
    data->SetAttribute("handleUnknown", "discard");
    return El(data, (std::string("gf:") + local).c_str());
  }
  void TextChild(XMLElement* parent, const char* name, const std::string& text) {
    XMLElement* e = El(parent, name);
    e->InsertEndChild(doc_.NewText(text.c_str()));
  }
  void St(XMLElement* parent, const std::string& code) {
    XMLElement* p = El(El(parent, "ST"), "xhtml:p");
    tinyxml2::XMLText* t = doc_.NewText(code.c_str());
    t->SetCData(code.find("]]>") == std::string::npos);
    p->InsertEndChild(t);
  }
  void Position(XMLElement* e, double x, double y) {
    XMLElement* p = El(e, "position");
    p->SetAttribute("x", Decimal(x).c_str());
    p->SetAttribute("y", Decimal(y).c_str());
  }
  void RelPosition(XMLElement* e, double x, double y) {
    XMLElement* p = El(e, "relPosition");
    p->SetAttribute("x", Decimal(x).c_str());
    p->SetAttribute("y", Decimal(y).c_str());
  }
  void Connect(XMLElement* in, std::int64_t ref, const std::string& formal) {
    XMLElement* c = El(in, "connection");
    c->SetAttribute("refLocalId", static_cast<int64_t>(ref));
    if (!formal.empty()) c->SetAttribute("formalParameter", formal.c_str());
  }

  std::optional<std::string> ToSt(const std::string& gf, bool statements, int line,
                                  const std::string& element, const char* what) {
    st::Error err;
    auto r = statements ? st::StatementsToSt(gf, &err) : st::ExpressionToSt(gf, &err);
    if (!r)
      Warn(line, element, std::string(what) + " has no ST form (" + err.ToString() +
                              "); it is kept in the gradeflow data only");
    return r;
  }

  struct Src {
    std::int64_t ref{0};
    std::string formal;
  };

  void Level(XMLElement* sfc, const std::string& parent) {
    std::vector<const StepDef*> steps;
    std::vector<const TransitionDef*> trans;
    for (const auto& s : d_.steps)
      if (s.parent == parent) steps.push_back(&s);
    for (const auto& t : d_.transitions)
      if (t.parent == parent) trans.push_back(&t);
    std::int64_t next = 1;
    std::map<std::string, std::int64_t> sid, tid, seldiv, selconv, jump_of;
    std::map<std::string, std::int64_t> simconv, simdiv;
    std::map<std::string, std::size_t> sindex;
    for (std::size_t k = 0; k < steps.size(); ++k) sid[steps[k]->id] = next++, sindex[steps[k]->id] = k;
    for (const auto* t : trans) tid[t->id] = next++;
    std::map<std::string, std::vector<const TransitionDef*>> outs;
    for (const auto* t : trans)
      for (const auto& f : t->from) outs[f].push_back(t);
    for (const auto* s : steps)
      if (outs[s->id].size() > 1) seldiv[s->id] = next++;
    std::map<std::string, std::vector<Src>> sources;  // step -> what feeds it
    for (const auto* t : trans) {
      if (t->from.size() > 1) simconv[t->id] = next++;
      if (t->to.size() > 1) simdiv[t->id] = next++;
      std::size_t max_from = 0;
      for (const auto& f : t->from) max_from = std::max(max_from, sindex[f]);
      if (t->to.size() == 1 && sindex[t->to[0]] <= max_from) {
        jump_of[t->id] = next++;
        continue;
      }
      for (const auto& to : t->to) {
        if (t->to.size() > 1) sources[to].push_back({simdiv[t->id], to});
        else sources[to].push_back({tid[t->id], ""});
      }
    }
    for (const auto* s : steps)
      if (sources[s->id].size() > 1) selconv[s->id] = next++;
    auto source_of_step_for = [&](const std::string& step, const TransitionDef* t) -> Src {
      if (seldiv.count(step)) return {seldiv[step], t->id};
      return {sid[step], ""};
    };
    auto pos_of = [&](const Layout& l, double dx, double dy, std::size_t k) {
      return std::pair<double, double>{l.x.value_or(dx), l.y.value_or(dy + 100.0 * static_cast<double>(k))};
    };

    // Steps.
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const StepDef& s = *steps[k];
      auto [x, y] = pos_of(s.layout, 0, 0, k);
      if (selconv.count(s.id)) {
        XMLElement* sc = El(sfc, "selectionConvergence");
        sc->SetAttribute("localId", static_cast<int64_t>(selconv[s.id]));
        Position(sc, x, y - 20);
        for (const auto& src : sources[s.id]) Connect(El(sc, "connectionPointIn"), src.ref, src.formal);
        El(sc, "connectionPointOut");
      }
      const bool macro = s.kind == StepKind::kMacro;
      XMLElement* e = El(sfc, macro ? "macroStep" : "step");
      e->SetAttribute("localId", static_cast<int64_t>(sid[s.id]));
      e->SetAttribute("name", s.id.c_str());
      if (!macro && (s.initial || s.enter)) e->SetAttribute("initialStep", "true");
      Position(e, x, y);
      const auto& src = sources[s.id];
      if (selconv.count(s.id)) {
        Connect(El(e, "connectionPointIn"), selconv[s.id], "");
      } else if (src.size() == 1) {
        Connect(El(e, "connectionPointIn"), src[0].ref, src[0].formal);
      } else if (!s.initial) {
        El(e, "connectionPointIn");
      }
      if (macro) {
        El(e, "connectionPointOut");
        XMLElement* body = El(e, "body");
        Level(El(body, "SFC"), s.id);
      } else {
        El(e, "connectionPointOut")->SetAttribute("formalParameter", "");
        El(e, "connectionPointOutAction")->SetAttribute("formalParameter", "");
      }
      StepData(Gf(e, "step"), s);
      if (!macro)
        ActionBlock(sfc, s, sid[s.id], next++, x + 150, y);
      else if (!s.actions.empty())
        Warn(s.where.line, s.id, "the actions of a macro step have no TC6 form (a macroStep has "
                                 "no action blocks); they are kept in the gradeflow data only");
      if (seldiv.count(s.id)) {
        XMLElement* sd = El(sfc, "selectionDivergence");
        sd->SetAttribute("localId", static_cast<int64_t>(seldiv[s.id]));
        Position(sd, x, y + 40);
        Connect(El(sd, "connectionPointIn"), sid[s.id], "");
        double bx = 0;
        for (const auto* t : outs[s.id]) {
          XMLElement* o = El(sd, "connectionPointOut");
          o->SetAttribute("formalParameter", t->id.c_str());
          RelPosition(o, bx, 0);
          bx += 100;
        }
      }
    }
    // Transitions.
    for (std::size_t k = 0; k < trans.size(); ++k) {
      const TransitionDef& t = *trans[k];
      auto [x, y] = pos_of(t.layout, 0, 50, k);
      if (simconv.count(t.id)) {
        XMLElement* sc = El(sfc, "simultaneousConvergence");
        sc->SetAttribute("localId", static_cast<int64_t>(simconv[t.id]));
        Position(sc, x, y - 20);
        for (const auto& f : t.from) {
          Src s = source_of_step_for(f, &t);
          Connect(El(sc, "connectionPointIn"), s.ref, s.formal);
        }
        El(sc, "connectionPointOut");
      }
      XMLElement* e = El(sfc, "transition");
      e->SetAttribute("localId", static_cast<int64_t>(tid[t.id]));
      if (t.priority) e->SetAttribute("priority", static_cast<int64_t>(*t.priority));
      Position(e, x, y);
      if (simconv.count(t.id)) {
        Connect(El(e, "connectionPointIn"), simconv[t.id], "");
      } else {
        Src s = source_of_step_for(t.from.at(0), &t);
        Connect(El(e, "connectionPointIn"), s.ref, s.formal);
      }
      El(e, "connectionPointOut");
      auto st = ToSt(t.condition, false, t.where.line, t.id, "condition");
      St(El(El(e, "condition"), "inline"), st ? *st : "FALSE");
      e->FirstChildElement("condition")->FirstChildElement("inline")->SetAttribute("name", "");
      XMLElement* g = Gf(e, "transition");
      g->SetAttribute("id", t.id.c_str());
      if (!t.label.empty()) g->SetAttribute("label", t.label.c_str());
      if (t.exception) g->SetAttribute("exception", "true");
      if (!t.confirm) g->SetAttribute("confirm", "false");
      if (t.priority) g->SetAttribute("priority", static_cast<int64_t>(*t.priority));
      if (t.layout.x) g->SetAttribute("x", st::FormatNumber(*t.layout.x).c_str());
      if (t.layout.y) g->SetAttribute("y", st::FormatNumber(*t.layout.y).c_str());
      TextChild(g, "gf:condition", t.condition);
      if (simdiv.count(t.id)) {
        XMLElement* sd = El(sfc, "simultaneousDivergence");
        sd->SetAttribute("localId", static_cast<int64_t>(simdiv[t.id]));
        Position(sd, x, y + 20);
        Connect(El(sd, "connectionPointIn"), tid[t.id], "");
        double bx = 0;
        for (const auto& to : t.to) {
          XMLElement* o = El(sd, "connectionPointOut");
          o->SetAttribute("formalParameter", to.c_str());
          RelPosition(o, bx, 0);
          bx += 100;
        }
      }
      if (jump_of.count(t.id)) {
        XMLElement* j = El(sfc, "jumpStep");
        j->SetAttribute("localId", static_cast<int64_t>(jump_of[t.id]));
        j->SetAttribute("targetName", t.to[0].c_str());
        Position(j, x, y + 30);
        Connect(El(j, "connectionPointIn"), tid[t.id], "");
      }
    }
  }

  void StepData(XMLElement* g, const StepDef& s) {
    const char* kind = s.kind == StepKind::kStepChange     ? "stepchange"
                       : s.kind == StepKind::kRamp          ? "ramp"
                       : s.kind == StepKind::kFunctionTable ? "functiontable"
                       : s.kind == StepKind::kMacro         ? "macrostep"
                                                            : "step";
    g->SetAttribute("kind", kind);
    if (s.enter) g->SetAttribute("enter", "true");
    if (s.exit) g->SetAttribute("exit", "true");
    if (s.final) g->SetAttribute("final", "true");
    if (!s.label.empty()) g->SetAttribute("label", s.label.c_str());
    if (s.layout.x) g->SetAttribute("x", st::FormatNumber(*s.layout.x).c_str());
    if (s.layout.y) g->SetAttribute("y", st::FormatNumber(*s.layout.y).c_str());
    if (s.max_time) g->SetAttribute("max-time", st::FormatNumber(*s.max_time).c_str());
    if (s.on_timeout == TimeoutAction::kBlock) g->SetAttribute("on-timeout", "block");
    if (!s.tag.empty()) g->SetAttribute("tag", s.tag.c_str());
    if (s.mode) g->SetAttribute("mode", ModeName(*s.mode));
    if (!s.value.empty()) TextChild(g, "gf:value", s.value);
    if (!s.duration.empty()) TextChild(g, "gf:duration", s.duration);
    for (const auto& p : s.table) {
      XMLElement* pe = El(g, "gf:point");
      pe->SetAttribute("t", st::FormatNumber(p.t).c_str());
      pe->SetAttribute("value", st::FormatNumber(p.value).c_str());
    }
    for (const auto& a : s.actions) {
      XMLElement* ae = El(g, "gf:action");
      ae->SetAttribute("qualifier", QualifierName(a.qualifier));
      if (!a.action.empty()) ae->SetAttribute("action", a.action.c_str());
      if (!a.text.empty()) TextChild(ae, "gf:text", a.text);
      if (!a.duration.empty()) TextChild(ae, "gf:duration", a.duration);
    }
  }

  /// The step's actions (and what its gradeflow element does, in ST) as one action block.
  void ActionBlock(XMLElement* sfc, const StepDef& s, std::int64_t step_id, std::int64_t id,
                   double x, double y) {
    struct A {
      const char* q;
      std::string duration;
      std::string reference;
      std::string st;
    };
    std::vector<A> list;
    const ActionSemantics sem = d_.options.actions;
    // Grade-change elements, in ST where ST can say it.
    auto st_of = [&](const std::string& gf, const char* what) {
      return ToSt(gf, false, s.where.line, s.id, what);
    };
    if (s.kind == StepKind::kStepChange) {
      if (auto v = st_of(s.value, "stepchange value")) list.push_back({"P1", "", "", s.tag + " := " + *v + ";"});
    } else if (s.kind == StepKind::kRamp) {
      auto target = st_of(s.value, "ramp target");
      auto dur = st_of(s.duration, "ramp duration");
      if (target && dur) {
        const std::string start = s.id + "_start", tgt = s.id + "_target", len = s.id + "_duration";
        helpers_.push_back(start);
        helpers_.push_back(tgt);
        helpers_.push_back(len);
        list.push_back({"P1", "", "",
                        start + " := " + s.tag + "; " + tgt + " := " + *target + "; " + len +
                            " := " + *dur + ";"});
        list.push_back({"N", "", "",
                        s.tag + " := SEL(" + len + " <= 0.0, " + start + " + (" + tgt + " - " +
                            start + ") * MIN(TIME_TO_REAL(" + s.id + ".T) / " + len +
                            ", 1.0), " + tgt + ");"});
      }
    } else if (s.kind == StepKind::kFunctionTable && !s.table.empty()) {
      const std::string t = "TIME_TO_REAL(" + s.id + ".T)";
      auto num = [](double v) {
        std::string n = st::FormatNumber(v);
        if (n.find_first_of(".eE") == std::string::npos) n += ".0";
        return n;
      };
      std::string e = num(s.table.back().value);
      for (std::size_t k = s.table.size() - 1; k-- > 0;) {
        const auto& a = s.table[k];
        const auto& b = s.table[k + 1];
        std::string seg = b.t > a.t ? num(a.value) + " + (" + num(b.value) + " - " + num(a.value) +
                                          ") * (" + t + " - " + num(a.t) + ") / " + num(b.t - a.t)
                                    : num(b.value);
        e = "SEL(" + t + " < " + num(b.t) + ", " + e + ", " + seg + ")";
      }
      e = "SEL(" + t + " < " + num(s.table.front().t) + ", " + e + ", " + num(s.table.front().value) + ")";
      list.push_back({"N", "", "", s.tag + " := " + e + ";"});
    }
    for (const auto& a : s.actions) {
      const char* q = Tc6Qualifier(a.qualifier, sem);
      if (!q) {
        Warn(a.where.line, s.id, std::string("action ") + QualifierName(a.qualifier) +
                                     " has no TC6 qualifier; it is kept in the gradeflow data only");
        continue;
      }
      A item{q, "", "", ""};
      if (!a.duration.empty()) {
        auto v = Number(a.duration);
        if (v) {
          item.duration = st::FormatTimeLiteral(*v);
        } else if (auto d = ToSt(a.duration, false, a.where.line, s.id, "action duration")) {
          item.duration = *d;
        } else {
          continue;
        }
      }
      if (!a.action.empty()) {
        item.reference = a.action;
      } else if (sem == ActionSemantics::kGrafchart && a.qualifier == Qualifier::kN) {
        std::string n = a.text;
        n.erase(0, n.find_first_not_of(" \t\r\n"));
        n.erase(n.find_last_not_of(" \t\r\n") + 1);
        item.reference = n;
      } else {
        auto code = ToSt(a.text, true, a.where.line, s.id, "action");
        if (!code) continue;
        item.st = *code;
      }
      list.push_back(std::move(item));
    }
    if (list.empty()) return;
    XMLElement* b = El(sfc, "actionBlock");
    b->SetAttribute("localId", static_cast<int64_t>(id));
    Position(b, x, y);
    Connect(El(b, "connectionPointIn"), step_id, "");
    double ay = 0;
    for (const auto& a : list) {
      XMLElement* ae = El(b, "action");
      ae->SetAttribute("localId", 0);
      ae->SetAttribute("qualifier", a.q);
      if (!a.duration.empty()) ae->SetAttribute("duration", a.duration.c_str());
      RelPosition(ae, 0, ay);
      ay += 20;
      if (!a.reference.empty()) {
        El(ae, "reference")->SetAttribute("name", a.reference.c_str());
      } else {
        St(El(ae, "inline"), a.st);
      }
    }
  }

  void Interface(XMLElement* iface) {
    XMLElement* local = El(iface, "localVars");
    auto add_var = [&](XMLElement* list, const std::string& name, const char* type,
                       std::optional<std::string> initial, bool helper) {
      XMLElement* v = El(list, "variable");
      v->SetAttribute("name", name.c_str());
      El(El(v, "type"), type);
      if (initial) El(El(v, "initialValue"), "simpleValue")->SetAttribute("value", initial->c_str());
      if (helper) Gf(v, "helper");
    };
    for (const auto& v : d_.variables) {
      const char* type = v.type == ValueType::kBool ? "BOOL" : v.type == ValueType::kInt ? "DINT" : "LREAL";
      std::string init = st::FormatNumber(v.initial);
      if (v.type == ValueType::kBool && (v.initial == 0 || v.initial == 1))
        init = v.initial == 1 ? "TRUE" : "FALSE";
      else if (v.type != ValueType::kInt && init.find_first_of(".eE") == std::string::npos &&
               init.find_first_of("ni") == std::string::npos)
        init += ".0";
      add_var(local, v.name, type, init, false);
    }
    for (const auto& h : helpers_) add_var(local, h, "LREAL", std::nullopt, true);
    if (!chart_.tags().empty()) {
      XMLElement* ext = El(iface, "externalVars");
      std::set<std::string> groups;
      for (const auto& t : chart_.tags()) {
        const auto dot = t.name.find('.');
        if (dot == std::string::npos) {
          add_var(ext, t.name, "LREAL", std::nullopt, false);
        } else if (groups.insert(t.name.substr(0, dot)).second) {
          // Dotted tags (LC1.sp) are members of a structured external LC1.
          XMLElement* v = El(ext, "variable");
          v->SetAttribute("name", t.name.substr(0, dot).c_str());
          El(El(v, "type"), "derived")->SetAttribute("name", "gradeflow_tags");
        }
      }
    }
  }

  void Actions(XMLElement* pou) {
    bool any = false;
    for (const auto& a : d_.named_actions) any |= !a.body.empty();
    if (!any) return;
    XMLElement* actions = El(pou, "actions");
    for (const auto& a : d_.named_actions) {
      if (a.body.empty()) continue;  // a boolean variable: referenced by name only
      XMLElement* e = El(actions, "action");
      e->SetAttribute("name", a.name.c_str());
      auto code = ToSt(a.body, true, a.where.line, a.name, "action body");
      St(El(e, "body"), code ? *code : "");
      TextChild(Gf(e, "body"), "gf:text", a.body);
    }
  }

  void ChartData(XMLElement* pou) {
    XMLElement* g = Gf(pou, "chart");
    g->SetAttribute("name", d_.name.c_str());
    g->SetAttribute("version", d_.version.c_str());
    const auto& o = d_.options;
    g->SetAttribute("alternatives", AlternativePolicyName(o.alternatives));
    g->SetAttribute("evolution", EvolutionPolicyName(o.evolution));
    g->SetAttribute("max-iterations", o.max_iterations);
    g->SetAttribute("scan-multiple", o.scan_multiple);
    g->SetAttribute("actions", ActionSemanticsName(o.actions));
    if (!d_.metadata.empty()) TextChild(g, "gf:metadata", d_.metadata);
    for (const auto& [prefix, uri] : d_.namespaces) {
      XMLElement* n = El(g, "gf:namespace");
      n->SetAttribute("prefix", prefix.c_str());
      n->SetAttribute("uri", uri.c_str());
    }
    for (const auto& s : d_.steps) El(g, "gf:step-order")->SetAttribute("id", s.id.c_str());
    for (const auto& t : d_.transitions) El(g, "gf:transition-order")->SetAttribute("id", t.id.c_str());
    for (const auto& a : d_.named_actions) El(g, "gf:action-order")->SetAttribute("id", a.name.c_str());
  }

  const ChartDef& d_;
  const Chart& chart_;
  ExportOptions opt_;
  std::vector<Problem>* problems_;
  tinyxml2::XMLDocument doc_;
  std::vector<std::string> helpers_;
};

}  // namespace

std::optional<std::vector<ImportedChart>> ImportTc6(std::string_view xml,
                                                    const ImportOptions& options,
                                                    std::vector<Problem>* problems) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    problems->push_back({Problem::Severity::kError, options.file, doc.ErrorLineNum(), "",
                         std::string("malformed XML: ") + doc.ErrorStr()});
    return std::nullopt;
  }
  const XMLElement* project = doc.RootElement();
  if (!project || LocalName(project) != "project") {
    problems->push_back({Problem::Severity::kError, options.file, project ? project->GetLineNum() : 1,
                         "", "not a PLCopen TC6 document (the root element is not <project>)"});
    return std::nullopt;
  }
  const std::string ns = Attr(project, "xmlns");
  if (ns != kTc6Namespace && ns != kTc6OldNamespace)
    problems->push_back({Problem::Severity::kWarning, options.file, project->GetLineNum(), "",
                         "unexpected namespace '" + ns + "' (expected " + kTc6Namespace + ")"});
  Importer imp(options, problems);
  std::vector<ImportedChart> out;
  bool found_pou = false;
  for (const XMLElement* pou : Children(Child(Child(project, "types"), "pous"), "pou")) {
    const std::string name = Attr(pou, "name");
    if (!options.pou.empty() && name != options.pou) continue;
    found_pou = true;
    const XMLElement* sfc = nullptr;
    for (const XMLElement* b : Children(pou, "body"))
      if (const XMLElement* s = Child(b, "SFC")) sfc = s;
    if (!sfc) {
      if (!options.pou.empty())
        problems->push_back({Problem::Severity::kError, options.file, pou->GetLineNum(), name,
                             "POU '" + name + "' has no SFC body"});
      continue;
    }
    auto def = imp.Pou(pou, sfc);
    if (def) out.push_back({name, std::move(*def)});
  }
  if (!options.pou.empty() && !found_pou)
    problems->push_back({Problem::Severity::kError, options.file, 1, options.pou,
                         "no POU named '" + options.pou + "'"});
  else if (options.pou.empty() && out.empty())
    problems->push_back({Problem::Severity::kError, options.file, 1, "", "the project has no SFC POU"});
  for (const auto& p : *problems)
    if (p.severity == Problem::Severity::kError) return std::nullopt;
  return out;
}

std::optional<std::string> ExportTc6(const ChartDef& chart, const ExportOptions& options,
                                     std::vector<Problem>* problems) {
  ChartBuilder::Options bo;
  bo.file = options.file;
  std::vector<Problem> build_problems;
  auto built = ChartBuilder(chart).Build(bo, &build_problems);
  if (!built) {
    for (auto& p : build_problems)
      if (p.severity == Problem::Severity::kError) problems->push_back(std::move(p));
    return std::nullopt;
  }
  Exporter ex(chart, *built, options, problems);
  return ex.Run();
}

std::string StripGradeflowData(std::string_view tc6_xml) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(tc6_xml.data(), tc6_xml.size()) != tinyxml2::XML_SUCCESS) return std::string(tc6_xml);
  std::function<void(XMLElement*)> strip = [&](XMLElement* e) {
    for (XMLElement* c = e->FirstChildElement(); c;) {
      XMLElement* next = c->NextSiblingElement();
      if (LocalName(c) == "addData") {
        for (XMLElement* d = c->FirstChildElement(); d;) {
          XMLElement* dn = d->NextSiblingElement();
          if (Attr(d, "name") == kTc6DataNamespace) c->DeleteChild(d);
          d = dn;
        }
        if (!c->FirstChildElement()) e->DeleteChild(c);
      } else {
        strip(c);
      }
      c = next;
    }
  };
  if (doc.RootElement()) strip(doc.RootElement());
  tinyxml2::XMLPrinter pr;
  doc.Print(&pr);
  return pr.CStr();
}

}  // namespace gradeflow::charts::plcopen

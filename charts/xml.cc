#include "charts/xml.h"

#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace gradeflow::charts {
namespace {

using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

std::string FormatNumber(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::optional<double> ParseNumber(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<std::string> SplitIds(const char* s) {
  std::vector<std::string> out;
  std::istringstream in(s ? s : "");
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

class Reader {
 public:
  Reader(const std::string& file, std::vector<Problem>* problems)
      : file_(file), problems_(problems) {}

  std::optional<ChartDef> Read(std::string_view xml) {
    tinyxml2::XMLDocument doc(true, tinyxml2::PRESERVE_WHITESPACE);
    if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
      std::string msg = doc.ErrorStr() ? doc.ErrorStr() : "parse error";
      // tinyxml2 prefixes "Error=XML_ERROR_... ErrorID=n (0xn) Line number=k: "; keep the tail.
      auto colon = msg.find(": ");
      if (msg.rfind("Error=", 0) == 0 && colon != std::string::npos) msg = msg.substr(colon + 2);
      Error(doc.ErrorLineNum(), "", "malformed XML: " + msg);
      return std::nullopt;
    }
    XMLElement* root = doc.RootElement();
    if (!root || std::string_view(root->Name()) != "chart") {
      Error(root ? root->GetLineNum() : 1, "",
            std::string("the root element must be <chart>, not <") +
                (root ? root->Name() : "") + ">");
      return std::nullopt;
    }
    ChartDef def;
    const char* ns = root->Attribute("xmlns");
    if (!ns || std::string_view(ns) != kChartNamespace)
      Error(root->GetLineNum(), "",
            std::string("<chart> must declare xmlns=\"") + kChartNamespace + "\"" +
                (ns ? std::string(", not \"") + ns + "\"" : std::string()));
    CheckAttributes(root, {"xmlns", "version", "name", "alternatives", "evolution",
                           "max-iterations", "scan-multiple"}, "");
    const char* version = root->Attribute("version");
    if (!version) {
      Error(root->GetLineNum(), "", "<chart> has no version attribute");
    } else if (std::string_view(version).rfind("1.", 0) != 0 ||
               std::string_view(version).size() < 3 ||
               std::string_view(version).find_first_not_of("0123456789", 2) != std::string_view::npos) {
      Error(root->GetLineNum(), "",
            std::string("chart format version ") + version +
                " is not supported (this reader reads major version 1, e.g. " + kChartVersion + ")");
    } else {
      def.version = version;
    }
    if (const char* n = root->Attribute("name")) def.name = n;
    if (const char* a = root->Attribute("alternatives")) {
      std::string_view v(a);
      if (v == "fire-all") def.options.alternatives = AlternativePolicy::kFireAll;
      else if (v == "left-to-right") def.options.alternatives = AlternativePolicy::kLeftToRight;
      else if (v == "priority") def.options.alternatives = AlternativePolicy::kPriority;
      else BadValue(root, "alternatives", "fire-all, left-to-right or priority", "");
    }
    if (const char* a = root->Attribute("evolution")) {
      std::string_view v(a);
      if (v == "one-hop") def.options.evolution = EvolutionPolicy::kOneHop;
      else if (v == "until-stable") def.options.evolution = EvolutionPolicy::kUntilStable;
      else BadValue(root, "evolution", "one-hop or until-stable", "");
    }
    if (auto v = Integer(root, "max-iterations", "")) def.options.max_iterations = static_cast<int>(*v);
    if (auto v = Integer(root, "scan-multiple", "")) def.options.scan_multiple = static_cast<int>(*v);

    bool seen_element = false, seen_variable = false;
    for (XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
      std::string_view name = e->Name();
      if (name == "metadata") {
        if (seen_element || seen_variable || seen_metadata_)
          Error(e->GetLineNum(), "", "<metadata> must come first, once");
        seen_metadata_ = true;
        tinyxml2::XMLPrinter printer(nullptr, true);
        for (const XMLNode* n = e->FirstChild(); n; n = n->NextSibling()) n->Accept(&printer);
        def.metadata = printer.CStr();
        continue;
      }
      if (name == "variable") {
        if (seen_element) Error(e->GetLineNum(), "", "<variable> must come before chart elements");
        seen_variable = true;
        ReadVariable(e, &def);
        continue;
      }
      seen_element = true;
      ReadElement(e, "", &def);
    }
    return def;
  }

  int errors() const { return errors_; }

 private:
  void Error(int line, const std::string& id, std::string msg) {
    problems_->push_back({Problem::Severity::kError, file_, line, id, std::move(msg)});
    ++errors_;
  }

  void CheckAttributes(const XMLElement* e, std::initializer_list<const char*> allowed,
                       const std::string& id) {
    for (const auto* a = e->FirstAttribute(); a; a = a->Next()) {
      std::string_view n = a->Name();
      bool ok = std::any_of(allowed.begin(), allowed.end(),
                            [&](const char* x) { return n == x; });
      if (!ok && n.rfind("xmlns:", 0) != 0)
        Error(e->GetLineNum(), id,
              "unknown attribute '" + std::string(n) + "' on <" + e->Name() + ">");
    }
  }

  void BadValue(const XMLElement* e, const char* attr, const std::string& expected,
                const std::string& id) {
    Error(e->GetLineNum(), id,
          std::string("attribute ") + attr + "=\"" + e->Attribute(attr) + "\" on <" + e->Name() +
              ">: expected " + expected);
  }

  std::optional<double> Number(const XMLElement* e, const char* attr, const std::string& id) {
    const char* v = e->Attribute(attr);
    if (!v) return std::nullopt;
    auto d = ParseNumber(v);
    if (!d) BadValue(e, attr, "a number", id);
    return d;
  }

  std::optional<std::int64_t> Integer(const XMLElement* e, const char* attr, const std::string& id) {
    auto d = Number(e, attr, id);
    if (!d) return std::nullopt;
    if (*d != std::floor(*d) || std::fabs(*d) > 1e15) {
      BadValue(e, attr, "an integer", id);
      return std::nullopt;
    }
    return static_cast<std::int64_t>(*d);
  }

  bool Bool(const XMLElement* e, const char* attr, bool fallback, const std::string& id) {
    const char* v = e->Attribute(attr);
    if (!v) return fallback;
    std::string_view s(v);
    if (s == "true") return true;
    if (s == "false") return false;
    BadValue(e, attr, "true or false", id);
    return fallback;
  }

  void ReadLayout(const XMLElement* e, Layout* l, const std::string& id) {
    l->x = Number(e, "x", id);
    l->y = Number(e, "y", id);
  }

  void ReadVariable(const XMLElement* e, ChartDef* def) {
    VariableDef v;
    v.where.line = e->GetLineNum();
    const char* n = e->Attribute("name");
    v.name = n ? n : "";
    CheckAttributes(e, {"name", "type", "initial"}, v.name);
    if (!n) Error(v.where.line, "", "<variable> has no name");
    if (const char* t = e->Attribute("type")) {
      std::string_view s(t);
      if (s == "real") v.type = ValueType::kReal;
      else if (s == "int") v.type = ValueType::kInt;
      else if (s == "bool") v.type = ValueType::kBool;
      else BadValue(e, "type", "real, int or bool", v.name);
    }
    if (const char* i = e->Attribute("initial")) {
      std::string_view s(i);
      if (s == "true") v.initial = 1;
      else if (s == "false") v.initial = 0;
      else if (auto d = Number(e, "initial", v.name)) v.initial = *d;
    }
    if (v.type == ValueType::kInt) v.initial = std::trunc(v.initial);
    if (v.type == ValueType::kBool) v.initial = v.initial != 0 ? 1 : 0;
    if (e->FirstChildElement()) Error(v.where.line, v.name, "<variable> has no child elements");
    def->variables.push_back(std::move(v));
  }

  void ReadActions(const XMLElement* e, StepDef* s) {
    const XMLElement* a = e;
    std::string_view q(a->Attribute("qualifier") ? a->Attribute("qualifier") : "");
    CheckAttributes(a, {"qualifier"}, s->id);
    ActionDef ad;
    ad.where.line = a->GetLineNum();
    ad.text = a->GetText() ? a->GetText() : "";
    if (q == "S") ad.qualifier = Qualifier::kS;
    else if (q == "X") ad.qualifier = Qualifier::kX;
    else if (q == "P") ad.qualifier = Qualifier::kP;
    else if (q == "N") ad.qualifier = Qualifier::kN;
    else if (q == "A") ad.qualifier = Qualifier::kA;
    else if (q.empty()) {
      Error(ad.where.line, s->id, "<action> has no qualifier (S, X, P, N or A)");
      return;
    } else if (q == "P1" || q == "P0" || q == "R" || q == "L" || q == "D" || q == "SD" ||
               q == "DS" || q == "SL" || q == "DL") {
      Error(ad.where.line, s->id,
            "qualifier '" + std::string(q) +
                "' is an IEC 61131-3 qualifier, not part of chart format 1.0 (use S, X, P, N or A)");
      return;
    } else {
      Error(ad.where.line, s->id,
            "unknown qualifier '" + std::string(q) + "' (use S, X, P, N or A)");
      return;
    }
    if (a->FirstChildElement()) Error(ad.where.line, s->id, "<action> holds text only");
    s->actions.push_back(std::move(ad));
  }

  void ReadElement(XMLElement* e, const std::string& parent, ChartDef* def) {
    std::string_view name = e->Name();
    const char* idp = e->Attribute("id");
    std::string id = idp ? idp : "";
    int line = e->GetLineNum();
    if (name == "transition") {
      CheckAttributes(e, {"id", "from", "to", "condition", "priority", "exception", "confirm",
                          "label", "x", "y"}, id);
      TransitionDef t;
      t.id = id;
      t.where.line = line;
      t.parent = parent;
      if (!idp) Error(line, "", "<transition> has no id");
      t.from = SplitIds(e->Attribute("from"));
      t.to = SplitIds(e->Attribute("to"));
      if (const char* c = e->Attribute("condition")) t.condition = c;
      if (auto p = Integer(e, "priority", id)) t.priority = *p;
      t.exception = Bool(e, "exception", false, id);
      t.confirm = Bool(e, "confirm", true, id);
      if (const char* l = e->Attribute("label")) t.label = l;
      ReadLayout(e, &t.layout, id);
      if (e->FirstChildElement()) Error(line, id, "<transition> has no child elements");
      def->transitions.push_back(std::move(t));
      return;
    }
    StepDef s;
    s.id = id;
    s.where.line = line;
    s.parent = parent;
    if (name == "step") s.kind = StepKind::kStep;
    else if (name == "stepchange") s.kind = StepKind::kStepChange;
    else if (name == "ramp") s.kind = StepKind::kRamp;
    else if (name == "functiontable") s.kind = StepKind::kFunctionTable;
    else if (name == "macrostep") s.kind = StepKind::kMacro;
    else {
      Error(line, id,
            "unknown element <" + std::string(name) +
                "> (expected step, stepchange, ramp, functiontable, macrostep or transition)");
      return;
    }
    if (!idp) Error(line, "", "<" + std::string(name) + "> has no id");
    switch (s.kind) {
      case StepKind::kStep:
        CheckAttributes(e, {"id", "initial", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y"}, id);
        break;
      case StepKind::kStepChange:
        CheckAttributes(e, {"id", "initial", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y", "tag", "value"}, id);
        break;
      case StepKind::kRamp:
        CheckAttributes(e, {"id", "initial", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y", "tag", "target", "duration"}, id);
        break;
      case StepKind::kFunctionTable:
        CheckAttributes(e, {"id", "initial", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y", "tag"}, id);
        break;
      case StepKind::kMacro:
        CheckAttributes(e, {"id", "initial", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y", "mode"}, id);
        break;
    }
    s.initial = Bool(e, "initial", false, id);
    s.enter = Bool(e, "enter", false, id);
    s.exit = Bool(e, "exit", false, id);
    s.max_time = Number(e, "max-time", id);
    if (const char* v = e->Attribute("on-timeout")) {
      std::string_view t(v);
      if (t == "alarm") s.on_timeout = TimeoutAction::kAlarm;
      else if (t == "block") s.on_timeout = TimeoutAction::kBlock;
      else BadValue(e, "on-timeout", "alarm or block", id);
    }
    if (const char* l = e->Attribute("label")) s.label = l;
    ReadLayout(e, &s.layout, id);
    if (const char* v = e->Attribute("tag")) s.tag = v;
    if (s.kind == StepKind::kRamp) {
      if (const char* v = e->Attribute("target")) s.value = v;
      if (const char* v = e->Attribute("duration")) s.duration = v;
    } else if (const char* v = e->Attribute("value")) {
      s.value = v;
    }
    if (const char* m = e->Attribute("mode")) {
      s.mode = ParseMode(m);
      if (!s.mode) BadValue(e, "mode", "auto, semi or manual", id);
    }
    if (s.kind != StepKind::kMacro) {
      bool after_action = false;
      for (XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        std::string_view cn = c->Name();
        if (cn == "action") {
          ReadActions(c, &s);
          after_action = true;
        } else if (cn == "point" && s.kind == StepKind::kFunctionTable) {
          if (after_action) Error(c->GetLineNum(), id, "<point> elements come before <action>");
          CheckAttributes(c, {"t", "value"}, id);
          TablePoint p;
          auto t = Number(c, "t", id);
          auto v = Number(c, "value", id);
          if (!c->Attribute("t") || !c->Attribute("value"))
            Error(c->GetLineNum(), id, "<point> needs t and value");
          p.t = t.value_or(0);
          p.value = v.value_or(0);
          s.table.push_back(p);
        } else {
          Error(c->GetLineNum(), id,
                "unexpected <" + std::string(cn) + "> inside <" + std::string(name) + ">");
        }
      }
      def->steps.push_back(std::move(s));
      return;
    }
    // Macro step: its actions, then its inside.
    std::vector<XMLElement*> inside;
    for (XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (std::string_view(c->Name()) == "action") {
        if (!inside.empty()) Error(c->GetLineNum(), id, "<action> of a macro step comes first");
        ReadActions(c, &s);
      } else {
        inside.push_back(c);
      }
    }
    def->steps.push_back(std::move(s));
    for (XMLElement* c : inside) ReadElement(c, id, def);
  }

  std::string file_;
  std::vector<Problem>* problems_;
  int errors_{0};
  bool seen_metadata_{false};
};

// ---- Writer --------------------------------------------------------------------------------

class Writer {
 public:
  explicit Writer(const ChartDef& def) : def_(def) {}

  std::string Write() {
    p_.PushDeclaration("xml version=\"1.0\" encoding=\"UTF-8\"");
    p_.OpenElement("chart");
    p_.PushAttribute("xmlns", kChartNamespace);
    p_.PushAttribute("version", def_.version.c_str());
    p_.PushAttribute("name", def_.name.c_str());
    const ChartOptions defaults;
    if (def_.options.alternatives != defaults.alternatives)
      p_.PushAttribute("alternatives", AlternativePolicyName(def_.options.alternatives));
    if (def_.options.evolution != defaults.evolution)
      p_.PushAttribute("evolution", EvolutionPolicyName(def_.options.evolution));
    if (def_.options.max_iterations != defaults.max_iterations)
      p_.PushAttribute("max-iterations", def_.options.max_iterations);
    if (def_.options.scan_multiple != defaults.scan_multiple)
      p_.PushAttribute("scan-multiple", def_.options.scan_multiple);
    if (!def_.metadata.empty()) {
      p_.OpenElement("metadata");
      tinyxml2::XMLDocument md(true, tinyxml2::PRESERVE_WHITESPACE);
      std::string wrapped = "<m>" + def_.metadata + "</m>";
      if (md.Parse(wrapped.c_str()) == tinyxml2::XML_SUCCESS && md.RootElement()) {
        for (const XMLNode* n = md.RootElement()->FirstChild(); n; n = n->NextSibling())
          n->Accept(&p_);
      }
      p_.CloseElement();
    }
    for (const auto& v : def_.variables) {
      p_.OpenElement("variable");
      p_.PushAttribute("name", v.name.c_str());
      if (v.type != ValueType::kReal) p_.PushAttribute("type", ValueTypeName(v.type));
      if (v.initial != 0) {
        if (v.type == ValueType::kBool)
          p_.PushAttribute("initial", v.initial != 0 ? "true" : "false");
        else
          p_.PushAttribute("initial", FormatNumber(v.initial).c_str());
      }
      p_.CloseElement();
    }
    WriteLevel("");
    p_.CloseElement();
    return p_.CStr();
  }

 private:
  void WriteLevel(const std::string& parent) {
    // Steps and transitions of this level, merged by source line (document order within each
    // list is kept; a chart made in memory has no lines and gets steps first).
    std::vector<std::size_t> steps, transitions;
    for (std::size_t i = 0; i < def_.steps.size(); ++i)
      if (def_.steps[i].parent == parent) steps.push_back(i);
    for (std::size_t i = 0; i < def_.transitions.size(); ++i)
      if (def_.transitions[i].parent == parent) transitions.push_back(i);
    std::size_t a = 0, b = 0;
    while (a < steps.size() || b < transitions.size()) {
      bool take_step;
      if (a == steps.size()) take_step = false;
      else if (b == transitions.size()) take_step = true;
      else {
        int ls = def_.steps[steps[a]].where.line, lt = def_.transitions[transitions[b]].where.line;
        take_step = ls == 0 || lt == 0 ? true : ls <= lt;
      }
      if (take_step) WriteStep(def_.steps[steps[a++]]);
      else WriteTransition(def_.transitions[transitions[b++]]);
    }
  }

  void WriteCommon(const StepDef& s) {
    p_.PushAttribute("id", s.id.c_str());
    if (s.initial) p_.PushAttribute("initial", "true");
    if (s.enter) p_.PushAttribute("enter", "true");
    if (s.exit) p_.PushAttribute("exit", "true");
    if (!s.label.empty()) p_.PushAttribute("label", s.label.c_str());
  }

  void WriteTail(const StepDef& s) {
    if (s.max_time) p_.PushAttribute("max-time", FormatNumber(*s.max_time).c_str());
    if (s.on_timeout == TimeoutAction::kBlock) p_.PushAttribute("on-timeout", "block");
    if (s.layout.x) p_.PushAttribute("x", FormatNumber(*s.layout.x).c_str());
    if (s.layout.y) p_.PushAttribute("y", FormatNumber(*s.layout.y).c_str());
  }

  void WriteActions(const StepDef& s) {
    for (const auto& a : s.actions) {
      p_.OpenElement("action");
      p_.PushAttribute("qualifier", QualifierName(a.qualifier));
      p_.PushText(a.text.c_str());
      p_.CloseElement(true);
    }
  }

  void WriteStep(const StepDef& s) {
    p_.OpenElement(StepKindName(s.kind));
    WriteCommon(s);
    switch (s.kind) {
      case StepKind::kStepChange:
        p_.PushAttribute("tag", s.tag.c_str());
        p_.PushAttribute("value", s.value.c_str());
        break;
      case StepKind::kRamp:
        p_.PushAttribute("tag", s.tag.c_str());
        p_.PushAttribute("target", s.value.c_str());
        p_.PushAttribute("duration", s.duration.c_str());
        break;
      case StepKind::kFunctionTable:
        p_.PushAttribute("tag", s.tag.c_str());
        break;
      case StepKind::kMacro:
        if (s.mode) p_.PushAttribute("mode", ModeName(*s.mode));
        break;
      case StepKind::kStep:
        break;
    }
    WriteTail(s);
    for (const auto& pt : s.table) {
      p_.OpenElement("point");
      p_.PushAttribute("t", FormatNumber(pt.t).c_str());
      p_.PushAttribute("value", FormatNumber(pt.value).c_str());
      p_.CloseElement();
    }
    WriteActions(s);
    if (s.kind == StepKind::kMacro) WriteLevel(s.id);
    p_.CloseElement();
  }

  static std::string JoinIds(const std::vector<std::string>& ids) {
    std::string r;
    for (const auto& id : ids) {
      if (!r.empty()) r += ' ';
      r += id;
    }
    return r;
  }

  void WriteTransition(const TransitionDef& t) {
    p_.OpenElement("transition");
    p_.PushAttribute("id", t.id.c_str());
    p_.PushAttribute("from", JoinIds(t.from).c_str());
    p_.PushAttribute("to", JoinIds(t.to).c_str());
    p_.PushAttribute("condition", t.condition.c_str());
    if (t.priority) p_.PushAttribute("priority", static_cast<int64_t>(*t.priority));
    if (t.exception) p_.PushAttribute("exception", "true");
    if (!t.confirm) p_.PushAttribute("confirm", "false");
    if (!t.label.empty()) p_.PushAttribute("label", t.label.c_str());
    if (t.layout.x) p_.PushAttribute("x", FormatNumber(*t.layout.x).c_str());
    if (t.layout.y) p_.PushAttribute("y", FormatNumber(*t.layout.y).c_str());
    p_.CloseElement();
  }

  const ChartDef& def_;
  tinyxml2::XMLPrinter p_;
};

}  // namespace

std::optional<ChartDef> ParseChartXml(std::string_view xml, const std::string& file,
                                      std::vector<Problem>* problems) {
  Reader r(file, problems);
  auto def = r.Read(xml);
  if (r.errors() > 0) return std::nullopt;
  return def;
}

std::shared_ptr<const Chart> LoadChartXml(std::string_view xml, const ChartBuilder::Options& options,
                                          std::vector<Problem>* problems) {
  Reader r(options.file, problems);
  auto def = r.Read(xml);
  if (!def) return nullptr;  // not well-formed: nothing more can be said
  // Build even when the XML had element-level problems, so that all problems are reported at
  // once; the chart is refused if there was any.
  ChartBuilder b(std::move(*def));
  auto chart = b.Build(options, problems);
  if (r.errors() > 0) return nullptr;
  return chart;
}

std::shared_ptr<const Chart> LoadChartFile(const std::string& path, ChartBuilder::Options options,
                                           std::vector<Problem>* problems) {
  if (options.file.empty()) options.file = path;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    problems->push_back({Problem::Severity::kError, path, 0, "", "cannot open file"});
    return nullptr;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return LoadChartXml(ss.str(), options, problems);
}

std::string WriteChartXml(const ChartDef& def) { return Writer(def).Write(); }

}  // namespace gradeflow::charts

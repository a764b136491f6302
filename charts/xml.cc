#include "charts/xml.h"

#include "base/text.h"
#include "base/file.h"

#include <tinyxml2.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace gradeflow::charts {
namespace {

using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

std::string FormatNumber(double v) { return FormatExact(v); }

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

// tinyxml2 is lenient where XML is not: it takes a bare '<' or '&' in an attribute value, and
// control characters. A chart that other XML tools would refuse is refused here too, with the
// line of the offence. Returns an empty message when the text is acceptable.
std::string CheckCharacters(std::string_view xml, int* line_out) {
  int line = 1;
  auto entity_ok = [&](std::size_t i, std::size_t* end) {
    // xml[i] == '&': a predefined entity or a character reference of an allowed character.
    std::size_t semi = xml.find(';', i);
    if (semi == std::string_view::npos || semi - i > 12) return false;
    std::string_view name = xml.substr(i + 1, semi - i - 1);
    *end = semi;
    if (name == "amp" || name == "lt" || name == "gt" || name == "quot" || name == "apos") return true;
    if (name.size() < 2 || name[0] != '#') return false;
    long code = 0;
    std::string_view digits = name.substr(1);
    int base = 10;
    if (digits[0] == 'x') {
      base = 16;
      digits.remove_prefix(1);
    }
    if (digits.empty()) return false;
    auto r = std::from_chars(digits.data(), digits.data() + digits.size(), code, base);
    if (r.ec != std::errc() || r.ptr != digits.data() + digits.size()) return false;
    return code == 9 || code == 10 || code == 13 || (code >= 0x20 && code <= 0x10FFFF);
  };
  enum class State { kText, kTag, kValue } state = State::kText;
  char quote = 0;
  for (std::size_t i = 0; i < xml.size(); ++i) {
    const char c = xml[i];
    if (c == '\n') ++line;
    if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\r' && c != '\t') {
      *line_out = line;
      char buf[64];
      std::snprintf(buf, sizeof buf, "control character U+%04X is not allowed in XML",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      return buf;
    }
    auto skip_to = [&](std::string_view end) {
      std::size_t k = xml.find(end, i);
      if (k == std::string_view::npos) k = xml.size();
      for (std::size_t j = i; j < k; ++j) line += xml[j] == '\n';
      i = k + end.size() - 1;
    };
    switch (state) {
      case State::kText:
        if (c == '<') {
          if (xml.substr(i, 4) == "<!--") skip_to("-->");
          else if (xml.substr(i, 9) == "<![CDATA[") skip_to("]]>");
          else if (xml.substr(i, 2) == "<?") skip_to("?>");
          else if (xml.substr(i, 2) == "<!") skip_to(">");
          else state = State::kTag;
        } else if (c == '&') {
          std::size_t end = i;
          if (!entity_ok(i, &end)) {
            *line_out = line;
            return "'&' must start an entity reference (write &amp; for '&')";
          }
          i = end;
        }
        break;
      case State::kTag:
        if (c == '"' || c == '\'') {
          quote = c;
          state = State::kValue;
        } else if (c == '>') {
          state = State::kText;
        }
        break;
      case State::kValue:
        if (c == quote) {
          state = State::kTag;
        } else if (c == '<') {
          *line_out = line;
          return "'<' is not allowed in an attribute value (write &lt; for '<')";
        } else if (c == '&') {
          std::size_t end = i;
          if (!entity_ok(i, &end)) {
            *line_out = line;
            return "'&' must start an entity reference (write &amp; for '&', so 'and' rather "
                   "than '&&' in expressions)";
          }
          i = end;
        }
        break;
    }
  }
  return {};
}

std::string XmlErrorText(const tinyxml2::XMLDocument& doc) {
  using tinyxml2::XMLError;
  std::string detail = doc.ErrorStr() ? doc.ErrorStr() : "";
  // tinyxml2 writes "Error=XML_ERROR_X ErrorID=n (0xn) Line number=k: detail".
  auto colon = detail.find(": ");
  detail = detail.rfind("Error=", 0) == 0 && colon != std::string::npos ? detail.substr(colon + 2) : "";
  switch (doc.ErrorID()) {
    case tinyxml2::XML_ERROR_EMPTY_DOCUMENT: return "the document is empty";
    case tinyxml2::XML_ERROR_MISMATCHED_ELEMENT:
      return "a closing tag does not match the open element (" + detail + ")";
    case tinyxml2::XML_ERROR_PARSING_ELEMENT: return "malformed element (" + detail + ")";
    case tinyxml2::XML_ERROR_PARSING_ATTRIBUTE: return "malformed attribute (" + detail + ")";
    case tinyxml2::XML_ERROR_PARSING_TEXT: return "malformed text (" + detail + ")";
    case tinyxml2::XML_ERROR_PARSING_CDATA: return "malformed CDATA section";
    case tinyxml2::XML_ERROR_PARSING_COMMENT: return "malformed comment";
    case tinyxml2::XML_ERROR_PARSING_DECLARATION: return "malformed declaration";
    case tinyxml2::XML_ERROR_PARSING_UNKNOWN: return "malformed markup";
    case tinyxml2::XML_ELEMENT_DEPTH_EXCEEDED:
      return "elements nest too deeply (at most 100 levels of XML elements, so about 98 levels "
             "of macro steps)";
    default: break;
  }
  return detail.empty() ? std::string(doc.ErrorName()) : detail;
}

class Reader {
 public:
  Reader(const std::string& file, std::vector<Problem>* problems)
      : file_(file), problems_(problems) {}

  std::optional<ChartDef> Read(std::string_view xml) {
    tinyxml2::XMLDocument doc(true, tinyxml2::PRESERVE_WHITESPACE);
    if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
      Error(std::max(1, doc.ErrorLineNum()), "", "malformed XML: " + XmlErrorText(doc));
      return std::nullopt;
    }
    int bad_line = 0;
    if (std::string why = CheckCharacters(xml, &bad_line); !why.empty()) {
      Error(bad_line, "", "malformed XML: " + why);
      return std::nullopt;
    }
    XMLElement* root = doc.RootElement();
    if (!root) {
      Error(1, "", "the document has no root element: expected <chart>");
      return std::nullopt;
    }
    if (std::string_view(root->Name()) != "chart") {
      Error(root->GetLineNum(), "",
            std::string("the root element must be <chart>, not <") + root->Name() + ">");
      return std::nullopt;
    }
    ChartDef def;
    const char* ns = root->Attribute("xmlns");
    if (!ns || std::string_view(ns) != kChartNamespace)
      Error(root->GetLineNum(), "",
            std::string("<chart> must declare xmlns=\"") + kChartNamespace + "\"" +
                (ns ? std::string(", not \"") + ns + "\"" : std::string()));
    CheckAttributes(root, {"xmlns", "version", "name", "alternatives", "evolution",
                           "max-iterations", "scan-multiple", "actions"}, "");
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
    for (const auto* a = root->FirstAttribute(); a; a = a->Next()) {
      std::string_view an = a->Name();
      if (an.rfind("xmlns:", 0) == 0) def.namespaces.emplace_back(an.substr(6), a->Value());
    }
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
    if (const char* a = root->Attribute("actions")) {
      std::string_view v(a);
      if (v == "grafchart") def.options.actions = ActionSemantics::kGrafchart;
      else if (v == "iec") def.options.actions = ActionSemantics::kIec;
      else BadValue(root, "actions", "grafchart or iec", "");
    }
    if (auto v = Integer(root, "max-iterations", "")) def.options.max_iterations = static_cast<int>(*v);
    if (auto v = Integer(root, "scan-multiple", "")) def.options.scan_multiple = static_cast<int>(*v);

    bool seen_element = false, seen_variable = false, seen_actions = false;
    CheckNoText(root, "");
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
        if (seen_element)
          Error(e->GetLineNum(), "", "<variable> must come before chart elements");
        else if (seen_actions)
          Error(e->GetLineNum(), "", "<variable> must come before <actions>");
        seen_variable = true;
        ReadVariable(e, &def);
        continue;
      }
      if (name == "actions") {
        if (seen_element || seen_actions)
          Error(e->GetLineNum(), "",
                "<actions> comes once, after the <variable> elements and before chart elements");
        seen_actions = true;
        ReadNamedActions(e, &def);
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

  // Text is allowed only in <action> (and anywhere inside <metadata>).
  void CheckNoText(const XMLElement* e, const std::string& id) {
    for (const XMLNode* n = e->FirstChild(); n; n = n->NextSibling()) {
      const auto* t = n->ToText();
      if (!t || !t->Value()) continue;
      std::string_view v(t->Value());
      if (v.find_first_not_of(" \t\r\n") != std::string_view::npos)
        Error(n->GetLineNum(), id, "unexpected text inside <" + std::string(e->Name()) + ">");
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
    const char* v = e->Attribute(attr);
    if (!v) return std::nullopt;
    std::string_view sv(v);
    std::int64_t out = 0;
    auto r = std::from_chars(sv.data(), sv.data() + sv.size(), out);
    if (sv.empty() || r.ec != std::errc() || r.ptr != sv.data() + sv.size()) {
      BadValue(e, attr, "an integer", id);
      return std::nullopt;
    }
    return out;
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

  // <actions> of an IEC chart: <action name="..">body</action> or <action name=".."/>.
  void ReadNamedActions(const XMLElement* e, ChartDef* def) {
    CheckAttributes(e, {}, "");
    CheckNoText(e, "");
    if (!e->FirstChildElement())
      Error(e->GetLineNum(), "", "<actions> holds no <action name=\"...\">");
    for (const XMLElement* a = e->FirstChildElement(); a; a = a->NextSiblingElement()) {
      const char* n = a->Attribute("name");
      NamedActionDef na;
      na.name = n ? n : "";
      na.where.line = a->GetLineNum();
      if (std::string_view(a->Name()) != "action") {
        Error(na.where.line, "",
              "unexpected <" + std::string(a->Name()) + "> inside <actions> (expected <action>)");
        continue;
      }
      CheckAttributes(a, {"name"}, na.name);
      if (!n) Error(na.where.line, "", "<action> of <actions> has no name");
      if (a->FirstChildElement()) Error(na.where.line, na.name, "<action> holds text only");
      na.body = a->GetText() ? a->GetText() : "";
      def->named_actions.push_back(std::move(na));
    }
  }

  void ReadActions(const XMLElement* e, StepDef* s) {
    const XMLElement* a = e;
    std::string_view q(a->Attribute("qualifier") ? a->Attribute("qualifier") : "");
    CheckAttributes(a, {"qualifier", "action", "duration"}, s->id);
    ActionDef ad;
    ad.where.line = a->GetLineNum();
    ad.text = a->GetText() ? a->GetText() : "";
    if (const char* v = a->Attribute("action")) ad.action = v;
    if (const char* v = a->Attribute("duration")) ad.duration = v;
    // Which qualifiers a chart may use depends on its actions policy: the builder checks that.
    if (auto parsed = ParseQualifier(q)) {
      ad.qualifier = *parsed;
    } else if (q.empty()) {
      Error(ad.where.line, s->id,
            "<action> has no qualifier (S, X, P, N or A; in actions=\"iec\" charts N, R, S, L, "
            "D, P, P1, P0, SD, DS or SL)");
      return;
    } else {
      Error(ad.where.line, s->id,
            "unknown qualifier '" + std::string(q) +
                "' (S, X, P, N or A; in actions=\"iec\" charts N, R, S, L, D, P, P1, P0, SD, DS "
                "or SL" + (q == "DL" ? std::string("; DL is not an IEC 61131-3 qualifier") : "") +
                ")");
      return;
    }
    if (!ad.action.empty() && !IsIdentifier(ad.action))
      BadValue(a, "action", "the name of an action of <actions>", s->id);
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
      CheckNoText(e, id);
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
        CheckAttributes(e, {"id", "initial", "final", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y"}, id);
        break;
      case StepKind::kStepChange:
        CheckAttributes(e, {"id", "initial", "final", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y", "tag", "value"}, id);
        break;
      case StepKind::kRamp:
        CheckAttributes(e, {"id", "initial", "final", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y", "tag", "target", "duration"}, id);
        break;
      case StepKind::kFunctionTable:
        CheckAttributes(e, {"id", "initial", "final", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y", "tag"}, id);
        break;
      case StepKind::kMacro:
        CheckAttributes(e, {"id", "initial", "final", "enter", "exit", "max-time", "on-timeout", "label",
                            "x", "y", "mode"}, id);
        break;
    }
    s.initial = Bool(e, "initial", false, id);
    s.final = Bool(e, "final", false, id);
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
    CheckNoText(e, id);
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

/// A small XML printer: indentation, escaping that survives any conforming reader (line breaks
/// and tabs in attribute values as character references, carriage returns everywhere).
class XmlOut {
 public:
  void Declaration() { out_ += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"; }
  void Open(const char* name) {
    FinishStart(true);
    Indent();
    out_ += '<';
    out_ += name;
    stack_.push_back(name);
    start_open_ = true;
    has_text_ = false;
  }
  void Attr(const char* name, const std::string& value) {
    out_ += ' ';
    out_ += name;
    out_ += "=\"";
    Escape(value, true);
    out_ += '"';
  }
  void Attr(const char* name, const char* value) { Attr(name, std::string(value)); }
  void Text(const std::string& text) {
    FinishStart(false);
    Escape(text, false);
    has_text_ = true;
  }
  void Raw(const std::string& xml) {
    FinishStart(false);
    out_ += xml;
    has_text_ = true;
  }
  void Close() {
    const std::string name = stack_.back();
    stack_.pop_back();
    if (start_open_) {
      out_ += "/>\n";
      start_open_ = false;
    } else {
      if (!has_text_) Indent();
      out_ += "</" + name + ">\n";
    }
    has_text_ = false;
  }
  std::string Take() { return std::move(out_); }

 private:
  void FinishStart(bool newline) {
    if (!start_open_) return;
    out_ += newline ? ">\n" : ">";
    start_open_ = false;
  }
  void Indent() { out_.append(2 * stack_.size(), ' '); }
  void Escape(const std::string& s, bool attribute) {
    for (char ch : s) {
      switch (ch) {
        case '&': out_ += "&amp;"; break;
        case '<': out_ += "&lt;"; break;
        case '>': out_ += "&gt;"; break;
        case '"': out_ += attribute ? "&quot;" : "\""; break;
        case '\r': out_ += "&#13;"; break;
        case '\n': out_ += attribute ? "&#10;" : "\n"; break;
        case '\t': out_ += attribute ? "&#9;" : "\t"; break;
        default: out_ += ch;
      }
    }
  }
  std::string out_;
  std::vector<std::string> stack_;
  bool start_open_{false};
  bool has_text_{false};
};

class Writer {
 public:
  explicit Writer(const ChartDef& def) : def_(def) {}

  std::string Write() {
    p_.Declaration();
    p_.Open("chart");
    p_.Attr("xmlns", kChartNamespace);
    for (const auto& [prefix, uri] : def_.namespaces) p_.Attr(("xmlns:" + prefix).c_str(), uri);
    p_.Attr("version", def_.version);
    p_.Attr("name", def_.name);
    const ChartOptions defaults;
    if (def_.options.alternatives != defaults.alternatives)
      p_.Attr("alternatives", AlternativePolicyName(def_.options.alternatives));
    if (def_.options.evolution != defaults.evolution)
      p_.Attr("evolution", EvolutionPolicyName(def_.options.evolution));
    if (def_.options.max_iterations != defaults.max_iterations)
      p_.Attr("max-iterations", std::to_string(def_.options.max_iterations));
    if (def_.options.scan_multiple != defaults.scan_multiple)
      p_.Attr("scan-multiple", std::to_string(def_.options.scan_multiple));
    if (def_.options.actions != defaults.actions)
      p_.Attr("actions", ActionSemanticsName(def_.options.actions));
    if (!def_.metadata.empty()) {
      p_.Open("metadata");
      p_.Raw(def_.metadata);
      p_.Close();
    }
    for (const auto& v : def_.variables) {
      p_.Open("variable");
      p_.Attr("name", v.name);
      if (v.type != ValueType::kReal) p_.Attr("type", ValueTypeName(v.type));
      if (v.initial != 0) {
        if (v.type == ValueType::kBool)
          p_.Attr("initial", v.initial != 0 ? "true" : "false");
        else
          p_.Attr("initial", FormatNumber(v.initial));
      }
      p_.Close();
    }
    if (!def_.named_actions.empty()) {
      p_.Open("actions");
      for (const auto& na : def_.named_actions) {
        p_.Open("action");
        p_.Attr("name", na.name);
        if (!na.body.empty()) p_.Text(na.body);
        p_.Close();
      }
      p_.Close();
    }
    WriteLevel("");
    p_.Close();
    return p_.Take();
  }

 private:
  // The smallest transition index inside a macro step (at any depth), or SIZE_MAX.
  std::size_t FirstTransitionInside(const std::string& macro) const {
    std::size_t first = SIZE_MAX;
    std::vector<std::string> levels{macro};
    while (!levels.empty()) {
      std::string level = levels.back();
      levels.pop_back();
      for (std::size_t i = 0; i < def_.transitions.size(); ++i)
        if (def_.transitions[i].parent == level) first = std::min(first, i);
      for (const auto& s : def_.steps)
        if (s.parent == level && s.kind == StepKind::kMacro) levels.push_back(s.id);
    }
    return first;
  }

  void WriteLevel(const std::string& parent) {
    // Steps and transitions of this level, interleaved so that reading the file gives the
    // same lists: by source line when the chart was read from a file; otherwise a transition
    // goes before a macro step whose inside holds a transition listed after it.
    std::vector<std::size_t> steps, transitions;
    for (std::size_t i = 0; i < def_.steps.size(); ++i)
      if (def_.steps[i].parent == parent) steps.push_back(i);
    for (std::size_t i = 0; i < def_.transitions.size(); ++i)
      if (def_.transitions[i].parent == parent) transitions.push_back(i);
    std::size_t a = 0, b = 0;
    while (a < steps.size() || b < transitions.size()) {
      bool take_step;
      if (a == steps.size()) {
        take_step = false;
      } else if (b == transitions.size()) {
        take_step = true;
      } else {
        const StepDef& s = def_.steps[steps[a]];
        int ls = s.where.line, lt = def_.transitions[transitions[b]].where.line;
        if (ls > 0 && lt > 0)
          take_step = ls <= lt;
        else
          take_step = s.kind != StepKind::kMacro || transitions[b] > FirstTransitionInside(s.id);
      }
      if (take_step)
        WriteStep(def_.steps[steps[a++]]);
      else
        WriteTransition(def_.transitions[transitions[b++]]);
    }
  }

  void WriteStep(const StepDef& s) {
    p_.Open(StepKindName(s.kind));
    p_.Attr("id", s.id);
    if (s.initial) p_.Attr("initial", "true");
    if (s.final) p_.Attr("final", "true");
    if (s.enter) p_.Attr("enter", "true");
    if (s.exit) p_.Attr("exit", "true");
    if (!s.label.empty()) p_.Attr("label", s.label);
    switch (s.kind) {
      case StepKind::kStepChange:
        p_.Attr("tag", s.tag);
        p_.Attr("value", s.value);
        break;
      case StepKind::kRamp:
        p_.Attr("tag", s.tag);
        p_.Attr("target", s.value);
        p_.Attr("duration", s.duration);
        break;
      case StepKind::kFunctionTable:
        p_.Attr("tag", s.tag);
        break;
      case StepKind::kMacro:
        if (s.mode) p_.Attr("mode", ModeName(*s.mode));
        break;
      case StepKind::kStep:
        break;
    }
    if (s.max_time) p_.Attr("max-time", FormatNumber(*s.max_time));
    if (s.on_timeout == TimeoutAction::kBlock) p_.Attr("on-timeout", "block");
    if (s.layout.x) p_.Attr("x", FormatNumber(*s.layout.x));
    if (s.layout.y) p_.Attr("y", FormatNumber(*s.layout.y));
    for (const auto& pt : s.table) {
      p_.Open("point");
      p_.Attr("t", FormatNumber(pt.t));
      p_.Attr("value", FormatNumber(pt.value));
      p_.Close();
    }
    for (const auto& a : s.actions) {
      p_.Open("action");
      p_.Attr("qualifier", QualifierName(a.qualifier));
      if (!a.action.empty()) p_.Attr("action", a.action);
      if (!a.duration.empty()) p_.Attr("duration", a.duration);
      if (!a.text.empty() || a.action.empty()) p_.Text(a.text);
      p_.Close();
    }
    if (s.kind == StepKind::kMacro) WriteLevel(s.id);
    p_.Close();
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
    p_.Open("transition");
    p_.Attr("id", t.id);
    p_.Attr("from", JoinIds(t.from));
    p_.Attr("to", JoinIds(t.to));
    p_.Attr("condition", t.condition);
    if (t.priority) p_.Attr("priority", std::to_string(*t.priority));
    if (t.exception) p_.Attr("exception", "true");
    if (!t.confirm) p_.Attr("confirm", "false");
    if (!t.label.empty()) p_.Attr("label", t.label);
    if (t.layout.x) p_.Attr("x", FormatNumber(*t.layout.x));
    if (t.layout.y) p_.Attr("y", FormatNumber(*t.layout.y));
    p_.Close();
  }

  const ChartDef& def_;
  XmlOut p_;
};

}  // namespace

std::optional<ChartDef> ParseChartXml(std::string_view xml, const std::string& file,
                                      std::vector<Problem>* problems) {
  Reader r(file, problems);
  auto def = r.Read(xml);
  if (r.errors() > 0) return std::nullopt;
  return def;
}

namespace {
// Builds even when the XML had element-level problems, so that all problems are reported at
// once; the chart is refused if there was any.
std::shared_ptr<const Chart> BuildRead(const Reader& r, std::optional<ChartDef> def,
                                       const ChartBuilder::Options& options,
                                       std::vector<Problem>* problems) {
  if (!def) return nullptr;  // not well-formed: nothing more can be said
  ChartBuilder b(std::move(*def));
  auto chart = b.Build(options, problems);
  if (r.errors() > 0) return nullptr;
  return chart;
}
}  // namespace

std::shared_ptr<const Chart> LoadChartXml(std::string_view xml, const ChartBuilder::Options& options,
                                          std::vector<Problem>* problems) {
  Reader r(options.file, problems);
  auto def = r.Read(xml);
  return BuildRead(r, std::move(def), options, problems);
}

std::shared_ptr<const Chart> LoadChartFile(const std::string& path, ChartBuilder::Options options,
                                           std::vector<Problem>* problems) {
  if (options.file.empty()) options.file = path;
  std::string text;
  if (std::string why; !ReadTextFile(path, &text, &why)) {
    problems->push_back({Problem::Severity::kError, path, 0, "", why});
    return nullptr;
  }
  // Parse, then let the text go before the chart is built: the peak memory of a large chart is
  // its definition plus its compiled form, not the file as well.
  Reader r(options.file, problems);
  auto def = r.Read(text);
  std::string().swap(text);
  return BuildRead(r, std::move(def), options, problems);
}

std::string WriteChartXml(const ChartDef& def) { return Writer(def).Write(); }

}  // namespace gradeflow::charts

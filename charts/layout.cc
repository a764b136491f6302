#include "charts/layout.h"
#include "base/text.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <utility>

namespace gradeflow::charts {
namespace {

using Json = nlohmann::ordered_json;

std::size_t U(std::ptrdiff_t i) { return static_cast<std::size_t>(i); }

std::string Num(double v) { return FormatSignificant(v, 6); }

std::string Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

/// A number literal as written, shortened ("2.6209" stays, "3.0" → "3"); other text as is.
std::string ValueText(std::string_view text) {
  std::string t = Trim(text);
  if (t.empty()) return t;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end && *end == '\0' && std::isfinite(v)) return Num(v);
  return t;
}

// ---- Condition text ------------------------------------------------------------------------

struct Token {
  enum class Kind : std::uint8_t { kName, kNumber, kOp, kOpen, kClose, kComma } kind{};
  std::string text;
  std::size_t begin{0}, end{0};
};

std::vector<Token> Tokenize(std::string_view s) {
  std::vector<Token> out;
  std::size_t i = 0;
  auto is_name_start = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; };
  auto is_name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  while (i < s.size()) {
    const char c = s[i];
    if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
    Token t;
    t.begin = i;
    if (is_name_start(c)) {
      t.kind = Token::Kind::kName;
      while (i < s.size() && (is_name_char(s[i]) ||
                              (s[i] == '.' && i + 1 < s.size() && is_name_start(s[i + 1]))))
        ++i;
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               (c == '.' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      t.kind = Token::Kind::kNumber;
      while (i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.')) ++i;
      if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        std::size_t j = i + 1;
        if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
        if (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) {
          i = j;
          while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
        }
      }
    } else if (c == '(') {
      t.kind = Token::Kind::kOpen;
      ++i;
    } else if (c == ')') {
      t.kind = Token::Kind::kClose;
      ++i;
    } else if (c == ',') {
      t.kind = Token::Kind::kComma;
      ++i;
    } else {
      t.kind = Token::Kind::kOp;
      static const char* two[] = {">=", "<=", "==", "!=", "&&", "||"};
      bool matched = false;
      for (const char* op : two)
        if (s.substr(i, 2) == op) { i += 2; matched = true; break; }
      if (!matched) ++i;
    }
    t.end = i;
    t.text = std::string(s.substr(t.begin, t.end - t.begin));
    out.push_back(std::move(t));
  }
  return out;
}

bool IsAnd(const Token& t) {
  return (t.kind == Token::Kind::kName && t.text == "and") ||
         (t.kind == Token::Kind::kOp && t.text == "&&");
}
bool IsOr(const Token& t) {
  return (t.kind == Token::Kind::kName && t.text == "or") ||
         (t.kind == Token::Kind::kOp && t.text == "||");
}

/// Splits "S1.t" into ("S1", "t"); false when there is no dot.
bool SplitAttribute(const std::string& name, std::string* object, std::string* attribute) {
  const auto dot = name.rfind('.');
  if (dot == std::string::npos) return false;
  *object = name.substr(0, dot);
  *attribute = name.substr(dot + 1);
  return true;
}

using StepTest = std::function<bool(const std::string&)>;

std::string PlainText(const std::vector<Token>& tk, std::size_t b, std::size_t e,
                      const StepTest& is_step);

/// Index of the token closing the parenthesis opened at `open`, or `e` when unbalanced.
std::size_t Closing(const std::vector<Token>& tk, std::size_t open, std::size_t e) {
  int depth = 0;
  for (std::size_t i = open; i < e; ++i) {
    if (tk[i].kind == Token::Kind::kOpen) ++depth;
    if (tk[i].kind == Token::Kind::kClose && --depth == 0) return i;
  }
  return e;
}

std::string PlainText(const std::vector<Token>& tk, std::size_t b, std::size_t e,
                      const StepTest& is_step) {
  std::string out;
  bool space_before = false;  // whether the next word needs a space before it
  auto emit = [&](const std::string& w, bool glue_left = false, bool glue_right = false) {
    if (!out.empty() && space_before && !glue_left) out += ' ';
    out += w;
    space_before = !glue_right;
  };
  for (std::size_t i = b; i < e; ++i) {
    const Token& t = tk[i];
    std::string obj, attr;
    const bool step_attr = t.kind == Token::Kind::kName && SplitAttribute(t.text, &obj, &attr) &&
                           (attr == "t" || attr == "x" || attr == "n") && is_step(obj);
    if (step_attr && attr == "t" && i + 2 < e &&
        tk[i + 1].kind == Token::Kind::kOp &&
        (tk[i + 1].text == ">=" || tk[i + 1].text == ">") &&
        tk[i + 2].kind == Token::Kind::kNumber) {
      emit(obj + " active " + (tk[i + 1].text == ">=" ? "≥ " : "> ") + ValueText(tk[i + 2].text) +
           " s");
      i += 2;
      continue;
    }
    if (step_attr) {
      if (attr == "t") emit("time in " + obj);
      else if (attr == "x") emit(obj + " active");
      else emit("activations of " + obj);
      continue;
    }
    if (t.kind == Token::Kind::kName && t.text == "abs" && i + 1 < e &&
        tk[i + 1].kind == Token::Kind::kOpen) {
      const std::size_t c = Closing(tk, i + 1, e);
      if (c < e) {
        emit("|" + PlainText(tk, i + 2, c, is_step) + "|");
        i = c;
        continue;
      }
    }
    if (IsAnd(t)) { emit("and"); continue; }
    if (IsOr(t)) { emit("or"); continue; }
    if ((t.kind == Token::Kind::kName && t.text == "not") ||
        (t.kind == Token::Kind::kOp && t.text == "!")) {
      emit("not");
      continue;
    }
    if (t.kind == Token::Kind::kOp) {
      static const std::map<std::string, std::string> ops = {
          {">=", "≥"}, {"<=", "≤"}, {"!=", "≠"}, {"==", "="}, {"-", "−"}};
      const bool unary = t.text == "-" &&
                         (i == b || tk[i - 1].kind == Token::Kind::kOp ||
                          tk[i - 1].kind == Token::Kind::kOpen ||
                          tk[i - 1].kind == Token::Kind::kComma || IsAnd(tk[i - 1]) ||
                          IsOr(tk[i - 1]));
      auto it = ops.find(t.text);
      const std::string w = it == ops.end() ? t.text : it->second;
      if (unary) emit(w, false, true);
      else emit(w);
      continue;
    }
    if (t.kind == Token::Kind::kOpen) {
      const bool call = i > b && tk[i - 1].kind == Token::Kind::kName && !IsAnd(tk[i - 1]) &&
                        !IsOr(tk[i - 1]) && tk[i - 1].text != "not";
      emit("(", call, true);
      continue;
    }
    if (t.kind == Token::Kind::kClose) { emit(")", true); continue; }
    if (t.kind == Token::Kind::kComma) { emit(",", true); continue; }
    if (t.kind == Token::Kind::kNumber) { emit(ValueText(t.text)); continue; }
    emit(t.text);
  }
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> PartRanges(const std::vector<Token>& tk) {
  std::vector<std::pair<std::size_t, std::size_t>> parts;
  int depth = 0;
  bool splittable = true;
  std::size_t begin = 0;
  for (std::size_t i = 0; i < tk.size(); ++i) {
    if (tk[i].kind == Token::Kind::kOpen) ++depth;
    if (tk[i].kind == Token::Kind::kClose) --depth;
    if (depth == 0 && (IsOr(tk[i]) || tk[i].text == "?" || tk[i].text == ":")) splittable = false;
  }
  if (!splittable || tk.empty()) {
    if (!tk.empty()) parts.emplace_back(0, tk.size());
    return parts;
  }
  depth = 0;
  for (std::size_t i = 0; i < tk.size(); ++i) {
    if (tk[i].kind == Token::Kind::kOpen) ++depth;
    if (tk[i].kind == Token::Kind::kClose) --depth;
    if (depth == 0 && IsAnd(tk[i])) {
      if (i > begin) parts.emplace_back(begin, i);
      begin = i + 1;
    }
  }
  if (begin < tk.size()) parts.emplace_back(begin, tk.size());
  return parts;
}

// ---- Step text -----------------------------------------------------------------------------

std::string Unit(const TagCatalog* catalog, const std::string& tag) {
  if (!catalog) return "";
  const auto* e = catalog->Find(tag);
  return e && !e->unit.empty() ? " " + e->unit : "";
}

/// A tag as people read it ("LC2.ff (u1)").
std::string Say(const TagCatalog* catalog, const std::string& tag) {
  return catalog ? catalog->Say(tag) : tag;
}

/// A value written for a tag: a number rounded to the tag's resolution, with its unit; an
/// expression as written.
std::string SayNumber(const TagCatalog* catalog, const std::string& tag, std::string_view text) {
  double v = 0;
  const std::string t = Trim(text);
  if (!ParseNumber(t, &v)) return t;
  const auto* e = catalog ? catalog->Find(tag) : nullptr;
  return e && e->resolution > 0 ? FormatResolved(v, e->resolution) : Num(v);
}
std::string SayValue(const TagCatalog* catalog, const std::string& tag, std::string_view text) {
  return SayNumber(catalog, tag, text) + Unit(catalog, tag);
}

/// A time in seconds as people read it: whole seconds from 10 s on ("14 s"), else tenths.
std::string SaySeconds(std::string_view text) {
  double v = 0;
  const std::string t = Trim(text);
  if (!ParseNumber(t, &v)) return t + " s";
  return FormatResolved(v, std::abs(v) >= 10 ? 1 : 0.1) + " s";
}

/// `a = 1; b = c + 2` as (target, value) pairs; empty when some statement is not a plain
/// assignment to a tag name.
std::vector<std::pair<std::string, std::string>> Assignments(std::string_view text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t b = 0;
  while (b <= text.size()) {
    std::size_t e = text.find(';', b);
    if (e == std::string_view::npos) e = text.size();
    const std::string st = Trim(text.substr(b, e - b));
    b = e + 1;
    if (st.empty()) continue;
    const std::size_t eq = st.find('=');
    if (eq == std::string::npos || eq + 1 >= st.size() || st[eq + 1] == '=') return {};
    const std::string lhs = Trim(std::string_view(st).substr(0, eq));
    if (!IsTagName(lhs)) return {};
    out.emplace_back(lhs, Trim(std::string_view(st).substr(eq + 1)));
  }
  return out;
}

/// "LC2.ff (u1) to 2.62 V, LC1.sp to 9 cm" for a list of assignments.
std::string SayAssignments(const TagCatalog* catalog,
                           const std::vector<std::pair<std::string, std::string>>& as) {
  std::string out;
  for (const auto& [tag, value] : as)
    out += (out.empty() ? "" : ", ") + Say(catalog, tag) + " to " + SayValue(catalog, tag, value);
  return out;
}

std::string StepText(const ChartDef& def, const StepDef& s, const TagCatalog* catalog) {
  switch (s.kind) {
    case StepKind::kStepChange:
      return "set " + Say(catalog, s.tag) + " to " + SayValue(catalog, s.tag, s.value);
    case StepKind::kRamp: {
      // A ramp that first sets its own tag (the optimizer's jump at a switching time) says so.
      for (const auto& a : s.actions) {
        if (a.qualifier != Qualifier::kS || def.options.actions == ActionSemantics::kIec) continue;
        const auto as = Assignments(a.text);
        if (as.size() == 1 && as[0].first == s.tag)
          return Say(catalog, s.tag) + " to " + SayValue(catalog, s.tag, as[0].second) +
                 ", then ramp to " + SayValue(catalog, s.tag, s.value) + " over " +
                 SaySeconds(s.duration);
      }
      return "ramp " + Say(catalog, s.tag) + " to " + SayValue(catalog, s.tag, s.value) +
             " over " + SaySeconds(s.duration);
    }
    case StepKind::kFunctionTable: {
      if (s.table.empty()) return Say(catalog, s.tag) + " follows an empty table";
      // The ends, and the lowest or highest point when the table passes beyond them.
      const double a = s.table.front().value, b = s.table.back().value;
      double lo = a, hi = a;
      for (const auto& p : s.table) lo = std::min(lo, p.value), hi = std::max(hi, p.value);
      auto n = [&](double v) { return SayNumber(catalog, s.tag, FormatExact(v)); };
      std::string via;
      if (n(lo) != n(std::min(a, b))) via = "lowest " + SayValue(catalog, s.tag, FormatExact(lo));
      if (n(hi) != n(std::max(a, b)))
        via += (via.empty() ? "" : ", ") + std::string("highest ") + SayValue(catalog, s.tag, FormatExact(hi));
      return Say(catalog, s.tag) + " follows a table " + n(a) + " → " +
             SayValue(catalog, s.tag, FormatExact(b)) + " over " +
             SaySeconds(FormatExact(s.table.back().t)) + (via.empty() ? "" : " (" + via + ")");
    }
    case StepKind::kMacro: {
      int steps = 0;
      for (const auto& o : def.steps) steps += o.parent == s.id ? 1 : 0;
      return "sub-chart of " + std::to_string(steps) + (steps == 1 ? " step" : " steps");
    }
    case StepKind::kStep: {
      std::string out;
      for (const auto& a : s.actions) {
        std::string t = Trim(a.text);
        while (!t.empty() && t.back() == ';') t.pop_back();
        if (def.options.actions == ActionSemantics::kIec) {
          // IEC action block: "N Fill", "L pump for 5 s", "P1 count = count + 1".
          const std::string what = a.action.empty() ? t : a.action;
          if (what.empty()) continue;
          std::string w = std::string(QualifierName(a.qualifier)) + " " + what;
          if (!a.duration.empty()) {
            const char* how = a.qualifier == Qualifier::kL || a.qualifier == Qualifier::kSL
                                  ? " for "
                                  : " after ";
            w += how + ValueText(a.duration) + " s";
          }
          out += (out.empty() ? "" : "; ") + w;
          continue;
        }
        if (t.empty()) continue;
        std::string w;
        const auto as = Assignments(t);
        switch (a.qualifier) {
          case Qualifier::kS: w = as.empty() ? t : "set " + SayAssignments(catalog, as); break;
          case Qualifier::kX: w = "on exit " + t; break;
          case Qualifier::kP: w = "while active " + t; break;
          case Qualifier::kN: w = t + " on while active"; break;
          case Qualifier::kA: w = "on abort " + t; break;
          default: w = std::string(QualifierName(a.qualifier)) + " " + t; break;
        }
        out += (out.empty() ? "" : "; ") + w;
      }
      return out;
    }
  }
  return "";
}

// ---- Layered layout ------------------------------------------------------------------------

struct Node {
  bool is_step{true};
  std::size_t index{0};  // into LevelLayout::steps or ::transitions
  std::vector<std::size_t> succ, pred;          // forward edges
  std::vector<std::size_t> back_succ;           // back edges
  int rank{0};
  double width{1};
  double x{0}, y{0};
  std::size_t order{0};  // DFS preorder
  /// A final step, or a transition that leads only to final steps: a branch where the sequence
  /// ends (a chart's start checks), drawn in a narrower column.
  bool narrow{false};
  bool narrow_column{false};  ///< placed in a column of narrow nodes (its box is narrower)
};

/// The width of a column of narrow nodes, as a part of LayoutMetrics::column.
constexpr double kNarrowColumn = 0.8;
/// The page's estimate of a character's width in a transition's words (web/static/js/chart.js
/// `charsIn`), in px.
constexpr double kCharWidth = 6.3;

/// Minimises the squared distance to `desired` (already sorted) with neighbours at least `gap`
/// apart (isotonic regression by pooling adjacent violators).
std::vector<double> Separate(const std::vector<double>& desired, double gap) {
  struct Block { double sum; std::size_t n; };
  std::vector<Block> blocks;
  for (std::size_t i = 0; i < desired.size(); ++i) {
    blocks.push_back({desired[i] - static_cast<double>(i) * gap, 1});
    while (blocks.size() > 1) {
      const Block& a = blocks[blocks.size() - 2];
      const Block& c = blocks.back();
      if (a.sum / static_cast<double>(a.n) <= c.sum / static_cast<double>(c.n)) break;
      Block m{a.sum + c.sum, a.n + c.n};
      blocks.pop_back();
      blocks.back() = m;
    }
  }
  std::vector<double> out;
  for (const auto& bl : blocks)
    for (std::size_t k = 0; k < bl.n; ++k)
      out.push_back(bl.sum / static_cast<double>(bl.n) +
                    static_cast<double>(out.size()) * gap);
  return out;
}

/// The level's boxes (its steps) and bars (its transitions), and the graph between them: one
/// node per step, then one per transition, in document order.
std::vector<Node> LevelNodes(const Chart& chart, const std::string& macro, const LayoutMetrics& m,
                             const TagCatalog* catalog, LevelLayout* level) {
  const ChartDef& def = chart.def();
  std::map<std::string, std::size_t> step_node;  // step id → node
  std::vector<Node> nodes;
  for (const auto& s : def.steps) {
    if (s.parent != macro) continue;
    StepBox b;
    b.id = s.id;
    b.kind = s.kind;
    b.w = m.step_width;
    b.h = m.step_height;
    b.initial = s.initial;
    b.enter = s.enter;
    b.exit = s.exit;
    b.final = s.final;
    b.has_max_time = s.max_time.has_value();
    b.max_time = s.max_time.value_or(0);
    b.label = s.label;
    b.text = StepText(def, s, catalog);
    if (s.kind == StepKind::kStepChange || s.kind == StepKind::kRamp || s.kind == StepKind::kFunctionTable)
      b.tag = s.tag;
    Node n;
    n.is_step = true;
    n.narrow = s.final;
    n.index = level->steps.size();
    step_node[s.id] = nodes.size();
    nodes.push_back(n);
    level->steps.push_back(std::move(b));
  }
  auto is_step = [&](const std::string& id) { return chart.FindStep(id) != kNone; };
  for (const auto& t : def.transitions) {
    if (t.parent != macro) continue;
    TransitionBar b;
    b.id = t.id;
    b.w = m.transition_width;
    b.condition = t.condition;
    b.exception = t.exception;
    b.confirm = t.confirm;
    b.label = t.label;
    b.from = t.from;
    b.to = t.to;
    const auto tk = Tokenize(t.condition);
    for (const auto& [pb, pe] : PartRanges(tk)) {
      ConditionPart p;
      p.source = t.condition.substr(tk[pb].begin, tk[pe - 1].end - tk[pb].begin);
      p.text = PlainText(tk, pb, pe, is_step);
      b.parts.push_back(std::move(p));
    }
    if (tk.size() == 3 && t.from.size() == 1 && tk[0].text == t.from[0] + ".t" &&
        (tk[1].text == ">=" || tk[1].text == ">") && tk[2].kind == Token::Kind::kNumber) {
      b.is_hold = true;
      b.hold_seconds = std::strtod(tk[2].text.c_str(), nullptr);
      b.text = "hold " + ValueText(tk[2].text) + " s";
    } else if (tk.size() == 1 && tk[0].text == "true") {
      b.text = "immediately";
    } else {
      b.text = PlainText(tk, 0, tk.size(), is_step);
    }
    const std::size_t tn = nodes.size();
    Node n;
    n.is_step = false;
    n.narrow = !t.to.empty();
    for (const auto& st : t.to) {
      const Index si = chart.FindStep(st);
      n.narrow = n.narrow && si != kNone && def.steps[static_cast<std::size_t>(si)].final;
    }
    n.index = level->transitions.size();
    nodes.push_back(n);
    for (const auto& f : t.from) {
      auto it = step_node.find(f);
      if (it != step_node.end()) nodes[it->second].succ.push_back(tn);
    }
    for (const auto& st : t.to) {
      auto it = step_node.find(st);
      if (it != step_node.end()) nodes[tn].succ.push_back(it->second);
    }
    level->transitions.push_back(std::move(b));
  }
  return nodes;
}

/// Depth-first search from the initial (or enter) steps: preorder, and back edges split off
/// (they are drawn as links on the left); then the forward predecessors. @returns the nodes in
/// a topological order (Kahn, ties by preorder), after ranking each by its longest path.
std::vector<std::size_t> OrderAndRank(const LevelLayout& level, bool top, std::vector<Node>* np) {
  std::vector<Node>& nodes = *np;
  const std::size_t N = nodes.size();
  std::vector<int> color(N, 0);
  std::size_t counter = 0;
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < N; ++i) {
    if (!nodes[i].is_step) continue;
    const StepBox& b = level.steps[nodes[i].index];
    if (top ? b.initial : b.enter) roots.push_back(i);
  }
  for (std::size_t i = 0; i < N; ++i) roots.push_back(i);
  std::vector<std::vector<std::size_t>> forward(N);
  for (std::size_t r : roots) {
    if (color[r] != 0) continue;
    std::vector<std::pair<std::size_t, std::size_t>> stack{{r, 0}};
    color[r] = 1;
    nodes[r].order = counter++;
    while (!stack.empty()) {
      auto& [v, k] = stack.back();
      if (k == nodes[v].succ.size()) {
        color[v] = 2;
        stack.pop_back();
        continue;
      }
      const std::size_t w = nodes[v].succ[k++];
      if (color[w] == 1) {
        nodes[v].back_succ.push_back(w);
      } else {
        forward[v].push_back(w);
        if (color[w] == 0) {
          color[w] = 1;
          nodes[w].order = counter++;
          stack.emplace_back(w, 0);
        }
      }
    }
  }
  for (std::size_t v = 0; v < N; ++v) {
    nodes[v].succ = forward[v];
    for (std::size_t w : forward[v]) nodes[w].pred.push_back(v);
  }
  std::vector<std::size_t> indeg(N), topo;
  for (std::size_t v = 0; v < N; ++v) indeg[v] = nodes[v].pred.size();
  auto by_order = [&](std::size_t a, std::size_t b) { return nodes[a].order > nodes[b].order; };
  std::vector<std::size_t> ready;
  for (std::size_t v = 0; v < N; ++v)
    if (indeg[v] == 0) ready.push_back(v);
  while (!ready.empty()) {
    std::sort(ready.begin(), ready.end(), by_order);
    const std::size_t v = ready.back();
    ready.pop_back();
    topo.push_back(v);
    for (std::size_t w : nodes[v].succ)
      if (--indeg[w] == 0) ready.push_back(w);
  }
  for (std::size_t v : topo) {
    int r = nodes[v].is_step ? 0 : 1;
    for (std::size_t p : nodes[v].pred) r = std::max(r, nodes[p].rank + 1);
    nodes[v].rank = r;
  }
  return topo;
}

/// The branches a node owns: its successors with no other predecessor.
std::vector<std::size_t> Owned(const std::vector<Node>& nodes, std::size_t v) {
  std::vector<std::size_t> o;
  for (std::size_t w : nodes[v].succ)
    if (nodes[w].pred.size() == 1) o.push_back(w);
  return o;
}

/// Width of each branch (in columns): the sum of the branches it owns, at least 1.
void BranchWidths(const std::vector<std::size_t>& topo, std::vector<Node>* np) {
  std::vector<Node>& nodes = *np;
  for (auto it = topo.rbegin(); it != topo.rend(); ++it) {
    double sum = 0;
    for (std::size_t w : Owned(nodes, *it)) sum += nodes[w].width;
    nodes[*it].width = std::max(1.0, sum);
  }
}

/// The chart's own positions, when every element of the level has them and no two coincide,
/// scaled to the metrics' column and pitch. @returns false (nothing set) otherwise.
bool ExplicitPositions(const ChartDef& def, const std::string& macro, const LayoutMetrics& m,
                       std::vector<Node>* np) {
  std::vector<Node>& nodes = *np;
  const std::size_t N = nodes.size();
  {
    std::set<std::pair<double, double>> seen;
    bool all = true;
    for (const auto& s : def.steps)
      if (s.parent == macro) all = all && s.layout.x && s.layout.y && seen.insert({*s.layout.x, *s.layout.y}).second;
    for (const auto& t : def.transitions)
      if (t.parent == macro) all = all && t.layout.x && t.layout.y && seen.insert({*t.layout.x, *t.layout.y}).second;
    if (!all) return false;
  }
  std::vector<std::pair<double, double>> xy;
  for (const auto& s : def.steps)
    if (s.parent == macro) xy.emplace_back(*s.layout.x, *s.layout.y);
  for (const auto& t : def.transitions)
    if (t.parent == macro) xy.emplace_back(*t.layout.x, *t.layout.y);
  // xy follows node order: steps first, then transitions, as nodes were made.
  double min_dx = std::numeric_limits<double>::infinity();
  double min_dy = std::numeric_limits<double>::infinity();
  std::vector<double> ys;
  for (std::size_t i = 0; i < N; ++i) {
    ys.push_back(xy[i].second);
    for (std::size_t j = i + 1; j < N; ++j)
      if (std::abs(xy[i].second - xy[j].second) < 1e-9) min_dx = std::min(min_dx, std::abs(xy[i].first - xy[j].first));
  }
  std::sort(ys.begin(), ys.end());
  for (std::size_t i = 1; i < ys.size(); ++i)
    if (ys[i] - ys[i - 1] > 1e-9) min_dy = std::min(min_dy, ys[i] - ys[i - 1]);
  const double sy = std::isfinite(min_dy) ? (m.pitch / 2) / min_dy : 1.0;
  const double sx = std::isfinite(min_dx) && min_dx > 1e-9 ? m.column / min_dx : sy;
  // Columns: the chart's x scaled, with the gap between two columns of narrow nodes only
  // kNarrowColumn as wide (their boxes are narrower, their conditions short).
  std::map<double, bool> column_narrow;  // chart x → every node there is narrow
  for (std::size_t i = 0; i < N; ++i) {
    auto [it, fresh] = column_narrow.emplace(xy[i].first, nodes[i].narrow);
    if (!fresh) it->second = it->second && nodes[i].narrow;
  }
  std::map<double, double> column_x;
  double at = 0, prev_x = 0;
  bool prev_narrow = false, first = true;
  for (const auto& [x, narrow] : column_narrow) {
    if (!first) at += (x - prev_x) * sx * (narrow && prev_narrow ? kNarrowColumn : 1.0);
    column_x[x] = at;
    prev_x = x;
    prev_narrow = narrow;
    first = false;
  }
  for (std::size_t i = 0; i < N; ++i) {
    nodes[i].x = column_x[xy[i].first];
    nodes[i].y = xy[i].second * sy;
    nodes[i].narrow_column = column_narrow[xy[i].first];
  }
  return true;
}

/// Layered positions: y by rank; x desired from the predecessors, rank by rank (a source at
/// the next free columns, an owned branch within its owner's width, a join at the mean of its
/// predecessors), then separated by a column within each rank.
void LayeredPositions(const LayoutMetrics& m, std::vector<Node>* np) {
  std::vector<Node>& nodes = *np;
  const std::size_t N = nodes.size();
  int max_rank = 0;
  for (const auto& n : nodes) max_rank = std::max(max_rank, n.rank);
  std::vector<std::vector<std::size_t>> ranks(U(max_rank) + 1);
  for (std::size_t v = 0; v < N; ++v) ranks[U(nodes[v].rank)].push_back(v);
  double source_x = 0;
  std::vector<double> desired(N, 0);
  for (auto& rank : ranks) {
    std::sort(rank.begin(), rank.end(), [&](std::size_t a, std::size_t b) { return nodes[a].order < nodes[b].order; });
    for (std::size_t v : rank) {
      const auto& pred = nodes[v].pred;
      if (pred.empty()) {
        desired[v] = source_x + (nodes[v].width - 1) / 2 * m.column;
        source_x += nodes[v].width * m.column;
      } else if (pred.size() == 1) {
        const std::size_t p = pred[0];
        const auto o = Owned(nodes, p);
        double total = 0, before = 0;
        for (std::size_t w : o) {
          if (w == v) before = total;
          total += nodes[w].width;
        }
        desired[v] = nodes[p].x + (before + nodes[v].width / 2 - total / 2) * m.column;
      } else {
        double sum = 0;
        for (std::size_t p : pred) sum += nodes[p].x;
        desired[v] = sum / static_cast<double>(pred.size());
      }
    }
    std::stable_sort(rank.begin(), rank.end(), [&](std::size_t a, std::size_t b) { return desired[a] < desired[b]; });
    std::vector<double> d;
    for (std::size_t v : rank) d.push_back(desired[v]);
    const auto x = Separate(d, m.column);
    for (std::size_t k = 0; k < rank.size(); ++k) nodes[rank[k]].x = x[k];
  }
  for (auto& n : nodes) {
    const double half = std::floor(n.rank / 2.0);
    n.y = half * m.pitch + (n.is_step ? 0.0 : m.pitch / 2);
  }
}

constexpr double kLaneGap = 14;  ///< between the lanes of back links, on the left

/// Moves the nodes onto the page (margins, room for the back links' lanes on the left), sizes
/// the level and gives the boxes and bars their positions.
void PlaceOnPage(const LayoutMetrics& m, std::vector<Node>* np, LevelLayout* level) {
  std::vector<Node>& nodes = *np;
  std::size_t lanes = 0;
  for (const auto& n : nodes) lanes += n.back_succ.size();
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  for (const auto& n : nodes) {
    min_x = std::min(min_x, n.x);
    min_y = std::min(min_y, n.y);
  }
  const double dx = m.margin + static_cast<double>(lanes) * kLaneGap + m.step_width / 2 - min_x;
  const double dy = m.margin + m.step_height / 2 - min_y;
  double max_x = 0, max_y = 0;
  for (auto& n : nodes) {
    n.x += dx;
    n.y += dy;
    max_x = std::max(max_x, n.x);
    max_y = std::max(max_y, n.y);
  }
  // As wide as its boxes and its transitions' words need: the words of a transition run to its
  // right (the page cuts them at the next transition on the row, or at the edge), at most
  // `text_room` of them. A level whose rightmost branch holds "hold 50 s" is not 200 px wider.
  double right = max_x + m.step_width / 2;
  for (const auto& n : nodes) {
    if (n.is_step) continue;
    const TransitionBar& t = level->transitions[n.index];
    auto chars = [](const std::string& w) {
      double c = 0;
      for (unsigned char ch : w) c += (ch & 0xC0) != 0x80;  // code points
      return c;
    };
    const double words = !t.label.empty() && chars(t.label) < chars(t.text) ? chars(t.label) : chars(t.text);
    const double start = n.x + m.transition_width / 2 + 8;
    right = std::max(right, start + std::min(m.text_room, kCharWidth * words + 8));
  }
  level->width = right + m.margin;
  level->height = max_y + m.step_height / 2 + m.margin + 16;
  for (const auto& n : nodes) {
    if (n.is_step) {
      level->steps[n.index].x = n.x;
      level->steps[n.index].y = n.y;
    } else {
      level->transitions[n.index].x = n.x;
      level->transitions[n.index].y = n.y;
    }
  }
}

/// The branch bars (splits and joins), the stubs from elements to their bars, the forward links
/// and the back links in their lanes.
void RouteLinks(const LayoutMetrics& m, const std::vector<Node>& nodes, LevelLayout* level) {
  const std::size_t N = nodes.size();
  std::size_t lanes = 0;
  for (const auto& n : nodes) lanes += n.back_succ.size();
  // Bars.
  const double half_h = m.step_height / 2;
  const double bar_gap = 14, line_gap = 10, reach = 12;
  auto id_of = [&](std::size_t v) -> const std::string& {
    return nodes[v].is_step ? level->steps[nodes[v].index].id
                            : level->transitions[nodes[v].index].id;
  };
  auto all_succ = [&](std::size_t v) {
    auto s = nodes[v].succ;
    s.insert(s.end(), nodes[v].back_succ.begin(), nodes[v].back_succ.end());
    return s;
  };
  std::vector<bool> split_bar(N, false), join_bar(N, false);
  for (std::size_t v = 0; v < N; ++v) {
    const auto succ = all_succ(v);
    if (succ.size() > 1) {
      split_bar[v] = true;
      BranchBar b;
      b.kind = nodes[v].is_step ? BranchBar::Kind::kAlternativeSplit
                                : BranchBar::Kind::kParallelSplit;
      b.element = id_of(v);
      b.y = nodes[v].is_step ? nodes[v].y + half_h + line_gap : nodes[v].y + bar_gap;
      b.x1 = b.x2 = nodes[v].x;
      for (std::size_t w : nodes[v].succ) {
        b.x1 = std::min(b.x1, nodes[w].x);
        b.x2 = std::max(b.x2, nodes[w].x);
      }
      b.x1 -= reach;
      b.x2 += reach;
      level->bars.push_back(b);
    }
    // Joins: a transition with several preceding steps (all its from steps count, back or
    // not); a step with several forward predecessors.
    const bool join = nodes[v].is_step
                          ? nodes[v].pred.size() > 1
                          : level->transitions[nodes[v].index].from.size() > 1;
    if (join) {
      join_bar[v] = true;
      BranchBar b;
      b.kind = nodes[v].is_step ? BranchBar::Kind::kAlternativeJoin
                                : BranchBar::Kind::kParallelJoin;
      b.element = id_of(v);
      b.y = nodes[v].is_step ? nodes[v].y - half_h - line_gap : nodes[v].y - bar_gap;
      b.x1 = b.x2 = nodes[v].x;
      for (std::size_t p : nodes[v].pred) {
        b.x1 = std::min(b.x1, nodes[p].x);
        b.x2 = std::max(b.x2, nodes[p].x);
      }
      b.x1 -= reach;
      b.x2 += reach;
      level->bars.push_back(b);
    }
  }
  auto bottom = [&](std::size_t v) { return nodes[v].is_step ? nodes[v].y + half_h : nodes[v].y; };
  auto top = [&](std::size_t v) { return nodes[v].is_step ? nodes[v].y - half_h : nodes[v].y; };
  auto is_exception = [&](std::size_t v) {
    return !nodes[v].is_step && level->transitions[nodes[v].index].exception;
  };
  // Stubs from elements to their bars.
  for (std::size_t v = 0; v < N; ++v) {
    if (split_bar[v]) {
      Link l;
      l.from = l.to = id_of(v);
      l.points = {{nodes[v].x, bottom(v)},
                  {nodes[v].x, nodes[v].is_step ? bottom(v) + line_gap : nodes[v].y + bar_gap}};
      level->links.push_back(std::move(l));
    }
    if (join_bar[v]) {
      Link l;
      l.from = l.to = id_of(v);
      l.points = {{nodes[v].x, nodes[v].is_step ? top(v) - line_gap : nodes[v].y - bar_gap},
                  {nodes[v].x, top(v)}};
      level->links.push_back(std::move(l));
    }
  }
  std::size_t lane = 0;
  for (std::size_t a = 0; a < N; ++a) {
    for (std::size_t b : nodes[a].succ) {
      Link l;
      l.from = id_of(a);
      l.to = id_of(b);
      l.exception = is_exception(a) || is_exception(b);
      double sx = nodes[a].x, sy = bottom(a);
      if (split_bar[a]) {
        sx = nodes[b].x;
        sy = nodes[a].is_step ? bottom(a) + line_gap : nodes[a].y + bar_gap;
      }
      double ex = nodes[b].x, ey = top(b);
      if (join_bar[b]) {
        ex = sx;
        ey = nodes[b].is_step ? top(b) - line_gap : nodes[b].y - bar_gap;
      }
      if (std::abs(sx - ex) < 1e-9) {
        l.points = {{sx, sy}, {ex, ey}};
      } else {
        const double ym = ey - std::min(reach, (ey - sy) / 2);
        l.points = {{sx, sy}, {sx, ym}, {ex, ym}, {ex, ey}};
      }
      level->links.push_back(std::move(l));
    }
    for (std::size_t b : nodes[a].back_succ) {
      Link l;
      l.from = id_of(a);
      l.to = id_of(b);
      l.back = true;
      l.exception = is_exception(a) || is_exception(b);
      const double lx = m.margin + static_cast<double>(lanes - lane - 1) * kLaneGap;
      ++lane;
      const double down = bottom(a) + 16;
      // Arrive from above, on the link into b (or its join line): down into b.
      const double arrive = (join_bar[b] && nodes[b].is_step ? top(b) - line_gap : top(b)) - 16;
      l.points = {{nodes[a].x, bottom(a)}, {nodes[a].x, down}, {lx, down},
                  {lx, arrive},            {nodes[b].x, arrive}, {nodes[b].x, top(b)}};
      level->links.push_back(std::move(l));
    }
  }
}

void LayoutLevel(const Chart& chart, const std::string& macro, const LayoutMetrics& m,
                 const TagCatalog* catalog, LevelLayout* level) {
  const ChartDef& def = chart.def();
  level->macro = macro;
  if (macro.empty()) {
    level->label = def.name;
  } else {
    const StepDef& ms = def.steps[U(chart.FindStep(macro))];
    level->parent = ms.parent;
    level->label = ms.label.empty() ? ms.id : ms.label;
  }
  std::vector<Node> nodes = LevelNodes(chart, macro, m, catalog, level);
  if (nodes.empty()) return;
  const std::vector<std::size_t> topo = OrderAndRank(*level, macro.empty(), &nodes);
  BranchWidths(topo, &nodes);
  const bool explicit_xy = ExplicitPositions(def, macro, m, &nodes);
  for (const auto& n : nodes)
    if (n.is_step && n.narrow_column)
      level->steps[n.index].w = std::min(level->steps[n.index].w, m.column * kNarrowColumn - 40);
  if (!explicit_xy) LayeredPositions(m, &nodes);
  level->from_chart = explicit_xy;
  PlaceOnPage(m, &nodes, level);
  RouteLinks(m, nodes, level);
}

double R(double v) { return std::round(v * 10) / 10; }

}  // namespace

const char* BranchBarKindName(BranchBar::Kind k) {
  switch (k) {
    case BranchBar::Kind::kParallelSplit: return "parallel-split";
    case BranchBar::Kind::kParallelJoin: return "parallel-join";
    case BranchBar::Kind::kAlternativeSplit: return "alternative-split";
    case BranchBar::Kind::kAlternativeJoin: return "alternative-join";
  }
  return "?";
}

const LevelLayout* ChartLayout::Find(std::string_view macro) const {
  for (const auto& l : levels)
    if (l.macro == macro) return &l;
  return nullptr;
}

std::string ConditionText(std::string_view condition) {
  const auto tk = Tokenize(condition);
  return PlainText(tk, 0, tk.size(), [](const std::string&) { return true; });
}

std::vector<std::string> ConditionParts(std::string_view condition) {
  const auto tk = Tokenize(condition);
  std::vector<std::string> out;
  for (const auto& [b, e] : PartRanges(tk))
    out.emplace_back(condition.substr(tk[b].begin, tk[e - 1].end - tk[b].begin));
  return out;
}

ChartLayout LayoutChart(const Chart& chart, const LayoutMetrics& metrics,
                        const TagCatalog* catalog) {
  ChartLayout out;
  out.chart = chart.name();
  LayoutLevel(chart, "", metrics, catalog, &out.levels.emplace_back());
  for (const auto& s : chart.def().steps)
    if (s.kind == StepKind::kMacro)
      LayoutLevel(chart, s.id, metrics, catalog, &out.levels.emplace_back());
  return out;
}

Json LayoutToJson(const ChartLayout& layout) {
  Json j;
  j["format"] = "gradeflow-drawing-1";
  j["chart"] = layout.chart;
  Json levels = Json::array();
  for (const auto& l : layout.levels) {
    Json lj;
    lj["macro"] = l.macro;
    lj["parent"] = l.parent;
    lj["label"] = l.label;
    lj["from_chart"] = l.from_chart;
    lj["width"] = R(l.width);
    lj["height"] = R(l.height);
    Json steps = Json::array();
    for (const auto& s : l.steps) {
      Json sj;
      sj["id"] = s.id;
      sj["kind"] = StepKindName(s.kind);
      sj["x"] = R(s.x);
      sj["y"] = R(s.y);
      sj["w"] = R(s.w);
      sj["h"] = R(s.h);
      sj["initial"] = s.initial;
      sj["enter"] = s.enter;
      sj["exit"] = s.exit;
      sj["final"] = s.final;
      if (s.has_max_time) sj["max_time"] = s.max_time;
      sj["label"] = s.label;
      sj["text"] = s.text;
      if (!s.tag.empty()) sj["tag"] = s.tag;
      steps.push_back(std::move(sj));
    }
    lj["steps"] = std::move(steps);
    Json trs = Json::array();
    for (const auto& t : l.transitions) {
      Json tj;
      tj["id"] = t.id;
      tj["x"] = R(t.x);
      tj["y"] = R(t.y);
      tj["w"] = R(t.w);
      tj["from"] = t.from;
      tj["to"] = t.to;
      tj["condition"] = t.condition;
      tj["text"] = t.text;
      Json parts = Json::array();
      for (const auto& p : t.parts) parts.push_back({{"source", p.source}, {"text", p.text}});
      tj["parts"] = std::move(parts);
      if (t.is_hold) tj["hold"] = t.hold_seconds;
      tj["exception"] = t.exception;
      tj["confirm"] = t.confirm;
      tj["label"] = t.label;
      trs.push_back(std::move(tj));
    }
    lj["transitions"] = std::move(trs);
    Json bars = Json::array();
    for (const auto& b : l.bars)
      bars.push_back({{"kind", BranchBarKindName(b.kind)}, {"element", b.element},
                      {"x1", R(b.x1)}, {"x2", R(b.x2)}, {"y", R(b.y)}});
    lj["bars"] = std::move(bars);
    Json links = Json::array();
    for (const auto& k : l.links) {
      Json kj;
      kj["from"] = k.from;
      kj["to"] = k.to;
      Json pts = Json::array();
      for (const auto& [x, y] : k.points) pts.push_back({R(x), R(y)});
      kj["points"] = std::move(pts);
      if (k.back) kj["back"] = true;
      if (k.exception) kj["exception"] = true;
      links.push_back(std::move(kj));
    }
    lj["links"] = std::move(links);
    levels.push_back(std::move(lj));
  }
  j["levels"] = std::move(levels);
  return j;
}

}  // namespace gradeflow::charts

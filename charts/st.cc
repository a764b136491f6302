// IEC 61131-3 Structured Text <-> gradeflow expressions (charts/st.h).

#include "charts/st.h"
#include "base/text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "charts/expression.h"

namespace gradeflow::charts::st {
namespace {

std::string Lower(std::string_view s) {
  std::string r(s);
  for (auto& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}
std::string Upper(std::string_view s) {
  std::string r(s);
  for (auto& c : r) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return r;
}
bool IsIdentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsIdentChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// ---- Gradeflow precedence levels (docs/expressions.md), tightest first ---------------------
enum Level : int {
  kPrimary = 1, kPower = 2, kUnary = 3, kProduct = 4, kSum = 5, kCompare = 6, kNot = 7,
  kAnd = 8, kOr = 9, kTernary = 10
};

/// A translated sub-expression: its text, the loosest operator at its top, its type.
struct Node {
  std::string text;
  int level{kPrimary};
  Type type{Type::kUnknown};
};

std::string Wrap(const Node& n, int max_level) {
  return n.level > max_level ? "(" + n.text + ")" : n.text;
}

// ---- ST lexer ----------------------------------------------------------------------------

enum class Tok : std::uint8_t {
  kEnd, kIdent, kNumber, kTime, kAssign, kLParen, kRParen, kComma, kSemi, kDot, kPlus, kMinus,
  kStar, kSlash, kPow, kEq, kNe, kLt, kLe, kGt, kGe, kAmp, kOther
};

struct Token {
  Tok kind{Tok::kEnd};
  std::string text;
  double value{0};
  bool integer{false};
  int line{1};
  int column{1};
};

class StLexer {
 public:
  explicit StLexer(std::string_view s) : s_(s) {}

  /// Tokenizes the whole text; false with *error on a lexical error.
  bool Run(std::vector<Token>* out, Error* error) {
    for (;;) {
      if (!SkipSpaceAndComments(error)) return false;
      Token t;
      t.line = line_;
      t.column = Column();
      if (pos_ >= s_.size()) {
        t.kind = Tok::kEnd;
        out->push_back(t);
        return true;
      }
      const char c = s_[pos_];
      if (IsIdentStart(c)) {
        std::size_t b = pos_;
        while (pos_ < s_.size() && IsIdentChar(s_[pos_])) ++pos_;
        t.text = std::string(s_.substr(b, pos_ - b));
        if (pos_ < s_.size() && s_[pos_] == '#') {  // typed or TIME literal
          const std::string prefix = Upper(t.text);
          ++pos_;
          std::size_t vb = pos_;
          if (pos_ < s_.size() && (s_[pos_] == '-' || s_[pos_] == '+')) ++pos_;
          while (pos_ < s_.size() && (IsIdentChar(s_[pos_]) || s_[pos_] == '.' || s_[pos_] == '#'))
            ++pos_;
          const std::string_view lit = s_.substr(b, pos_ - b);
          const std::string_view val = s_.substr(vb, pos_ - vb);
          t.text = std::string(lit);
          if (prefix == "T" || prefix == "TIME" || prefix == "LTIME" || prefix == "LT") {
            auto secs = ParseTimeLiteral(lit);
            if (!secs) return Fail(t, "bad TIME literal '" + std::string(lit) + "'", error);
            t.kind = Tok::kTime;
            t.value = *secs;
          } else if (prefix == "BOOL") {
            const std::string v = Upper(val);
            if (v != "TRUE" && v != "FALSE" && v != "1" && v != "0")
              return Fail(t, "bad BOOL literal '" + std::string(lit) + "'", error);
            t.kind = Tok::kIdent;
            t.text = (v == "TRUE" || v == "1") ? "TRUE" : "FALSE";
          } else {
            static const char* kNumeric[] = {"SINT", "INT", "DINT", "LINT", "USINT", "UINT",
                                             "UDINT", "ULINT", "REAL", "LREAL", "BYTE", "WORD",
                                             "DWORD", "LWORD"};
            bool numeric = false;
            for (const char* n : kNumeric) numeric |= prefix == n;
            bool is_int = false;
            auto v = numeric ? ParseNumber(val, &is_int) : std::nullopt;
            if (!v)
              return Fail(t, "unsupported literal '" + std::string(lit) + "'", error);
            t.kind = Tok::kNumber;
            t.value = *v;
            t.integer = prefix != "REAL" && prefix != "LREAL";
          }
        } else {
          t.kind = Tok::kIdent;
        }
        out->push_back(t);
        continue;
      }
      if (std::isdigit(static_cast<unsigned char>(c))) {
        std::size_t b = pos_;
        while (pos_ < s_.size() && (IsIdentChar(s_[pos_]) || s_[pos_] == '#')) ++pos_;
        if (pos_ + 1 < s_.size() && s_[pos_] == '.' &&
            std::isdigit(static_cast<unsigned char>(s_[pos_ + 1]))) {
          ++pos_;
          while (pos_ < s_.size() && IsIdentChar(s_[pos_])) ++pos_;
        }
        // exponent sign: 1.5E-3
        if (pos_ < s_.size() && (s_[pos_] == '-' || s_[pos_] == '+') && pos_ > b &&
            (s_[pos_ - 1] == 'e' || s_[pos_ - 1] == 'E') && s_.substr(b, pos_ - b).find('#') ==
                                                              std::string_view::npos) {
          ++pos_;
          while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_;
        }
        t.text = std::string(s_.substr(b, pos_ - b));
        bool is_int = false;
        auto v = ParseNumber(t.text, &is_int);
        if (!v) return Fail(t, "bad number '" + t.text + "'", error);
        t.kind = Tok::kNumber;
        t.value = *v;
        t.integer = is_int;
        out->push_back(t);
        continue;
      }
      ++pos_;
      auto two = [&](char n) {
        if (pos_ < s_.size() && s_[pos_] == n) {
          ++pos_;
          return true;
        }
        return false;
      };
      switch (c) {
        case ':': t.kind = two('=') ? Tok::kAssign : Tok::kOther; break;
        case '(': t.kind = Tok::kLParen; break;
        case ')': t.kind = Tok::kRParen; break;
        case ',': t.kind = Tok::kComma; break;
        case ';': t.kind = Tok::kSemi; break;
        case '.': t.kind = Tok::kDot; break;
        case '+': t.kind = Tok::kPlus; break;
        case '-': t.kind = Tok::kMinus; break;
        case '*': t.kind = two('*') ? Tok::kPow : Tok::kStar; break;
        case '/': t.kind = Tok::kSlash; break;
        case '=': t.kind = Tok::kEq; break;
        case '<': t.kind = two('>') ? Tok::kNe : two('=') ? Tok::kLe : Tok::kLt; break;
        case '>': t.kind = two('=') ? Tok::kGe : Tok::kGt; break;
        case '&': t.kind = Tok::kAmp; break;
        case '\'': case '"':
          return Fail(t, "strings are not supported", error);
        default: t.kind = Tok::kOther; break;
      }
      t.text = std::string(1, c);
      if (t.kind == Tok::kOther)
        return Fail(t, std::string("unexpected character '") + c + "'", error);
      out->push_back(t);
    }
  }

  static std::optional<double> ParseNumber(std::string_view text, bool* is_int) {
    std::string t;
    for (char ch : text)
      if (ch != '_') t.push_back(ch);
    if (t.empty()) return std::nullopt;
    auto hash = t.find('#');
    if (hash != std::string::npos) {  // based literal 16#FF, 2#1010, 8#17
      int base = 0;
      auto r = std::from_chars(t.data(), t.data() + hash, base);
      if (r.ec != std::errc() || r.ptr != t.data() + hash || (base != 2 && base != 8 && base != 16))
        return std::nullopt;
      unsigned long long v = 0;
      auto r2 = std::from_chars(t.data() + hash + 1, t.data() + t.size(), v, base);
      if (r2.ec != std::errc() || r2.ptr != t.data() + t.size() || hash + 1 == t.size())
        return std::nullopt;
      *is_int = true;
      return static_cast<double>(v);
    }
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (*b == '+') ++b;
    if (b == e) return std::nullopt;
    double v = 0;
    auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) return std::nullopt;
    *is_int = t.find_first_of(".eE") == std::string::npos;
    return v;
  }

 private:
  int Column() const { return static_cast<int>(pos_ - line_start_) + 1; }
  bool Fail(const Token& t, std::string msg, Error* error) {
    *error = {t.line, t.column, std::move(msg)};
    return false;
  }
  void Advance() {
    if (s_[pos_] == '\n') {
      ++line_;
      line_start_ = pos_ + 1;
    }
    ++pos_;
  }
  bool SkipSpaceAndComments(Error* error) {
    for (;;) {
      while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) Advance();
      if (pos_ + 1 < s_.size() && s_[pos_] == '(' && s_[pos_ + 1] == '*') {
        const int l = line_, c = Column();
        Advance();
        Advance();
        while (pos_ + 1 < s_.size() && !(s_[pos_] == '*' && s_[pos_ + 1] == ')')) Advance();
        if (pos_ + 1 >= s_.size()) {
          *error = {l, c, "comment not closed"};
          return false;
        }
        Advance();
        Advance();
        continue;
      }
      if (pos_ + 1 < s_.size() && s_[pos_] == '/' && s_[pos_ + 1] == '/') {
        while (pos_ < s_.size() && s_[pos_] != '\n') Advance();
        continue;
      }
      return true;
    }
  }

  std::string_view s_;
  std::size_t pos_{0};
  std::size_t line_start_{0};
  int line_{1};
};

// ---- ST parser, emitting gradeflow ---------------------------------------------------------

bool IsKeyword(const Token& t, const char* kw) {
  return t.kind == Tok::kIdent && Upper(t.text) == kw;
}

const char* const kStatementKeywords[] = {
    "IF", "THEN", "ELSE", "ELSIF", "END_IF", "CASE", "OF", "END_CASE", "FOR", "TO", "BY", "DO",
    "END_FOR", "WHILE", "END_WHILE", "REPEAT", "UNTIL", "END_REPEAT", "RETURN", "EXIT",
    "CONTINUE", "JMP", "VAR", "END_VAR"};

bool IsStatementKeyword(const Token& t) {
  if (t.kind != Tok::kIdent) return false;
  const std::string u = Upper(t.text);
  for (const char* k : kStatementKeywords)
    if (u == k) return true;
  return false;
}

class StParser {
 public:
  StParser(std::vector<Token> tokens, const Names& names) : t_(std::move(tokens)), names_(names) {}

  bool failed() const { return failed_; }
  const Error& error() const { return error_; }
  const Token& Peek(std::size_t k = 0) const { return t_[std::min(i_ + k, t_.size() - 1)]; }
  bool AtEnd() const { return Peek().kind == Tok::kEnd; }
  void Next() {
    if (i_ + 1 < t_.size()) ++i_;
  }
  bool Accept(Tok k) {
    if (Peek().kind != k) return false;
    Next();
    return true;
  }
  bool Fail(const Token& at, std::string msg) {
    if (!failed_) error_ = {at.line, at.column, std::move(msg)};
    failed_ = true;
    return false;
  }
  bool Expect(Tok k, const char* what) {
    if (Accept(k)) return true;
    return Fail(Peek(), std::string("expected ") + what + Found());
  }
  std::string Found() const {
    const Token& t = Peek();
    if (t.kind == Tok::kEnd) return ", found the end of the text";
    return ", found '" + t.text + "'";
  }

  // expression := xor { OR xor }
  Node Expression() {
    Node l = Xor();
    while (!failed_ && IsKeyword(Peek(), "OR")) {
      const Token op = Peek();
      Next();
      Node r = Xor();
      l = Logical(op, l, r, "or", kOr);
    }
    return l;
  }

  // Statements; returns the gradeflow text.
  std::string Statements() {
    std::vector<std::string> out;
    while (!failed_ && !AtEnd()) {
      if (Accept(Tok::kSemi)) continue;
      const Token& t = Peek();
      if (IsStatementKeyword(t)) {
        Fail(t, "ST statement '" + Upper(t.text) + "' is not supported (only assignments)");
        break;
      }
      if (t.kind != Tok::kIdent) {
        Fail(t, "expected an assignment 'name := expression;'" + Found());
        break;
      }
      const Token target = t;
      Next();
      if (Peek().kind == Tok::kLParen) {
        Fail(target, "function block call '" + target.text + "(...)' is not supported");
        break;
      }
      std::string target_name = VariableName(target.text).name;
      if (Peek().kind == Tok::kDot) {
        const std::string* group = names_.FindTagGroup(target.text);
        if (!group || Peek(1).kind != Tok::kIdent) {
          Fail(Peek(), "assignment to a member ('" + target.text +
                           ".…') is not supported (only members of external tag groups)");
          break;
        }
        Next();
        target_name = *group + "." + Peek().text;
        Next();
      }
      if (!Expect(Tok::kAssign, "':='")) break;
      Node value = Expression();
      if (failed_) break;
      out.push_back(target_name + " = " + value.text);
      if (!AtEnd() && !Expect(Tok::kSemi, "';'")) break;
    }
    std::string s;
    for (std::size_t k = 0; k < out.size(); ++k) s += (k ? "; " : "") + out[k];
    return s;
  }

  NameInfo VariableName(const std::string& st_name) const {
    if (const NameInfo* n = names_.FindVariable(st_name)) return *n;
    return {GradeflowName(st_name), Type::kUnknown};
  }

 private:
  Node Logical(const Token& op, const Node& l, const Node& r, const char* word, int level) {
    if (l.type == Type::kInt && r.type == Type::kInt)
      Fail(op, "bitwise " + Upper(op.text) + " on integers is not supported");
    return {Wrap(l, level) + " " + word + " " + Wrap(r, level - 1), level, Type::kBool};
  }

  // xor := and { XOR and }: (not a) != (not b)
  Node Xor() {
    Node l = And();
    while (!failed_ && IsKeyword(Peek(), "XOR")) {
      const Token op = Peek();
      Next();
      Node r = And();
      if (l.type == Type::kInt && r.type == Type::kInt)
        Fail(op, "bitwise XOR on integers is not supported");
      l = {"(not " + Wrap(l, kNot) + ") != (not " + Wrap(r, kNot) + ")", kCompare, Type::kBool};
    }
    return l;
  }

  // and := equality { (AND | &) equality }
  Node And() {
    Node l = Equality();
    while (!failed_ && (IsKeyword(Peek(), "AND") || Peek().kind == Tok::kAmp)) {
      const Token op = Peek();
      Next();
      Node r = Equality();
      l = Logical(op, l, r, "and", kAnd);
    }
    return l;
  }

  // equality := relation { (= | <>) relation }
  Node Equality() {
    Node l = Relation();
    while (!failed_ && (Peek().kind == Tok::kEq || Peek().kind == Tok::kNe)) {
      const char* op = Peek().kind == Tok::kEq ? " == " : " != ";
      Next();
      Node r = Relation();
      l = {Wrap(l, kCompare - 1) + op + Wrap(r, kCompare - 1), kCompare, Type::kBool};
    }
    return l;
  }

  // relation := sum { (< | > | <= | >=) sum }
  Node Relation() {
    Node l = Sum();
    for (;;) {
      if (failed_) return l;
      const char* op = nullptr;
      switch (Peek().kind) {
        case Tok::kLt: op = " < "; break;
        case Tok::kLe: op = " <= "; break;
        case Tok::kGt: op = " > "; break;
        case Tok::kGe: op = " >= "; break;
        default: return l;
      }
      Next();
      Node r = Sum();
      l = {Wrap(l, kCompare - 1) + op + Wrap(r, kCompare - 1), kCompare, Type::kBool};
    }
  }

  static Type Arith(Type a, Type b) {
    if (a == Type::kInt && b == Type::kInt) return Type::kInt;
    if (a == Type::kTime || b == Type::kTime) return Type::kTime;
    if (a == Type::kReal || b == Type::kReal) return Type::kReal;
    return Type::kUnknown;
  }

  Node Sum() {
    Node l = Product();
    while (!failed_ && (Peek().kind == Tok::kPlus || Peek().kind == Tok::kMinus)) {
      const char* op = Peek().kind == Tok::kPlus ? " + " : " - ";
      Next();
      Node r = Product();
      l = {Wrap(l, kSum) + op + Wrap(r, kProduct), kSum, Arith(l.type, r.type)};
    }
    return l;
  }

  Node Product() {
    Node l = Power();
    for (;;) {
      if (failed_) return l;
      const Token& t = Peek();
      if (t.kind == Tok::kStar) {
        Next();
        Node r = Power();
        l = {Wrap(l, kProduct) + " * " + Wrap(r, kUnary), kProduct, Arith(l.type, r.type)};
      } else if (t.kind == Tok::kSlash) {
        Next();
        Node r = Power();
        if (l.type == Type::kInt && r.type == Type::kInt)  // ST integer division truncates
          l = {"trunc(" + l.text + " / " + Wrap(r, kUnary) + ")", kPrimary, Type::kInt};
        else
          l = {Wrap(l, kProduct) + " / " + Wrap(r, kUnary), kProduct, Arith(l.type, r.type)};
      } else if (IsKeyword(t, "MOD")) {
        Next();
        Node r = Power();
        l = {Wrap(l, kProduct) + " % " + Wrap(r, kUnary), kProduct, Arith(l.type, r.type)};
      } else {
        return l;
      }
    }
  }

  // power := unary { ** unary }   (left-associative in ST)
  Node Power() {
    Node l = Unary();
    while (!failed_ && Peek().kind == Tok::kPow) {
      Next();
      Node r = Unary();
      l = {Wrap(l, kPrimary) + "^" + Wrap(r, kUnary), kPower, Type::kReal};
    }
    return l;
  }

  // unary := (- | + | NOT) unary | primary
  Node Unary() {
    const Token& t = Peek();
    if (t.kind == Tok::kMinus) {
      Next();
      Node n = Unary();
      return {"-" + Wrap(n, kUnary), kUnary, n.type};
    }
    if (t.kind == Tok::kPlus) {
      Next();
      return Unary();
    }
    if (IsKeyword(t, "NOT")) {
      const Token op = t;
      Next();
      Node n = Unary();
      if (n.type == Type::kInt) Fail(op, "bitwise NOT on integers is not supported");
      return {"not " + Wrap(n, kNot), kNot, Type::kBool};
    }
    return Primary();
  }

  Node Primary() {
    const Token t = Peek();
    switch (t.kind) {
      case Tok::kNumber:
        Next();
        return {FormatNumber(t.value), kPrimary, t.integer ? Type::kInt : Type::kReal};
      case Tok::kTime:
        Next();
        return {FormatNumber(t.value), kPrimary, Type::kTime};
      case Tok::kLParen: {
        Next();
        Node n = Expression();
        Expect(Tok::kRParen, "')'");
        return {"(" + n.text + ")", kPrimary, n.type};
      }
      case Tok::kIdent: break;
      default:
        Fail(t, "expected a value" + Found());
        return {};
    }
    const std::string u = Upper(t.text);
    if (u == "TRUE" || u == "FALSE") {
      Next();
      return {u == "TRUE" ? "true" : "false", kPrimary, Type::kBool};
    }
    if (IsStatementKeyword(t) || u == "AND" || u == "OR" || u == "XOR" || u == "NOT" ||
        u == "MOD") {
      Fail(t, "unexpected keyword '" + u + "'");
      return {};
    }
    Next();
    if (Peek().kind == Tok::kLParen) return Call(t);
    if (Peek().kind == Tok::kDot) {
      const Token dot = Peek();
      Next();
      const Token member = Peek();
      if (member.kind != Tok::kIdent) {
        Fail(member, "expected a member name after '.'");
        return {};
      }
      Next();
      const std::string* step = names_.FindStep(t.text);
      const std::string m = Upper(member.text);
      if (step && m == "X") return {*step + ".x", kPrimary, Type::kBool};
      if (step && m == "T") return {*step + ".t", kPrimary, Type::kTime};
      if (const std::string* group = step ? nullptr : names_.FindTagGroup(t.text))
        return {*group + "." + member.text, kPrimary, Type::kUnknown};
      const std::string* action = step ? nullptr : names_.FindAction(t.text);
      if (action && m == "Q") return {*action + ".q", kPrimary, Type::kBool};
      if (action) {
        Fail(member, "action '" + t.text + "' has no flag '" + member.text + "' (Q is supported)");
        return {};
      }
      if (step)
        Fail(member, "step '" + t.text + "' has no attribute '" + member.text +
                         "' (X and T are supported)");
      else
        Fail(dot, "member access '" + t.text + "." + member.text +
                      "' is not supported (only step flags S.X and S.T)");
      return {};
    }
    NameInfo n = VariableName(t.text);
    if (!names_.FindVariable(t.text) && names_.FindStep(t.text)) {
      Fail(t, "'" + t.text + "' is a step; write " + t.text + ".X for its activity");
      return {};
    }
    return {n.name, kPrimary, n.type};
  }

  Node Call(const Token& fn) {
    Next();  // (
    std::vector<Node> args;
    if (Peek().kind != Tok::kRParen) {
      for (;;) {
        if (Peek().kind == Tok::kIdent && Peek(1).kind == Tok::kAssign) {
          Fail(Peek(), "formal arguments ('" + Peek().text + " := ...') are not supported");
          return {};
        }
        args.push_back(Expression());
        if (failed_) return {};
        if (Accept(Tok::kComma)) continue;
        break;
      }
    }
    if (!Expect(Tok::kRParen, "')' or ','")) return {};
    const std::string u = Upper(fn.text);
    auto arity = [&](std::size_t lo, std::size_t hi) {
      if (args.size() < lo || args.size() > hi) {
        Fail(fn, u + " takes " + std::to_string(lo) +
                     (hi != lo ? (hi > 100 ? " or more" : " to " + std::to_string(hi)) : "") +
                     " argument(s), not " + std::to_string(args.size()));
        return false;
      }
      return true;
    };
    auto call = [&](const std::string& name, Type type) {
      std::string s = name + "(";
      for (std::size_t k = 0; k < args.size(); ++k) s += (k ? ", " : "") + args[k].text;
      return Node{s + ")", kPrimary, type};
    };
    struct Simple {
      const char* st;
      const char* gf;
    };
    static const Simple kSimple[] = {{"SQRT", "sqrt"}, {"EXP", "exp"}, {"LN", "ln"},
                                     {"LOG", "log10"}, {"SIN", "sin"}, {"COS", "cos"},
                                     {"TAN", "tan"},   {"ASIN", "asin"}, {"ACOS", "acos"},
                                     {"ATAN", "atan"}};
    for (const auto& s : kSimple)
      if (u == s.st) return arity(1, 1) ? call(s.gf, Type::kReal) : Node{};
    if (u == "ABS") return arity(1, 1) ? call("abs", args[0].type) : Node{};
    if (u == "TRUNC") return arity(1, 1) ? call("trunc", Type::kInt) : Node{};
    if (u == "EXPT") return arity(2, 2) ? call("pow", Type::kReal) : Node{};
    if (u == "MIN" || u == "MAX") {
      if (!arity(1, 1000)) return {};
      Type ty = args[0].type;
      for (const auto& a : args) ty = a.type == ty ? ty : Arith(ty, a.type);
      return call(u == "MIN" ? "min" : "max", ty);
    }
    if (u == "LIMIT") {  // LIMIT(MN, IN, MX) -> clamp(IN, MN, MX)
      if (!arity(3, 3)) return {};
      return {"clamp(" + args[1].text + ", " + args[0].text + ", " + args[2].text + ")", kPrimary,
              args[1].type};
    }
    if (u == "SEL") {  // SEL(G, IN0, IN1) -> if(G, IN1, IN0)
      if (!arity(3, 3)) return {};
      return {"if(" + args[0].text + ", " + args[2].text + ", " + args[1].text + ")", kPrimary,
              args[1].type == args[2].type ? args[1].type : Type::kUnknown};
    }
    if (u == "MOVE") return arity(1, 1) ? Node{args[0].text, args[0].level, args[0].type} : Node{};
    // Type conversions X_TO_Y.
    auto to = u.find("_TO_");
    if (to != std::string::npos) {
      const std::string from_t = u.substr(0, to), to_t = u.substr(to + 4);
      auto kind = [](const std::string& ty) -> Type {
        static const char* kInts[] = {"SINT", "INT", "DINT", "LINT", "USINT", "UINT", "UDINT",
                                      "ULINT", "BYTE", "WORD", "DWORD", "LWORD"};
        for (const char* i : kInts)
          if (ty == i) return Type::kInt;
        if (ty == "REAL" || ty == "LREAL") return Type::kReal;
        if (ty == "BOOL") return Type::kBool;
        if (ty == "TIME" || ty == "LTIME") return Type::kTime;
        return Type::kUnknown;
      };
      const Type f = kind(from_t), g = kind(to_t);
      if (f != Type::kUnknown && g != Type::kUnknown && arity(1, 1)) {
        const Node& a = args[0];
        if (g == Type::kBool) return {Wrap(a, kCompare - 1) + " != 0", kCompare, Type::kBool};
        if (g == Type::kInt && f == Type::kReal) return {"round(" + a.text + ")", kPrimary, g};
        if ((f == Type::kTime) != (g == Type::kTime) &&
            !(f == Type::kTime && g == Type::kReal) && !(f == Type::kReal && g == Type::kTime)) {
          Fail(fn, u + " is not supported (TIME converts to and from REAL/LREAL, in seconds)");
          return {};
        }
        return {a.text, a.level, g};
      }
      if (failed_) return {};
    }
    Fail(fn, "function '" + fn.text + "' is not supported");
    return {};
  }

  std::vector<Token> t_;
  std::size_t i_{0};
  const Names& names_;
  bool failed_{false};
  Error error_;
};

bool Lex(std::string_view st, std::vector<Token>* tokens, Error* error) {
  StLexer lx(st);
  return lx.Run(tokens, error);
}

// ---- gradeflow -> ST ----------------------------------------------------------------------

// ST precedence levels, tightest first.
enum StLevel : int {
  sPrimary = 1, sUnary = 2, sPower = 3, sProduct = 4, sSum = 5, sRelation = 6, sEquality = 7,
  sAnd = 8, sXor = 9, sOr = 10
};

struct StNode {
  std::string text;
  int level{sPrimary};
};
std::string WrapSt(const StNode& n, int max_level) {
  return n.level > max_level ? "(" + n.text + ")" : n.text;
}

std::string StNumber(double v) {
  std::string s = FormatNumber(v);
  auto e = s.find_first_of("eE");
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

class GfParser {
 public:
  explicit GfParser(std::string_view s) : s_(s) {}
  bool failed() const { return failed_; }
  const Error& error() const { return error_; }

  StNode Expression() { return Ternary(); }

  std::string Statements() {
    std::string out;
    Skip();
    while (!failed_ && pos_ < s_.size()) {
      if (s_[pos_] == ';') {
        ++pos_;
        Skip();
        continue;
      }
      std::string name = Ident();
      if (name.empty()) {
        Fail("expected a statement 'name = expression'");
        break;
      }
      if (pos_ < s_.size() && s_[pos_] == '.') {  // a dotted tag: LC1.sp = ...
        ++pos_;
        const std::string member = Ident();
        if (member.empty()) {
          Fail("expected a name after '.'");
          break;
        }
        name += "." + member;
      }
      Skip();
      if (pos_ >= s_.size() || s_[pos_] != '=' || (pos_ + 1 < s_.size() && s_[pos_ + 1] == '=')) {
        Fail("expected '='");
        break;
      }
      ++pos_;
      StNode v = Expression();
      if (failed_) break;
      out += (out.empty() ? "" : " ") + name + " := " + v.text + ";";
      Skip();
      if (pos_ < s_.size() && s_[pos_] != ';') {
        Fail("expected ';'");
        break;
      }
    }
    return out;
  }

  bool AtEnd() {
    Skip();
    return pos_ >= s_.size();
  }
  void Fail(std::string msg) {
    if (failed_) return;
    failed_ = true;
    error_ = {1, static_cast<int>(pos_) + 1, std::move(msg)};
  }

 private:
  void Skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool Eat(std::string_view tok) {
    Skip();
    if (s_.substr(pos_, tok.size()) != tok) return false;
    if (std::isalpha(static_cast<unsigned char>(tok[0]))) {  // whole word
      std::size_t e = pos_ + tok.size();
      if (e < s_.size() && IsIdentChar(s_[e])) return false;
    }
    pos_ += tok.size();
    return true;
  }
  std::string Ident() {
    Skip();
    if (pos_ >= s_.size() || !IsIdentStart(s_[pos_])) return {};
    std::size_t b = pos_;
    while (pos_ < s_.size() && IsIdentChar(s_[pos_])) ++pos_;
    return std::string(s_.substr(b, pos_ - b));
  }

  StNode Ternary() {
    StNode c = Or();
    if (!failed_ && Eat("?")) {
      StNode a = Expression();
      if (!Eat(":")) {
        Fail("expected ':'");
        return {};
      }
      StNode b = Expression();
      return {"SEL(" + c.text + ", " + b.text + ", " + a.text + ")", sPrimary};
    }
    return c;
  }
  StNode Or() {
    StNode l = And();
    while (!failed_ && (Eat("or") || Eat("||"))) {
      StNode r = And();
      l = {WrapSt(l, sOr) + " OR " + WrapSt(r, sXor), sOr};
    }
    return l;
  }
  StNode And() {
    StNode l = Not();
    while (!failed_ && (Eat("and") || Eat("&&"))) {
      StNode r = Not();
      l = {WrapSt(l, sAnd) + " AND " + WrapSt(r, sEquality), sAnd};
    }
    return l;
  }
  StNode Not() {
    Skip();
    if (Eat("not") || (pos_ < s_.size() && s_[pos_] == '!' &&
                       !(pos_ + 1 < s_.size() && s_[pos_ + 1] == '=') && Eat("!"))) {
      StNode n = Not();
      return {"NOT " + WrapSt(n, sPrimary), sUnary};
    }
    return Compare();
  }
  StNode Compare() {
    StNode l = Sum();
    if (failed_) return l;
    struct C {
      const char* gf;
      const char* st;
      int level;
    };
    static const C kOps[] = {{"<=", " <= ", sRelation}, {">=", " >= ", sRelation},
                             {"==", " = ", sEquality},  {"!=", " <> ", sEquality},
                             {"<", " < ", sRelation},   {">", " > ", sRelation}};
    for (const auto& op : kOps) {
      if (Eat(op.gf)) {
        StNode r = Sum();
        return {WrapSt(l, op.level - 1) + op.st + WrapSt(r, op.level - 1), op.level};
      }
    }
    return l;
  }
  StNode Sum() {
    StNode l = Product();
    for (;;) {
      if (failed_) return l;
      const char* op = Eat("+") ? " + " : Eat("-") ? " - " : nullptr;
      if (!op) return l;
      StNode r = Product();
      l = {WrapSt(l, sSum) + op + WrapSt(r, sProduct), sSum};
    }
  }
  StNode Product() {
    StNode l = Unary();
    for (;;) {
      if (failed_) return l;
      const char* op = Eat("*") ? " * " : Eat("/") ? " / " : Eat("%") ? " MOD " : nullptr;
      if (!op) return l;
      StNode r = Unary();
      l = {WrapSt(l, sProduct) + op + WrapSt(r, sPower), sProduct};
    }
  }
  StNode Unary() {
    if (Eat("-")) {
      StNode n = Unary();
      return {"-" + WrapSt(n, sPrimary), sUnary};
    }
    if (Eat("+")) return Unary();
    return Power();
  }
  StNode Power() {
    StNode b = Primary();
    if (!failed_ && Eat("^")) {
      StNode e = Unary();  // right-associative in gradeflow
      return {WrapSt(b, sUnary) + " ** " + WrapSt(e, sUnary), sPower};
    }
    return b;
  }
  StNode Primary() {
    Skip();
    if (pos_ >= s_.size()) {
      Fail("unexpected end of the expression");
      return {};
    }
    const char c = s_[pos_];
    if (c == '(') {
      ++pos_;
      StNode n = Expression();
      if (!Eat(")")) Fail("expected ')'");
      return {"(" + n.text + ")", sPrimary};
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      std::size_t b = pos_;
      while (pos_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[pos_])) ||
                                  s_[pos_] == '.'))
        ++pos_;
      if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
        ++pos_;
        if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
        while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      }
      double v = 0;
      auto r = std::from_chars(s_.data() + b, s_.data() + pos_, v);
      if (r.ec != std::errc() || r.ptr != s_.data() + pos_) {
        pos_ = b;
        Fail("bad number");
        return {};
      }
      return {StNumber(v), sPrimary};
    }
    const std::size_t at = pos_;
    std::string name = Ident();
    if (name.empty()) {
      Fail(std::string("unexpected '") + c + "'");
      return {};
    }
    if (name == "true") return {"TRUE", sPrimary};
    if (name == "false") return {"FALSE", sPrimary};
    if (name == "pi") return {StNumber(3.141592653589793), sPrimary};
    Skip();
    if (pos_ < s_.size() && s_[pos_] == '(') {
      ++pos_;
      std::vector<StNode> args;
      if (!Eat(")")) {
        for (;;) {
          args.push_back(Expression());
          if (failed_) return {};
          if (Eat(",")) continue;
          if (!Eat(")")) {
            Fail("expected ')' or ','");
            return {};
          }
          break;
        }
      }
      return Call(name, args, at);
    }
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      std::string attr = Ident();
      if (attr == "x") return {name + ".X", sPrimary};
      if (attr == "t") return {"TIME_TO_REAL(" + name + ".T)", sPrimary};
      if (attr == "q") return {name + ".Q", sPrimary};
      if (attr == "n" || attr.empty()) {
        pos_ = at;
        Fail("step attribute '" + name + "." + attr + "' has no ST equivalent");
        return {};
      }
      return {name + "." + attr, sPrimary};  // a dotted tag: member of a structured external
    }
    return {name, sPrimary};
  }
  StNode Call(const std::string& f, const std::vector<StNode>& a, std::size_t at) {
    auto join = [&](const std::string& name) {
      std::string s = name + "(";
      for (std::size_t k = 0; k < a.size(); ++k) s += (k ? ", " : "") + a[k].text;
      return StNode{s + ")", sPrimary};
    };
    struct M {
      const char* gf;
      const char* st;
      std::size_t n;
    };
    static const M kMap[] = {{"abs", "ABS", 1},   {"sqrt", "SQRT", 1}, {"exp", "EXP", 1},
                             {"ln", "LN", 1},     {"log", "LN", 1},    {"log10", "LOG", 1},
                             {"sin", "SIN", 1},   {"cos", "COS", 1},   {"tan", "TAN", 1},
                             {"asin", "ASIN", 1}, {"acos", "ACOS", 1}, {"atan", "ATAN", 1},
                             {"trunc", "TRUNC", 1}, {"pow", "EXPT", 2}};
    for (const auto& m : kMap)
      if (f == m.gf && a.size() == m.n) return join(m.st);
    if ((f == "min" || f == "max") && !a.empty()) {
      if (a.size() == 1) return a[0];
      return join(f == "min" ? "MIN" : "MAX");
    }
    if (f == "clamp" && a.size() == 3)
      return {"LIMIT(" + a[1].text + ", " + a[0].text + ", " + a[2].text + ")", sPrimary};
    if (f == "if" && a.size() == 3)
      return {"SEL(" + a[0].text + ", " + a[2].text + ", " + a[1].text + ")", sPrimary};
    if (f == "fmod" && a.size() == 2)
      return {WrapSt(a[0], sProduct) + " MOD " + WrapSt(a[1], sPower), sProduct};
    if ((f == "sum" || f == "avg") && !a.empty()) {
      std::string s;
      for (std::size_t k = 0; k < a.size(); ++k) s += (k ? " + " : "") + WrapSt(a[k], sProduct);
      if (f == "sum") return {s, a.size() > 1 ? sSum : a[0].level};
      return {"(" + s + ") / " + StNumber(static_cast<double>(a.size())) + ".0", sProduct};
    }
    pos_ = at;
    Fail("function '" + f + "' with " + std::to_string(a.size()) +
         " argument(s) has no ST equivalent");
    return {};
  }

  std::string_view s_;
  std::size_t pos_{0};
  bool failed_{false};
  Error error_;
};

}  // namespace

// ---- public --------------------------------------------------------------------------------

void Names::AddVariable(std::string_view st_name, std::string gradeflow_name, Type type) {
  variables_.push_back({Lower(st_name), {std::move(gradeflow_name), type}});
}
void Names::AddStep(std::string_view st_name, std::string gradeflow_id) {
  steps_.push_back({Lower(st_name), std::move(gradeflow_id)});
}
void Names::AddAction(std::string_view st_name, std::string gradeflow_name) {
  actions_.push_back({Lower(st_name), std::move(gradeflow_name)});
}
const std::string* Names::FindAction(std::string_view st_name) const {
  const std::string k = Lower(st_name);
  for (const auto& [key, id] : actions_)
    if (key == k) return &id;
  return nullptr;
}
void Names::AddTagGroup(std::string_view st_name, std::string gradeflow_name) {
  groups_.push_back({Lower(st_name), std::move(gradeflow_name)});
}
const std::string* Names::FindTagGroup(std::string_view st_name) const {
  const std::string k = Lower(st_name);
  for (const auto& [key, id] : groups_)
    if (key == k) return &id;
  return nullptr;
}
const NameInfo* Names::FindVariable(std::string_view st_name) const {
  const std::string k = Lower(st_name);
  for (const auto& [key, info] : variables_)
    if (key == k) return &info;
  return nullptr;
}
const std::string* Names::FindStep(std::string_view st_name) const {
  const std::string k = Lower(st_name);
  for (const auto& [key, id] : steps_)
    if (key == k) return &id;
  return nullptr;
}

std::string Error::ToString() const {
  return "line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + message;
}

std::string GradeflowName(std::string_view st_name) {
  std::string n(st_name);
  if (expr::IsReserved(n)) n += "_";
  return n;
}

std::optional<std::string> TranslateExpression(std::string_view st, const Names& names,
                                               Error* error) {
  std::vector<Token> tokens;
  if (!Lex(st, &tokens, error)) return std::nullopt;
  StParser p(std::move(tokens), names);
  if (p.AtEnd()) {
    *error = {p.Peek().line, p.Peek().column, "empty expression"};
    return std::nullopt;
  }
  Node n = p.Expression();
  if (!p.failed() && !p.AtEnd()) p.Fail(p.Peek(), "unexpected '" + p.Peek().text + "' after the expression");
  if (p.failed()) {
    *error = p.error();
    return std::nullopt;
  }
  return n.text;
}

std::optional<std::string> TranslateStatements(std::string_view st, const Names& names,
                                               Error* error) {
  std::vector<Token> tokens;
  if (!Lex(st, &tokens, error)) return std::nullopt;
  StParser p(std::move(tokens), names);
  std::string s = p.Statements();
  if (p.failed()) {
    *error = p.error();
    return std::nullopt;
  }
  return s;
}

std::optional<std::string> TranslateTransitionBody(std::string_view st, std::string_view name,
                                                   const Names& names, Error* error) {
  std::vector<Token> tokens;
  if (!Lex(st, &tokens, error)) return std::nullopt;
  StParser p(std::move(tokens), names);
  if (p.Peek().kind == Tok::kAssign) {
    p.Next();
  } else if (p.Peek().kind == Tok::kIdent && p.Peek(1).kind == Tok::kAssign &&
             Lower(p.Peek().text) == Lower(name)) {
    p.Next();
    p.Next();
  }
  if (p.AtEnd()) {
    *error = {p.Peek().line, p.Peek().column, "empty transition condition"};
    return std::nullopt;
  }
  Node n = p.Expression();
  if (!p.failed()) p.Accept(Tok::kSemi);
  if (!p.failed() && !p.AtEnd()) p.Fail(p.Peek(), "unexpected '" + p.Peek().text + "' after the condition");
  if (p.failed()) {
    *error = p.error();
    return std::nullopt;
  }
  return n.text;
}

std::optional<double> ParseTimeLiteral(std::string_view text) {
  auto hash = text.find('#');
  if (hash == std::string_view::npos) return std::nullopt;
  const std::string prefix = Upper(text.substr(0, hash));
  if (prefix != "T" && prefix != "TIME" && prefix != "LT" && prefix != "LTIME") return std::nullopt;
  std::string s;
  for (char c : text.substr(hash + 1))
    if (c != '_') s.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  bool negative = false;
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) negative = s[i++] == '-';
  if (i >= s.size()) return std::nullopt;
  double total = 0;
  int last_rank = 100;
  bool fraction_seen = false;
  while (i < s.size()) {
    if (fraction_seen) return std::nullopt;  // only the last unit may have a fraction
    std::size_t b = i;
    while (i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.')) ++i;
    if (b == i) return std::nullopt;
    double v = 0;
    auto r = std::from_chars(s.data() + b, s.data() + i, v);
    if (r.ec != std::errc() || r.ptr != s.data() + i) return std::nullopt;
    fraction_seen = s.substr(b, i - b).find('.') != std::string::npos;
    std::size_t u = i;
    while (i < s.size() && std::isalpha(static_cast<unsigned char>(s[i]))) ++i;
    const std::string unit = s.substr(u, i - u);
    struct U {
      const char* name;
      double seconds;
      int rank;
    };
    static const U kUnits[] = {{"d", 86400, 6}, {"h", 3600, 5}, {"m", 60, 4}, {"s", 1, 3},
                               {"ms", 1e-3, 2}, {"us", 1e-6, 1}, {"ns", 1e-9, 0}};
    const U* found = nullptr;
    for (const auto& k : kUnits)
      if (unit == k.name) found = &k;
    if (!found || found->rank >= last_rank) return std::nullopt;
    last_rank = found->rank;
    total += v * found->seconds;
  }
  return negative ? -total : total;
}

std::string FormatTimeLiteral(double seconds) {
  const double ms = seconds * 1000.0;
  if (std::abs(seconds - std::round(seconds)) < 1e-12 * std::max(1.0, std::abs(seconds)))
    return "T#" + FormatNumber(std::round(seconds)) + "s";
  if (std::abs(ms - std::round(ms)) < 1e-9 * std::max(1.0, std::abs(ms)))
    return "T#" + FormatNumber(std::round(ms)) + "ms";
  std::string s = FormatNumber(seconds);
  if (s.find_first_of("eE") != std::string::npos) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9f", seconds);
    s = buf;
  }
  return "T#" + s + "s";
}

std::optional<double> ParseSimpleValue(std::string_view text) {
  std::string_view t = text;
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.remove_suffix(1);
  const std::string u = Upper(t);
  if (u == "TRUE" || u == "BOOL#TRUE" || u == "BOOL#1") return 1.0;
  if (u == "FALSE" || u == "BOOL#FALSE" || u == "BOOL#0") return 0.0;
  if (auto time = ParseTimeLiteral(t)) return time;
  bool negative = false;
  std::string_view num = t;
  auto hash = t.find('#');
  if (hash != std::string_view::npos && !std::isdigit(static_cast<unsigned char>(t[0])))
    num = t.substr(hash + 1);  // typed literal INT#5
  if (!num.empty() && (num[0] == '-' || num[0] == '+')) {
    negative = num[0] == '-';
    num.remove_prefix(1);
  }
  bool is_int = false;
  auto v = StLexer::ParseNumber(num, &is_int);
  if (!v) return std::nullopt;
  return negative ? -*v : *v;
}

std::optional<std::string> ExpressionToSt(std::string_view expression, Error* error) {
  GfParser p(expression);
  StNode n = p.Expression();
  if (!p.failed() && !p.AtEnd()) p.Fail("unexpected text after the expression");
  if (p.failed()) {
    *error = p.error();
    return std::nullopt;
  }
  return n.text;
}

std::optional<std::string> StatementsToSt(std::string_view statements, Error* error) {
  GfParser p(statements);
  std::string s = p.Statements();
  if (p.failed()) {
    *error = p.error();
    return std::nullopt;
  }
  return s;
}

std::string FormatNumber(double v) { return FormatExact(v); }

}  // namespace gradeflow::charts::st

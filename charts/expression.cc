/// @file
/// Compiler and evaluator of the gradeflow expression language (see expression.h and the grammar
/// in docs/expressions.md).
///
/// Pipeline, all at chart build time:
///   1. Lexer: text -> tokens. Lexical errors become diagnostics and error tokens.
///   2. Parser: recursive descent over the grammar -> an AST in an arena. Names are resolved
///      while parsing. The arena is in post-order (children before their parent), which lets the
///      later passes run as loops instead of recursion (a left-deep chain `a+b+c+...` of any
///      length is safe; recursion depth of the parser itself is bounded by kMaxNesting).
///   3. Folder: every subtree without slot reads becomes a constant, computed by the evaluator
///      itself so that folding and evaluation cannot disagree.
///   4. Planner/emitter: AST -> flat postfix code with fused instructions (slot or constant right
///      operands, `slot CMP const` in one instruction, `and`/`or` with such a comparison in one
///      instruction), commutative operands swapped to fuse leaves and to save stack.
///   5. Verifier: the stack effect of the code is simulated; deeper than Program::kMaxStack is a
///      compile error, so Evaluate can use a fixed local array without any run-time check.
///
/// Evaluation keeps the top of the stack in a local ("acc") and runs a single switch loop.

#include "charts/expression.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace gradeflow::expr {

/// The only code allowed to build a Program from its parts (Program befriends it).
class Compiler {
 public:
  static Program Make(std::vector<Instruction> code, std::vector<Slot> reads, int max_stack) {
    Program p;
    if (code.size() <= Program::kInline) {
      std::copy(code.begin(), code.end(), p.inline_.begin());
      p.inline_size_ = static_cast<std::uint8_t>(code.size());
    } else {
      p.code_ = std::move(code);
    }
    p.reads_ = std::move(reads);
    p.max_stack_ = max_stack;
    return p;
  }
};

namespace {

// ---------------------------------------------------------------------------------------------
// Semantics of the operators, shared by evaluation and constant folding.

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A value is true when it is non-zero and not NaN (fabs(NaN) > 0 is false).
inline bool Truth(double v) noexcept { return std::fabs(v) > 0.0; }
inline double Bool(bool b) noexcept { return static_cast<double>(b); }

inline double AddF(double x, double y) noexcept { return x + y; }
inline double SubF(double x, double y) noexcept { return x - y; }
inline double MulF(double x, double y) noexcept { return x * y; }
inline double DivF(double x, double y) noexcept { return x / y; }
inline double ModF(double x, double y) noexcept { return std::fmod(x, y); }
inline double PowF(double x, double y) noexcept { return std::pow(x, y); }
inline double LtF(double x, double y) noexcept { return Bool(x < y); }
inline double LeF(double x, double y) noexcept { return Bool(x <= y); }
inline double GtF(double x, double y) noexcept { return Bool(x > y); }
inline double GeF(double x, double y) noexcept { return Bool(x >= y); }
inline double EqF(double x, double y) noexcept { return Bool(x == y); }
inline double NeF(double x, double y) noexcept { return Bool(x != y); }
// Both operands are always evaluated (no side effects), so `&`/`|` avoid branches.
inline int Bit(bool b) noexcept { return static_cast<int>(b); }
inline double AndF(double x, double y) noexcept { return Bool(Bit(Truth(x)) & Bit(Truth(y))); }
inline double OrF(double x, double y) noexcept { return Bool(Bit(Truth(x)) | Bit(Truth(y))); }
/// min/max: NaN in, NaN out; between equal values the first one is kept.
inline double MinF(double x, double y) noexcept { return (y < x || std::isnan(y)) ? y : x; }
inline double MaxF(double x, double y) noexcept { return (y > x || std::isnan(y)) ? y : x; }
inline double Atan2F(double x, double y) noexcept { return std::atan2(x, y); }
inline double HypotF(double x, double y) noexcept { return std::hypot(x, y); }
/// Reversed forms: the right operand comes first in the code.
inline double RSubF(double x, double y) noexcept { return y - x; }
inline double RDivF(double x, double y) noexcept { return y / x; }
inline double SignF(double v) noexcept { return v > 0 ? 1.0 : (v < 0 ? -1.0 : v); }

/// The interpreter. Programs are verified at compile time: the stack never holds more than
/// Program::kMaxStack values, never underflows and the code ends with kReturn.
[[gnu::always_inline]] inline double Execute(const Instruction* pc, const double* slots) noexcept {
  double stack[Program::kMaxStack];
  double* sp = stack;
  double acc = 0.0;
  // clang-format off
#define GRADEFLOW_BINARY(NAME, F)                          \
  case Op::k##NAME: {                                      \
    const double x = *--sp;                                \
    acc = F(x, acc);                                       \
    break;                                                 \
  }                                                        \
  case Op::k##NAME##S: acc = F(acc, slots[pc->a]); break;  \
  case Op::k##NAME##K: acc = F(acc, pc->k); break;
#define GRADEFLOW_COMPARE(NAME, CMP)                                              \
  case Op::k##NAME##SK: *sp++ = acc; acc = Bool(slots[pc->a] CMP pc->k); break;   \
  case Op::kAnd##NAME##SK: acc = Bool(Bit(Truth(acc)) & Bit(slots[pc->a] CMP pc->k)); break; \
  case Op::kOr##NAME##SK: acc = Bool(Bit(Truth(acc)) | Bit(slots[pc->a] CMP pc->k)); break;
#define GRADEFLOW_UNARY(NAME, EXPR) \
  case Op::k##NAME: acc = EXPR; break;
  for (;; ++pc) {
    switch (pc->op) {
      case Op::kReturn: return acc;
      case Op::kConst: *sp++ = acc; acc = pc->k; break;
      case Op::kSlot: *sp++ = acc; acc = slots[pc->a]; break;
      GRADEFLOW_BINARY(Add, AddF)
      GRADEFLOW_BINARY(Sub, SubF)
      GRADEFLOW_BINARY(Mul, MulF)
      GRADEFLOW_BINARY(Div, DivF)
      GRADEFLOW_BINARY(Mod, ModF)
      GRADEFLOW_BINARY(Pow, PowF)
      GRADEFLOW_BINARY(Lt, LtF)
      GRADEFLOW_BINARY(Le, LeF)
      GRADEFLOW_BINARY(Gt, GtF)
      GRADEFLOW_BINARY(Ge, GeF)
      GRADEFLOW_BINARY(Eq, EqF)
      GRADEFLOW_BINARY(Ne, NeF)
      GRADEFLOW_BINARY(And, AndF)
      GRADEFLOW_BINARY(Or, OrF)
      GRADEFLOW_BINARY(Min, MinF)
      GRADEFLOW_BINARY(Max, MaxF)
      GRADEFLOW_BINARY(Atan2, Atan2F)
      GRADEFLOW_BINARY(Hypot, HypotF)
      GRADEFLOW_BINARY(RSub, RSubF)
      GRADEFLOW_BINARY(RDiv, RDivF)
      GRADEFLOW_COMPARE(Lt, <)
      GRADEFLOW_COMPARE(Le, <=)
      GRADEFLOW_COMPARE(Gt, >)
      GRADEFLOW_COMPARE(Ge, >=)
      GRADEFLOW_COMPARE(Eq, ==)
      GRADEFLOW_COMPARE(Ne, !=)
      GRADEFLOW_UNARY(Neg, -acc)
      GRADEFLOW_UNARY(Not, Bool(!Truth(acc)))
      GRADEFLOW_UNARY(Abs, std::fabs(acc))
      GRADEFLOW_UNARY(Sqrt, std::sqrt(acc))
      GRADEFLOW_UNARY(Exp, std::exp(acc))
      GRADEFLOW_UNARY(Ln, std::log(acc))
      GRADEFLOW_UNARY(Log10, std::log10(acc))
      GRADEFLOW_UNARY(Log2, std::log2(acc))
      GRADEFLOW_UNARY(Sin, std::sin(acc))
      GRADEFLOW_UNARY(Cos, std::cos(acc))
      GRADEFLOW_UNARY(Tan, std::tan(acc))
      GRADEFLOW_UNARY(Asin, std::asin(acc))
      GRADEFLOW_UNARY(Acos, std::acos(acc))
      GRADEFLOW_UNARY(Atan, std::atan(acc))
      GRADEFLOW_UNARY(Sinh, std::sinh(acc))
      GRADEFLOW_UNARY(Cosh, std::cosh(acc))
      GRADEFLOW_UNARY(Tanh, std::tanh(acc))
      GRADEFLOW_UNARY(Floor, std::floor(acc))
      GRADEFLOW_UNARY(Ceil, std::ceil(acc))
      GRADEFLOW_UNARY(Round, std::round(acc))
      GRADEFLOW_UNARY(Trunc, std::trunc(acc))
      GRADEFLOW_UNARY(Sign, SignF(acc))
      case Op::kSelect: {
        const double a = *--sp;
        const double c = *--sp;
        acc = Truth(c) ? a : acc;
        break;
      }
    }
  }
#undef GRADEFLOW_BINARY
#undef GRADEFLOW_COMPARE
#undef GRADEFLOW_UNARY
  // clang-format on
}

// ---------------------------------------------------------------------------------------------
// Opcode classification.

/// The binary operators in opcode order; each has three consecutive forms (stack, S, K).
constexpr Op kFirstBinary = Op::kAdd;
constexpr Op kLastBinary = Op::kRDivK;
static_assert(static_cast<int>(kLastBinary) - static_cast<int>(kFirstBinary) + 1 == 20 * 3);
static_assert(static_cast<int>(Op::kLtSK) == static_cast<int>(kLastBinary) + 1);
static_assert(static_cast<int>(Op::kAndLtSK) == static_cast<int>(Op::kLtSK) + 6);
static_assert(static_cast<int>(Op::kOrLtSK) == static_cast<int>(Op::kAndLtSK) + 6);
static_assert(static_cast<int>(Op::kNeS) == static_cast<int>(Op::kNe) + 1);
static_assert(static_cast<int>(Op::kNe) == static_cast<int>(Op::kLt) + 15);

constexpr int Code(Op op) { return static_cast<int>(op); }
constexpr Op Shift(Op op, int by) { return static_cast<Op>(Code(op) + by); }

/// Form of a binary opcode: 0 stack, 1 slot right operand, 2 constant right operand.
constexpr int BinaryForm(Op op) { return (Code(op) - Code(kFirstBinary)) % 3; }
constexpr bool IsBinary(Op op) { return op >= kFirstBinary && op <= kLastBinary; }
/// The stack form (kLt) of a stack-form comparison, or false.
constexpr bool IsCompare(Op op) { return op >= Op::kLt && op <= Op::kNe && BinaryForm(op) == 0; }
/// kLt -> kLtSK etc.
constexpr Op CompareSK(Op cmp) { return Shift(Op::kLtSK, (Code(cmp) - Code(Op::kLt)) / 3); }
/// `a CMP b` == `b FLIP(CMP) a`.
constexpr Op FlipCompare(Op cmp) {
  switch (cmp) {
    case Op::kLt:
      return Op::kGt;
    case Op::kLe:
      return Op::kGe;
    case Op::kGt:
      return Op::kLt;
    case Op::kGe:
      return Op::kLe;
    default:
      return cmp;  // == and != are symmetric
  }
}
/// The operator that computes `l OP r` from (r, l), or kReturn when there is none.
constexpr Op Swapped(Op op) {
  switch (op) {
    case Op::kAdd:
    case Op::kMul:
    case Op::kEq:
    case Op::kNe:
    case Op::kAnd:
    case Op::kOr:
      return op;
    case Op::kLt:
    case Op::kLe:
    case Op::kGt:
    case Op::kGe:
      return FlipCompare(op);
    case Op::kSub:
      return Op::kRSub;
    case Op::kDiv:
      return Op::kRDiv;
    case Op::kRSub:
      return Op::kSub;
    case Op::kRDiv:
      return Op::kDiv;
    default:
      return Op::kReturn;
  }
}

/// Change in the number of values (acc included) an instruction makes, and how many it needs.
struct StackEffect {
  int needs;
  int delta;
};
StackEffect EffectOf(Op op) {
  if (op == Op::kReturn) return {1, 0};
  if (op == Op::kConst || op == Op::kSlot) return {0, 1};
  if (IsBinary(op)) return BinaryForm(op) == 0 ? StackEffect{2, -1} : StackEffect{1, 0};
  if (op >= Op::kLtSK && op <= Op::kNeSK) return {0, 1};
  if (op >= Op::kAndLtSK && op <= Op::kOrNeSK) return {1, 0};
  if (op == Op::kSelect) return {3, -2};
  return {1, 0};  // unary
}
bool ReadsSlot(Op op) {
  if (op == Op::kSlot) return true;
  if (IsBinary(op)) return BinaryForm(op) == 1;
  return op >= Op::kLtSK && op <= Op::kOrNeSK;
}

// ---------------------------------------------------------------------------------------------
// Functions and reserved words.

enum class FnKind : std::uint8_t { kUnary, kBinary, kMin, kMax, kSum, kAvg, kClamp, kIf };

struct Function {
  std::string_view name;
  FnKind kind;
  Op op;      // for kUnary and kBinary
  int arity;  // -1: one or more
};

constexpr Function kFunctions[] = {
    {"abs", FnKind::kUnary, Op::kAbs, 1},     {"sqrt", FnKind::kUnary, Op::kSqrt, 1},
    {"exp", FnKind::kUnary, Op::kExp, 1},     {"ln", FnKind::kUnary, Op::kLn, 1},
    {"log", FnKind::kUnary, Op::kLn, 1},      {"log10", FnKind::kUnary, Op::kLog10, 1},
    {"log2", FnKind::kUnary, Op::kLog2, 1},   {"sin", FnKind::kUnary, Op::kSin, 1},
    {"cos", FnKind::kUnary, Op::kCos, 1},     {"tan", FnKind::kUnary, Op::kTan, 1},
    {"asin", FnKind::kUnary, Op::kAsin, 1},   {"acos", FnKind::kUnary, Op::kAcos, 1},
    {"atan", FnKind::kUnary, Op::kAtan, 1},   {"atan2", FnKind::kBinary, Op::kAtan2, 2},
    {"sinh", FnKind::kUnary, Op::kSinh, 1},   {"cosh", FnKind::kUnary, Op::kCosh, 1},
    {"tanh", FnKind::kUnary, Op::kTanh, 1},   {"floor", FnKind::kUnary, Op::kFloor, 1},
    {"ceil", FnKind::kUnary, Op::kCeil, 1},   {"round", FnKind::kUnary, Op::kRound, 1},
    {"trunc", FnKind::kUnary, Op::kTrunc, 1}, {"sign", FnKind::kUnary, Op::kSign, 1},
    {"pow", FnKind::kBinary, Op::kPow, 2},    {"min", FnKind::kMin, Op::kMin, -1},
    {"max", FnKind::kMax, Op::kMax, -1},      {"sum", FnKind::kSum, Op::kAdd, -1},
    {"avg", FnKind::kAvg, Op::kAdd, -1},      {"clamp", FnKind::kClamp, Op::kMin, 3},
    {"if", FnKind::kIf, Op::kSelect, 3},      {"hypot", FnKind::kBinary, Op::kHypot, 2},
    {"fmod", FnKind::kBinary, Op::kMod, 2},
};

const Function* FindFunction(std::string_view name) {
  for (const Function& f : kFunctions)
    if (f.name == name) return &f;
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Diagnostics.

/// Collects diagnostics, at most kMaxDiagnostics of them (fuzzed input can make many).
class DiagSink {
 public:
  static constexpr std::size_t kMaxDiagnostics = 100;

  void Add(int column, std::string message) {
    if (list_.size() < kMaxDiagnostics) {
      list_.push_back({column, std::move(message)});
    } else if (!full_) {
      full_ = true;
      list_.push_back({column, "too many errors; giving up"});
    }
  }
  std::size_t size() const { return list_.size(); }
  bool empty() const { return list_.empty(); }
  /// Appends the diagnostics, ordered by column, to *out (when out is not null).
  void MoveTo(std::vector<Diagnostic>* out) {
    std::stable_sort(list_.begin(), list_.end(),
                     [](const Diagnostic& a, const Diagnostic& b) { return a.column < b.column; });
    if (out) out->insert(out->end(), list_.begin(), list_.end());
  }

 private:
  std::vector<Diagnostic> list_;
  bool full_{false};
};

/// Length of the valid UTF-8 sequence at s[i], or 0.
std::size_t Utf8Length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

/// Source text made safe to show in a message: printable ASCII and valid UTF-8 as they are,
/// other bytes as \xHH; long text is cut.
std::string Printable(std::string_view s) {
  constexpr std::size_t kMax = 80;
  std::string out;
  std::size_t i = 0;
  while (i < s.size() && i < kMax) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
      ++i;
    } else if (std::size_t n = c >= 0x80 ? Utf8Length(s, i) : 0; n > 0) {
      out.append(s.substr(i, n));
      i += n;
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
      ++i;
    }
  }
  if (i < s.size()) out += "...";
  return out;
}

std::string Quoted(std::string_view s) { return "'" + Printable(s) + "'"; }

// ---------------------------------------------------------------------------------------------
// Lexer.

// clang-format off
enum class Tok : std::uint8_t {
  kEnd, kError, kNumber, kName, kAttr,
  kAnd, kOr, kNot, kTrue, kFalse, kPi,
  kPlus, kMinus, kStar, kSlash, kPercent, kCaret,
  kLParen, kRParen, kComma, kSemicolon, kQuestion, kColon,
  kLt, kLe, kGt, kGe, kEq, kNe, kAssign,
};
// clang-format on

struct Token {
  Tok kind{Tok::kEnd};
  int pos{0};       ///< byte offset of the first character
  int len{0};       ///< length in bytes
  int dot{0};       ///< kAttr: byte offset of the '.'
  double value{0};  ///< kNumber
};

constexpr std::size_t kMaxText = std::size_t{1} << 24;

bool IsIdentStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool IsIdentChar(char c) { return IsIdentStart(c) || (c >= '0' && c <= '9'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

Tok KeywordKind(std::string_view w) {
  if (w == "and") return Tok::kAnd;
  if (w == "or") return Tok::kOr;
  if (w == "not") return Tok::kNot;
  if (w == "true") return Tok::kTrue;
  if (w == "false") return Tok::kFalse;
  if (w == "pi") return Tok::kPi;
  return Tok::kName;
}

/// The token of a one-character operator or punctuation mark, or kError.
Tok Punctuation(char c) {
  switch (c) {
    case '+':
      return Tok::kPlus;
    case '-':
      return Tok::kMinus;
    case '*':
      return Tok::kStar;
    case '/':
      return Tok::kSlash;
    case '%':
      return Tok::kPercent;
    case '^':
      return Tok::kCaret;
    case '(':
      return Tok::kLParen;
    case ')':
      return Tok::kRParen;
    case ',':
      return Tok::kComma;
    case ';':
      return Tok::kSemicolon;
    case '?':
      return Tok::kQuestion;
    case ':':
      return Tok::kColon;
    case '<':
      return Tok::kLt;
    case '>':
      return Tok::kGt;
    case '=':
      return Tok::kAssign;
    case '!':
      return Tok::kNot;
    default:
      return Tok::kError;
  }
}

/// Splits text (at most kMaxText bytes) into tokens, ending with kEnd. Lexical errors go to
/// *diags (when not null) and leave a kError token in the stream.
std::vector<Token> Lex(std::string_view text, DiagSink* diags) {
  std::vector<Token> out;
  const std::size_t n = text.size();
  auto error = [&](std::size_t pos, std::size_t len, std::string message) {
    out.push_back({Tok::kError, static_cast<int>(pos), static_cast<int>(len), 0, 0.0});
    if (diags) diags->Add(static_cast<int>(pos) + 1, std::move(message));
  };
  std::size_t i = 0;
  while (i < n) {
    const char c = text[i];
    if (IsSpace(c)) {
      ++i;
      continue;
    }
    const std::size_t start = i;
    auto emit = [&](Tok kind, std::size_t len) {
      out.push_back({kind, static_cast<int>(start), static_cast<int>(len), 0, 0.0});
      i = start + len;
    };
    const char next = i + 1 < n ? text[i + 1] : '\0';
    if (IsDigit(c) || (c == '.' && IsDigit(next))) {
      while (i < n && IsDigit(text[i])) ++i;
      if (i < n && text[i] == '.') {
        ++i;
        while (i < n && IsDigit(text[i])) ++i;
      }
      bool ok = true;
      if (i < n && (text[i] == 'e' || text[i] == 'E')) {
        ++i;
        if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
        if (i < n && IsDigit(text[i])) {
          while (i < n && IsDigit(text[i])) ++i;
        } else {
          ok = false;
        }
      }
      // A number glued to letters, digits or dots (`12abc`, `1.2.3`, `1e`) is one bad token.
      while (i < n && (IsIdentChar(text[i]) || text[i] == '.')) {
        ok = false;
        ++i;
      }
      const std::string_view s = text.substr(start, i - start);
      if (!ok) {
        error(start, s.size(), "malformed number " + Quoted(s));
        continue;
      }
      double v = 0;
      const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
        error(start, s.size(), "number out of range: " + Quoted(s));
        continue;
      }
      out.push_back({Tok::kNumber, static_cast<int>(start), static_cast<int>(s.size()), 0, v});
      continue;
    }
    if (IsIdentStart(c)) {
      while (i < n && IsIdentChar(text[i])) ++i;
      const std::string_view word = text.substr(start, i - start);
      if (i < n && text[i] == '.') {
        const std::size_t dot = i;
        if (i + 1 < n && IsIdentStart(text[i + 1])) {
          i += 2;
          while (i < n && IsIdentChar(text[i])) ++i;
          out.push_back({Tok::kAttr, static_cast<int>(start), static_cast<int>(i - start),
                         static_cast<int>(dot), 0.0});
          continue;
        }
        error(start, dot + 1 - start,
              "expected an attribute name after " + Quoted(text.substr(start, dot + 1 - start)));
        i = dot + 1;
        continue;
      }
      out.push_back(
          {KeywordKind(word), static_cast<int>(start), static_cast<int>(word.size()), 0, 0.0});
      continue;
    }
    if (next == '=' && (c == '<' || c == '>' || c == '=' || c == '!')) {
      emit(c == '<' ? Tok::kLe : c == '>' ? Tok::kGe : c == '=' ? Tok::kEq : Tok::kNe, 2);
      continue;
    }
    if ((c == '&' || c == '|') && next == c) {
      emit(c == '&' ? Tok::kAnd : Tok::kOr, 2);
      continue;
    }
    if (const Tok kind = Punctuation(c); kind != Tok::kError) {
      emit(kind, 1);
      continue;
    }
    if (c == '&' || c == '|') {
      error(start, 1,
            std::string("unexpected character '") + c + "'; use " +
                (c == '&' ? "'and' or '&&'" : "'or' or '||'"));
      i = start + 1;
      continue;
    }
    std::size_t len = 1;
    if (static_cast<unsigned char>(c) >= 0x80) len = std::max<std::size_t>(1, Utf8Length(text, i));
    error(start, len, "unexpected character " + Quoted(text.substr(start, len)));
    i = start + len;
  }
  out.push_back({Tok::kEnd, static_cast<int>(n), 0, 0, 0.0});
  return out;
}

// ---------------------------------------------------------------------------------------------
// AST.

enum class NodeKind : std::uint8_t { kConst, kSlot, kUnary, kBinary, kSelect };

/// A node of the AST. Children always have smaller indices than their parent.
struct Node {
  NodeKind kind{NodeKind::kConst};
  Op op{Op::kReturn};  ///< kUnary: the unary opcode; kBinary: the stack form of the operator
  int column{1};
  int a{-1}, b{-1}, c{-1};  ///< children (operand; left, right; condition, then, else)
  double value{0};          ///< kConst
  Slot slot{0};             ///< kSlot
};

/// How one node is emitted: its children in this order, then one instruction.
struct Plan {
  int child[3]{-1, -1, -1};
  int count{0};
  Instruction ins;
};

/// Turns the AST under a root into a Program (fold, plan, emit, verify).
class Builder {
 public:
  Builder(std::vector<Node>* nodes, DiagSink* diags) : nodes_(*nodes), diags_(diags) {}

  std::optional<Program> Build(int root) {
    Fold(root);
    const std::size_t n = static_cast<std::size_t>(root) + 1;
    plans_.assign(n, Plan{});
    depth_.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      plans_[i] = MakePlan(nodes_[i]);
      int d = 1;
      for (int k = 0; k < plans_[i].count; ++k)
        d = std::max(d, depth_[static_cast<std::size_t>(plans_[i].child[k])] + k);
      depth_[i] = d;
    }
    if (depth_[n - 1] > Program::kMaxStack) {
      // Report at the innermost node (lowest index) of the emitted tree that is too deep.
      std::vector<bool> reachable(n, false);
      reachable[n - 1] = true;
      int column = nodes_[n - 1].column;
      for (std::size_t i = n; i-- > 0;) {
        if (!reachable[i]) continue;
        if (depth_[i] > Program::kMaxStack) column = nodes_[i].column;
        for (int k = 0; k < plans_[i].count; ++k)
          reachable[static_cast<std::size_t>(plans_[i].child[k])] = true;
      }
      diags_->Add(column, "expression nests too deeply");
      return std::nullopt;
    }
    std::vector<Instruction> code = Emit(root);
    // Verify the stack discipline that Execute relies on.
    int values = 0, max_values = 0;
    std::vector<Slot> reads;
    for (const Instruction& ins : code) {
      const StackEffect e = EffectOf(ins.op);
      if (values < e.needs) return Internal();
      values += e.delta;
      max_values = std::max(max_values, values);
      if (ReadsSlot(ins.op)) reads.push_back(ins.a);
    }
    if (values != 1 || code.empty() || code.back().op != Op::kReturn ||
        max_values > Program::kMaxStack)
      return Internal();
    std::sort(reads.begin(), reads.end());
    reads.erase(std::unique(reads.begin(), reads.end()), reads.end());
    return Compiler::Make(std::move(code), std::move(reads), max_values);
  }

 private:
  std::optional<Program> Internal() {
    diags_->Add(1, "internal error: bad compiled code");
    return std::nullopt;
  }

  static double Run(std::initializer_list<Instruction> code) {
    return Execute(code.begin(), nullptr);
  }

  /// Replaces every constant subtree under root by its value (children first).
  void Fold(int root) {
    for (int i = 0; i <= root; ++i) {
      Node& x = nodes_[static_cast<std::size_t>(i)];
      const auto child = [&](int k) -> const Node& { return nodes_[static_cast<std::size_t>(k)]; };
      const auto is_const = [&](int k) { return child(k).kind == NodeKind::kConst; };
      const auto constant = [&](double v) {
        x.kind = NodeKind::kConst;
        x.value = v;
      };
      switch (x.kind) {
        case NodeKind::kConst:
        case NodeKind::kSlot:
          break;
        case NodeKind::kUnary:
          if (is_const(x.a)) constant(Run({{Op::kConst, 0, child(x.a).value}, {x.op, 0, 0}, {}}));
          break;
        case NodeKind::kBinary:
          if (is_const(x.a) && is_const(x.b))
            constant(Run({{Op::kConst, 0, child(x.a).value},
                          {Op::kConst, 0, child(x.b).value},
                          {x.op, 0, 0},
                          {}}));
          break;
        case NodeKind::kSelect:
          if (is_const(x.a)) {
            // Both branches are evaluated and one is selected: with a known condition the
            // result is simply the selected branch.
            const int column = x.column;
            x = child(Truth(child(x.a).value) ? x.b : x.c);
            x.column = column;
          }
          break;
      }
    }
  }

  static bool IsLeaf(const Node& x) {
    return x.kind == NodeKind::kConst || x.kind == NodeKind::kSlot;
  }
  /// The operand form (S or K) of a binary operator with a leaf right operand.
  static Instruction Fused(Op op, const Node& leaf) {
    if (leaf.kind == NodeKind::kSlot) return {Shift(op, 1), leaf.slot, 0.0};
    return {Shift(op, 2), 0, leaf.value};
  }
  /// For `slot CMP const` or `const CMP slot`: the compare-slot-constant instruction.
  std::optional<Instruction> SlotCompareConst(const Node& x) const {
    if (x.kind != NodeKind::kBinary || !IsCompare(x.op)) return std::nullopt;
    const Node& l = nodes_[static_cast<std::size_t>(x.a)];
    const Node& r = nodes_[static_cast<std::size_t>(x.b)];
    if (l.kind == NodeKind::kSlot && r.kind == NodeKind::kConst)
      return Instruction{CompareSK(x.op), l.slot, r.value};
    if (l.kind == NodeKind::kConst && r.kind == NodeKind::kSlot)
      return Instruction{CompareSK(FlipCompare(x.op)), r.slot, l.value};
    return std::nullopt;
  }

  Plan MakePlan(const Node& x) const {
    Plan p;
    const auto children = [&](std::initializer_list<int> list, Instruction ins) {
      for (int k : list) p.child[p.count++] = k;
      p.ins = ins;
      return p;
    };
    switch (x.kind) {
      case NodeKind::kConst:
        return children({}, {Op::kConst, 0, x.value});
      case NodeKind::kSlot:
        return children({}, {Op::kSlot, x.slot, 0.0});
      case NodeKind::kUnary:
        return children({x.a}, {x.op, 0, 0.0});
      case NodeKind::kSelect:
        return children({x.a, x.b, x.c}, {Op::kSelect, 0, 0.0});
      case NodeKind::kBinary:
        break;
    }
    const Node& l = nodes_[static_cast<std::size_t>(x.a)];
    const Node& r = nodes_[static_cast<std::size_t>(x.b)];
    if (auto sk = SlotCompareConst(x)) return children({}, *sk);
    if (x.op == Op::kAnd || x.op == Op::kOr) {
      const int shift = x.op == Op::kAnd ? 6 : 12;
      if (auto sk = SlotCompareConst(r))
        return children({x.a}, {Shift(sk->op, shift), sk->a, sk->k});
      if (auto sk = SlotCompareConst(l))
        return children({x.b}, {Shift(sk->op, shift), sk->a, sk->k});
    }
    if (IsLeaf(r)) return children({x.a}, Fused(x.op, r));
    const Op swapped = Swapped(x.op);
    const bool can_swap = swapped != Op::kReturn;
    if (IsLeaf(l) && can_swap) return children({x.b}, Fused(swapped, l));
    // Sethi-Ullman: the deeper operand first needs less stack.
    if (can_swap && depth_[static_cast<std::size_t>(x.b)] > depth_[static_cast<std::size_t>(x.a)])
      return children({x.b, x.a}, {swapped, 0, 0.0});
    return children({x.a, x.b}, {x.op, 0, 0.0});
  }

  std::vector<Instruction> Emit(int root) const {
    struct Task {
      int node;  // -1: emit ins
      Instruction ins;
    };
    std::vector<Instruction> code;
    std::vector<Task> todo{{-1, {Op::kReturn, 0, 0.0}}, {root, {}}};
    while (!todo.empty()) {
      const Task t = todo.back();
      todo.pop_back();
      if (t.node < 0) {
        code.push_back(t.ins);
        continue;
      }
      const Plan& p = plans_[static_cast<std::size_t>(t.node)];
      todo.push_back({-1, p.ins});
      for (int k = p.count - 1; k >= 0; --k) todo.push_back({p.child[k], {}});
    }
    return code;
  }

  std::vector<Node>& nodes_;
  DiagSink* diags_;
  std::vector<Plan> plans_;
  std::vector<int> depth_;
};

// ---------------------------------------------------------------------------------------------
// Parser.

/// Parses (and resolves) one text: a condition/value or a list of statements.
class Parser {
 public:
  /// Deepest nesting of parentheses, unary operators, `not`, `^` and `?:` accepted.
  static constexpr int kMaxNesting = 200;

  Parser(std::string_view text, const Resolver& resolver, DiagSink* diags)
      : text_(text), resolver_(resolver), diags_(diags) {
    if (text.size() > kMaxText) {
      diags_->Add(1, "expression is too long");
      tokens_.push_back({Tok::kEnd, 0, 0, 0, 0.0});
      too_long_ = true;
    } else {
      tokens_ = Lex(text, diags);
    }
  }

  /// A single expression (condition or value).
  std::optional<Program> Expression(const char* empty_message) {
    if (too_long_) return std::nullopt;
    if (Peek().kind == Tok::kEnd) {
      if (diags_->empty()) diags_->Add(1, empty_message);
      return std::nullopt;
    }
    int root = ParseExpr();
    if (root >= 0 && Peek().kind != Tok::kEnd)
      root = Fail(Peek(), "unexpected " + Describe(Peek()));
    if (root < 0) ScanRest(false);
    if (!diags_->empty()) return std::nullopt;
    return Builder(&nodes_, diags_).Build(root);
  }

  /// `name = expr { ; name = expr } [;]`, or nothing.
  std::optional<std::vector<Assignment>> Statements() {
    std::vector<Assignment> out;
    if (too_long_) return std::nullopt;
    while (Peek().kind != Tok::kEnd) {
      failed_ = false;
      nodes_.clear();
      if (!Statement(&out)) {
        ScanRest(true);
        while (Peek().kind != Tok::kEnd && Peek().kind != Tok::kSemicolon) Next();
      }
      if (Peek().kind == Tok::kSemicolon) Next();
    }
    if (!diags_->empty()) return std::nullopt;
    return out;
  }

 private:
  // --- tokens ---
  const Token& Peek() const { return tokens_[pos_]; }
  const Token& PeekAt(std::size_t k) const {
    return tokens_[std::min(pos_ + k, tokens_.size() - 1)];
  }
  Token Next() {
    Token t = tokens_[pos_];
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  std::string_view Text(const Token& t) const {
    return text_.substr(static_cast<std::size_t>(t.pos), static_cast<std::size_t>(t.len));
  }
  std::string Describe(const Token& t) const {
    if (t.kind == Tok::kEnd) return "end of expression";
    return Quoted(Text(t));
  }
  static std::string Column(const Token& t) { return std::to_string(t.pos + 1); }

  // --- errors ---
  /// A syntax error: reported, and parsing of the current expression stops (-1 is returned).
  /// Nothing is reported at an error token: the lexer already did.
  int Fail(const Token& at, std::string message) {
    if (!failed_ && at.kind != Tok::kError) diags_->Add(at.pos + 1, std::move(message));
    failed_ = true;
    return -1;
  }
  /// Fail() for the statement parser.
  bool Stop(const Token& at, std::string message) {
    Fail(at, std::move(message));
    return false;
  }
  /// An error after which parsing goes on.
  void Error(const Token& at, std::string message) { diags_->Add(at.pos + 1, std::move(message)); }
  /// Reports an unknown name once per compile.
  void Unknown(const Token& at, std::string message) {
    if (reported_.insert(message).second) Error(at, std::move(message));
  }

  /// After a syntax error: report the unknown names among the tokens not yet parsed, to the
  /// end of the text (or of the statement).
  void ScanRest(bool statement) {
    for (std::size_t i = pos_; i < tokens_.size(); ++i) {
      const Token& t = tokens_[i];
      if (t.kind == Tok::kEnd || (statement && t.kind == Tok::kSemicolon)) break;
      const bool call = i + 1 < tokens_.size() && tokens_[i + 1].kind == Tok::kLParen;
      if (t.kind == Tok::kName) {
        if (call) {
          if (!FindFunction(Text(t))) Unknown(t, "unknown function " + Quoted(Text(t)));
        } else if (!FindFunction(Text(t))) {
          if (!LookupName(t)) Unknown(t, "unknown name " + Quoted(Text(t)));
        }
      } else if (t.kind == Tok::kAttr) {
        if (!LookupAttribute(t)) Unknown(t, "unknown attribute " + Quoted(Text(t)));
      }
    }
  }

  std::optional<Symbol> LookupName(const Token& t) const {
    if (!resolver_.name) return std::nullopt;
    return resolver_.name(Text(t));
  }
  std::optional<Symbol> LookupAttribute(const Token& t) const {
    if (!resolver_.attribute) return std::nullopt;
    const auto dot = static_cast<std::size_t>(t.dot);
    const auto begin = static_cast<std::size_t>(t.pos);
    const auto end = begin + static_cast<std::size_t>(t.len);
    return resolver_.attribute(text_.substr(begin, dot - begin),
                               text_.substr(dot + 1, end - dot - 1));
  }

  /// Counts one level of nesting; false (and an error) when too deep.
  class Nest {
   public:
    explicit Nest(Parser* p) : p_(p) { ++p_->depth_; }
    ~Nest() { --p_->depth_; }
    Nest(const Nest&) = delete;
    Nest& operator=(const Nest&) = delete;
    bool ok() {
      if (p_->depth_ <= kMaxNesting) return true;
      p_->Fail(p_->Peek(), "expression nests too deeply");
      return false;
    }

   private:
    Parser* p_;
  };

  // --- nodes ---
  int Add(Node n) {
    nodes_.push_back(n);
    return static_cast<int>(nodes_.size()) - 1;
  }
  int Constant(double v, int pos) {
    Node n;
    n.value = v;
    n.column = pos + 1;
    return Add(n);
  }
  int Placeholder(int pos) { return Constant(kNaN, pos); }
  int Unary(Op op, int a, int pos) {
    Node n;
    n.kind = NodeKind::kUnary;
    n.op = op;
    n.a = a;
    n.column = pos + 1;
    return Add(n);
  }
  int Binary(Op op, int a, int b, int pos) {
    Node n;
    n.kind = NodeKind::kBinary;
    n.op = op;
    n.a = a;
    n.b = b;
    n.column = pos + 1;
    return Add(n);
  }
  int Select(int c, int a, int b, int pos) {
    Node n;
    n.kind = NodeKind::kSelect;
    n.a = c;
    n.b = a;
    n.c = b;
    n.column = pos + 1;
    return Add(n);
  }

  // --- grammar ---
  bool Statement(std::vector<Assignment>* out) {
    const Token target = Peek();
    const std::size_t errors_before = diags_->size();
    std::optional<Symbol> symbol;
    switch (target.kind) {
      case Tok::kName:
      case Tok::kAttr: {
        Next();
        const std::string name(Text(target));
        if (target.kind == Tok::kName && FindFunction(name)) {
          Error(target, "cannot assign to " + Quoted(name) + ": reserved word");
          break;
        }
        symbol = target.kind == Tok::kName ? LookupName(target) : LookupAttribute(target);
        if (!symbol)
          Unknown(target, (target.kind == Tok::kName ? "unknown name " : "unknown attribute ") +
                              Quoted(name));
        else if (!symbol->assignable)
          Error(target, "cannot assign to " + Quoted(name) + ": not assignable");
        break;
      }
      case Tok::kAnd:
      case Tok::kOr:
      case Tok::kNot:
      case Tok::kTrue:
      case Tok::kFalse:
      case Tok::kPi:
        if (Text(target) == "&&" || Text(target) == "||" || Text(target) == "!")
          return Stop(target, "expected a name to assign to, found " + Describe(target));
        Next();
        Error(target, "cannot assign to " + Quoted(Text(target)) + ": reserved word");
        break;
      default:
        return Stop(target, "expected a name to assign to, found " + Describe(target));
    }
    if (Peek().kind != Tok::kAssign) {
      if (Peek().kind == Tok::kEq) return Stop(Peek(), "'==' compares; use '=' to assign");
      return Stop(Peek(), "expected '=' after " + Quoted(Text(target)));
    }
    Next();
    const int root = ParseExpr();
    if (root < 0) return false;
    if (Peek().kind != Tok::kSemicolon && Peek().kind != Tok::kEnd) {
      const Token& t = Peek();
      if (t.kind == Tok::kName || t.kind == Tok::kAttr)
        return Stop(t, "expected ';' before " + Describe(t));
      return Stop(t, "unexpected " + Describe(t));
    }
    if (diags_->size() != errors_before) return true;  // reported; nothing to build
    std::optional<Program> value = Builder(&nodes_, diags_).Build(root);
    if (value && symbol)
      out->push_back({symbol->slot, std::string(Text(target)), std::move(*value)});
    return true;
  }

  int ParseExpr() {
    Nest nest(this);
    if (!nest.ok()) return -1;
    const int c = ParseOr();
    if (c < 0 || Peek().kind != Tok::kQuestion) return c;
    const Token q = Next();
    const int a = ParseExpr();
    if (a < 0) return -1;
    if (Peek().kind != Tok::kColon)
      return Fail(Peek(), "expected ':' to match '?' at column " + Column(q));
    Next();
    const int b = ParseExpr();
    if (b < 0) return -1;
    return Select(c, a, b, q.pos);
  }

  int ParseOr() {
    int l = ParseAnd();
    while (l >= 0 && Peek().kind == Tok::kOr) {
      const Token t = Next();
      const int r = ParseAnd();
      l = r < 0 ? -1 : Binary(Op::kOr, l, r, t.pos);
    }
    return l;
  }

  int ParseAnd() {
    int l = ParseNot();
    while (l >= 0 && Peek().kind == Tok::kAnd) {
      const Token t = Next();
      const int r = ParseNot();
      l = r < 0 ? -1 : Binary(Op::kAnd, l, r, t.pos);
    }
    return l;
  }

  int ParseNot() {
    if (Peek().kind != Tok::kNot) return ParseCompare();
    const Token t = Next();
    Nest nest(this);
    if (!nest.ok()) return -1;
    const int a = ParseNot();
    return a < 0 ? -1 : Unary(Op::kNot, a, t.pos);
  }

  static std::optional<Op> CompareOp(Tok kind) {
    switch (kind) {
      case Tok::kLt:
        return Op::kLt;
      case Tok::kLe:
        return Op::kLe;
      case Tok::kGt:
        return Op::kGt;
      case Tok::kGe:
        return Op::kGe;
      case Tok::kEq:
        return Op::kEq;
      case Tok::kAssign:
        return Op::kEq;  // reported; parsed as == to find further errors
      case Tok::kNe:
        return Op::kNe;
      default:
        return std::nullopt;
    }
  }

  int ParseCompare() {
    int l = ParseSum();
    bool first = true;
    while (l >= 0) {
      const std::optional<Op> op = CompareOp(Peek().kind);
      if (!op) break;
      const Token t = Next();
      if (!first)
        Error(t, "unexpected " + Describe(t) +
                     ": comparisons cannot be chained; combine them "
                     "with 'and'");
      else if (t.kind == Tok::kAssign)
        Error(t, "'=' is assignment; use '==' to compare");
      first = false;
      const int r = ParseSum();
      l = r < 0 ? -1 : Binary(*op, l, r, t.pos);
    }
    return l;
  }

  int ParseSum() {
    int l = ParseProduct();
    while (l >= 0 && (Peek().kind == Tok::kPlus || Peek().kind == Tok::kMinus)) {
      const Token t = Next();
      const int r = ParseProduct();
      l = r < 0 ? -1 : Binary(t.kind == Tok::kPlus ? Op::kAdd : Op::kSub, l, r, t.pos);
    }
    return l;
  }

  int ParseProduct() {
    int l = ParseUnary();
    for (;;) {
      if (l < 0) return -1;
      Op op;
      switch (Peek().kind) {
        case Tok::kStar:
          op = Op::kMul;
          break;
        case Tok::kSlash:
          op = Op::kDiv;
          break;
        case Tok::kPercent:
          op = Op::kMod;
          break;
        default:
          return l;
      }
      const Token t = Next();
      const int r = ParseUnary();
      l = r < 0 ? -1 : Binary(op, l, r, t.pos);
    }
  }

  int ParseUnary() {
    const Tok kind = Peek().kind;
    if (kind != Tok::kMinus && kind != Tok::kPlus) return ParsePower();
    const Token t = Next();
    Nest nest(this);
    if (!nest.ok()) return -1;
    const int a = ParseUnary();
    if (a < 0 || kind == Tok::kPlus) return a;
    return Unary(Op::kNeg, a, t.pos);
  }

  int ParsePower() {
    const int base = ParsePrimary();
    if (base < 0 || Peek().kind != Tok::kCaret) return base;
    const Token t = Next();
    Nest nest(this);
    if (!nest.ok()) return -1;
    const int exponent = ParseUnary();
    return exponent < 0 ? -1 : Binary(Op::kPow, base, exponent, t.pos);
  }

  int ParsePrimary() {
    const Token t = Peek();
    switch (t.kind) {
      case Tok::kNumber:
        Next();
        return Constant(t.value, t.pos);
      case Tok::kTrue:
        Next();
        return Constant(1.0, t.pos);
      case Tok::kFalse:
        Next();
        return Constant(0.0, t.pos);
      case Tok::kPi:
        Next();
        return Constant(std::numbers::pi, t.pos);
      case Tok::kName: {
        Next();
        const std::string_view name = Text(t);
        if (Peek().kind == Tok::kLParen) return ParseCall(t);
        if (FindFunction(name)) {
          Error(t, Quoted(name) + " is a function; write " + std::string(name) + "(...)");
          return Placeholder(t.pos);
        }
        const std::optional<Symbol> s = LookupName(t);
        if (!s) {
          Unknown(t, "unknown name " + Quoted(name));
          return Placeholder(t.pos);
        }
        Node n;
        n.kind = NodeKind::kSlot;
        n.slot = s->slot;
        n.column = t.pos + 1;
        return Add(n);
      }
      case Tok::kAttr: {
        Next();
        const std::optional<Symbol> s = LookupAttribute(t);
        if (!s) {
          Unknown(t, "unknown attribute " + Quoted(Text(t)));
          return Placeholder(t.pos);
        }
        Node n;
        n.kind = NodeKind::kSlot;
        n.slot = s->slot;
        n.column = t.pos + 1;
        return Add(n);
      }
      case Tok::kLParen: {
        const Token open = Next();
        const int e = ParseExpr();
        if (e < 0) return -1;
        if (Peek().kind != Tok::kRParen)
          return Fail(Peek(), "expected ')' to close '(' at column " + Column(open));
        Next();
        return e;
      }
      default:
        return Fail(t, "unexpected " + Describe(t));
    }
  }

  int ParseCall(const Token& name_token) {
    const std::string name(Text(name_token));
    const Function* f = FindFunction(name);
    if (!f) Unknown(name_token, "unknown function " + Quoted(name));
    const Token open = Next();  // '('
    std::vector<int> args;
    if (Peek().kind != Tok::kRParen) {
      for (;;) {
        const int e = ParseExpr();
        if (e < 0) return -1;
        args.push_back(e);
        if (Peek().kind != Tok::kComma) break;
        Next();
      }
    }
    if (Peek().kind != Tok::kRParen)
      return Fail(Peek(), "expected ')' to close '(' at column " + Column(open));
    Next();
    const int pos = name_token.pos;
    if (!f) return Placeholder(pos);
    const int count = static_cast<int>(args.size());
    if (f->arity < 0 && count < 1) {
      Error(name_token, name + " expects at least 1 argument");
      return Placeholder(pos);
    }
    if (f->arity >= 0 && count != f->arity) {
      Error(name_token, name + " expects " + std::to_string(f->arity) +
                            (f->arity == 1 ? " argument" : " arguments"));
      return Placeholder(pos);
    }
    switch (f->kind) {
      case FnKind::kUnary:
        return Unary(f->op, args[0], pos);
      case FnKind::kBinary:
        return Binary(f->op, args[0], args[1], pos);
      case FnKind::kMin:
      case FnKind::kMax:
      case FnKind::kSum:
      case FnKind::kAvg: {
        // Left to right, as written: min(a, b, c) = min(min(a, b), c); sum likewise.
        int acc = args[0];
        for (std::size_t k = 1; k < args.size(); ++k) acc = Binary(f->op, acc, args[k], pos);
        if (f->kind == FnKind::kAvg)
          acc = Binary(Op::kDiv, acc, Constant(static_cast<double>(count), pos), pos);
        return acc;
      }
      case FnKind::kClamp:  // clamp(x, lo, hi) = min(max(x, lo), hi)
        return Binary(Op::kMin, Binary(Op::kMax, args[0], args[1], pos), args[2], pos);
      case FnKind::kIf:
        return Select(args[0], args[1], args[2], pos);
    }
    return Placeholder(pos);
  }

  std::string_view text_;
  const Resolver& resolver_;
  DiagSink* diags_;
  std::vector<Token> tokens_;
  std::size_t pos_{0};
  std::vector<Node> nodes_;
  std::set<std::string> reported_;
  int depth_{0};
  bool failed_{false};
  bool too_long_{false};
};

std::optional<Program> CompileExpression(std::string_view text, const Resolver& resolver,
                                         std::vector<Diagnostic>* errors, const char* empty) {
  DiagSink diags;
  Parser parser(text, resolver, &diags);
  std::optional<Program> p = parser.Expression(empty);
  if (!diags.empty()) {
    diags.MoveTo(errors);
    return std::nullopt;
  }
  return p;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public interface.

double Program::Evaluate(const double* slots) const noexcept {
  if (inline_size_) return Execute(inline_.data(), slots);
  if (code_.empty()) return 0.0;
  return Execute(code_.data(), slots);
}

bool Program::Test(const double* slots) const noexcept {
  if (inline_size_) return Truth(Execute(inline_.data(), slots));
  if (code_.empty()) return false;
  // No special case for one-instruction programs (`S12.t >= 30`): measured, a fast path in
  // front of the loop made a realistic mix of conditions slower (one more unpredictable branch)
  // and saved under half a nanosecond on the single case.
  return Truth(Execute(code_.data(), slots));
}

bool Program::is_constant() const noexcept { return reads_.empty(); }

std::optional<Program> CompileCondition(std::string_view text, const Resolver& resolver,
                                        std::vector<Diagnostic>* errors) {
  return CompileExpression(text, resolver, errors, "empty condition");
}

std::optional<Program> CompileValue(std::string_view text, const Resolver& resolver,
                                    std::vector<Diagnostic>* errors) {
  return CompileExpression(text, resolver, errors, "empty expression");
}

std::optional<std::vector<Assignment>> CompileStatements(std::string_view text,
                                                         const Resolver& resolver,
                                                         std::vector<Diagnostic>* errors) {
  DiagSink diags;
  Parser parser(text, resolver, &diags);
  std::optional<std::vector<Assignment>> out = parser.Statements();
  if (!diags.empty()) {
    diags.MoveTo(errors);
    return std::nullopt;
  }
  return out;
}

std::vector<NameUse> ScanNames(std::string_view text) {
  std::vector<NameUse> out;
  if (text.size() > kMaxText) return out;
  const std::vector<Token> tokens = Lex(text, nullptr);
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const Token& t = tokens[i];
    if (t.kind != Tok::kName && t.kind != Tok::kAttr) continue;
    const Tok next = i + 1 < tokens.size() ? tokens[i + 1].kind : Tok::kEnd;
    const bool statement_start = i == 0 || tokens[i - 1].kind == Tok::kSemicolon;
    const auto pos = static_cast<std::size_t>(t.pos);
    NameUse use;
    use.column = t.pos + 1;
    use.assigned = statement_start && next == Tok::kAssign;
    if (t.kind == Tok::kName) {
      if (next == Tok::kLParen) continue;  // a function call
      use.name = std::string(text.substr(pos, static_cast<std::size_t>(t.len)));
      if (IsReserved(use.name)) continue;
    } else {
      const auto dot = static_cast<std::size_t>(t.dot);
      const std::size_t end = pos + static_cast<std::size_t>(t.len);
      use.name = std::string(text.substr(pos, dot - pos));
      use.attribute = std::string(text.substr(dot + 1, end - dot - 1));
    }
    out.push_back(std::move(use));
  }
  return out;
}

bool IsReserved(std::string_view word) {
  return KeywordKind(word) != Tok::kName || FindFunction(word) != nullptr;
}

}  // namespace gradeflow::expr

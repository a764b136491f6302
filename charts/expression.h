#pragma once
/// @file
/// The expression language of gradeflow charts: conditions of transitions and the statements
/// of actions. Text is compiled once, when a chart is built, into a flat program that reads
/// values from one array of doubles (the instance's slots: the tag image, chart variables and
/// step attributes). Evaluation never allocates, never throws and never reads outside the slots
/// that compilation resolved. The grammar is documented in docs/expressions.md.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gradeflow::expr {

/// Index into the slot array that a program reads (and that an assignment writes).
using Slot = std::uint32_t;

/// What a name in an expression refers to, as told by the resolver.
struct Symbol {
  Slot slot{0};
  /// True when a statement may assign to it (tags and chart variables; not step attributes).
  bool assignable{false};
};

/// How names are resolved while compiling. Both callbacks return std::nullopt for unknown names;
/// the compiler then reports "unknown name 'x'" (or "unknown attribute 'S1.q'").
struct Resolver {
  /// A bare identifier: `level1`, `count`.
  std::function<std::optional<Symbol>(std::string_view name)> name;
  /// An attribute of an object: `S1.x`, `S1.t`.
  std::function<std::optional<Symbol>(std::string_view object, std::string_view attribute)>
      attribute;
};

/// A compile error, located in the source text.
struct Diagnostic {
  int column{0};  ///< 1-based column (byte offset + 1) in the expression text.
  std::string message;
};

/// Opcodes of the compiled program. Internal to the compiler and evaluator, but public so that
/// tests and the benchmark can inspect the shape of compiled code.
///
/// The evaluator keeps the top of the stack in a register ("acc"). Leaf instructions push (the
/// old acc goes to the stack); every other instruction combines acc with values below it.
/// Each binary operator comes in three forms, in this order: on the stack (`x OP acc`, x popped),
/// with a slot right operand (S: `acc OP slots[a]`) and with a constant right operand
/// (K: `acc OP k`). kRSub/kRDiv are the reversed forms (`acc - x`, `slots[a] - acc`, `k - acc`),
/// used when the compiler swaps operands to save stack or to fuse a leaf operand.
enum class Op : std::uint8_t {
  kReturn,  ///< End of the program; the result is acc.
  kConst,   ///< Push k.
  kSlot,    ///< Push slots[a].
  // clang-format off
  kAdd, kAddS, kAddK,        ///< +
  kSub, kSubS, kSubK,        ///< -
  kMul, kMulS, kMulK,        ///< *
  kDiv, kDivS, kDivK,        ///< /
  kMod, kModS, kModK,        ///< % and fmod (std::fmod)
  kPow, kPowS, kPowK,        ///< ^ and pow (std::pow)
  kLt, kLtS, kLtK,           ///< <   (1 or 0)
  kLe, kLeS, kLeK,           ///< <=
  kGt, kGtS, kGtK,           ///< >
  kGe, kGeS, kGeK,           ///< >=
  kEq, kEqS, kEqK,           ///< ==
  kNe, kNeS, kNeK,           ///< !=
  kAnd, kAndS, kAndK,        ///< and (1 or 0)
  kOr, kOrS, kOrK,           ///< or  (1 or 0)
  kMin, kMinS, kMinK,        ///< min of two (NaN if either is NaN)
  kMax, kMaxS, kMaxK,        ///< max of two (NaN if either is NaN)
  kAtan2, kAtan2S, kAtan2K,  ///< atan2(y, x)
  kHypot, kHypotS, kHypotK,  ///< hypot(x, y)
  kRSub, kRSubS, kRSubK,     ///< reversed -: right operand minus acc
  kRDiv, kRDivS, kRDivK,     ///< reversed /: right operand divided by acc
  /// Push (slots[a] CMP k): the whole of a condition like `S12.t >= 30`.
  kLtSK, kLeSK, kGtSK, kGeSK, kEqSK, kNeSK,
  /// acc = acc and (slots[a] CMP k).
  kAndLtSK, kAndLeSK, kAndGtSK, kAndGeSK, kAndEqSK, kAndNeSK,
  /// acc = acc or (slots[a] CMP k).
  kOrLtSK, kOrLeSK, kOrGtSK, kOrGeSK, kOrEqSK, kOrNeSK,
  // clang-format on
  kNeg,  ///< acc = -acc
  kNot,  ///< acc = not acc (1 or 0)
  kAbs, kSqrt, kExp, kLn, kLog10, kLog2, kSin, kCos, kTan, kAsin, kAcos, kAtan,  ///< <cmath>
  kSinh, kCosh, kTanh, kFloor, kCeil, kRound, kTrunc,                           ///< <cmath>
  kSign,    ///< -1, 0 or 1 (NaN stays NaN)
  kSelect,  ///< c a acc -> (truth of c) ? a : acc; pops two.
};

/// One instruction. `a` is a slot index or an argument count; `k` a constant operand.
struct Instruction {
  Op op{};
  std::uint32_t a{0};
  double k{0.0};
};

/// A compiled expression: immutable, cheap to evaluate, independent of any instance.
class Program {
 public:
  Program() = default;

  /// Value of the expression given the slot values. Booleans are 1.0 and 0.0.
  double Evaluate(const double* slots) const noexcept;

  /// Truth of the expression: non-zero and not NaN.
  bool Test(const double* slots) const noexcept;

  /// True when the expression depends on no slot (it was folded to a constant).
  bool is_constant() const noexcept;

  /// Slots the program reads, sorted and unique.
  const std::vector<Slot>& reads() const noexcept { return reads_; }

  /// The instructions (held inline for short programs, so that evaluating the typical condition
  /// touches no memory beyond the Program itself).
  std::span<const Instruction> code() const noexcept {
    return inline_size_ ? std::span<const Instruction>(inline_.data(), inline_size_)
                        : std::span<const Instruction>(code_);
  }

  /// Deepest evaluation stack the program needs (at most kMaxStack).
  int max_stack() const noexcept { return max_stack_; }

  static constexpr int kMaxStack = 64;

 private:
  friend class Compiler;
  static constexpr std::size_t kInline = 4;
  std::array<Instruction, kInline> inline_{};
  std::uint8_t inline_size_{0};
  std::vector<Instruction> code_;  ///< used when the program is longer than kInline
  std::vector<Slot> reads_;
  int max_stack_{0};
};

/// One statement of an action: `target = value`.
struct Assignment {
  Slot target{0};
  std::string target_name;
  Program value;
};

/// Compiles a condition (a single expression; no assignment allowed).
/// @returns the program, or std::nullopt with every error appended to *errors.
std::optional<Program> CompileCondition(std::string_view text, const Resolver& resolver,
                                        std::vector<Diagnostic>* errors);

/// Compiles a single expression used as a value (same rules as a condition).
std::optional<Program> CompileValue(std::string_view text, const Resolver& resolver,
                                    std::vector<Diagnostic>* errors);

/// Compiles the statements of an action: `tag = expr; var = expr; ...` (a trailing `;` and an
/// empty text are allowed). Every target must resolve to an assignable symbol.
std::optional<std::vector<Assignment>> CompileStatements(std::string_view text,
                                                         const Resolver& resolver,
                                                         std::vector<Diagnostic>* errors);

/// Names an expression text refers to, without resolving them: bare identifiers (including
/// assignment targets) and object.attribute pairs. Used by the chart builder to create implicit
/// tags and by validation to list unknown names. Syntax errors are ignored here.
struct NameUse {
  std::string name;       ///< identifier, or the object of an attribute reference
  std::string attribute;  ///< empty for a bare identifier
  bool assigned{false};   ///< true when it is the target of an assignment
  int column{0};
};
std::vector<NameUse> ScanNames(std::string_view text);

/// True for the words the grammar reserves (and, or, not, true, false, pi, function names).
bool IsReserved(std::string_view word);

}  // namespace gradeflow::expr

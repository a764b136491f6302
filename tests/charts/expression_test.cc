// Tests of the expression compiler and evaluator (charts/expression.h).

#include "charts/expression.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace gradeflow::expr {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Names and their slots. Tags and variables are assignable; step attributes are not.
const std::map<std::string, Slot> kNames = {{"x", 0}, {"y", 1}, {"z", 2},  {"a", 3},  {"b", 4},
                                            {"c", 5}, {"d", 6}, {"h1", 7}, {"u1", 8}, {"count", 9}};
const std::map<std::string, Slot> kAttributes = {
    {"S1.x", 20}, {"S1.t", 21}, {"S1.n", 22}, {"S3.t", 23}, {"S12.t", 24}};
constexpr int kSlots = 32;

Resolver TestResolver() {
  Resolver r;
  r.name = [](std::string_view n) -> std::optional<Symbol> {
    auto it = kNames.find(std::string(n));
    if (it == kNames.end()) return std::nullopt;
    return Symbol{it->second, true};
  };
  r.attribute = [](std::string_view o, std::string_view a) -> std::optional<Symbol> {
    auto it = kAttributes.find(std::string(o) + "." + std::string(a));
    if (it == kAttributes.end()) return std::nullopt;
    return Symbol{it->second, false};
  };
  return r;
}

/// Slot values used unless a test sets its own: x=2 y=3 z=4 a=1 b=0 c=1.5 d=2 h1=13 ...
std::vector<double> DefaultSlots() {
  std::vector<double> s(kSlots, 0.0);
  s[0] = 2, s[1] = 3, s[2] = 4, s[3] = 1, s[4] = 0, s[5] = 1.5, s[6] = 2, s[7] = 13, s[8] = 2.5;
  s[20] = 1, s[21] = 31, s[22] = 2, s[23] = 6, s[24] = 30;
  return s;
}

Program Compile(const std::string& text) {
  std::vector<Diagnostic> errors;
  auto p = CompileValue(text, TestResolver(), &errors);
  EXPECT_TRUE(p.has_value()) << text << ": " << (errors.empty() ? "" : errors.front().message);
  return p ? *p : Program{};
}

double Eval(const std::string& text, const std::vector<double>& slots = DefaultSlots()) {
  return Compile(text).Evaluate(slots.data());
}

std::vector<Diagnostic> ConditionErrors(const std::string& text) {
  std::vector<Diagnostic> errors;
  auto p = CompileCondition(text, TestResolver(), &errors);
  EXPECT_FALSE(p.has_value()) << text;
  return errors;
}

std::vector<Diagnostic> StatementErrors(const std::string& text) {
  std::vector<Diagnostic> errors;
  auto p = CompileStatements(text, TestResolver(), &errors);
  EXPECT_FALSE(p.has_value()) << text;
  return errors;
}

std::string Show(const std::vector<Diagnostic>& errors) {
  std::string s;
  for (const auto& e : errors) s += std::to_string(e.column) + ": " + e.message + "\n";
  return s;
}

/// Expects exactly one error, with this column and message.
void ExpectError(const std::string& text, int column, const std::string& message) {
  const auto errors = ConditionErrors(text);
  ASSERT_EQ(errors.size(), 1u) << text << "\n" << Show(errors);
  EXPECT_EQ(errors[0].column, column) << text;
  EXPECT_EQ(errors[0].message, message) << text;
}

bool SameValue(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b;
}

// ---- Precedence and associativity ------------------------------------------------------------

struct Case {
  const char* text;
  double value;
};

// Each row is checked twice: with literals (folded at compile time) and with the literals
// 2, 3, 4 replaced by the variables x, y, z (evaluated at run time).
const Case kPrecedence[] = {
    {"2 + 3 * 4", 14},
    {"(2 + 3) * 4", 20},
    {"2 * 3 + 4", 10},
    {"4 - 3 - 2", -1},
    {"4 - (3 - 2)", 3},
    {"4 / 2 / 2", 1},
    {"3 * 4 % 2", 0},
    {"4 % 3 * 2", 2},
    {"2 ^ 3 ^ 2", 512},
    {"(2 ^ 3) ^ 2", 64},
    {"-2 ^ 2", -4},
    {"(-2) ^ 2", 4},
    {"2 ^ -2", 0.25},
    {"-2 ^ -2", -0.25},
    {"2 * 3 ^ 2", 18},
    {"- -2", 2},
    {"+-+2", -2},
    {"2 - -3", 5},
    {"2 + 3 < 4", 0},
    {"2 < 3 + 4", 1},
    {"2 * 3 == 2 + 4", 1},
    {"not 2 > 3", 1},
    {"not 3 > 2", 0},
    {"not not 2", 1},
    {"!(2 > 3)", 1},
    {"not 2 > 3 and 4 < 3", 0},
    {"2 > 3 or 3 > 2 and 4 > 3", 1},
    {"2 < 3 or 2 > 3 and 4 < 3", 1},
    {"(2 < 3 or 2 > 3) and 4 < 3", 0},
    {"2 > 3 ? 2 : 3", 3},
    {"2 < 3 ? 2 : 3", 2},
    {"2 > 3 ? 2 : 3 > 4 ? 3 : 4", 4},
    {"2 < 3 ? 3 > 4 ? 2 : 3 : 4", 3},
    {"2 > 3 or 3 < 4 ? 2 : 3", 2},
    {"2 && 3 || 0", 1},
    {"2 - 3 && 4", 1},
    {"(2 < 3) + (3 < 4)", 2},
};

std::string WithVariables(std::string s) {
  for (char& c : s) {
    if (c == '2')
      c = 'x';
    else if (c == '3')
      c = 'y';
    else if (c == '4')
      c = 'z';
  }
  return s;
}

TEST(Expression, PrecedenceAndAssociativityFollowTheGrammar) {
  for (const Case& c : kPrecedence) {
    EXPECT_EQ(Eval(c.text), c.value) << c.text;
    EXPECT_EQ(Eval(WithVariables(c.text)), c.value) << WithVariables(c.text);
  }
}

TEST(Expression, UnaryMinusBindsLooserThanPowerAndTighterThanProduct) {
  EXPECT_EQ(Eval("-x^2"), -4);
  EXPECT_EQ(Eval("-x*y"), -6);
  EXPECT_EQ(Eval("x^-y"), 0.125);
  EXPECT_EQ(Eval("x^y^x"), 512);
}

TEST(Expression, ComparisonsDoNotChain) {
  ExpectError("a < b < c", 7,
              "unexpected '<': comparisons cannot be chained; combine them with 'and'");
  ExpectError("x == 2 != 0", 8,
              "unexpected '!=': comparisons cannot be chained; combine them with 'and'");
  EXPECT_EQ(Eval("(x < y) < z"), 1);
}

// ---- Operators and functions against <cmath> -------------------------------------------------

const double kInputs[] = {-7.5, -2, -1,  -0.5, -0.0, 0.0,  0.25,  0.5,
                          1,    2,  2.5, 3.7,  100,  kInf, -kInf, kNaN};

TEST(Expression, UnaryFunctionsMatchCmath) {
  struct F {
    const char* name;
    double (*f)(double);
  };
  const F functions[] = {
      {"abs", [](double v) { return std::fabs(v); }},
      {"sqrt", [](double v) { return std::sqrt(v); }},
      {"exp", [](double v) { return std::exp(v); }},
      {"ln", [](double v) { return std::log(v); }},
      {"log", [](double v) { return std::log(v); }},
      {"log10", [](double v) { return std::log10(v); }},
      {"log2", [](double v) { return std::log2(v); }},
      {"sin", [](double v) { return std::sin(v); }},
      {"cos", [](double v) { return std::cos(v); }},
      {"tan", [](double v) { return std::tan(v); }},
      {"asin", [](double v) { return std::asin(v); }},
      {"acos", [](double v) { return std::acos(v); }},
      {"atan", [](double v) { return std::atan(v); }},
      {"sinh", [](double v) { return std::sinh(v); }},
      {"cosh", [](double v) { return std::cosh(v); }},
      {"tanh", [](double v) { return std::tanh(v); }},
      {"floor", [](double v) { return std::floor(v); }},
      {"ceil", [](double v) { return std::ceil(v); }},
      {"round", [](double v) { return std::round(v); }},
      {"trunc", [](double v) { return std::trunc(v); }},
      {"sign", [](double v) { return v > 0   ? 1.0
                                     : v < 0 ? -1.0
                                             : v; }},
      {"-", [](double v) { return -v; }},
      {"+", [](double v) { return v; }},
      {"not ", [](double v) { return v != 0 && !std::isnan(v) ? 0.0 : 1.0; }},
  };
  for (const F& f : functions) {
    const bool op = !std::isalpha(static_cast<unsigned char>(f.name[0]));
    const Program p = Compile(std::string(f.name) + (op ? "x" : "(x)"));
    for (double v : kInputs) {
      auto slots = DefaultSlots();
      slots[0] = v;
      EXPECT_TRUE(SameValue(p.Evaluate(slots.data()), f.f(v))) << f.name << "(" << v << ")";
      // The same with a constant argument, computed by the folder.
      std::vector<Diagnostic> errors;
      char literal[64];
      std::snprintf(literal, sizeof literal, "%.17g", std::fabs(v));
      std::string arg = std::isnan(v) ? "(0/0)" : std::isinf(v) ? "(1/0)" : literal;
      if (std::signbit(v)) arg = "(-" + arg + ")";
      auto folded = CompileValue(std::string(f.name) + "(" + arg + ")", TestResolver(), &errors);
      ASSERT_TRUE(folded) << f.name << arg;
      EXPECT_TRUE(folded->is_constant());
      EXPECT_TRUE(SameValue(folded->Evaluate(nullptr), f.f(v))) << f.name << arg;
    }
  }
  EXPECT_EQ(Eval("round(2.5)"), 3);
  EXPECT_EQ(Eval("round(-2.5)"), -3);
}

TEST(Expression, BinaryOperatorsAndFunctionsMatchCmath) {
  struct F {
    const char* format;  // @ is the left operand, # the right one
    double (*f)(double, double);
  };
  const F functions[] = {
      {"@ + #", [](double p, double q) { return p + q; }},
      {"@ - #", [](double p, double q) { return p - q; }},
      {"@ * #", [](double p, double q) { return p * q; }},
      {"@ / #", [](double p, double q) { return p / q; }},
      {"@ % #", [](double p, double q) { return std::fmod(p, q); }},
      {"fmod(@, #)", [](double p, double q) { return std::fmod(p, q); }},
      {"@ ^ #", [](double p, double q) { return std::pow(p, q); }},
      {"pow(@, #)", [](double p, double q) { return std::pow(p, q); }},
      {"atan2(@, #)", [](double p, double q) { return std::atan2(p, q); }},
      {"hypot(@, #)", [](double p, double q) { return std::hypot(p, q); }},
      {"@ < #", [](double p, double q) { return p < q ? 1.0 : 0.0; }},
      {"@ <= #", [](double p, double q) { return p <= q ? 1.0 : 0.0; }},
      {"@ > #", [](double p, double q) { return p > q ? 1.0 : 0.0; }},
      {"@ >= #", [](double p, double q) { return p >= q ? 1.0 : 0.0; }},
      {"@ == #", [](double p, double q) { return p == q ? 1.0 : 0.0; }},
      {"@ != #", [](double p, double q) { return p != q ? 1.0 : 0.0; }},
      {"@ and #",
       [](double p, double q) {
         return (p != 0 && !std::isnan(p)) && (q != 0 && !std::isnan(q)) ? 1.0 : 0.0;
       }},
      {"@ && #",
       [](double p, double q) {
         return (p != 0 && !std::isnan(p)) && (q != 0 && !std::isnan(q)) ? 1.0 : 0.0;
       }},
      {"@ or #",
       [](double p, double q) {
         return (p != 0 && !std::isnan(p)) || (q != 0 && !std::isnan(q)) ? 1.0 : 0.0;
       }},
      {"@ || #",
       [](double p, double q) {
         return (p != 0 && !std::isnan(p)) || (q != 0 && !std::isnan(q)) ? 1.0 : 0.0;
       }},
      {"@ > 1 and # < 2", [](double p, double q) { return p > 1 && q < 2 ? 1.0 : 0.0; }},
      {"@ != 1 or # >= 2", [](double p, double q) { return p != 1 || q >= 2 ? 1.0 : 0.0; }},
      {"min(@, #)",
       [](double p, double q) { return std::isnan(p) || std::isnan(q) ? kNaN : std::min(p, q); }},
      {"max(@, #)",
       [](double p, double q) { return std::isnan(p) || std::isnan(q) ? kNaN : std::max(p, q); }},
      {"sum(@, #, @)", [](double p, double q) { return p + q + p; }},
      {"avg(@, #)", [](double p, double q) { return (p + q) / 2; }},
      {"if(@, #, 7)", [](double p, double q) { return p != 0 && !std::isnan(p) ? q : 7.0; }},
      {"@ ? # : 7", [](double p, double q) { return p != 0 && !std::isnan(p) ? q : 7.0; }},
      {"clamp(@, -1, #)",
       [](double p, double q) {
         return std::isnan(p) || std::isnan(q) ? kNaN : std::min(std::max(p, -1.0), q);
       }},
  };
  const auto fill = [](std::string s, const std::string& left, const std::string& right) {
    std::string out;
    for (char ch : s) out += ch == '@' ? left : ch == '#' ? right : std::string(1, ch);
    return out;
  };
  const auto literal = [](double v) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g", std::fabs(v));
    return std::signbit(v) ? "(-" + std::string(buffer) + ")" : std::string(buffer);
  };
  // The compiler emits different instructions for slot, constant and computed operands (and
  // swaps operands of some operators); check each combination.
  for (const F& f : functions) {
    for (double p : kInputs) {
      for (double q : kInputs) {
        auto slots = DefaultSlots();
        slots[0] = p;
        slots[1] = q;
        slots[2] = 1;  // z: 0*z is 0
        const double want = f.f(p, q);
        std::vector<std::string> texts = {fill(f.format, "x", "y")};
        if (std::isfinite(q)) texts.push_back(fill(f.format, "x", literal(q)));
        if (std::isfinite(p)) texts.push_back(fill(f.format, literal(p), "y"));
        if (std::isfinite(p) && std::isfinite(q))
          texts.push_back(fill(f.format, literal(p), literal(q)));
        // (x+0*z) is x except for -0.0
        const bool p_zero = p == 0 && std::signbit(p), q_zero = q == 0 && std::signbit(q);
        if (!p_zero) texts.push_back(fill(f.format, "(x+0*z)", "y"));
        if (!q_zero) texts.push_back(fill(f.format, "x", "(y+0*z)"));
        if (!p_zero && !q_zero) texts.push_back(fill(f.format, "(x+0*z)", "(y+0*z)"));
        if (!p_zero) texts.push_back(fill(f.format, "(x+0*z)", "(y)"));
        for (const auto& text : texts)
          EXPECT_TRUE(SameValue(Eval(text, slots), want))
              << text << " with x=" << p << " y=" << q << ": " << Eval(text, slots)
              << " != " << want;
      }
    }
  }
}

TEST(Expression, VariadicFunctionsTakeOneOrMoreArgumentsLeftToRight) {
  EXPECT_EQ(Eval("min(x)"), 2);
  EXPECT_EQ(Eval("min(z, x, y)"), 2);
  EXPECT_EQ(Eval("max(x, z, y, 1)"), 4);
  EXPECT_EQ(Eval("sum(x, y, z)"), 9);
  EXPECT_EQ(Eval("avg(x, y, z)"), 3);
  EXPECT_EQ(Eval("avg(x)"), 2);
  EXPECT_EQ(Eval("clamp(h1, 0, 10)"), 10);
  EXPECT_EQ(Eval("clamp(-h1, 0, 10)"), 0);
  EXPECT_EQ(Eval("clamp(c, 0, 10)"), 1.5);
  EXPECT_EQ(Eval("if(b, 1, 2)"), 2);
  EXPECT_EQ(Eval("pi"), std::numbers::pi);
  EXPECT_EQ(Eval("true + true"), 2);
  EXPECT_EQ(Eval("false"), 0);
}

TEST(Expression, NumbersInAllNotations) {
  EXPECT_EQ(Eval("12"), 12);
  EXPECT_EQ(Eval("1.5"), 1.5);
  EXPECT_EQ(Eval(".5"), 0.5);
  EXPECT_EQ(Eval("1e-3"), 1e-3);
  EXPECT_EQ(Eval("2.5E+4"), 2.5e4);
  EXPECT_EQ(Eval("7E2"), 700);
  EXPECT_EQ(Eval("x+.5"), 2.5);
}

TEST(Expression, LogicAndComparisonsYieldZeroOrOne) {
  EXPECT_EQ(Eval("x and y"), 1);
  EXPECT_EQ(Eval("x or b"), 1);
  EXPECT_EQ(Eval("b or b"), 0);
  EXPECT_EQ(Eval("not x"), 0);
  EXPECT_EQ(Eval("x > 1"), 1);
  EXPECT_EQ(Eval("x and 7"), 1);
  EXPECT_EQ(Eval("7 and x"), 1);
}

TEST(Expression, NaNIsFalseInfinityIsTrue) {
  auto slots = DefaultSlots();
  slots[0] = kNaN;
  slots[1] = kInf;
  slots[2] = -0.0;
  auto test = [&](const char* text) { return Compile(text).Test(slots.data()); };
  EXPECT_FALSE(test("x"));
  EXPECT_TRUE(test("not x"));
  EXPECT_FALSE(test("x and 1"));
  EXPECT_FALSE(test("x or 0"));
  EXPECT_FALSE(test("x or b"));
  EXPECT_TRUE(test("x or y"));
  EXPECT_FALSE(test("x == x"));
  EXPECT_TRUE(test("x != x"));
  EXPECT_FALSE(test("x > 0 or x <= 0"));
  EXPECT_TRUE(test("y"));
  EXPECT_TRUE(test("-y"));
  EXPECT_FALSE(test("z"));
  EXPECT_TRUE(test("not z"));
  EXPECT_EQ(Compile("if(x, 1, 2)").Evaluate(slots.data()), 2);
  EXPECT_EQ(Compile("x ? 1 : 2").Evaluate(slots.data()), 2);
  EXPECT_TRUE(std::isnan(Compile("x + 1").Evaluate(slots.data())));
  EXPECT_TRUE(std::isnan(Compile("min(1, x)").Evaluate(slots.data())));
  EXPECT_TRUE(std::isnan(Compile("max(x, 1)").Evaluate(slots.data())));
  // A constant NaN condition is false too.
  EXPECT_FALSE(Compile("0/0").Test(nullptr));
}

// ---- Folding, reads, code shape --------------------------------------------------------------

TEST(Expression, ConstantSubexpressionsAreFolded) {
  for (const char* text : {"1 + 2 * 3", "sqrt(4) > 1 and true", "pi / 2", "-(3)", "min(1,2,3)",
                           "if(1 > 0, 4, 5)", "not false", "2 ^ 10"}) {
    const Program p = Compile(text);
    EXPECT_TRUE(p.is_constant()) << text;
    ASSERT_EQ(p.code().size(), 2u) << text;
    EXPECT_EQ(p.code()[0].op, Op::kConst) << text;
    EXPECT_EQ(p.code()[1].op, Op::kReturn) << text;
    EXPECT_TRUE(p.reads().empty());
  }
  EXPECT_FALSE(Compile("x * 0").is_constant());  // x may be NaN or infinite
  const Program p = Compile("if(1, x, y)");      // a known condition selects x
  EXPECT_EQ(p.reads(), std::vector<Slot>{0});
  EXPECT_TRUE(Program().is_constant());
}

TEST(Expression, ReadsAreSortedAndUnique) {
  EXPECT_EQ(Compile("z + y + z > y and S1.t > 2 or x").reads(), (std::vector<Slot>{0, 1, 2, 21}));
  EXPECT_EQ(Compile("h1").reads(), std::vector<Slot>{7});
  EXPECT_TRUE(Compile("3").reads().empty());
}

TEST(Expression, TypicalConditionsCompileToFusedInstructions) {
  Program p = Compile("S12.t >= 30");
  ASSERT_EQ(p.code().size(), 2u);
  EXPECT_EQ(p.code()[0].op, Op::kGeSK);
  EXPECT_EQ(p.code()[0].a, 24u);
  EXPECT_EQ(p.code()[0].k, 30);
  EXPECT_EQ(p.max_stack(), 1);

  p = Compile("30 < S12.t");  // the comparison is flipped to put the slot first
  ASSERT_EQ(p.code().size(), 2u);
  EXPECT_EQ(p.code()[0].op, Op::kGtSK);

  p = Compile("h1 > 12.5 and S3.t > 5");
  ASSERT_EQ(p.code().size(), 3u);
  EXPECT_EQ(p.code()[0].op, Op::kGtSK);
  EXPECT_EQ(p.code()[1].op, Op::kAndGtSK);

  p = Compile("x > 1 or y < 2 or z == 3");
  ASSERT_EQ(p.code().size(), 4u);
  EXPECT_EQ(p.code()[2].op, Op::kOrEqSK);

  p = Compile("x + 2 * 3");
  ASSERT_EQ(p.code().size(), 3u);
  EXPECT_EQ(p.code()[1].op, Op::kAddK);

  p = Compile("x < y");
  ASSERT_EQ(p.code().size(), 3u);
  EXPECT_EQ(p.code()[1].op, Op::kLtS);

  p = Compile("not (a or b) and c < 2*d");
  EXPECT_LE(p.code().size(), 8u);
  EXPECT_LE(p.max_stack(), 2);

  // A long left-deep chain needs no stack; a right-nested one is turned around.
  std::string chain = "x";
  for (int i = 0; i < 50; ++i) chain = i % 2 ? "(x*y) + (" + chain + ")" : "(" + chain + ") - y*z";
  EXPECT_LE(Compile(chain).max_stack(), 3);
}

TEST(Expression, DefaultProgramEvaluatesToZero) {
  const Program p;
  EXPECT_EQ(p.Evaluate(nullptr), 0.0);
  EXPECT_FALSE(p.Test(nullptr));
}

// ---- Errors ----------------------------------------------------------------------------------

TEST(Expression, ErrorsNameTheTokenAndItsColumn) {
  ExpectError("lvl > 2", 1, "unknown name 'lvl'");
  ExpectError("S1.q > 2", 1, "unknown attribute 'S1.q'");
  ExpectError("S9.t > 2", 1, "unknown attribute 'S9.t'");
  ExpectError("(x + y))", 8, "unexpected ')'");
  ExpectError("x + )", 5, "unexpected ')'");
  ExpectError("x +", 4, "unexpected end of expression");
  ExpectError("x y", 3, "unexpected 'y'");
  ExpectError("x > (y + 1", 11, "expected ')' to close '(' at column 5");
  ExpectError("min(x, y", 9, "expected ')' to close '(' at column 4");
  ExpectError("x = 1", 3, "'=' is assignment; use '==' to compare");
  ExpectError("foo(1) > 2", 1, "unknown function 'foo'");
  ExpectError("min() > 1", 1, "min expects at least 1 argument");
  ExpectError("1 < max()", 5, "max expects at least 1 argument");
  ExpectError("atan2(x) > 1", 1, "atan2 expects 2 arguments");
  ExpectError("sqrt(x, y)", 1, "sqrt expects 1 argument");
  ExpectError("clamp(x, y)", 1, "clamp expects 3 arguments");
  ExpectError("x > 1e999", 5, "number out of range: '1e999'");
  ExpectError("x > 1e", 5, "malformed number '1e'");
  ExpectError("x > 12abc", 5, "malformed number '12abc'");
  ExpectError("x > 1.2.3", 5, "malformed number '1.2.3'");
  ExpectError("x # 2", 3, "unexpected character '#'");
  ExpectError("x & y", 3, "unexpected character '&'; use 'and' or '&&'");
  ExpectError("x | y", 3, "unexpected character '|'; use 'or' or '||'");
  ExpectError("x > 2 \x01", 7, "unexpected character '\\x01'");
  ExpectError("x > 2\xc2\xb0", 6, "unexpected character '\xc2\xb0'");  // valid UTF-8 kept
  ExpectError("x \xff", 3, "unexpected character '\\xff'");
  ExpectError("S1. > 2", 1, "expected an attribute name after 'S1.'");
  ExpectError("x ? y", 6, "expected ':' to match '?' at column 3");
  ExpectError("sin > 2", 1, "'sin' is a function; write sin(...)");
  ExpectError("x > and", 5, "unexpected 'and'");
  ExpectError("", 1, "empty condition");
  ExpectError("  \t ", 1, "empty condition");
  ExpectError("(x, y)", 3, "expected ')' to close '(' at column 1");
  std::vector<Diagnostic> errors;
  EXPECT_FALSE(CompileValue("", TestResolver(), &errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "empty expression");
}

TEST(Expression, ReportsEveryUnknownNameAndOtherErrorsAtOnce) {
  auto errors = ConditionErrors("lvl > 2 and S1.q or foo(x) and temp = 3 and lvl < 9");
  ASSERT_EQ(errors.size(), 5u) << Show(errors);
  EXPECT_EQ(errors[0].message, "unknown name 'lvl'");
  EXPECT_EQ(errors[0].column, 1);
  EXPECT_EQ(errors[1].message, "unknown attribute 'S1.q'");
  EXPECT_EQ(errors[1].column, 13);
  EXPECT_EQ(errors[2].message, "unknown function 'foo'");
  EXPECT_EQ(errors[2].column, 21);
  EXPECT_EQ(errors[3].message, "unknown name 'temp'");
  EXPECT_EQ(errors[4].message, "'=' is assignment; use '==' to compare");
  EXPECT_EQ(errors[4].column, 37);

  // Unknown names after a syntax error are still reported.
  errors = ConditionErrors("lvl > (2 + ) and temp > 1 and x.y");
  ASSERT_EQ(errors.size(), 4u) << Show(errors);
  EXPECT_EQ(errors[0].message, "unknown name 'lvl'");
  EXPECT_EQ(errors[1].message, "unexpected ')'");
  EXPECT_EQ(errors[2].message, "unknown name 'temp'");
  EXPECT_EQ(errors[3].message, "unknown attribute 'x.y'");

  // Lexical errors everywhere, in column order.
  errors = ConditionErrors("# x $ y @");
  ASSERT_EQ(errors.size(), 3u) << Show(errors);
  EXPECT_EQ(errors[0].column, 1);
  EXPECT_EQ(errors[1].column, 5);
  EXPECT_EQ(errors[2].column, 9);

  // The list is bounded.
  errors = ConditionErrors(std::string(5000, '#'));
  EXPECT_LE(errors.size(), 101u);
  EXPECT_EQ(errors.back().message, "too many errors; giving up");
}

TEST(Expression, ErrorsAreAppendedToTheCallersList) {
  std::vector<Diagnostic> errors{{7, "earlier"}};
  EXPECT_FALSE(CompileCondition("lvl", TestResolver(), &errors));
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0].message, "earlier");
  EXPECT_FALSE(CompileCondition("lvl", TestResolver(), nullptr));  // no list: no crash
}

TEST(Expression, MissingResolverCallbacksMeanUnknownNames) {
  std::vector<Diagnostic> errors;
  EXPECT_FALSE(CompileCondition("x > S1.t", Resolver{}, &errors));
  EXPECT_EQ(errors.size(), 2u);
  EXPECT_TRUE(CompileCondition("1 < 2", Resolver{}, &errors));
}

// ---- Statements ------------------------------------------------------------------------------

TEST(Expression, StatementsAssignToResolvedTargets) {
  std::vector<Diagnostic> errors;
  auto s = CompileStatements("u1 = 2.5; count = count + 1;", TestResolver(), &errors);
  ASSERT_TRUE(s) << Show(errors);
  ASSERT_EQ(s->size(), 2u);
  EXPECT_EQ((*s)[0].target, 8u);
  EXPECT_EQ((*s)[0].target_name, "u1");
  EXPECT_EQ((*s)[0].value.Evaluate(nullptr), 2.5);
  EXPECT_TRUE((*s)[0].value.is_constant());
  EXPECT_EQ((*s)[1].target, 9u);
  auto slots = DefaultSlots();
  slots[9] = 4;
  EXPECT_EQ((*s)[1].value.Evaluate(slots.data()), 5);

  s = CompileStatements("x = y == z", TestResolver(), &errors);  // `==` in the value compares
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)[0].value.Evaluate(DefaultSlots().data()), 0);

  for (const char* empty : {"", "  ", "\n\t"}) {
    s = CompileStatements(empty, TestResolver(), &errors);
    ASSERT_TRUE(s) << "'" << empty << "'";
    EXPECT_TRUE(s->empty());
  }
  EXPECT_TRUE(errors.empty()) << Show(errors);
}

TEST(Expression, StatementErrors) {
  auto errors = StatementErrors("S1.t = 3");
  ASSERT_EQ(errors.size(), 1u) << Show(errors);
  EXPECT_EQ(errors[0].message, "cannot assign to 'S1.t': not assignable");
  EXPECT_EQ(errors[0].column, 1);

  errors = StatementErrors("x = 1; lvl = 2; y = zz");
  ASSERT_EQ(errors.size(), 2u) << Show(errors);
  EXPECT_EQ(errors[0].message, "unknown name 'lvl'");
  EXPECT_EQ(errors[0].column, 8);
  EXPECT_EQ(errors[1].message, "unknown name 'zz'");
  EXPECT_EQ(errors[1].column, 21);

  errors = StatementErrors("x == 1");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "'==' compares; use '=' to assign");
  EXPECT_EQ(errors[0].column, 3);

  errors = StatementErrors("x 1");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "expected '=' after 'x'");

  errors = StatementErrors("x = 1 y = 2");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "expected ';' before 'y'");
  EXPECT_EQ(errors[0].column, 7);

  errors = StatementErrors("3 = x");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "expected a name to assign to, found '3'");

  errors = StatementErrors("pi = 3; sin = 2");
  ASSERT_EQ(errors.size(), 2u) << Show(errors);
  EXPECT_EQ(errors[0].message, "cannot assign to 'pi': reserved word");
  EXPECT_EQ(errors[1].message, "cannot assign to 'sin': reserved word");

  // One error per statement; the following statements are still checked.
  errors = StatementErrors("x = (1; y = 2 +; z = lvl");
  ASSERT_EQ(errors.size(), 3u) << Show(errors);
  EXPECT_EQ(errors[0].message, "expected ')' to close '(' at column 5");
  EXPECT_EQ(errors[1].message, "unexpected ';'");
  EXPECT_EQ(errors[2].message, "unknown name 'lvl'");

  errors = StatementErrors("x = 1;; y = 2");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "expected a name to assign to, found ';'");
  EXPECT_EQ(errors[0].column, 7);

  errors = StatementErrors("x = 1 = 2");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "'=' is assignment; use '==' to compare");
}

// ---- ScanNames and IsReserved ----------------------------------------------------------------

TEST(Expression, ScanNamesListsIdentifiersAndAttributes) {
  auto names = ScanNames("lvl > 2 and S1.t > 3 or sin(x) > pi and foo(y) and not z");
  ASSERT_EQ(names.size(), 5u);
  EXPECT_EQ(names[0].name, "lvl");
  EXPECT_EQ(names[0].column, 1);
  EXPECT_EQ(names[1].name, "S1");
  EXPECT_EQ(names[1].attribute, "t");
  EXPECT_EQ(names[1].column, 13);
  EXPECT_EQ(names[2].name, "x");
  EXPECT_EQ(names[3].name, "y");  // foo( is a call, not a name
  EXPECT_EQ(names[4].name, "z");
  for (const auto& n : names) EXPECT_FALSE(n.assigned);

  names = ScanNames("u1 = u1 + 1; count = S1.n; x == 2; S1.t = 0");
  ASSERT_EQ(names.size(), 6u);
  EXPECT_TRUE(names[0].assigned);
  EXPECT_FALSE(names[1].assigned);
  EXPECT_TRUE(names[2].assigned);
  EXPECT_EQ(names[2].name, "count");
  EXPECT_FALSE(names[3].assigned);
  EXPECT_FALSE(names[4].assigned);  // x == 2 compares
  EXPECT_TRUE(names[5].assigned);   // S1.t = 0 (rejected later by the compiler)
  EXPECT_EQ(names[5].attribute, "t");
}

TEST(Expression, ScanNamesIgnoresSyntaxErrors) {
  auto names = ScanNames("a # ( b ) ) 1e c.");
  ASSERT_EQ(names.size(), 2u);
  EXPECT_EQ(names[0].name, "a");
  EXPECT_EQ(names[1].name, "b");
  EXPECT_TRUE(ScanNames("").empty());
}

TEST(Expression, ReservedWords) {
  for (const char* w :
       {"and",  "or",    "not",  "true",  "false", "pi",    "abs",   "sqrt", "exp",  "ln",
        "log",  "log10", "log2", "sin",   "cos",   "tan",   "asin",  "acos", "atan", "atan2",
        "sinh", "cosh",  "tanh", "floor", "ceil",  "round", "trunc", "sign", "pow",  "min",
        "max",  "sum",   "avg",  "clamp", "if",    "hypot", "fmod"})
    EXPECT_TRUE(IsReserved(w)) << w;
  for (const char* w : {"x", "level1", "AND", "e", "S1", ""}) EXPECT_FALSE(IsReserved(w)) << w;
}

// ---- Limits and robustness -------------------------------------------------------------------

TEST(Expression, NestingIsLimited) {
  const auto nested = [](int n) { return std::string(n, '(') + "x" + std::string(n, ')'); };
  EXPECT_EQ(Compile(nested(150)).Evaluate(DefaultSlots().data()), 2);
  auto errors = ConditionErrors(nested(5000));
  ASSERT_EQ(errors.size(), 1u) << Show(errors);
  EXPECT_EQ(errors[0].message, "expression nests too deeply");

  errors = ConditionErrors(std::string(100000, '-') + "x");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "expression nests too deeply");
  errors = ConditionErrors(std::string(100000, '!') + "x");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "expression nests too deeply");

  // Right-associative power cannot be reordered: each level needs one more stack entry.
  std::string power = "x";
  for (int i = 0; i < 64; ++i) power = "x^" + power;
  EXPECT_EQ(Compile(power).max_stack(), 64);
  errors = ConditionErrors("x^" + power);
  ASSERT_EQ(errors.size(), 1u) << Show(errors);
  EXPECT_EQ(errors[0].message, "expression nests too deeply");

  // Long flat chains are fine.
  std::string sum = "x";
  for (int i = 0; i < 100000; ++i) sum += i % 3 ? " + y" : " * z";
  const Program p = Compile(sum);
  EXPECT_LE(p.max_stack(), 2);
}

TEST(Expression, ArbitraryInputNeverCrashes) {
  std::mt19937 rng(12345);
  const std::string pieces[] = {"x",    "S1.t", "S1.", "1",    "2.5e3", ".5", "(",  ")",    "+",
                                "-",    "*",    "/",   "%",    "^",     "<",  "<=", "==",   "=",
                                "!=",   "!",    "and", "or",   "not",   "?",  ":",  ",",    ";",
                                "min(", "sin(", "if(", "foo(", " ",     "1e", "#",  "\xff", "pi",
                                "true", "&&",   "||",  "&",    "lvl"};
  const Resolver r = TestResolver();
  const auto slots = DefaultSlots();
  for (int i = 0; i < 20000; ++i) {
    std::string text;
    const int n = static_cast<int>(rng() % 30);
    if (i % 2) {
      for (int k = 0; k < n; ++k) text += pieces[rng() % std::size(pieces)];
    } else {
      for (int k = 0; k < n; ++k) text += static_cast<char>(rng() % 256);
    }
    std::vector<Diagnostic> errors;
    if (auto p = CompileCondition(text, r, &errors)) {
      (void)p->Test(slots.data());
      EXPECT_LE(p->max_stack(), Program::kMaxStack);
    } else {
      EXPECT_FALSE(errors.empty()) << text;
      for (const auto& e : errors) {
        EXPECT_GE(e.column, 1);
        EXPECT_LE(e.column, static_cast<int>(text.size()) + 1);
      }
    }
    errors.clear();
    (void)CompileStatements(text, r, &errors);
    for (const auto& u : ScanNames(text)) EXPECT_FALSE(u.name.empty());
  }
}

}  // namespace
}  // namespace gradeflow::expr

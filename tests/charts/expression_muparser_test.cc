// Differential test of the expression compiler against muparser (Debian libmuparser-dev 2.3.3).
//
// Random well-formed expressions (seeded, so the run is deterministic) are generated as trees
// over the operators and functions both languages have. Each tree is printed twice: in gradeflow
// syntax with as few parentheses as the grammar allows (plus some redundant ones, and with both
// spellings of the logic operators), which exercises precedence and associativity, and fully
// parenthesized in muparser syntax. Both are evaluated on random variable values and compared,
// and both are also compared with a direct evaluation of the tree.
//
// Where the two languages differ on purpose the samples are skipped (counted, and the count is
// bounded): muparser's min/max do not propagate a NaN in a later argument, its abs(-0) is -0,
// its sum starts from +0, and its optimizer computes `c*x` as `x*c + 0`, which turns a -0
// product into +0 (so samples where a product or quotient is -0 are skipped). muparser has no
// `not`, `!` or `%` and treats NaN as true in && and ||; the generator therefore feeds logic
// operators and conditions only with comparisons and logic (never NaN), and `not c` is written
// `(c==0)` for muparser.

#include <gtest/gtest.h>
#include <muParser.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "charts/expression.h"

namespace gradeflow::expr {
namespace {

// Variables: gradeflow name, muparser name.
struct Variable {
  const char* name;
  const char* mu_name;
};
constexpr Variable kVariables[] = {{"x0", "x0"},         {"x1", "x1"},     {"x2", "x2"},
                                   {"level1", "level1"}, {"S1.t", "S1_t"}, {"S2.x", "S2_x"}};
constexpr int kVariableCount = static_cast<int>(std::size(kVariables));

Resolver VariableResolver() {
  Resolver r;
  r.name = [](std::string_view n) -> std::optional<Symbol> {
    for (int i = 0; i < kVariableCount; ++i)
      if (n == kVariables[i].name) return Symbol{static_cast<Slot>(i), true};
    return std::nullopt;
  };
  r.attribute = [](std::string_view o, std::string_view a) -> std::optional<Symbol> {
    const std::string full = std::string(o) + "." + std::string(a);
    for (int i = 0; i < kVariableCount; ++i)
      if (full == kVariables[i].name) return Symbol{static_cast<Slot>(i), false};
    return std::nullopt;
  };
  return r;
}

enum class Kind { kVar, kNum, kNeg, kBinary, kCompare, kLogic, kNot, kTernary, kCall };

struct Tree {
  Kind kind{Kind::kNum};
  std::string op;  // operator or function name
  std::vector<Tree> kids;
  double num{0};
  int var{0};
};

// Precedence levels of the gradeflow grammar (higher binds tighter).
enum Level {
  kTernaryL = 1,
  kOrL,
  kAndL,
  kNotL,
  kCompareL,
  kSumL,
  kProductL,
  kUnaryL,
  kPowerL,
  kPrimaryL
};

const char* const kUnaryFunctions[] = {"sin",  "cos",  "tan",   "exp",  "sqrt", "abs",
                                       "ln",   "log",  "log10", "log2", "asin", "acos",
                                       "atan", "sinh", "cosh",  "tanh"};
const char* const kVariadic[] = {"min", "max", "sum", "avg"};

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : rng_(seed) {}

  Tree Number(int depth) {
    if (depth <= 0 || Chance(0.25)) return Leaf();
    switch (Pick(10)) {
      case 0:
        return Node(Kind::kNeg, "-", {Number(depth - 1)});
      case 1:
      case 2:
      case 3: {
        static const char* const ops[] = {"+", "-", "*", "/", "^"};
        std::string op = ops[Pick(5)];
        if (op == "^") return Node(Kind::kBinary, op, {Number(depth - 1), Small(depth - 1)});
        return Node(Kind::kBinary, op, {Number(depth - 1), Number(depth - 1)});
      }
      case 4: {
        // (Random choices in separate statements: argument order is unspecified.)
        const char* f = kUnaryFunctions[Pick(std::size(kUnaryFunctions))];
        return Node(Kind::kCall, f, {Number(depth - 1)});
      }
      case 5: {
        std::vector<Tree> args;
        const int n = 1 + Pick(4);
        for (int i = 0; i < n; ++i) args.push_back(Number(depth - 1));
        const char* f = kVariadic[Pick(std::size(kVariadic))];
        return Node(Kind::kCall, f, std::move(args));
      }
      case 6:
        return Node(Kind::kCall, "atan2", {Number(depth - 1), Number(depth - 1)});
      case 7:
        return Node(Kind::kTernary, "?",
                    {Boolean(depth - 1), Number(depth - 1), Number(depth - 1)});
      case 8:
        return Boolean(depth - 1);
      default:
        return Leaf();
    }
  }

  Tree Boolean(int depth) {
    if (depth <= 0 || Chance(0.5)) {
      static const char* const ops[] = {"<", "<=", ">", ">=", "==", "!="};
      const int d = std::max(depth - 1, 0);
      // == and != mostly between small values, so that they are sometimes true.
      std::string op = ops[Pick(6)];
      if (op == "==" || op == "!=") return Node(Kind::kCompare, op, {Leaf(), Small(0)});
      return Node(Kind::kCompare, op, {Number(d), Number(d)});
    }
    switch (Pick(3)) {
      case 0:
        return Node(Kind::kLogic, "and", {Boolean(depth - 1), Boolean(depth - 1)});
      case 1:
        return Node(Kind::kLogic, "or", {Boolean(depth - 1), Boolean(depth - 1)});
      default:
        return Node(Kind::kNot, "not", {Boolean(depth - 1)});
    }
  }

  /// Random variable values: small integers, fractions, larger numbers, exact zeros.
  double Value() {
    switch (Pick(5)) {
      case 0:
        return static_cast<double>(Pick(7)) - 3.0;
      case 1:
        return std::uniform_real_distribution<double>(-5, 5)(rng_);
      case 2:
        return std::uniform_real_distribution<double>(0, 200)(rng_);
      case 3:
        return 0.0;
      default:
        return std::uniform_real_distribution<double>(-1, 1)(rng_);
    }
  }

  bool Chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  int Pick(std::size_t n) { return static_cast<int>(rng_() % n); }

 private:
  Tree Leaf() {
    if (Chance(0.6)) {
      Tree t;
      t.kind = Kind::kVar;
      t.var = Pick(kVariableCount);
      return t;
    }
    return Constant();
  }
  Tree Constant() {
    Tree t;
    static const double pretty[] = {0, 1, 2, 3, 0.5, 2.5, 10, 12.5, 100, 1e-3, 2.5e3};
    t.num = Chance(0.6) ? pretty[Pick(std::size(pretty))]
                        : std::uniform_real_distribution<double>(0, 50)(rng_);
    return t;
  }
  /// A small exponent or comparison value: keeps powers finite most of the time.
  Tree Small(int depth) {
    if (depth > 0 && Chance(0.3)) return Node(Kind::kNeg, "-", {Small(depth - 1)});
    if (Chance(0.3)) {
      Tree t;
      t.kind = Kind::kVar;
      t.var = Pick(kVariableCount);
      return t;
    }
    Tree t;
    t.num = static_cast<double>(Pick(4));
    if (Chance(0.3)) t.num += 0.5;
    return t;
  }
  static Tree Node(Kind kind, std::string op, std::vector<Tree> kids) {
    Tree t;
    t.kind = kind;
    t.op = std::move(op);
    t.kids = std::move(kids);
    return t;
  }

  std::mt19937_64 rng_;
};

std::string Literal(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

/// Concatenation by appending (GCC 12 at -O3 warns falsely on `"(" + std::string&&`).
std::string Join(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (std::string_view p : parts) s.append(p);
  return s;
}

/// gradeflow syntax with minimal parentheses (and a few redundant ones).
struct Printed {
  std::string text;
  int level;
};

class GradeflowPrinter {
 public:
  explicit GradeflowPrinter(Generator* g) : g_(g) {}

  Printed Print(const Tree& t) {
    Printed p = Raw(t);
    if (p.level < kPrimaryL && g_->Chance(0.05)) return {"(" + p.text + ")", kPrimaryL};
    return p;
  }

 private:
  std::string At(const Tree& t, int level) {
    Printed p = Print(t);
    return p.level < level ? Join({"(", p.text, ")"}) : p.text;
  }
  // Join({...}) evaluates its parts left to right, so the random choices are deterministic.
  Printed Raw(const Tree& t) {
    switch (t.kind) {
      case Kind::kVar:
        return {kVariables[t.var].name, kPrimaryL};
      case Kind::kNum:
        return {Literal(t.num), kPrimaryL};
      case Kind::kNeg:
        return {Join({"-", At(t.kids[0], kUnaryL)}), kUnaryL};
      case Kind::kBinary:
        if (t.op == "+" || t.op == "-")
          return {Join({At(t.kids[0], kSumL), " ", t.op, " ", At(t.kids[1], kProductL)}), kSumL};
        if (t.op == "*" || t.op == "/")
          return {Join({At(t.kids[0], kProductL), t.op, At(t.kids[1], kUnaryL)}), kProductL};
        return {Join({At(t.kids[0], kPrimaryL), "^", At(t.kids[1], kUnaryL)}), kPowerL};
      case Kind::kCompare:
        return {Join({At(t.kids[0], kSumL), " ", t.op, " ", At(t.kids[1], kSumL)}), kCompareL};
      case Kind::kLogic:
        if (t.op == "and")
          return {Join({At(t.kids[0], kAndL), g_->Chance(0.5) ? " and " : " && ",
                        At(t.kids[1], kNotL)}),
                  kAndL};
        return {
            Join({At(t.kids[0], kOrL), g_->Chance(0.5) ? " or " : " || ", At(t.kids[1], kAndL)}),
            kOrL};
      case Kind::kNot:
        return {Join({g_->Chance(0.5) ? "not " : "!", At(t.kids[0], kNotL)}), kNotL};
      case Kind::kTernary:
        if (g_->Chance(0.3))
          return {
              Join({"if(", At(t.kids[0], 0), ", ", At(t.kids[1], 0), ", ", At(t.kids[2], 0), ")"}),
              kPrimaryL};
        return {Join({At(t.kids[0], kOrL), " ? ", At(t.kids[1], kTernaryL), " : ",
                      At(t.kids[2], kTernaryL)}),
                kTernaryL};
      case Kind::kCall: {
        std::string s = t.op;
        s += '(';
        for (std::size_t i = 0; i < t.kids.size(); ++i) {
          if (i) s += ", ";
          s += At(t.kids[i], 0);
        }
        s += ')';
        return {s, kPrimaryL};
      }
    }
    return {"", kPrimaryL};
  }

  Generator* g_;
};

/// muparser syntax, fully parenthesized.
std::string MuParser(const Tree& t) {
  const auto kid = [&](std::size_t i) { return MuParser(t.kids[i]); };
  switch (t.kind) {
    case Kind::kVar:
      return kVariables[t.var].mu_name;
    case Kind::kNum:
      return Literal(t.num);
    case Kind::kNeg:
      return Join({"(-", kid(0), ")"});
    case Kind::kBinary:
    case Kind::kCompare:
      return Join({"(", kid(0), t.op, kid(1), ")"});
    case Kind::kLogic:
      return Join({"(", kid(0), t.op == "and" ? "&&" : "||", kid(1), ")"});
    case Kind::kNot:
      return Join({"(", kid(0), "==0)"});
    case Kind::kTernary:
      return Join({"(", kid(0), "?", kid(1), ":", kid(2), ")"});
    case Kind::kCall: {
      std::string s = t.op;
      s += '(';
      for (std::size_t i = 0; i < t.kids.size(); ++i) {
        if (i) s += ',';
        s += kid(i);
      }
      return s + ")";
    }
  }
  return "";
}

double ReferenceNode(const Tree& t, const double* v, bool* ambiguous);

/// Direct evaluation of the tree with gradeflow's semantics. Sets *ambiguous where muparser's
/// documented semantics differ (see the file comment).
double Reference(const Tree& t, const double* v, bool* ambiguous) {
  const double r = ReferenceNode(t, v, ambiguous);
  const bool product = t.kind == Kind::kBinary && (t.op == "*" || t.op == "/");
  if (product && r == 0 && std::signbit(r)) *ambiguous = true;
  return r;
}

double ReferenceNode(const Tree& t, const double* v, bool* ambiguous) {
  const auto kid = [&](std::size_t i) { return Reference(t.kids[i], v, ambiguous); };
  const auto truth = [](double d) { return d != 0 && !std::isnan(d); };
  switch (t.kind) {
    case Kind::kVar:
      return v[t.var];
    case Kind::kNum:
      return t.num;
    case Kind::kNeg:
      return -kid(0);
    case Kind::kBinary: {
      const double a = kid(0), b = kid(1);
      if (t.op == "+") return a + b;
      if (t.op == "-") return a - b;
      if (t.op == "*") return a * b;
      if (t.op == "/") return a / b;
      return std::pow(a, b);
    }
    case Kind::kCompare: {
      const double a = kid(0), b = kid(1);
      if (t.op == "<") return a < b;
      if (t.op == "<=") return a <= b;
      if (t.op == ">") return a > b;
      if (t.op == ">=") return a >= b;
      if (t.op == "==") return a == b;
      return a != b;
    }
    case Kind::kLogic: {
      const bool a = truth(kid(0)), b = truth(kid(1));
      return t.op == "and" ? (a && b) : (a || b);
    }
    case Kind::kNot:
      return !truth(kid(0));
    case Kind::kTernary: {
      const double c = kid(0), a = kid(1), b = kid(2);
      return truth(c) ? a : b;
    }
    case Kind::kCall: {
      std::vector<double> a;
      for (std::size_t i = 0; i < t.kids.size(); ++i) a.push_back(kid(i));
      const std::string& f = t.op;
      if (a.empty()) return 0;  // the generator always gives arguments
      if (f == "min" || f == "max") {
        double r = a[0];
        for (double x : a) {
          if (std::isnan(x)) *ambiguous = true;
          r = f == "min" ? std::min(r, x) : std::max(r, x);
        }
        return r;
      }
      if (f == "sum" || f == "avg") {
        if (a[0] == 0 && std::signbit(a[0])) *ambiguous = true;
        double r = a[0];
        for (std::size_t i = 1; i < a.size(); ++i) r += a[i];
        return f == "sum" ? r : r / static_cast<double>(a.size());
      }
      if (f == "atan2") return std::atan2(a[0], a[1]);
      const double x = a[0];
      if (f == "sin") return std::sin(x);
      if (f == "cos") return std::cos(x);
      if (f == "tan") return std::tan(x);
      if (f == "exp") return std::exp(x);
      if (f == "sqrt") return std::sqrt(x);
      if (f == "abs") {
        if (x == 0 && std::signbit(x)) *ambiguous = true;
        return std::fabs(x);
      }
      if (f == "ln" || f == "log") return std::log(x);
      if (f == "log10") return std::log10(x);
      if (f == "log2") return std::log2(x);
      if (f == "asin") return std::asin(x);
      if (f == "acos") return std::acos(x);
      if (f == "atan") return std::atan(x);
      if (f == "sinh") return std::sinh(x);
      if (f == "cosh") return std::cosh(x);
      if (f == "tanh") return std::tanh(x);
      ADD_FAILURE() << "no reference for " << f;
      return 0;
    }
  }
  return 0;
}

bool Close(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (a == b) return true;  // includes equal infinities
  if (std::isinf(a) || std::isinf(b)) return false;
  // Relative 1e-12. muparser computes log2(v) as log(v)/log(2) and x^2, x^3 by multiplication,
  // which can differ in the last bits; cancellation later can turn that into a tiny absolute
  // difference between results near zero, hence the absolute floor.
  return std::fabs(a - b) <= 1e-12 * std::max({std::fabs(a), std::fabs(b), 1e-3});
}

TEST(Expression, AgreesWithMuparserOnRandomExpressions) {
  Generator gen(20240611);
  GradeflowPrinter printer(&gen);
  const Resolver resolver = VariableResolver();
  constexpr int kExpressions = 4000;
  constexpr int kValueSets = 6;
  int compared = 0, skipped = 0, constant = 0, mismatches = 0;
  double values[kVariableCount];
  for (int e = 0; e < kExpressions; ++e) {
    const Tree tree = gen.Number(1 + gen.Pick(5));
    const std::string ours = printer.Print(tree).text;
    const std::string theirs = MuParser(tree);

    std::vector<Diagnostic> errors;
    const auto program = CompileValue(ours, resolver, &errors);
    ASSERT_TRUE(program) << ours << "\n" << (errors.empty() ? "" : errors[0].message);
    if (program->is_constant()) ++constant;

    mu::Parser parser;
    for (int i = 0; i < kVariableCount; ++i) parser.DefineVar(kVariables[i].mu_name, &values[i]);
    parser.SetExpr(theirs);

    for (int s = 0; s < kValueSets; ++s) {
      for (int i = 0; i < kVariableCount; ++i) values[i] = gen.Value();
      values[5] = gen.Chance(0.5) ? 1.0 : 0.0;  // S2.x is a step activity
      bool ambiguous = false;
      const double reference = Reference(tree, values, &ambiguous);
      if (ambiguous) {
        ++skipped;
        continue;
      }
      const double got = program->Evaluate(values);
      double mu_value = 0;
      try {
        mu_value = parser.Eval();
      } catch (const mu::Parser::exception_type& ex) {
        FAIL() << "muparser rejects " << theirs << ": " << ex.GetMsg();
      }
      ++compared;
      const bool ok = Close(got, mu_value) && Close(got, reference);
      if (!ok && ++mismatches <= 10) {
        std::string vals;
        for (int i = 0; i < kVariableCount; ++i)
          vals += std::string(kVariables[i].name) + "=" + Literal(values[i]) + " ";
        ADD_FAILURE() << "gradeflow: " << ours << " = " << Literal(got) << "\nmuparser:  " << theirs
                      << " = " << Literal(mu_value) << "\nreference: " << Literal(reference)
                      << "\nwith " << vals;
      }
      EXPECT_EQ(program->Test(values), got != 0 && !std::isnan(got));
    }
  }
  EXPECT_EQ(mismatches, 0);
  // The comparison must mean something: most samples compared, not all of them constant.
  EXPECT_GT(compared, kExpressions * kValueSets * 9 / 10);
  EXPECT_LT(constant, kExpressions / 4);
  std::printf("compared %d samples (%d skipped as ambiguous, %d constant expressions)\n", compared,
              skipped, constant);
}

TEST(Expression, AgreesWithMuparserOnHandWrittenConditions) {
  // Typical transition conditions, in both syntaxes.
  const std::pair<const char*, const char*> cases[] = {
      {"S1.t >= 30", "S1_t>=30"},
      {"level1 > 12.5 and S1.t > 5", "level1>12.5&&S1_t>5"},
      {"not (x0 > 1 or x1 > 1) and x2 < 2*level1", "((x0>1||x1>1)==0)&&x2<2*level1"},
      {"-x0^2 + 2^-x1", "-x0^2+2^-x1"},
      {"x0 - x1 - x2 / level1 / 2", "x0-x1-x2/level1/2"},
      {"x0 > 0 ? x1 : x2 > 0 ? 1 : 2", "x0>0?x1:x2>0?1:2"},
      {"abs(level1 - 12.5) < 0.05 or S2.x", "abs(level1-12.5)<0.05||S2_x"},
      {"min(x0, x1, 3) + max(x2, 1) * avg(x0, x1) - sum(1, 2, x2)",
       "min(x0,x1,3)+max(x2,1)*avg(x0,x1)-sum(1,2,x2)"},
  };
  const Resolver resolver = VariableResolver();
  Generator gen(7);
  double values[kVariableCount];
  for (const auto& [ours, theirs] : cases) {
    std::vector<Diagnostic> errors;
    const auto program = CompileCondition(ours, resolver, &errors);
    ASSERT_TRUE(program) << ours;
    mu::Parser parser;
    for (int i = 0; i < kVariableCount; ++i) parser.DefineVar(kVariables[i].mu_name, &values[i]);
    parser.SetExpr(theirs);
    for (int s = 0; s < 200; ++s) {
      for (double& v : values) v = gen.Value();
      values[5] = s % 2;
      EXPECT_TRUE(Close(program->Evaluate(values), parser.Eval())) << ours;
    }
  }
}

}  // namespace
}  // namespace gradeflow::expr

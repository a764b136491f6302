// Table 3.3 of the thesis (quadruple tank, section 3.7) by the optimizer, against the printed
// values and the independent scipy reference solution (its results are copied here as
// constants; the product never reads the reference). Tolerances: docs/optimizer.md
// "Acceptance".

#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <string>

#include "optimizer/optimizer.h"

namespace gradeflow::optimizer {
namespace {

struct Row {
  const char* from;
  const char* to;
  double tf;
  // Thesis Table 3.3 (printed, 4 decimals).
  double thesis_pwc2, thesis_pwl2, thesis_pwl4, thesis_riots;
  // Reference (scipy SLSQP with exact sensitivities; RIOTS: Pontryagin shooting).
  double ref_pwc2, ref_pwl2, ref_pwl4, ref_riots;
};

constexpr Row kRows[] = {
    {"A", "B", 50, 1.5309, 1.2190, 1.2148, 1.2143, 1.5308757663293546, 1.2189900642249791, 1.2147972512416108,
     1.2143254952709854},
    {"B", "C", 100, 1.1255, 0.8950, 0.8664, 0.8655, 1.0672891652739942, 0.8710182867364951, 0.8667296201404344,
     0.8654932116377699},
    {"C", "A", 70, 0.9753, 0.7900, 0.7864, 0.7861, 0.9675558321468545, 0.7888428576374017, 0.7863621521443114,
     0.7861187554040374},
};

Problem MakeProblem(const Row& r, int order, int segments, Times times) {
  Problem p;
  p.from = r.from;
  p.to = r.to;
  p.horizon = r.tf;
  p.default_control.order = order;
  p.default_control.segments = segments;
  p.default_control.times = times;
  return p;
}

Solution SolveOk(const Problem& p) {
  Solution s;
  std::string error;
  SolveOptions o;
  o.trajectories = false;
  EXPECT_TRUE(Solve(p, o, &s, &error)) << error;
  EXPECT_EQ(s.status, Status::kConverged) << s.message;
  EXPECT_LT(s.max_residual, 1e-6) << "terminal residual [cm]";
  return s;
}

std::string Name(const Row& r) { return std::string(r.from) + "->" + r.to; }

TEST(Table33, Pwc2MatchesThesisForAToBAndReferenceOtherwise) {
  for (const auto& r : kRows) {
    SCOPED_TRACE(Name(r));
    const auto s = SolveOk(MakeProblem(r, 0, 2, Times::kFree));
    EXPECT_NEAR(s.cost, r.ref_pwc2, 2e-4);
    // The time scale of step groups and the KKT stop (docs/optimizer.md "Numerics", "Status"):
    // 22–31 evaluations; before them B->C took 75 and C->A 94.
    EXPECT_LE(s.iterations, 45) << s.message;
    EXPECT_LE(s.kkt_residual, 1e-6) << s.message;
    if (std::string(r.from) == "A") {
      EXPECT_NEAR(s.cost, r.thesis_pwc2, 2e-4);
    } else {
      EXPECT_LT(s.cost, r.thesis_pwc2);  // the thesis's solver stopped early
    }
  }
}

TEST(Table33, Pwl2MatchesThesisForAToBAndReferenceOtherwise) {
  for (const auto& r : kRows) {
    SCOPED_TRACE(Name(r));
    const auto s = SolveOk(MakeProblem(r, 1, 2, Times::kFree));
    EXPECT_NEAR(s.cost, r.ref_pwl2, 2e-4);
    if (std::string(r.from) == "A") {
      EXPECT_NEAR(s.cost, r.thesis_pwl2, 2e-4);
    }
  }
}

TEST(Table33, Pwl4EqualSegmentsMatchesReference) {
  for (const auto& r : kRows) {
    SCOPED_TRACE(Name(r));
    const auto s = SolveOk(MakeProblem(r, 1, 4, Times::kFixed));
    EXPECT_NEAR(s.cost, r.ref_pwl4, 2e-4);
    if (std::string(r.from) == "A") {
      EXPECT_NEAR(s.cost, r.thesis_pwl4, 2e-4);
    }
  }
}

// Free segment lengths of ramps. SLSQP crawls along the nearly flat switching-time directions
// and stops at its evaluation limit; Newton steps on the KKT system then reach a verified
// first-order optimum (docs/optimizer.md "Status"), below the equal-segment optimum and the
// thesis's PWL-4 values, from the naive start.
TEST(Table33, Pwl4FreeSegmentsConvergesBelowEqualSegmentsAndThesis) {
  // The points reached (free-length PWL-4, KKT residual below 1e-7 in scaled variables).
  constexpr double kFreePwl4[] = {1.2146391434, 0.8658259610, 0.7862796338};
  for (std::size_t i = 0; i < std::size(kRows); ++i) {
    const Row& r = kRows[i];
    SCOPED_TRACE(Name(r));
    const Problem p = MakeProblem(r, 1, 4, Times::kFree);  // 1000 evaluations, the default
    const auto s = SolveOk(p);
    EXPECT_LE(s.kkt_residual, 1e-6) << s.message;
    EXPECT_NEAR(s.cost, kFreePwl4[i], 1e-8);
    EXPECT_LT(s.cost, r.ref_pwl4 - 1e-5);  // the free lengths are worth something
    EXPECT_LT(s.cost, r.thesis_pwl4);
    EXPECT_GE(s.cost, r.ref_riots - 1e-6);  // never below the continuous optimum
    // The work, not the wall time (which depends on the machine and the build): 663–717
    // simulations over the horizon for the three changes.
    EXPECT_LE(s.integrations, 800) << "free-length PWL-4 simulations";
  }
}

// The fine discretization approximates the continuous optimum (RIOTS column).
void CheckFine(const Row& r) {
  SCOPED_TRACE(Name(r));
  const auto s = SolveOk(MakeProblem(r, 1, 40, Times::kFixed));
  EXPECT_NEAR(s.cost, r.thesis_riots, 2e-4);
  EXPECT_GE(s.cost, r.ref_riots - 1e-7);
  EXPECT_NEAR(s.cost, r.ref_riots, 5e-5);
}

TEST(Table33, Fine40RampsMatchRiotsAToB) { CheckFine(kRows[0]); }

TEST(Table33, Fine40RampsMatchRiotsBToCAndCToA) {
  CheckFine(kRows[1]);
  CheckFine(kRows[2]);
}

}  // namespace
}  // namespace gradeflow::optimizer

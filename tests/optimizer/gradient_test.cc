// Exact gradients (CVODES forward sensitivities with the jump conditions of thesis 3.6) against
// central finite differences, for the three grade changes of Table 3.3.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "optimizer/problem.h"
#include "optimizer/sensitivity.h"
#include "plants/registry.h"

namespace gradeflow::optimizer {
namespace {

struct Change {
  const char* from;
  const char* to;
  double tf;
};
constexpr Change kChanges[] = {{"A", "B", 50}, {"B", "C", 100}, {"C", "A", 70}};

struct Case {
  const char* name;
  int order;
  int segments;
  Times times;
  bool continuous;
  bool common;
};

/// State weights that exercise the state term of the running cost (integrated with the state).
const std::vector<double> kStateWeights = {0.01, 0.02, 0, 0.01};

/// The problem of a gradient case (q: the state weights; empty: the inputs only, whose cost
/// is integrated exactly).
Problem CaseProblem(const Change& gc, const Case& cs, SensitivityMethod method, const std::vector<double>& q) {
  Problem pr;
  pr.from = gc.from;
  pr.to = gc.to;
  pr.horizon = gc.tf;
  pr.default_control.order = cs.order;
  pr.default_control.segments = cs.segments;
  pr.default_control.times = cs.times;
  pr.default_control.continuous = cs.continuous;
  pr.common_times = cs.common;
  pr.q = q;
  pr.sensitivity = method;
  pr.rtol = 1e-11;
  pr.atol = 1e-11;
  return pr;
}

/// A generic point: values spread around the new grade's u, breakpoints moved off the equal
/// grid (different per control, so the switches do not coincide).
Eigen::VectorXd GenericPoint(const internal::Parameterization& par, const Eigen::VectorXd& u, double tf) {
  Eigen::VectorXd p = par.NaiveStart(u);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int j = 0; j < par.num_controls(); ++j) {
    const auto& c = par.control(j);
    for (int i = 0; i < c.num_values; ++i) p(c.value_offset + i) += 1.5 * U(rng);
  }
  for (const auto& g : par.groups())
    for (int k = 1; k < g.segments; ++k) p(g.offset + k - 1) += 0.15 * tf / g.segments * U(rng);
  return p;
}

void CheckGradient(const Change& gc, const Case& cs, SensitivityMethod method = SensitivityMethod::kAugmented,
                   const std::vector<double>& q = kStateWeights) {
  SCOPED_TRACE(std::string(gc.from) + "->" + gc.to + " " + cs.name +
               (method == SensitivityMethod::kCvodes ? " (CVODES sensitivities)" : " (augmented)") +
               (q.empty() ? ", inputs-only cost" : ", with state weights"));
  auto plant = plants::MakePlant("quadtank");
  Problem pr = CaseProblem(gc, cs, method, q);
  std::string err;
  ASSERT_TRUE(ResolveControls(*plant, &pr, &err)) << err;
  ASSERT_TRUE(CheckProblem(*plant, pr, &err)) << err;
  const auto from = plant->SolveGrade(plant->grade_spec(gc.from));
  const auto to = plant->SolveGrade(plant->grade_spec(gc.to));
  internal::Parameterization par(*plant, pr);
  internal::Simulator sim(*plant, pr, par, from.x, to.x, to.u);
  const Eigen::VectorXd p = GenericPoint(par, to.u, gc.tf);
  const auto e = sim.Evaluate(p, true);
  ASSERT_TRUE(e.ok) << e.message;
  const int n = plant->num_states();
  for (int i = 0; i < par.size(); ++i) {
    const bool is_time = i >= par.control(par.num_controls() - 1).value_offset +
                                  par.control(par.num_controls() - 1).num_values;
    const double h = is_time ? 1e-3 * gc.tf / 50 : 1e-4;
    Eigen::VectorXd pp = p, pm = p;
    pp(i) += h;
    pm(i) -= h;
    const auto ep = sim.Evaluate(pp, false), em = sim.Evaluate(pm, false);
    ASSERT_TRUE(ep.ok && em.ok);
    const double fd = (ep.cost - em.cost) / (2 * h);
    EXPECT_NEAR(e.dcost(i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "dcost/dp" << i;
    for (int r = 0; r < n; ++r) {
      const double fdx = (ep.x_final(r) - em.x_final(r)) / (2 * h);
      EXPECT_NEAR(e.dx_final(r, i), fdx, 1e-5 * std::max(1.0, std::abs(fdx))) << "dx" << r + 1 << "/dp" << i;
    }
  }
}

const Case kCases[] = {
    {"PWC-2 free", 0, 2, Times::kFree, true, false},
    {"PWL-2 free", 1, 2, Times::kFree, true, false},
    {"PWL-4 free", 1, 4, Times::kFree, true, false},
    {"PWL-3 free, ramps with jumps", 1, 3, Times::kFree, false, false},
    {"PWC-3 common times", 0, 3, Times::kFree, true, true},
};

TEST(OptimizerGradient, MatchesCentralDifferencesOnAllGradeChanges) {
  for (const auto& gc : kChanges)
    for (int c = 0; c < 3; ++c) CheckGradient(gc, kCases[c]);
}

TEST(OptimizerGradient, CvodesSensitivityModuleMatchesToo) {
  for (const auto& gc : kChanges) CheckGradient(gc, kCases[0], SensitivityMethod::kCvodes);
  CheckGradient(kChanges[2], kCases[2], SensitivityMethod::kCvodes);
  CheckGradient(kChanges[0], kCases[3], SensitivityMethod::kCvodes);
}

TEST(OptimizerGradient, MatchesCentralDifferencesWithJumpsAndCommonTimes) {
  CheckGradient(kChanges[0], kCases[3]);
  CheckGradient(kChanges[1], kCases[4]);
}

// Without state weights the cost is integrated exactly, outside the ODE, and its gradient is in
// closed form: values, switching times of steps and ramps, ramps with jumps, common times.
TEST(OptimizerGradient, MatchesCentralDifferencesWithTheExactInputCost) {
  for (const auto& gc : kChanges)
    for (const auto& cs : kCases) CheckGradient(gc, cs, SensitivityMethod::kAugmented, {});
  CheckGradient(kChanges[1], kCases[0], SensitivityMethod::kCvodes, {});
}

// The exact cost against CVODES integrating the same cost: state weights of 1e-300 put the
// cost into the ODE while changing it by nothing measurable.
TEST(OptimizerGradient, TheExactInputCostAgreesWithTheIntegratedOne) {
  auto plant = plants::MakePlant("quadtank");
  for (const auto& gc : kChanges)
    for (const auto& cs : kCases) {
      SCOPED_TRACE(std::string(gc.from) + "->" + gc.to + " " + cs.name);
      Problem exact = CaseProblem(gc, cs, SensitivityMethod::kAugmented, {});
      Problem integrated = CaseProblem(gc, cs, SensitivityMethod::kAugmented, {1e-300, 1e-300, 1e-300, 1e-300});
      std::string err;
      ASSERT_TRUE(ResolveControls(*plant, &exact, &err) && CheckProblem(*plant, exact, &err)) << err;
      ASSERT_TRUE(ResolveControls(*plant, &integrated, &err) && CheckProblem(*plant, integrated, &err)) << err;
      const auto from = plant->SolveGrade(plant->grade_spec(gc.from));
      const auto to = plant->SolveGrade(plant->grade_spec(gc.to));
      internal::Parameterization par(*plant, exact);
      internal::Simulator se(*plant, exact, par, from.x, to.x, to.u);
      internal::Simulator si(*plant, integrated, par, from.x, to.x, to.u);
      const Eigen::VectorXd p = GenericPoint(par, to.u, gc.tf);
      const auto a = se.Evaluate(p, true), b = si.Evaluate(p, true);
      ASSERT_TRUE(a.ok && b.ok);
      EXPECT_GT(a.cost, 0.01);
      EXPECT_NEAR(a.cost, b.cost, 1e-9 * a.cost);
      for (int i = 0; i < par.size(); ++i) EXPECT_NEAR(a.dcost(i), b.dcost(i), 1e-7 * std::max(1.0, std::abs(b.dcost(i)))) << i;
      EXPECT_LT((a.x_final - b.x_final).cwiseAbs().maxCoeff(), 1e-8);
      // Without integrating at all, the same number.
      double c = 0;
      ASSERT_TRUE(se.CostWithoutIntegration(p, &c));
      EXPECT_EQ(c, a.cost);
      EXPECT_FALSE(si.CostWithoutIntegration(p, &c));
    }
}

}  // namespace
}  // namespace gradeflow::optimizer

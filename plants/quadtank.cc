#include "plants/quadtank.h"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace gradeflow::plants {
namespace {

struct Values {
  std::array<double, 4> A, a;
  std::array<double, 2> k, gamma;
};

// Areas and holes in Johansson's numbering (they reproduce Table 3.2; RESULTS.md section 1).
constexpr std::array<double, 4> kAreas{28, 32, 28, 32};
constexpr std::array<double, 4> kHoles{0.071, 0.057, 0.071, 0.057};

Values ValuesOf(std::string_view config) {
  if (config == "thesis-ch3") return {kAreas, kHoles, {3.14, 3.29}, {0.30, 0.30}};
  if (config == "thesis-ch4") return {kAreas, kHoles, {3.33, 3.35}, {0.25, 0.35}};
  // Table 3.1 as printed; γ from the text of section 3.7.
  return {{28, 28, 32, 32}, {0.071, 0.071, 0.057, 0.057}, {3.33, 3.35}, {0.30, 0.30}};
}

void DeclareTable32Grades(std::vector<GradeSpec>* out, double kc) {
  // Table 3.2: the lower-tank levels (x1, x2) of grades A, B, C, given as outputs y = kc·x.
  struct Row { const char* name; double x1, x2; };
  for (const Row& r : {Row{"A", 7, 12}, Row{"B", 9, 12}, Row{"C", 7, 14}}) {
    out->push_back({r.name,
                    "Table 3.2: x1 = " + std::to_string(static_cast<int>(r.x1)) + " cm, x2 = " +
                        std::to_string(static_cast<int>(r.x2)) + " cm",
                    GradeSpec::By::kOutputs,
                    {{"y1", kc * r.x1}, {"y2", kc * r.x2}}});
  }
}

}  // namespace

const std::vector<std::string>& QuadTank::ConfigNames() {
  static const std::vector<std::string> names{"thesis-ch3", "thesis-ch4", "table-3.1"};
  return names;
}

QuadTank::QuadTank(std::string_view config) : AutoDiffPlant(kName, std::string(config)) {
  const auto& names = ConfigNames();
  if (std::find(names.begin(), names.end(), config) == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("plant 'quadtank' has no configuration '" + std::string(config) +
                                "' (configurations: " + known + ")");
  }
  const Values v = ValuesOf(config);

  for (int i = 0; i < 4; ++i) {
    const std::string id = std::to_string(i + 1);
    const char* where = i < 2 ? "lower" : "upper";
    StateLimits limits;
    limits.lower.behavior = LimitBehavior::kHold;
    limits.upper.behavior = LimitBehavior::kHoldAndAlarm;
    limits.upper.alarm = "x" + id + "_overflow";
    DeclareState({"x" + id, "cm", "level of tank " + id + " (" + where + ")", 0, kMaxLevel},
                 limits);
  }
  DeclareInput({"u1", "V", "pump 1 voltage (tanks 1 and 4)", 0, 10});
  DeclareInput({"u2", "V", "pump 2 voltage (tanks 2 and 3)", 0, 10});
  DeclareOutput({"y1", "V", "measured level of tank 1 (kc·x1)", 0, 10});
  DeclareOutput({"y2", "V", "measured level of tank 2 (kc·x2)", 0, 10});

  for (std::size_t i = 0; i < 4; ++i) {
    const std::string id = std::to_string(i + 1);
    A_[i] = DeclareParameter({"A" + id, "cm^2", v.A[i], "cross-section of tank " + id});
  }
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string id = std::to_string(i + 1);
    a_[i] = DeclareParameter({"a" + id, "cm^2", v.a[i], "cross-section of the outlet of tank " + id});
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string id = std::to_string(i + 1);
    k_[i] = DeclareParameter({"k" + id, "cm^3/(V s)", v.k[i], "gain of pump " + id});
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string id = std::to_string(i + 1);
    gamma_[i] = DeclareParameter(
        {"gamma" + id, "1", v.gamma[i], "share of pump " + id + " to lower tank " + id});
  }
  kc_ = DeclareParameter({"kc", "V/cm", 0.50, "level sensor gain"});
  g_ = DeclareParameter({"g", "cm/s^2", 981, "gravitational acceleration"});

  std::vector<GradeSpec> grades;
  if (config == "thesis-ch4") {
    grades.push_back({"P0", "Table 4.1: u = (3, 3) V", GradeSpec::By::kInputs,
                      {{"u1", 3.0}, {"u2", 3.0}}});
  } else {
    DeclareTable32Grades(&grades, parameter_value(kc_));
  }
  for (auto& g : grades) DeclareGrade(std::move(g));
}

}  // namespace gradeflow::plants

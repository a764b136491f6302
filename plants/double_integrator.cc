#include "plants/double_integrator.h"

#include <stdexcept>

namespace gradeflow::plants {

const std::vector<std::string>& DoubleIntegrator::ConfigNames() {
  static const std::vector<std::string> names{"thesis-ch6"};
  return names;
}

DoubleIntegrator::DoubleIntegrator(std::string_view config)
    : AutoDiffPlant(kName, std::string(config)) {
  if (config != "thesis-ch6") {
    throw std::invalid_argument("plant 'double-integrator' has no configuration '" +
                                std::string(config) + "' (configurations: thesis-ch6)");
  }
  DeclareState({"x1", "1", "position"});
  DeclareState({"x2", "1/s", "velocity", -0.1, 0.1});
  DeclareInput({"u", "1/s^2", "acceleration", -0.3, 0.3});
  DeclareOutput({"y", "1", "measured position"});
  DeclareGrade({"origin", "at rest at 0", GradeSpec::By::kOutputs, {{"y", 0.0}}});
  DeclareGrade({"one", "at rest at 1", GradeSpec::By::kOutputs, {{"y", 1.0}}});
}

}  // namespace gradeflow::plants

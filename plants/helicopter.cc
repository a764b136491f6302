#include "plants/helicopter.h"

#include <stdexcept>

namespace gradeflow::plants {

const std::vector<std::string>& Helicopter::ConfigNames() {
  static const std::vector<std::string> names{"thesis-ch4"};
  return names;
}

Helicopter::Helicopter(std::string_view config) : AutoDiffPlant(kName, std::string(config)) {
  if (config != "thesis-ch4") {
    throw std::invalid_argument("plant 'helicopter' has no configuration '" +
                                std::string(config) + "' (configurations: thesis-ch4)");
  }
  DeclareState({"theta_e", "rad", "elevation angle of the arm", -0.5, 0.6});
  DeclareState({"omega_e", "rad/s", "elevation rate"});
  DeclareState({"theta_r", "rad", "travel angle (rotation of the arm)"});
  DeclareState({"omega_r", "rad/s", "travel rate"});
  DeclareState({"theta_p", "rad", "pitch angle of the bar", -1, 1});
  DeclareState({"omega_p", "rad/s", "pitch rate"});
  DeclareInput({"V_f", "V", "front motor voltage"});
  DeclareInput({"V_b", "V", "back motor voltage"});
  DeclareOutput({"elevation", "rad", "measured elevation angle", -0.5, 0.6});
  DeclareOutput({"travel", "rad", "measured travel angle"});
  DeclareOutput({"pitch", "rad", "measured pitch angle", -1, 1});

  // Table 4.3.
  je_ = DeclareParameter({"Je", "kg m^2", 0.91, "moment of inertia about the elevation axis"});
  la_ = DeclareParameter({"la", "m", 0.66, "arm length from the elevation axis to the body"});
  kf_ = DeclareParameter({"Kf", "N/V", 0.5, "motor force constant"});
  fg_ = DeclareParameter({"Fg", "N", 0.5, "differential force of gravity and counterweight"});
  jp_ = DeclareParameter({"Jp", "kg m^2", 0.0364, "moment of inertia about the pitch axis"});
  lh_ = DeclareParameter({"lh", "m", 0.177, "distance from the pitch axis to either motor"});
  jt_ = DeclareParameter({"Jt", "kg m^2", 0.91, "moment of inertia about the travel axis"});

  DeclareGrade({"hover", "section 4.5 linearization point: level arm, travel 0",
                GradeSpec::By::kOutputs, {{"elevation", 0.0}, {"travel", 0.0}}});
}

}  // namespace gradeflow::plants

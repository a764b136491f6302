#pragma once
/// @file
/// MPCSim (thesis 4.4): the controller of a controller file in closed loop with a plant — the
/// nonlinear gradeflow plant (integrated by CVODES between samples, the inputs held and
/// saturated at their ranges) or the controller's own linearized model — over a scenario of set
/// point changes and input disturbances. Every sample is kept: set points, measurements,
/// inputs, states, and the controller's step (the QP's iterations, time, fallback, and the
/// predicted trajectories).

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "mpc/config.h"
#include "mpc/controller.h"
#include "plants/plant.h"
#include "plants/simulator.h"

namespace gradeflow::mpc {

/// A set point change of a controlled output at a time: to `value`, or by it (`relative`:
/// from the operating point).
struct SetPointChange {
  std::string output;
  double time{0};
  double value{0};
  bool relative{false};
};
/// Parses NAME:TIME:VALUE; a VALUE with a sign (+6, -0.5) is relative to the operating point.
/// @throws std::invalid_argument naming the text and what is wrong.
SetPointChange ParseSetPointChange(std::string_view text);

struct MpcScenario {
  double until{600};   ///< s
  bool linear{false};  ///< the controller's linearized model as the plant
  std::vector<SetPointChange> set_points;
  std::vector<plants::Disturbance> disturbances;  ///< on inputs only
};

/// Reads a scenario file: {"until", "plant": "nonlinear"|"linear", "set_points": ["y1:60:+3"],
/// "disturbances": ["u2:step:600:1"]}. @throws std::invalid_argument naming the field.
MpcScenario LoadMpcScenario(const std::string& path);

struct MpcSample {
  double t{0};
  Eigen::VectorXd r;  ///< set points (plant units)
  Eigen::VectorXd y;  ///< the measured outputs (plant units)
  Eigen::VectorXd z;  ///< the controlled outputs (plant units)
  Eigen::VectorXd u;  ///< the inputs the plant got (after disturbance and saturation)
  Eigen::VectorXd x;  ///< the plant's state (plant units)
  ControlStep step;   ///< u is the controller's (deviation); predictions as deviations
};

struct MpcSimResult {
  std::vector<MpcSample> samples;
  std::string error;  ///< why the simulation stopped early (the integrator), else ""
};

/// Runs the scenario. `plant` is the plant simulated (nullptr: the controller file's plant;
/// ignored when scenario.linear); it must have the controller's inputs and the named outputs
/// and states. @throws std::invalid_argument for a scenario that does not fit (an unknown
/// output or input name).
/// `observe`, when given, is called after each sample's Update with the controller (e.g. to
/// write the sample's QP).
MpcSimResult SimulateMpc(const MpcConfig& config, const MpcScenario& scenario, const plants::Plant* plant,
                         const std::function<void(const Controller&)>& observe = {});

}  // namespace gradeflow::mpc

#pragma once
/// @file
/// An MPC controller file (docs/mpc.md "Controller files"): the plant and grade it is designed
/// at (or the model as matrices), the sample, which plant outputs or states are measured,
/// controlled and constrained, the mode, horizons, weights, Kalman covariances, limits (in the
/// plant's units) and the QP solver. Read into a ControllerSpec in deviation variables, with
/// the names and operating point that turn the deviations back into plant values.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "mpc/controller.h"
#include "plants/plant.h"

namespace gradeflow::mpc {

struct MpcConfig {
  std::string name, description;
  std::string plant, config, grade;  ///< the design point; plant empty: the model as matrices
  ControllerSpec spec;
  /// Names (plant outputs or states, or the model file's names) and their operating-point
  /// values: plant value = operating point + deviation.
  std::vector<std::string> inputs, measured, controlled, constrained;
  Eigen::VectorXd u_op, y_op, z_op, zc_op;
  /// Whether each measured / controlled / constrained name is a plant state (else an output).
  std::vector<bool> measured_is_state, controlled_is_state, constrained_is_state;
};

/// Reads a controller file's JSON. `where` prefixes every message (the file's name).
/// @throws std::invalid_argument naming the field and what is wrong (an unknown field, a name
///   that is not an output or state of the plant, a matrix of the wrong size, ...), or what the
///   controller refuses (Controller::Make); std::runtime_error when no Kalman filter exists.
MpcConfig MpcConfigFromJson(const nlohmann::json& j, const std::string& where);
/// Reads and parses a controller file. @throws as MpcConfigFromJson, and when it cannot be read.
MpcConfig LoadMpcConfig(const std::string& path);

/// `plant` (e.g. the design plant with a parameter scaled: model error) linearized at the
/// configuration's grade and sample, with the controller's measurement as its C_y (the named
/// measured outputs, or the whole state in modes 0 and 1): the plant for AnalyzeLoop.
/// @throws std::invalid_argument when the plant has no such grade or names.
DiscreteModel LinearizeForController(const MpcConfig& config, const plants::Plant& plant);

/// The values of the named plant outputs or states (is_state per name) at state x.
Eigen::VectorXd Pick(const plants::Plant& plant, const std::vector<std::string>& names,
                     const std::vector<bool>& is_state, const Eigen::VectorXd& x);

}  // namespace gradeflow::mpc

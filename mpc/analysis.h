#pragma once
/// @file
/// MPCfrsp (thesis 4.2, "Linear properties"; Appendix B): while no constraint is active the
/// controller is linear (Controller::Linear). With a linear model of the plant it controls —
/// its own design model, or the plant as it really is (a mismatch) — this gives:
///   - the closed loop's poles, and whether it is stable;
///   - the sensitivity S(z) = (I − P(z) C(z))⁻¹ from a disturbance v added to the measured
///     outputs to those outputs, and T = I − S (from measurement noise to the outputs, with
///     the sign reversed), P the plant from u to the measurements, C the controller from the
///     measurements to u (the loop gain is L = −P C, negative feedback);
///   - their frequency responses at z = e^{jωh}, and the static S(1) (chapter 5: the rows of
///     the controlled outputs are zero with the disturbance observer's v_a model).

#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "mpc/controller.h"
#include "mpc/model.h"

namespace gradeflow::mpc {

struct FrequencyPoint {
  double w{0};           ///< rad/s
  Eigen::MatrixXcd S, T, L;  ///< p × p (p the measurements)
};

struct LoopAnalysis {
  Eigen::VectorXcd poles;             ///< of the closed loop (plant and controller)
  Eigen::VectorXcd controller_poles;  ///< of the controller alone
  bool stable{false};                 ///< every closed-loop pole inside the unit circle
  Eigen::MatrixXd S0;                 ///< S(1): the static sensitivity (real)
  std::vector<FrequencyPoint> response;
  double sensitivity_peak{0};    ///< the largest singular value of S over the response
  double sensitivity_peak_w{0};  ///< where (rad/s)
};

/// `plant`: the linear model the controller is put on, from u to the controller's
/// measurement (its Cy: the measured outputs in modes 2–4, the identity in modes 0 and 1).
/// `points` frequencies, logarithmically spaced from w_min to the Nyquist frequency π/h
/// (w_min ≤ 0: three decades below it). @throws std::invalid_argument when the sizes do not
/// fit the controller.
LoopAnalysis AnalyzeLoop(const Controller& c, const DiscreteModel& plant, int points = 200, double w_min = 0);

/// The controller's design model with its measurement as C_y (the whole state in modes 0 and
/// 1): the nominal plant of AnalyzeLoop.
DiscreteModel DesignLoopPlant(const Controller& c);

}  // namespace gradeflow::mpc

#pragma once
/// @file
/// Plant models: declared, named states, inputs, outputs and parameters (with units and
/// bounds), dynamics dx/dt = f(x, u), outputs y = h(x), and exact Jacobians. A plant is a
/// const description; simulation state lives elsewhere (plants/simulator.h).
///
/// Adding a plant is writing one class derived from AutoDiffPlant (plants/autodiff_plant.h: one
/// templated dynamics gives f and its exact Jacobians) and adding it to the explicit table in
/// plants/registry.cc (see plants/README.md).
///
/// Thread safety: every const method may be called concurrently; none caches anything.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gradeflow::plants {

/// A named quantity of a plant.
///
/// For an input, [min, max] is the actuator range: the input saturates there (the simulator
/// clips what the DCS writes). For a state, [min, max] is the physical or operating range;
/// what happens at each end is described by the state's StateLimits. For an output, it is the
/// measurement range.
struct Quantity {
  std::string name;         ///< tag-friendly identifier: x1, u1, y1
  std::string unit;         ///< cm, V, ...
  std::string description;
  double min{-std::numeric_limits<double>::infinity()};
  double max{std::numeric_limits<double>::infinity()};
};

/// What physically happens when a state reaches one of its bounds (Quantity::min / max).
/// The dynamics f stay smooth across the bounds (the optimizer and Newton's method need that);
/// the simulator enforces this behaviour on top of f.
enum class LimitBehavior : std::uint8_t {
  /// Nothing physical: the bound is an operating limit (a constraint for controllers and the
  /// optimizer, e.g. the helicopter's pitch). An infinite bound is always kNone.
  kNone,
  /// The state cannot pass the bound: the simulator clamps it to the bound, and holds it there
  /// while f points outwards (an empty tank stays empty).
  kHold,
  /// As kHold, and the simulator raises StateLimit::alarm while the state is held at the bound
  /// (a tank overflows: the level holds at the top, the excess is spilled).
  kHoldAndAlarm,
};

/// One end of a state's range.
struct StateLimit {
  double value{0};  ///< the bound (copied from the state's Quantity::min or max)
  LimitBehavior behavior{LimitBehavior::kNone};
  std::string alarm;  ///< kHoldAndAlarm: tag-friendly alarm identifier, e.g. "x1_overflow"
};

/// What the simulator needs to know about a state's range: both ends and their behaviour.
struct StateLimits {
  StateLimit lower;
  StateLimit upper;
};

/// A model parameter.
struct Parameter {
  std::string name;
  std::string unit;
  double value{0};
  std::string description;
};

/// How a grade (stationary point) is defined: by values of some outputs or of the inputs; the
/// rest of the stationary point is computed from the model. There must be exactly one value per
/// input (then f(x, u) = 0 plus the spec is a square system).
struct GradeSpec {
  enum class By : std::uint8_t { kOutputs, kInputs };
  std::string name;
  std::string description;
  By by{By::kOutputs};
  /// Output or input names and their values, e.g. {{"y1", 3.5}, {"y2", 6.0}}.
  std::vector<std::pair<std::string, double>> values;
};

/// A stationary point: f(x, u) = 0.
struct Grade {
  std::string name;
  std::string description;
  Eigen::VectorXd x;
  Eigen::VectorXd u;
  Eigen::VectorXd y;
  double residual{0};  ///< max |f(x, u)| at the computed point
  int iterations{0};   ///< Newton iterations used
};

/// A parameter scaled by a factor (model mismatch), as recorded by the plant.
struct ParameterScaling {
  std::string parameter;
  double factor{1};
};

namespace internal {
class PlantScaler;  // plants/registry.cc: applies the factory's scalings
}  // namespace internal

class Plant {
 public:
  virtual ~Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  const std::string& name() const { return name_; }
  const std::string& config() const { return config_; }
  const std::vector<Quantity>& states() const { return states_; }
  const std::vector<Quantity>& inputs() const { return inputs_; }
  const std::vector<Quantity>& outputs() const { return outputs_; }
  const std::vector<Parameter>& parameters() const { return parameters_; }
  const std::vector<GradeSpec>& grade_specs() const { return grade_specs_; }
  /// One per state, in state order.
  const std::vector<StateLimits>& state_limits() const { return state_limits_; }
  /// The scalings applied to this plant's parameters (model mismatch), in order; empty for the
  /// nominal model.
  const std::vector<ParameterScaling>& scalings() const { return scalings_; }
  int num_states() const { return static_cast<int>(states_.size()); }
  int num_inputs() const { return static_cast<int>(inputs_.size()); }
  int num_outputs() const { return static_cast<int>(outputs_.size()); }

  /// dx = f(x, u) (dx is resized to num_states(); no allocation if it already has that size).
  /// @throws std::invalid_argument on wrong sizes or a null pointer.
  void CalcDerivatives(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                       Eigen::VectorXd* dx) const;
  /// Exact Jacobians df/dx (n×n) and df/du (n×m). @throws std::invalid_argument as above.
  void CalcJacobians(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::MatrixXd* dfdx,
                     Eigen::MatrixXd* dfdu) const;
  /// y = h(x) and its Jacobian dh/dx (p×n). @throws std::invalid_argument as above.
  void CalcOutputs(const Eigen::VectorXd& x, Eigen::VectorXd* y) const;
  void CalcOutputJacobian(const Eigen::VectorXd& x, Eigen::MatrixXd* dhdx) const;

  /// The stationary point of a grade, computed by damped Newton's method on f(x, u) = 0 plus
  /// the spec's equations, with the exact Jacobians, from the middle of the declared bounds.
  /// @throws std::invalid_argument if the spec names unknown or repeated quantities or does not
  ///   give exactly one value per input.
  /// @throws std::runtime_error if it does not converge to max |f| <= 1e-10, or the point lies
  ///   outside the declared bounds of the states, inputs or outputs (the message names them).
  Grade SolveGrade(const GradeSpec& spec) const;
  /// All grades of the plant's configuration, in declaration order.
  std::vector<Grade> SolveGrades() const;
  /// A declared grade spec by name. @throws std::out_of_range naming the known grades.
  const GradeSpec& grade_spec(std::string_view n) const;
  /// @returns the index of a named quantity, or -1.
  int FindState(std::string_view n) const;
  int FindInput(std::string_view n) const;
  int FindOutput(std::string_view n) const;
  /// A parameter's value. @throws std::out_of_range for an unknown name.
  double parameter(std::string_view n) const;

 protected:
  Plant(std::string name, std::string config) : name_(std::move(name)), config_(std::move(config)) {}
  /// Declares a state; its limits' values are taken from q.min and q.max (`limits` gives only
  /// the behaviour and alarm names). @returns its index.
  /// @throws std::logic_error for a duplicate name or min > max.
  int DeclareState(Quantity q, StateLimits limits = {});
  int DeclareInput(Quantity q);
  int DeclareOutput(Quantity q);
  /// @returns the parameter's index, for parameter_value().
  int DeclareParameter(Parameter p);
  void DeclareGrade(GradeSpec g);
  /// Scales a parameter (model mismatch for robustness tests) and records it in scalings().
  /// @throws std::out_of_range for an unknown name.
  void ScaleParameter(std::string_view n, double factor);
  /// The current value of the parameter declared with this index (cheap: for the dynamics).
  double parameter_value(int index) const { return parameters_[static_cast<std::size_t>(index)].value; }

 private:
  friend class internal::PlantScaler;

  // Arguments are checked and outputs sized by the public Calc… methods.
  virtual void DoCalcDerivatives(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                 Eigen::VectorXd* dx) const = 0;
  virtual void DoCalcJacobians(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                               Eigen::MatrixXd* dfdx, Eigen::MatrixXd* dfdu) const = 0;
  virtual void DoCalcOutputs(const Eigen::VectorXd& x, Eigen::VectorXd* y) const = 0;
  virtual void DoCalcOutputJacobian(const Eigen::VectorXd& x, Eigen::MatrixXd* dhdx) const = 0;

  void CheckSizes(const char* where, const Eigen::VectorXd& x, const Eigen::VectorXd* u,
                  const void* out) const;
  std::string Label() const;

  std::string name_, config_;
  std::vector<Quantity> states_, inputs_, outputs_;
  std::vector<StateLimits> state_limits_;
  std::vector<Parameter> parameters_;
  std::vector<GradeSpec> grade_specs_;
  std::vector<ParameterScaling> scalings_;
};

}  // namespace gradeflow::plants

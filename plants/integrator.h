#pragma once
/// @file
/// Integration of a plant between scans with SUNDIALS CVODES (BDF, Newton, dense direct linear
/// solver with the plant's exact Jacobian).
///
/// The inputs u are piecewise constant: the DCS writes them once per scan, and they are held
/// until the next one (zero-order hold). Integrator::AdvanceTo(t_end, u) integrates
/// dx/dt = f(x, u) + d over [t, t_end] with u (and a derivative offset d, used for state
/// disturbances) held constant. The solver is set up once; between calls it keeps its history
/// and only re-initializes (CVodeReInit) when the policy in IntegratorOptions::input_change says
/// the inputs jumped, or when the state jumps (Reset, a state reaching a limit).
///
/// States with a physical limit (Plant::state_limits(), LimitBehavior::kHold / kHoldAndAlarm)
/// are clamped exactly: CVODE root functions find the moment a state reaches its bound; from
/// then on the state is held at the bound (its derivative is zero) until f points back inside,
/// which is again found by a root function. The plant's f itself is left smooth.
///
/// The SUNDIALS handles are owned by move-only RAII wrappers (namespace sundials below), one
/// owner per handle. Every CVODE return code is mapped to text in one place: CvodeMessage().
///
/// CVODES (not CVODE) is linked: it has the same API for plain integration and adds forward
/// sensitivities for the optimizer, and the two libraries define the same symbols, so one
/// program must use only one of them.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include "plants/plant.h"

namespace gradeflow::plants {

namespace sundials {

/// Owns a SUNContext (SUNContext_Create / SUNContext_Free). Move-only.
class Context {
 public:
  /// @throws std::runtime_error if SUNDIALS cannot create a context.
  Context();
  ~Context();
  Context(Context&& other) noexcept;
  Context& operator=(Context&& other) noexcept;
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  SUNContext get() const { return ctx_; }

 private:
  SUNContext ctx_{nullptr};
};

/// Owns a serial N_Vector (N_VNew_Serial / N_VDestroy). Move-only.
class Vector {
 public:
  Vector() = default;
  /// @throws std::runtime_error on allocation failure.
  Vector(sunindextype length, const Context& ctx);
  ~Vector();
  Vector(Vector&& other) noexcept;
  Vector& operator=(Vector&& other) noexcept;
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  N_Vector get() const { return v_; }
  double* data() const { return N_VGetArrayPointer_Serial(v_); }
  sunindextype size() const { return v_ ? N_VGetLength_Serial(v_) : 0; }

 private:
  N_Vector v_{nullptr};
};

/// Owns a dense SUNMatrix (SUNDenseMatrix / SUNMatDestroy). Move-only.
class DenseMatrix {
 public:
  DenseMatrix() = default;
  /// @throws std::runtime_error on allocation failure.
  DenseMatrix(sunindextype rows, sunindextype cols, const Context& ctx);
  ~DenseMatrix();
  DenseMatrix(DenseMatrix&& other) noexcept;
  DenseMatrix& operator=(DenseMatrix&& other) noexcept;
  DenseMatrix(const DenseMatrix&) = delete;
  DenseMatrix& operator=(const DenseMatrix&) = delete;
  SUNMatrix get() const { return m_; }

 private:
  SUNMatrix m_{nullptr};
};

/// Owns a dense direct linear solver (SUNLinSol_Dense / SUNLinSolFree). Move-only.
class DenseLinearSolver {
 public:
  DenseLinearSolver() = default;
  /// @throws std::runtime_error on failure.
  DenseLinearSolver(const Vector& y, const DenseMatrix& a, const Context& ctx);
  ~DenseLinearSolver();
  DenseLinearSolver(DenseLinearSolver&& other) noexcept;
  DenseLinearSolver& operator=(DenseLinearSolver&& other) noexcept;
  DenseLinearSolver(const DenseLinearSolver&) = delete;
  DenseLinearSolver& operator=(const DenseLinearSolver&) = delete;
  SUNLinearSolver get() const { return ls_; }

 private:
  SUNLinearSolver ls_{nullptr};
};

/// Owns CVODE(S) memory (CVodeCreate / CVodeFree). Move-only.
class CvodeMemory {
 public:
  CvodeMemory() = default;
  /// @param lmm the multistep method, CV_BDF (the default: stiff plants) or CV_ADAMS.
  /// @throws std::runtime_error on failure.
  explicit CvodeMemory(const Context& ctx, int lmm = kBdf);
  static constexpr int kBdf = 2;  ///< CV_BDF (cvodes.h), without including it here
  ~CvodeMemory();
  CvodeMemory(CvodeMemory&& other) noexcept;
  CvodeMemory& operator=(CvodeMemory&& other) noexcept;
  CvodeMemory(const CvodeMemory&) = delete;
  CvodeMemory& operator=(const CvodeMemory&) = delete;
  void* get() const { return mem_; }

 private:
  void* mem_{nullptr};
};

/// Owns an array of serial N_Vectors shaped like one (N_VCloneVectorArray /
/// N_VDestroyVectorArray): the forward sensitivities. Move-only.
class VectorArray {
 public:
  VectorArray() = default;
  /// @throws std::runtime_error on allocation failure.
  VectorArray(int count, N_Vector like);
  ~VectorArray();
  VectorArray(VectorArray&& other) noexcept;
  VectorArray& operator=(VectorArray&& other) noexcept;
  VectorArray(const VectorArray&) = delete;
  VectorArray& operator=(const VectorArray&) = delete;
  N_Vector* get() const { return v_; }
  double* data(int i) const { return N_VGetArrayPointer_Serial(v_[i]); }

 private:
  N_Vector* v_{nullptr};
  int count_{0};
};

/// Owns a SUNNonlinearSolver (SUNNonlinSol_* / SUNNonlinSolFree). Move-only.
class NonlinearSolver {
 public:
  NonlinearSolver() = default;
  /// Takes ownership of `solver`. @throws std::runtime_error when it is null (creation failed).
  explicit NonlinearSolver(SUNNonlinearSolver solver);
  ~NonlinearSolver();
  NonlinearSolver(NonlinearSolver&& other) noexcept;
  NonlinearSolver& operator=(NonlinearSolver&& other) noexcept;
  NonlinearSolver(const NonlinearSolver&) = delete;
  NonlinearSolver& operator=(const NonlinearSolver&) = delete;
  SUNNonlinearSolver get() const { return s_; }

 private:
  SUNNonlinearSolver s_{nullptr};
};

}  // namespace sundials

/// The symbolic name of a CVODE return code ("CV_TOO_MUCH_WORK"), or "CV_UNKNOWN".
const char* CvodeFlagName(int flag);
/// What a CVODE return code means, in words, with the symbolic name first:
/// "CV_TOO_MUCH_WORK: the solver took mxstep internal steps without reaching the output time".
/// Every code of cvodes.h has its text here; this is the only place that maps them.
const char* CvodeMessage(int flag);

struct IntegratorOptions {
  /// Relative tolerance of CVODE's local error test (docs/plants.md "Tolerances" has the
  /// measured errors against a reference at rtol = atol = 1e-12; tests/plants/integrator_test.cc
  /// checks them).
  double rtol{1e-8};
  /// Absolute tolerance, in the units of the states (cm for the quadruple tank).
  double atol{1e-8};
  /// Most internal steps in one AdvanceTo call (CVodeSetMaxNumSteps).
  long max_steps{100000};
  /// Largest internal step (s); 0: no limit.
  double max_step{0};
  /// Most limit events (a state reaching or leaving a bound) in one AdvanceTo call; more is
  /// taken as chattering and fails the call.
  int max_limit_events{1000};

  /// What to do when the inputs (or the derivative offset) differ from those of the last call
  /// (docs/plants.md "Integration" has the measurements behind the default).
  enum class InputChange : std::uint8_t {
    /// CVodeReInit at every change: the history restarts at order 1, with a first step of the
    /// whole interval (first_step_to_stop). One or two steps per interval whatever the size of
    /// the change; the default.
    kReinit,
    /// Treat u as a parameter: keep the history and let the error test absorb the jump; re-init
    /// only when some input moves by more than `jump_threshold` times its range (or 1 if
    /// unbounded). Cheaper for tiny smooth changes at loose tolerances, but the kink in f at
    /// every change makes CVODE reject and shrink steps: with noisy loop outputs and tight
    /// tolerances it takes several times more steps than kReinit.
    kReinitOnJump,
  };
  InputChange input_change{InputChange::kReinit};
  /// kReinitOnJump: a change larger than this fraction of an input's range is a jump.
  double jump_threshold{0.01};
  /// After a re-init at an input change, try the whole interval to the next possible change
  /// (the stop time) as the first step, instead of CVODE's cautious estimate.
  bool first_step_to_stop{true};

  /// @returns true when the options are usable; else false with the reason in *error.
  bool IsValid(std::string* error) const;
};

/// Counters over the integrator's life (CVODE's own counters are summed across re-inits).
struct IntegratorStats {
  long steps{0};              ///< internal steps
  long rhs_evals{0};          ///< evaluations of f (CVODE's; not counting Jacobian or roots)
  long jac_evals{0};          ///< evaluations of the plant's exact Jacobian
  long jac_reuses{0};         ///< requests after a re-init served by the last evaluation
  long error_test_fails{0};
  long nonlinear_fails{0};    ///< Newton convergence failures
  long reinits{0};            ///< CVodeReInit calls (state jumps, input jumps, limit events)
  long limit_events{0};       ///< a state reached or left a bound
  long advances{0};           ///< AdvanceTo calls
};

/// The result of AdvanceTo. `ok` false means the integration failed; the state is then the
/// last one CVODE reached (time()) and the integrator must be Reset before further use.
struct AdvanceStatus {
  bool ok{true};
  int flag{0};                 ///< the CVODE return code of the failure (0 when ok)
  const char* message{"ok"};   ///< CvodeMessage(flag), or a message of the integrator
  double time{0};              ///< the time reached
};

/// The integrator's state between two AdvanceTo calls, as a plain value (for the recovery
/// journal). Restoring it into an integrator of the same plant and options and continuing gives
/// the trajectory of the saved one: CVODE restarts at the restored point with the step it would
/// have tried and the same cached Jacobian (a run that kept its history across the save point,
/// because its inputs did not change, differs by at most the integration tolerance).
struct IntegratorState {
  bool started{false};
  double time{0};
  std::vector<double> x;        ///< per state, inside the limits
  std::vector<int> held;        ///< per state: -1, 0, +1
  std::vector<double> offset;   ///< derivative offset per state
  double last_step{0};          ///< the last internal step taken (0: none yet)
  bool jacobian_valid{false};
  std::vector<double> jacobian;            ///< df/dx at (jacobian_x, jacobian_u), row-major
  std::vector<double> jacobian_x, jacobian_u;
  bool operator==(const IntegratorState&) const = default;
};

/// Integrates one plant. Not copyable; the plant must outlive the integrator.
class Integrator {
 public:
  /// Sets CVODE up for the plant (no integration yet: call Reset).
  /// @throws std::invalid_argument for invalid options; std::runtime_error if SUNDIALS setup
  ///   fails (the message names the CVODE call and its return code).
  Integrator(const Plant& plant, IntegratorOptions options);
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;
  Integrator(Integrator&&) = delete;
  Integrator& operator=(Integrator&&) = delete;

  /// Starts (or restarts) at time t in state x. A state beyond a physical limit is clamped to
  /// it. @throws std::invalid_argument if x has the wrong size or is not finite.
  void Reset(double t, const Eigen::VectorXd& x);

  /// Integrates to t_end >= time() with u held constant (inputs are used as given: the caller
  /// saturates them) plus the derivative offset set by set_offset. Never throws. Allocates
  /// nothing itself; a Jacobian evaluation of an AutoDiffPlant does (plants/autodiff_plant.h),
  /// and those happen once every many steps.
  ///
  /// `hold_until` (>= t_end; ignored when smaller) promises that u and the offset stay as they
  /// are until then: CVODE may step up to it and later calls interpolate, e.g. while the DCS
  /// loops execute every n-th scan. Breaking the promise costs a re-init, not accuracy. Without
  /// it, CVODE stops exactly at t_end whenever u changed, and steps freely (interpolating at
  /// t_end) while u stays the same from call to call.
  AdvanceStatus AdvanceTo(double t_end, const Eigen::VectorXd& u, double hold_until = 0) noexcept;

  /// The state between calls (see IntegratorState).
  IntegratorState Save() const;
  /// Continues from a saved state: the next AdvanceTo re-initializes CVODE there.
  /// @throws std::invalid_argument when the sizes do not fit the plant or a value is not finite.
  void Restore(const IntegratorState& state);

  /// A constant added to dx/dt (per state, in state units per second) from the next AdvanceTo
  /// on: used for ramp disturbances on a state. Default zero.
  void set_offset(const Eigen::VectorXd& d);

  double time() const { return t_; }
  /// The state at time(), inside every physical limit.
  const Eigen::VectorXd& state() const { return x_; }
  /// Per state: -1 held at its lower bound, +1 at its upper bound, 0 free.
  int held(int i) const { return held_[static_cast<std::size_t>(i)]; }
  const IntegratorStats& stats() const;
  const IntegratorOptions& options() const { return options_; }
  const Plant& plant() const { return plant_; }

 private:
  struct Callbacks;
  friend struct Callbacks;

  void Check(int flag, const char* call) const;  // throws std::runtime_error unless flag >= 0
  void ReInit(double t);                          // CVodeReInit from x_ at t; updates held_
  void UpdateHeld();                              // decides held_ from x_ (clamped) and f
  void ApplyRoots();                              // x_ and held_ at a root (y_ holds y there)
  bool Finish();                                  // x_ from y_ at t_; true if a limit was missed
  void Derivatives(const double* y, double* dy);  // f + offset with held rows zeroed
  bool InputsJumped(const Eigen::VectorXd& u) const;
  bool JacobianStillGood() const;  // xe_, u_ near the point of the cached Jacobian
  void Accumulate() const;

  const Plant& plant_;
  const IntegratorOptions options_;
  const int n_;

  sundials::Context ctx_;
  sundials::Vector y_;
  sundials::DenseMatrix jac_;
  sundials::DenseLinearSolver ls_;
  sundials::CvodeMemory mem_;

  std::vector<double> lower_, upper_;  // per state: the bound where a hold applies, else ±inf
  std::vector<int> held_, held_before_;
  std::vector<int> roots_;             // CVodeGetRootInfo scratch
  int num_roots_{0};

  double t_{0};           // time of x_ (the last output time)
  double t_solver_{0};    // CVODE's internal time (may run ahead of t_ while inputs are constant)
  bool started_{false};
  bool have_u_{false};
  double stop_{0};        // the stop time set at the last input change
  double last_h_{0};      // the last step before the last re-init (0: none yet)
  bool pending_root_{false};  // CVODE found a root at root_time_, not yet reached by t_
  double root_time_{0};
  bool restored_{false};      // Restore(): the next AdvanceTo re-initializes with last_h_

  // Evaluation buffers (sized once; no allocation while integrating).
  Eigen::VectorXd x_, u_, offset_, xe_, fe_;
  Eigen::MatrixXd dfdx_, dfdu_;
  Eigen::VectorXd x_jac_, u_jac_;  // where dfdx_ was evaluated
  bool jac_valid_{false};
  bool jac_fresh_{false};          // the next Jacobian request is the one after a re-init
  Eigen::VectorXd u_last_, offset_last_;  // inputs the current CVODE history was computed with
  const char* callback_error_{nullptr};

  mutable IntegratorStats stats_;
  mutable IntegratorStats base_;  // counters of CVODE runs before the last re-init
};

}  // namespace gradeflow::plants

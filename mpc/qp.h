#pragma once
/// @file
/// Dense convex QP solvers for the MPC's problem (thesis 4.3):
///
///   min_x ½ xᵀ H x + gᵀ x   subject to   A x ≤ b,   H symmetric positive definite,
///
/// with H factored once (it does not depend on the sample) and g, A, b given per solve.
///  - ActiveSetQp: a primal active-set method in the variables w = Lᵀ x (H = L Lᵀ, so the
///    Hessian is the identity there), with the working set's rows kept as a QR factorization
///    updated by Givens rotations when a row enters or leaves (O(n²) per iteration). It
///    starts from a given point and working set (the previous sample's, shifted: a warm start),
///    or from the unconstrained minimizer; when the start is infeasible, a feasibility phase
///    first minimizes the sum of the violated constraints (Fletcher, "Practical Methods of
///    Optimization", the feasible-point problem) by the same active-set steps. Every iterate
///    after the feasibility phase is feasible, so a solve stopped early (chapter 6) returns a
///    feasible point.
///  - InteriorPointQp: Mehrotra's predictor–corrector primal–dual interior-point method (Wright,
///    "Primal-Dual Interior-Point Methods"): each Newton step by the normal equations
///    H + Aᵀ S⁻¹ Λ A while they are accurate, else by the augmented system.
/// Both report a status, the iterations, the multipliers and the optimality residual (the
/// largest violation of the KKT conditions).

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gradeflow::mpc {

enum class QpStatus : std::uint8_t {
  kOptimal,         ///< the KKT conditions hold to the tolerance
  kInfeasible,      ///< no x satisfies A x ≤ b
  kIterationLimit,  ///< stopped at max_iterations (active set: x is feasible)
  kInvalid,         ///< sizes that do not agree, a non-finite entry
};
const char* QpStatusName(QpStatus s);

/// The active set solver's working set at its solution, factored (N = Q [R; 0], the rows in
/// its order): a start that carries it (ActiveSetQp::Start::factor) skips factoring it again.
/// Valid only for the solver and constraint matrix (SetConstraints) it came from.
struct WorkingSetFactor {
  Eigen::MatrixXd Q, R;
  std::vector<int> rows;
  const void* owner{nullptr};
  std::uint64_t generation{0};
};

struct QpResult {
  QpStatus status{QpStatus::kInvalid};
  Eigen::VectorXd x;
  Eigen::VectorXd lambda;   ///< one per row of A, ≥ 0 (0 for the inactive ones)
  std::vector<int> active;  ///< the rows in the final working set (active set) or with λ > 0
  int iterations{0};        ///< of both phases (active set) or Newton steps (interior point)
  int phase1_iterations{0}; ///< of the feasibility phase (active set)
  double residual{0};       ///< max of stationarity, primal, dual and complementarity violations
  std::string message;      ///< what went wrong, for kInfeasible and kInvalid
  /// Active set with SetConstraints: the final working set, factored (for the next start).
  std::shared_ptr<const WorkingSetFactor> factor;
};

struct QpOptions {
  int max_iterations{200};
  double tolerance{1e-10};  ///< on the KKT conditions, relative to the data's scale
};

/// The largest violation of the KKT conditions of (x, λ): ‖H x + g + Aᵀ λ‖∞, max(A x − b)₊,
/// max(−λ)₊, max |λᵢ (aᵢ x − bᵢ)|.
double KktResidual(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& A,
                   const Eigen::VectorXd& b, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda);

/// Solve keeps its work vectors and working-set factorization in the solver between calls, so
/// that a solve whose sizes do not change allocates nothing unless its working set changes (and
/// with the QpResult* overload, nothing at all then). So one solver object must not run two
/// solves at once; copies have work storage of their own.
class ActiveSetQp {
 public:
  ActiveSetQp();
  ~ActiveSetQp();
  ActiveSetQp(const ActiveSetQp& other);
  ActiveSetQp& operator=(const ActiveSetQp& other);
  ActiveSetQp(ActiveSetQp&& other) noexcept;
  ActiveSetQp& operator=(ActiveSetQp&& other) noexcept;

  /// Factors H. @returns false (and the solver cannot be used) when H is not symmetric positive
  /// definite.
  bool Setup(const Eigen::MatrixXd& H);
  /// A start: a point and the rows thought active there (those not active at x, or dependent
  /// on the others, are left out).
  struct Start {
    Eigen::VectorXd x;
    std::vector<int> active;
    /// The previous solve's QpResult::factor, when its working set is `active` (optional).
    std::shared_ptr<const WorkingSetFactor> factor;
  };
  QpResult Solve(const Eigen::VectorXd& g, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                 const Start* start = nullptr, const QpOptions& options = {}) const;
  /// Fixes A (the MPC's Ω does not change from sample to sample): its rows in the solver's
  /// variables w = Lᵀ x are computed once, and Solve(g, b, ...) uses them.
  /// @returns false when A does not fit H or is not finite.
  bool SetConstraints(const Eigen::MatrixXd& A);
  QpResult Solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const Start* start = nullptr,
                 const QpOptions& options = {}) const;
  /// The same, into *out, whose storage is reused: in the steady state of a controller (the same
  /// sizes, and `start` the previous result's x, active and factor) a solve allocates nothing
  /// while its working set stays the same.
  void Solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const Start* start, const QpOptions& options,
             QpResult* out) const;

 private:
  struct Workspace;
  struct WorkspaceDeleter {
    void operator()(Workspace* w) const;
  };
  void Run(const Eigen::VectorXd& g, const Eigen::MatrixXd& At, const Eigen::MatrixXd& Ab, const Eigen::VectorXd& anorm,
           bool fixed_a, const Eigen::VectorXd& b, const Start* start, const QpOptions& options, QpResult* out) const;

  Eigen::MatrixXd H_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd L_;   ///< H = L Lᵀ
  Eigen::MatrixXd Li_;  ///< L⁻¹ (lower triangular), for ḡ = L⁻¹ g and x = L⁻ᵀ w as products
  Eigen::MatrixXd A_;   ///< SetConstraints's A
  Eigen::MatrixXd At_;  ///< L⁻¹ Aᵀ: A's rows in w, as columns
  Eigen::MatrixXd Ab_;  ///< Ā = A L⁻ᵀ = At_ᵀ, column-major for the product Ā w
  Eigen::VectorXd anorm_;        ///< the norms of At_'s columns
  std::uint64_t generation_{0};  ///< of SetConstraints: a factor of another A is not used
  std::unique_ptr<Workspace, WorkspaceDeleter> work_;  ///< Solve's work storage (see the class)
};

class InteriorPointQp {
 public:
  bool Setup(const Eigen::MatrixXd& H);
  QpResult Solve(const Eigen::VectorXd& g, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                 const QpOptions& options = {}) const;

 private:
  Eigen::MatrixXd H_;
};

}  // namespace gradeflow::mpc

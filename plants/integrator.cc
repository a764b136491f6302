#include "plants/integrator.h"

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace gradeflow::plants {

// ---- RAII wrappers ---------------------------------------------------------------------------

namespace sundials {

Context::Context() {
  if (SUNContext_Create(nullptr, &ctx_) != 0 || ctx_ == nullptr) {
    throw std::runtime_error("SUNContext_Create failed");
  }
}
Context::~Context() {
  if (ctx_ != nullptr) SUNContext_Free(&ctx_);
}
Context::Context(Context&& other) noexcept : ctx_(other.ctx_) { other.ctx_ = nullptr; }
Context& Context::operator=(Context&& other) noexcept {
  if (this != &other) {
    if (ctx_ != nullptr) SUNContext_Free(&ctx_);
    ctx_ = other.ctx_;
    other.ctx_ = nullptr;
  }
  return *this;
}

Vector::Vector(sunindextype length, const Context& ctx) : v_(N_VNew_Serial(length, ctx.get())) {
  if (v_ == nullptr) throw std::runtime_error("N_VNew_Serial failed");
}
Vector::~Vector() {
  if (v_ != nullptr) N_VDestroy(v_);
}
Vector::Vector(Vector&& other) noexcept : v_(other.v_) { other.v_ = nullptr; }
Vector& Vector::operator=(Vector&& other) noexcept {
  if (this != &other) {
    if (v_ != nullptr) N_VDestroy(v_);
    v_ = other.v_;
    other.v_ = nullptr;
  }
  return *this;
}

DenseMatrix::DenseMatrix(sunindextype rows, sunindextype cols, const Context& ctx)
    : m_(SUNDenseMatrix(rows, cols, ctx.get())) {
  if (m_ == nullptr) throw std::runtime_error("SUNDenseMatrix failed");
}
DenseMatrix::~DenseMatrix() {
  if (m_ != nullptr) SUNMatDestroy(m_);
}
DenseMatrix::DenseMatrix(DenseMatrix&& other) noexcept : m_(other.m_) { other.m_ = nullptr; }
DenseMatrix& DenseMatrix::operator=(DenseMatrix&& other) noexcept {
  if (this != &other) {
    if (m_ != nullptr) SUNMatDestroy(m_);
    m_ = other.m_;
    other.m_ = nullptr;
  }
  return *this;
}

DenseLinearSolver::DenseLinearSolver(const Vector& y, const DenseMatrix& a, const Context& ctx)
    : ls_(SUNLinSol_Dense(y.get(), a.get(), ctx.get())) {
  if (ls_ == nullptr) throw std::runtime_error("SUNLinSol_Dense failed");
}
DenseLinearSolver::~DenseLinearSolver() {
  if (ls_ != nullptr) SUNLinSolFree(ls_);
}
DenseLinearSolver::DenseLinearSolver(DenseLinearSolver&& other) noexcept : ls_(other.ls_) {
  other.ls_ = nullptr;
}
DenseLinearSolver& DenseLinearSolver::operator=(DenseLinearSolver&& other) noexcept {
  if (this != &other) {
    if (ls_ != nullptr) SUNLinSolFree(ls_);
    ls_ = other.ls_;
    other.ls_ = nullptr;
  }
  return *this;
}

static_assert(CvodeMemory::kBdf == CV_BDF);

CvodeMemory::CvodeMemory(const Context& ctx, int lmm) : mem_(CVodeCreate(lmm, ctx.get())) {
  if (mem_ == nullptr) throw std::runtime_error("CVodeCreate failed");
}
CvodeMemory::~CvodeMemory() {
  if (mem_ != nullptr) CVodeFree(&mem_);
}
CvodeMemory::CvodeMemory(CvodeMemory&& other) noexcept : mem_(other.mem_) { other.mem_ = nullptr; }
CvodeMemory& CvodeMemory::operator=(CvodeMemory&& other) noexcept {
  if (this != &other) {
    if (mem_ != nullptr) CVodeFree(&mem_);
    mem_ = other.mem_;
    other.mem_ = nullptr;
  }
  return *this;
}

VectorArray::VectorArray(int count, N_Vector like) : count_(count) {
  if (count > 0) {
    v_ = N_VCloneVectorArray(count, like);
    if (v_ == nullptr) throw std::runtime_error("N_VCloneVectorArray failed");
  }
}
VectorArray::~VectorArray() {
  if (v_ != nullptr) N_VDestroyVectorArray(v_, count_);
}
VectorArray::VectorArray(VectorArray&& other) noexcept : v_(other.v_), count_(other.count_) {
  other.v_ = nullptr;
  other.count_ = 0;
}
VectorArray& VectorArray::operator=(VectorArray&& other) noexcept {
  if (this != &other) {
    if (v_ != nullptr) N_VDestroyVectorArray(v_, count_);
    v_ = other.v_;
    count_ = other.count_;
    other.v_ = nullptr;
    other.count_ = 0;
  }
  return *this;
}

NonlinearSolver::NonlinearSolver(SUNNonlinearSolver solver) : s_(solver) {
  if (s_ == nullptr) throw std::runtime_error("SUNNonlinSol creation failed");
}
NonlinearSolver::~NonlinearSolver() {
  if (s_ != nullptr) SUNNonlinSolFree(s_);
}
NonlinearSolver::NonlinearSolver(NonlinearSolver&& other) noexcept : s_(other.s_) { other.s_ = nullptr; }
NonlinearSolver& NonlinearSolver::operator=(NonlinearSolver&& other) noexcept {
  if (this != &other) {
    if (s_ != nullptr) SUNNonlinSolFree(s_);
    s_ = other.s_;
    other.s_ = nullptr;
  }
  return *this;
}

}  // namespace sundials

// ---- Return codes: the one place they are mapped to text -------------------------------------

namespace {

struct FlagText {
  int flag;
  const char* name;
  const char* message;
};

// Every return code of cvodes.h (CVODE and CVODES).
constexpr FlagText kCvodeFlags[] = {
    {CV_SUCCESS, "CV_SUCCESS", "CV_SUCCESS: the output time was reached"},
    {CV_TSTOP_RETURN, "CV_TSTOP_RETURN", "CV_TSTOP_RETURN: the stop time was reached"},
    {CV_ROOT_RETURN, "CV_ROOT_RETURN", "CV_ROOT_RETURN: a root function crossed zero (a state reached or left a limit)"},
    {CV_WARNING, "CV_WARNING", "CV_WARNING: CVODE succeeded with a warning"},
    {CV_TOO_MUCH_WORK, "CV_TOO_MUCH_WORK", "CV_TOO_MUCH_WORK: the solver took the maximum number of internal steps (IntegratorOptions::max_steps) without reaching the output time"},
    {CV_TOO_MUCH_ACC, "CV_TOO_MUCH_ACC", "CV_TOO_MUCH_ACC: the solver could not satisfy the accuracy demanded (tolerances too small for double precision)"},
    {CV_ERR_FAILURE, "CV_ERR_FAILURE", "CV_ERR_FAILURE: the local error test failed repeatedly or with the minimum step size"},
    {CV_CONV_FAILURE, "CV_CONV_FAILURE", "CV_CONV_FAILURE: the Newton iteration failed to converge repeatedly or with the minimum step size"},
    {CV_LINIT_FAIL, "CV_LINIT_FAIL", "CV_LINIT_FAIL: the linear solver's initialization failed"},
    {CV_LSETUP_FAIL, "CV_LSETUP_FAIL", "CV_LSETUP_FAIL: the linear solver's setup failed (the Jacobian evaluation or the LU factorization failed unrecoverably)"},
    {CV_LSOLVE_FAIL, "CV_LSOLVE_FAIL", "CV_LSOLVE_FAIL: the linear solver's solve failed unrecoverably"},
    {CV_RHSFUNC_FAIL, "CV_RHSFUNC_FAIL", "CV_RHSFUNC_FAIL: the plant's derivative function failed unrecoverably"},
    {CV_FIRST_RHSFUNC_ERR, "CV_FIRST_RHSFUNC_ERR", "CV_FIRST_RHSFUNC_ERR: the plant's derivative function failed at the first call"},
    {CV_REPTD_RHSFUNC_ERR, "CV_REPTD_RHSFUNC_ERR", "CV_REPTD_RHSFUNC_ERR: the plant's derivative function had repeated recoverable errors"},
    {CV_UNREC_RHSFUNC_ERR, "CV_UNREC_RHSFUNC_ERR", "CV_UNREC_RHSFUNC_ERR: the plant's derivative function had a recoverable error that could not be recovered from"},
    {CV_RTFUNC_FAIL, "CV_RTFUNC_FAIL", "CV_RTFUNC_FAIL: the limit (root) function failed"},
    {CV_NLS_INIT_FAIL, "CV_NLS_INIT_FAIL", "CV_NLS_INIT_FAIL: the nonlinear solver's initialization failed"},
    {CV_NLS_SETUP_FAIL, "CV_NLS_SETUP_FAIL", "CV_NLS_SETUP_FAIL: the nonlinear solver's setup failed"},
    {CV_CONSTR_FAIL, "CV_CONSTR_FAIL", "CV_CONSTR_FAIL: the inequality constraints could not be met"},
    {CV_NLS_FAIL, "CV_NLS_FAIL", "CV_NLS_FAIL: the nonlinear solver failed unrecoverably"},
    {CV_MEM_FAIL, "CV_MEM_FAIL", "CV_MEM_FAIL: a memory allocation failed"},
    {CV_MEM_NULL, "CV_MEM_NULL", "CV_MEM_NULL: the CVODE memory is null"},
    {CV_ILL_INPUT, "CV_ILL_INPUT", "CV_ILL_INPUT: an input to CVODE was illegal (e.g. a time behind the current time, non-positive tolerances)"},
    {CV_NO_MALLOC, "CV_NO_MALLOC", "CV_NO_MALLOC: CVODE was not initialized (CVodeInit)"},
    {CV_BAD_K, "CV_BAD_K", "CV_BAD_K: the derivative order asked of CVodeGetDky is out of range"},
    {CV_BAD_T, "CV_BAD_T", "CV_BAD_T: the time asked of CVodeGetDky is outside the last step"},
    {CV_BAD_DKY, "CV_BAD_DKY", "CV_BAD_DKY: the output vector of CVodeGetDky is null"},
    {CV_TOO_CLOSE, "CV_TOO_CLOSE", "CV_TOO_CLOSE: the output time is too close to the start time"},
    {CV_VECTOROP_ERR, "CV_VECTOROP_ERR", "CV_VECTOROP_ERR: a vector operation failed"},
    {CV_NO_QUAD, "CV_NO_QUAD", "CV_NO_QUAD: quadratures were not initialized"},
    {CV_QRHSFUNC_FAIL, "CV_QRHSFUNC_FAIL", "CV_QRHSFUNC_FAIL: the quadrature function failed unrecoverably"},
    {CV_FIRST_QRHSFUNC_ERR, "CV_FIRST_QRHSFUNC_ERR", "CV_FIRST_QRHSFUNC_ERR: the quadrature function failed at the first call"},
    {CV_REPTD_QRHSFUNC_ERR, "CV_REPTD_QRHSFUNC_ERR", "CV_REPTD_QRHSFUNC_ERR: the quadrature function had repeated recoverable errors"},
    {CV_UNREC_QRHSFUNC_ERR, "CV_UNREC_QRHSFUNC_ERR", "CV_UNREC_QRHSFUNC_ERR: the quadrature function had an unrecoverable error"},
    {CV_NO_SENS, "CV_NO_SENS", "CV_NO_SENS: sensitivities were not initialized"},
    {CV_SRHSFUNC_FAIL, "CV_SRHSFUNC_FAIL", "CV_SRHSFUNC_FAIL: the sensitivity function failed unrecoverably"},
    {CV_FIRST_SRHSFUNC_ERR, "CV_FIRST_SRHSFUNC_ERR", "CV_FIRST_SRHSFUNC_ERR: the sensitivity function failed at the first call"},
    {CV_REPTD_SRHSFUNC_ERR, "CV_REPTD_SRHSFUNC_ERR", "CV_REPTD_SRHSFUNC_ERR: the sensitivity function had repeated recoverable errors"},
    {CV_UNREC_SRHSFUNC_ERR, "CV_UNREC_SRHSFUNC_ERR", "CV_UNREC_SRHSFUNC_ERR: the sensitivity function had an unrecoverable error"},
    {CV_BAD_IS, "CV_BAD_IS", "CV_BAD_IS: the sensitivity index is out of range"},
    {CV_NO_QUADSENS, "CV_NO_QUADSENS", "CV_NO_QUADSENS: quadrature sensitivities were not initialized"},
    {CV_QSRHSFUNC_FAIL, "CV_QSRHSFUNC_FAIL", "CV_QSRHSFUNC_FAIL: the quadrature sensitivity function failed unrecoverably"},
    {CV_FIRST_QSRHSFUNC_ERR, "CV_FIRST_QSRHSFUNC_ERR", "CV_FIRST_QSRHSFUNC_ERR: the quadrature sensitivity function failed at the first call"},
    {CV_REPTD_QSRHSFUNC_ERR, "CV_REPTD_QSRHSFUNC_ERR", "CV_REPTD_QSRHSFUNC_ERR: the quadrature sensitivity function had repeated recoverable errors"},
    {CV_UNREC_QSRHSFUNC_ERR, "CV_UNREC_QSRHSFUNC_ERR", "CV_UNREC_QSRHSFUNC_ERR: the quadrature sensitivity function had an unrecoverable error"},
    {CV_CONTEXT_ERR, "CV_CONTEXT_ERR", "CV_CONTEXT_ERR: the SUNContext is missing or wrong"},
    {CV_PROJ_MEM_NULL, "CV_PROJ_MEM_NULL", "CV_PROJ_MEM_NULL: projection was not enabled"},
    {CV_PROJFUNC_FAIL, "CV_PROJFUNC_FAIL", "CV_PROJFUNC_FAIL: the projection function failed unrecoverably"},
    {CV_REPTD_PROJFUNC_ERR, "CV_REPTD_PROJFUNC_ERR", "CV_REPTD_PROJFUNC_ERR: the projection function had repeated recoverable errors"},
    {CV_UNRECOGNIZED_ERR, "CV_UNRECOGNIZED_ERR", "CV_UNRECOGNIZED_ERR: an unknown error occurred in CVODE"},
    {CV_NO_ADJ, "CV_NO_ADJ", "CV_NO_ADJ: the adjoint module was not initialized"},
    {CV_NO_FWD, "CV_NO_FWD", "CV_NO_FWD: no forward integration was done before the backward one"},
    {CV_NO_BCK, "CV_NO_BCK", "CV_NO_BCK: no backward problem was created"},
    {CV_BAD_TB0, "CV_BAD_TB0", "CV_BAD_TB0: the final time of the backward problem is outside the forward interval"},
    {CV_REIFWD_FAIL, "CV_REIFWD_FAIL", "CV_REIFWD_FAIL: re-initializing the forward problem failed"},
    {CV_FWD_FAIL, "CV_FWD_FAIL", "CV_FWD_FAIL: the forward integration failed during the backward one"},
    {CV_GETY_BADT, "CV_GETY_BADT", "CV_GETY_BADT: the time asked of CVodeGetAdjY is outside the stored interval"},
};

// The linear solver interface's codes (cvodes_ls.h); they overlap numerically with the above.
constexpr FlagText kCvlsFlags[] = {
    {CVLS_SUCCESS, "CVLS_SUCCESS", "CVLS_SUCCESS: success"},
    {CVLS_MEM_NULL, "CVLS_MEM_NULL", "CVLS_MEM_NULL: the CVODE memory is null"},
    {CVLS_LMEM_NULL, "CVLS_LMEM_NULL", "CVLS_LMEM_NULL: the linear solver interface is not attached"},
    {CVLS_ILL_INPUT, "CVLS_ILL_INPUT", "CVLS_ILL_INPUT: the linear solver or matrix is not compatible"},
    {CVLS_MEM_FAIL, "CVLS_MEM_FAIL", "CVLS_MEM_FAIL: a memory allocation failed"},
    {CVLS_PMEM_NULL, "CVLS_PMEM_NULL", "CVLS_PMEM_NULL: the preconditioner memory is null"},
    {CVLS_JACFUNC_UNRECVR, "CVLS_JACFUNC_UNRECVR", "CVLS_JACFUNC_UNRECVR: the Jacobian function failed unrecoverably"},
    {CVLS_JACFUNC_RECVR, "CVLS_JACFUNC_RECVR", "CVLS_JACFUNC_RECVR: the Jacobian function failed recoverably"},
    {CVLS_SUNMAT_FAIL, "CVLS_SUNMAT_FAIL", "CVLS_SUNMAT_FAIL: a matrix operation failed"},
    {CVLS_SUNLS_FAIL, "CVLS_SUNLS_FAIL", "CVLS_SUNLS_FAIL: a linear solver operation failed"},
};

const FlagText* Lookup(const FlagText* begin, const FlagText* end, int flag) {
  for (const FlagText* f = begin; f != end; ++f)
    if (f->flag == flag) return f;
  return nullptr;
}

const char* LsMessage(int flag) {
  const FlagText* f = Lookup(std::begin(kCvlsFlags), std::end(kCvlsFlags), flag);
  return f != nullptr ? f->message : "CVLS_UNKNOWN: unknown linear solver return code";
}

// Messages of the integrator itself (not CVODE return codes).
constexpr const char* kNotReset = "integrator: Reset was not called (or a failure needs a Reset)";
constexpr const char* kBadInputs = "integrator: u has the wrong size or is not finite";
constexpr const char* kBehind = "integrator: the end time is before the current time";
constexpr const char* kChatter = "integrator: too many limit events in one interval (IntegratorOptions::max_limit_events): a state chatters at a bound";

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

const char* CvodeFlagName(int flag) {
  const FlagText* f = Lookup(std::begin(kCvodeFlags), std::end(kCvodeFlags), flag);
  return f != nullptr ? f->name : "CV_UNKNOWN";
}

const char* CvodeMessage(int flag) {
  const FlagText* f = Lookup(std::begin(kCvodeFlags), std::end(kCvodeFlags), flag);
  return f != nullptr ? f->message : "CV_UNKNOWN: unknown CVODE return code";
}

// ---- Options --------------------------------------------------------------------------------

bool IntegratorOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(rtol > 0) || !std::isfinite(rtol)) return fail("rtol must be positive and finite");
  if (rtol < 1e-15) return fail("rtol below 1e-15 cannot be met in double precision");
  if (!(atol > 0) || !std::isfinite(atol)) return fail("atol must be positive and finite");
  if (max_steps <= 0) return fail("max_steps must be positive");
  if (!(max_step >= 0) || !std::isfinite(max_step)) return fail("max_step must be >= 0 (0: no limit)");
  if (max_limit_events <= 0) return fail("max_limit_events must be positive");
  if (!(jump_threshold >= 0) || !std::isfinite(jump_threshold))
    return fail("jump_threshold must be >= 0");
  return true;
}

// ---- Integrator ------------------------------------------------------------------------------

// C callbacks: they forward to the integrator and never let an exception escape into C.
struct Integrator::Callbacks {
  static int Rhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Integrator*>(data);
    try {
      self->Derivatives(N_VGetArrayPointer_Serial(y), N_VGetArrayPointer_Serial(ydot));
    } catch (const std::exception&) {
      self->callback_error_ = "integrator: the plant's CalcDerivatives threw";
      return -1;
    }
    const double* d = N_VGetArrayPointer_Serial(ydot);
    for (int i = 0; i < self->n_; ++i)
      if (!std::isfinite(d[i])) return 1;  // recoverable: CVODE retries with a smaller step
    return 0;
  }

  static int Jac(sunrealtype /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* data,
                 N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Integrator*>(data);
    const double* yd = N_VGetArrayPointer_Serial(y);
    const int n = self->n_;
    for (int i = 0; i < n; ++i) self->xe_(i) = yd[i];
    // CVODE evaluates the Jacobian at the first step after every re-init. When the state and
    // inputs are where the last evaluation was made (relative to the tolerances' scale), that
    // Jacobian is reused, as CVODE itself reuses one for many steps. Any later request (CVODE
    // judged the Jacobian bad, or it is old) gets a new evaluation.
    const bool reuse = self->jac_fresh_ && self->jac_valid_ && self->JacobianStillGood();
    self->jac_fresh_ = false;
    if (!reuse) {
      try {
        self->plant_.CalcJacobians(self->xe_, self->u_, &self->dfdx_, &self->dfdu_);
      } catch (const std::exception&) {
        self->callback_error_ = "integrator: the plant's CalcJacobians threw";
        return -1;
      }
      self->x_jac_ = self->xe_;
      self->u_jac_ = self->u_;
      self->jac_valid_ = true;
      ++self->stats_.jac_evals;
    } else {
      ++self->stats_.jac_reuses;
    }
    double* a = SUNDenseMatrix_Data(jac);  // column-major
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        a[j * n + i] = self->held_[static_cast<std::size_t>(i)] != 0 ? 0.0 : self->dfdx_(i, j);
    return 0;
  }

  // Two root functions per limited state (see the file comment of integrator.h); every one
  // fires when it crosses from positive to negative.
  static int Roots(sunrealtype /*t*/, N_Vector y, sunrealtype* g, void* data) {
    auto* self = static_cast<Integrator*>(data);
    const double* yd = N_VGetArrayPointer_Serial(y);
    bool any_held = false;
    for (int v : self->held_) any_held |= v != 0;
    if (any_held) {
      try {
        self->Derivatives(yd, nullptr);  // leaves the unmasked f in fe_
      } catch (const std::exception&) {
        self->callback_error_ = "integrator: the plant's CalcDerivatives threw";
        return -1;
      }
    }
    int k = 0;
    for (int i = 0; i < self->n_; ++i) {
      const auto si = static_cast<std::size_t>(i);
      const double lo = self->lower_[si], hi = self->upper_[si];
      if (lo == -kInf && hi == kInf) continue;
      const int h = self->held_[si];
      // Lower slot: a free state reaches its lower bound, or a state held there is pushed up.
      g[k++] = h == 0 ? (lo == -kInf ? 1.0 : yd[i] - lo) : (h < 0 ? -self->fe_(i) : 1.0);
      // Upper slot: a free state reaches its upper bound, or a state held there drains.
      g[k++] = h == 0 ? (hi == kInf ? 1.0 : hi - yd[i]) : (h > 0 ? self->fe_(i) : 1.0);
    }
    return 0;
  }

  static void Error(int /*code*/, const char* /*module*/, const char* /*function*/, char* /*msg*/,
                    void* /*data*/) {
    // Silences CVODE's printing to stderr: every failure is reported through AdvanceStatus.
  }
};

Integrator::Integrator(const Plant& plant, IntegratorOptions options)
    : plant_(plant), options_(options), n_(plant.num_states()) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("integrator options: " + why);
  if (n_ <= 0) throw std::invalid_argument("integrator: the plant has no states");

  const auto n = static_cast<std::size_t>(n_);
  lower_.assign(n, -kInf);
  upper_.assign(n, kInf);
  held_.assign(n, 0);
  held_before_.assign(n, 0);
  const auto& limits = plant_.state_limits();
  for (std::size_t i = 0; i < n; ++i) {
    if (limits[i].lower.behavior != LimitBehavior::kNone) lower_[i] = limits[i].lower.value;
    if (limits[i].upper.behavior != LimitBehavior::kNone) upper_[i] = limits[i].upper.value;
    if (lower_[i] != -kInf || upper_[i] != kInf) num_roots_ += 2;
  }
  roots_.assign(static_cast<std::size_t>(std::max(num_roots_, 1)), 0);

  x_ = Eigen::VectorXd::Zero(n_);
  xe_ = Eigen::VectorXd::Zero(n_);
  fe_ = Eigen::VectorXd::Zero(n_);
  offset_ = Eigen::VectorXd::Zero(n_);
  offset_last_ = offset_;
  u_ = Eigen::VectorXd::Zero(plant_.num_inputs());
  u_last_ = u_;
  dfdx_ = Eigen::MatrixXd::Zero(n_, n_);
  x_jac_ = x_;
  u_jac_ = u_;
  dfdu_ = Eigen::MatrixXd::Zero(n_, plant_.num_inputs());

  y_ = sundials::Vector(n_, ctx_);
  jac_ = sundials::DenseMatrix(n_, n_, ctx_);
  ls_ = sundials::DenseLinearSolver(y_, jac_, ctx_);
  mem_ = sundials::CvodeMemory(ctx_);
  void* m = mem_.get();
  for (int i = 0; i < n_; ++i) y_.data()[i] = 0;
  Check(CVodeSetErrHandlerFn(m, &Callbacks::Error, this), "CVodeSetErrHandlerFn");
  Check(CVodeInit(m, &Callbacks::Rhs, 0.0, y_.get()), "CVodeInit");
  Check(CVodeSetUserData(m, this), "CVodeSetUserData");
  Check(CVodeSStolerances(m, options_.rtol, options_.atol), "CVodeSStolerances");
  Check(CVodeSetMaxNumSteps(m, options_.max_steps), "CVodeSetMaxNumSteps");
  if (options_.max_step > 0) Check(CVodeSetMaxStep(m, options_.max_step), "CVodeSetMaxStep");
  int ls = CVodeSetLinearSolver(m, ls_.get(), jac_.get());
  if (ls != CVLS_SUCCESS)
    throw std::runtime_error(std::string("integrator setup: CVodeSetLinearSolver: ") + LsMessage(ls));
  ls = CVodeSetJacFn(m, &Callbacks::Jac);
  if (ls != CVLS_SUCCESS)
    throw std::runtime_error(std::string("integrator setup: CVodeSetJacFn: ") + LsMessage(ls));
  if (num_roots_ > 0) {
    Check(CVodeRootInit(m, num_roots_, &Callbacks::Roots), "CVodeRootInit");
    std::vector<int> dir(static_cast<std::size_t>(num_roots_), -1);
    Check(CVodeSetRootDirection(m, dir.data()), "CVodeSetRootDirection");
    Check(CVodeSetNoInactiveRootWarn(m), "CVodeSetNoInactiveRootWarn");
  }
}

Integrator::~Integrator() = default;

void Integrator::Check(int flag, const char* call) const {
  if (flag < 0)
    throw std::runtime_error(std::string("integrator setup: ") + call + ": " + CvodeMessage(flag));
}

void Integrator::Reset(double t, const Eigen::VectorXd& x) {
  if (x.size() != n_)
    throw std::invalid_argument("integrator Reset: x has " + std::to_string(x.size()) +
                                " entries, expected " + std::to_string(n_));
  if (!x.allFinite() || !std::isfinite(t))
    throw std::invalid_argument("integrator Reset: x or t is not finite");
  x_ = x;
  for (int i = 0; i < n_; ++i) {
    const auto si = static_cast<std::size_t>(i);
    x_(i) = std::clamp(x_(i), lower_[si], upper_[si]);
    held_[si] = 0;  // decided at the first AdvanceTo, when u is known
  }
  t_ = t;
  t_solver_ = t;
  started_ = true;
  have_u_ = false;
  last_h_ = 0;  // a new start: CVODE estimates the first step
  restored_ = false;
}

IntegratorState Integrator::Save() const {
  IntegratorState s;
  s.started = started_;
  s.time = t_;
  s.x.assign(x_.data(), x_.data() + n_);
  s.held = held_;
  s.offset.assign(offset_.data(), offset_.data() + n_);
  // The step a re-init here would start from (ReInit's rule).
  s.last_step = last_h_;
  long nst = 0;
  sunrealtype h = 0;
  if (!restored_ && CVodeGetNumSteps(mem_.get(), &nst) == CV_SUCCESS && nst > 0 &&
      CVodeGetLastStep(mem_.get(), &h) == CV_SUCCESS)
    s.last_step = std::abs(h);
  s.jacobian_valid = jac_valid_;
  if (jac_valid_) {
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) s.jacobian.push_back(dfdx_(i, j));
    s.jacobian_x.assign(x_jac_.data(), x_jac_.data() + x_jac_.size());
    s.jacobian_u.assign(u_jac_.data(), u_jac_.data() + u_jac_.size());
  }
  return s;
}

void Integrator::Restore(const IntegratorState& s) {
  const auto n = static_cast<std::size_t>(n_);
  const auto m = static_cast<std::size_t>(plant_.num_inputs());
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("integrator state: " + what);
  };
  if (s.x.size() != n || s.held.size() != n || s.offset.size() != n)
    fail("x, held and offset need " + std::to_string(n) + " entries each");
  if (s.jacobian_valid && (s.jacobian.size() != n * n || s.jacobian_x.size() != n ||
                           s.jacobian_u.size() != m))
    fail("the cached Jacobian has the wrong size");
  if (!std::isfinite(s.time) || !std::isfinite(s.last_step) || s.last_step < 0)
    fail("time or last step is not finite");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.offset[i])) fail("x or offset is not finite");
    if (s.held[i] < -1 || s.held[i] > 1) fail("held must be -1, 0 or 1");
  }
  for (std::size_t i = 0; i < n; ++i) {
    x_(static_cast<Eigen::Index>(i)) = std::clamp(s.x[i], lower_[i], upper_[i]);
    offset_(static_cast<Eigen::Index>(i)) = s.offset[i];
  }
  held_ = s.held;
  t_ = s.time;
  t_solver_ = s.time;
  started_ = s.started;
  have_u_ = false;
  last_h_ = s.last_step;
  pending_root_ = false;
  jac_valid_ = s.jacobian_valid;
  if (jac_valid_) {
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) dfdx_(i, j) = s.jacobian[static_cast<std::size_t>(i * n_ + j)];
    for (int i = 0; i < n_; ++i) x_jac_(i) = s.jacobian_x[static_cast<std::size_t>(i)];
    for (std::size_t j = 0; j < m; ++j) u_jac_(static_cast<Eigen::Index>(j)) = s.jacobian_u[j];
  }
  restored_ = true;
}

void Integrator::set_offset(const Eigen::VectorXd& d) {
  if (d.size() != n_) throw std::invalid_argument("integrator set_offset: wrong size");
  offset_ = d;
}

void Integrator::Derivatives(const double* y, double* dy) {
  for (int i = 0; i < n_; ++i) xe_(i) = y[i];
  plant_.CalcDerivatives(xe_, u_, &fe_);
  fe_ += offset_;
  if (dy == nullptr) return;
  for (int i = 0; i < n_; ++i) dy[i] = held_[static_cast<std::size_t>(i)] != 0 ? 0.0 : fe_(i);
}

void Integrator::UpdateHeld() {
  // States at a bound: held while f points outwards. x_ is inside the bounds already.
  Derivatives(x_.data(), nullptr);
  for (int i = 0; i < n_; ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (x_(i) >= upper_[si] && fe_(i) >= 0) {
      held_[si] = 1;
    } else if (x_(i) <= lower_[si] && fe_(i) <= 0) {
      held_[si] = -1;
    } else {
      held_[si] = 0;
    }
  }
}

bool Integrator::JacobianStillGood() const {
  // Within 1 % of the scale of each quantity: |x| + 1000·atol for states, the range for inputs.
  for (int i = 0; i < n_; ++i)
    if (std::abs(xe_(i) - x_jac_(i)) > 1e-2 * (std::abs(x_jac_(i)) + 1e3 * options_.atol)) return false;
  const auto& in = plant_.inputs();
  for (Eigen::Index j = 0; j < u_.size(); ++j) {
    const auto& q = in[static_cast<std::size_t>(j)];
    const double range = std::isfinite(q.max - q.min) ? q.max - q.min : 1.0 + std::abs(u_jac_(j));
    if (std::abs(u_(j) - u_jac_(j)) > 1e-2 * range) return false;
  }
  return true;
}

bool Integrator::InputsJumped(const Eigen::VectorXd& u) const {
  const auto& in = plant_.inputs();
  for (Eigen::Index j = 0; j < u.size(); ++j) {
    const auto& q = in[static_cast<std::size_t>(j)];
    const double range = std::isfinite(q.max - q.min) ? q.max - q.min : 1.0;
    if (std::abs(u(j) - u_last_(j)) > options_.jump_threshold * range) return true;
  }
  return offset_ != offset_last_;
}

void Integrator::Accumulate() const {
  void* m = mem_.get();
  long v = 0;
  if (CVodeGetNumSteps(m, &v) == CV_SUCCESS) base_.steps += v;
  if (CVodeGetNumRhsEvals(m, &v) == CV_SUCCESS) base_.rhs_evals += v;
  if (CVodeGetNumErrTestFails(m, &v) == CV_SUCCESS) base_.error_test_fails += v;
  if (CVodeGetNumNonlinSolvConvFails(m, &v) == CV_SUCCESS) base_.nonlinear_fails += v;
}

const IntegratorStats& Integrator::stats() const {
  void* m = mem_.get();
  long steps = 0, rhs = 0, etf = 0, ncf = 0;
  CVodeGetNumSteps(m, &steps);
  CVodeGetNumRhsEvals(m, &rhs);
  CVodeGetNumErrTestFails(m, &etf);
  CVodeGetNumNonlinSolvConvFails(m, &ncf);
  stats_.steps = base_.steps + steps;
  stats_.rhs_evals = base_.rhs_evals + rhs;
  stats_.error_test_fails = base_.error_test_fails + etf;
  stats_.nonlinear_fails = base_.nonlinear_fails + ncf;
  return stats_;
}

void Integrator::ReInit(double t) {
  long nst = 0;
  sunrealtype h = 0;
  if (!restored_ && CVodeGetNumSteps(mem_.get(), &nst) == CV_SUCCESS && nst > 0 &&
      CVodeGetLastStep(mem_.get(), &h) == CV_SUCCESS)
    last_h_ = std::abs(h);
  restored_ = false;
  Accumulate();
  jac_fresh_ = true;  // CVODE asks for a Jacobian at the first step: it may be the cached one
  double* y = y_.data();
  for (int i = 0; i < n_; ++i) y[i] = x_(i);
  // Cannot fail here: the memory exists, was initialized, and t and y are finite.
  CVodeReInit(mem_.get(), t, y_.get());
  t_solver_ = t;
  pending_root_ = false;
  ++stats_.reinits;
}

void Integrator::ApplyRoots() {
  // The state at the root, inside the bounds; then the states whose root fired change mode.
  const double* y = y_.data();
  for (int i = 0; i < n_; ++i) {
    const auto si = static_cast<std::size_t>(i);
    x_(i) = std::clamp(y[i], lower_[si], upper_[si]);
  }
  int k = 0;
  for (int i = 0; i < n_; ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (lower_[si] == -kInf && upper_[si] == kInf) continue;
    const bool lo_root = roots_[static_cast<std::size_t>(k)] != 0;
    const bool hi_root = roots_[static_cast<std::size_t>(k + 1)] != 0;
    k += 2;
    if (held_[si] == 0 && lo_root) {
      x_(i) = lower_[si];
      held_[si] = -1;
    } else if (held_[si] == 0 && hi_root) {
      x_(i) = upper_[si];
      held_[si] = 1;
    } else if ((held_[si] < 0 && lo_root) || (held_[si] > 0 && hi_root)) {
      held_[si] = 0;  // released: f points back inside
    }
  }
}

bool Integrator::Finish() {
  // y_ holds y(t_). Root functions detect sign changes; one that starts at exactly zero (a tank
  // held at the top whose inflow equals its outflow, a state resting on its bound) is not seen
  // when it moves the wrong way. Such events are caught here, at the end of the interval: a
  // free state beyond its bound is held, a held state whose f points back inside is released.
  const double* y = y_.data();
  bool missed = false, any_held = false;
  for (int i = 0; i < n_; ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (held_[si] == 0 && (y[i] > upper_[si] || y[i] < lower_[si])) {
      held_[si] = y[i] > upper_[si] ? 1 : -1;
      missed = true;
    }
    x_(i) = held_[si] > 0 ? upper_[si] : held_[si] < 0 ? lower_[si]
                                                      : std::clamp(y[i], lower_[si], upper_[si]);
    any_held |= held_[si] != 0;
  }
  if (any_held) {
    Derivatives(x_.data(), nullptr);
    for (int i = 0; i < n_; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if ((held_[si] > 0 && fe_(i) < 0) || (held_[si] < 0 && fe_(i) > 0)) {
        held_[si] = 0;
        missed = true;
      }
    }
  }
  return missed;
}

AdvanceStatus Integrator::AdvanceTo(double t_end, const Eigen::VectorXd& u,
                                    double hold_until) noexcept {
  ++stats_.advances;
  AdvanceStatus st;
  st.time = t_;
  auto fail = [&](int flag, const char* message) {
    st.ok = false;
    st.flag = flag;
    st.message = message;
    st.time = t_;
    started_ = false;
    return st;
  };
  if (!started_) return fail(0, kNotReset);
  if (u.size() != u_.size() || !u.allFinite()) return fail(0, kBadInputs);
  if (!(t_end >= t_)) return fail(0, kBehind);
  if (t_end == t_) return st;

  void* m = mem_.get();
  callback_error_ = nullptr;
  try {
    u_ = u;
    const bool changed = !have_u_ || u_ != u_last_ || offset_ != offset_last_;
    if (changed) {
      // The history can be kept only if CVODE is at t_ (it stopped there).
      // (A stop time that the caller computed with a different rounding, a few ulps off, is
      // "at t_".)
      const bool at_t = std::abs(t_solver_ - t_) <= 1e-12 * std::max(1.0, std::abs(t_));
      bool reinit = !have_u_ || !at_t || pending_root_ ||
                    options_.input_change == IntegratorOptions::InputChange::kReinit ||
                    InputsJumped(u_);
      // A state held at a bound may be released by the new inputs.
      bool any_held = !have_u_ && !restored_;  // restored: held_ is the saved decision
      for (int h : held_) any_held |= h != 0;
      if (any_held) {
        held_before_ = held_;  // same size: no allocation
        UpdateHeld();
        reinit |= held_before_ != held_;
      }
      u_last_ = u_;
      offset_last_ = offset_;
      have_u_ = true;
      // u may change again at t_end (or at the promised time): CVODE must not step past it.
      stop_ = std::isfinite(hold_until) ? std::max(t_end, hold_until) : t_end;
      if (reinit) {
        ReInit(t_);
        // First step: the whole interval to the next possible change, at most ten times the
        // last step taken (CVODE's own growth limit); the error test shortens it if needed.
        // CVODE's own estimate starts far smaller, and a restart then takes about three steps to
        // reach a 0.1 s interval. Without a step taken yet: CVODE's estimate.
        if (options_.first_step_to_stop)
          CVodeSetInitStep(m, last_h_ > 0 ? std::min(stop_ - t_, 10 * last_h_) : 0.0);
      }
      CVodeSetStopTime(m, stop_);
    }
    // CVODE runs in CV_ONE_STEP mode: each call is one internal step (with its root search);
    // output times inside the last step are interpolated (CVodeGetDky), so scans that fall
    // inside one step cost no step.
    int events = 0;
    long steps = 0;
    for (;;) {
      if (pending_root_ && root_time_ <= t_end) {
        if (++events > options_.max_limit_events) return fail(CV_ROOT_RETURN, kChatter);
        ++stats_.limit_events;
        CVodeGetDky(m, root_time_, 0, y_.get());
        ApplyRoots();
        t_ = root_time_;
        if (options_.first_step_to_stop) CVodeSetInitStep(m, 0.0);  // CVODE's estimate
        ReInit(t_);
        if (stop_ > t_) CVodeSetStopTime(m, stop_);
        continue;
      }
      if (t_solver_ >= t_end) {
        const int flag = CVodeGetDky(m, t_end, 0, y_.get());
        if (flag < 0) return fail(flag, CvodeMessage(flag));
        t_ = t_end;
        if (Finish()) {
          ++stats_.limit_events;
          if (options_.first_step_to_stop) CVodeSetInitStep(m, 0.0);
          ReInit(t_);
          if (stop_ > t_) CVodeSetStopTime(m, stop_);
        }
        st.time = t_;
        return st;
      }
      if (++steps > options_.max_steps) return fail(CV_TOO_MUCH_WORK, CvodeMessage(CV_TOO_MUCH_WORK));
      sunrealtype tret = t_;
      // In CV_ONE_STEP mode tout only scales CVODE's first-step estimate after a (re)init:
      // the stop time, not the scan end, so that the steps do not depend on the scan period.
      const int flag = CVode(m, std::max(t_end, stop_), y_.get(), &tret, CV_ONE_STEP);
      if (flag < 0) {
        if (callback_error_ != nullptr) return fail(flag, callback_error_);
        return fail(flag, CvodeMessage(flag));
      }
      sunrealtype tcur = tret;
      CVodeGetCurrentTime(m, &tcur);
      // At a stop time CVODE ends a few ulps short of it; that is "at the stop time".
      t_solver_ = flag == CV_TSTOP_RETURN ? std::max(tcur, tret) : tcur;
      if (flag == CV_ROOT_RETURN) {
        pending_root_ = true;
        root_time_ = tret;
        CVodeGetRootInfo(m, roots_.data());
      }
    }
  } catch (const std::exception&) {
    return fail(0, "integrator: the plant threw while deciding the limits");
  }
}

}  // namespace gradeflow::plants

#include "mpc/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mpc/estimator.h"

namespace gradeflow::mpc {

namespace {

[[noreturn]] void Bad(const std::string& why) { throw std::invalid_argument(why); }

std::string Size(const Eigen::MatrixXd& M) { return std::to_string(M.rows()) + "x" + std::to_string(M.cols()); }

bool Near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || (a - b).cwiseAbs().maxCoeff() <= 1e-9 * std::max(1.0, b.cwiseAbs().maxCoeff()));
}

Eigen::MatrixXd Zero(Eigen::Index r, Eigen::Index c) { return Eigen::MatrixXd::Zero(r, c); }
Eigen::MatrixXd Eye(Eigen::Index n) { return Eigen::MatrixXd::Identity(n, n); }

Eigen::VectorXd Clip(const Eigen::VectorXd& u, const Limits& lim) {
  Eigen::VectorXd v = u;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (lim.u_max.size() == v.size() && v(i) > lim.u_max(i)) v(i) = lim.u_max(i);
    if (lim.u_min.size() == v.size() && v(i) < lim.u_min(i)) v(i) = lim.u_min(i);
  }
  return v;
}

}  // namespace

const char* ControlModeName(ControlMode m) {
  switch (m) {
    case ControlMode::kStateFeedback: return "state feedback";
    case ControlMode::kStateIntegrators: return "state feedback with integrators";
    case ControlMode::kObserver: return "observer";
    case ControlMode::kObserverIntegrators: return "observer with integrators";
    case ControlMode::kDisturbanceObserver: return "disturbance observer";
  }
  return "?";
}

const char* QpSolverName(QpSolver s) { return s == QpSolver::kActiveSet ? "active-set" : "interior-point"; }

const char* FallbackName(ControlStep::Fallback f) {
  switch (f) {
    case ControlStep::Fallback::kNone: return "none";
    case ControlStep::Fallback::kSoftened: return "softened";
    case ControlStep::Fallback::kHeld: return "held";
  }
  return "?";
}

Controller Controller::Make(const ControllerSpec& spec) {
  const DiscreteModel& md = spec.model;
  if (const std::string why = md.Check(); !why.empty()) Bad("model: " + why);
  const Eigen::Index n = md.A.rows(), m = md.B.cols(), pz = md.Cz.rows(), py = md.Cy.rows();
  const ControlMode mode = spec.mode;
  const bool integrators = mode == ControlMode::kStateIntegrators || mode == ControlMode::kObserverIntegrators;
  const bool observer = mode == ControlMode::kObserver || mode == ControlMode::kObserverIntegrators ||
                        mode == ControlMode::kDisturbanceObserver;
  if (static_cast<int>(mode) > 4) Bad("mode " + std::to_string(static_cast<int>(mode)) + ": the modes are 0-4");
  if (pz < 1) Bad("the model has no controlled outputs");
  if (integrators && md.Dz.size() > 0 && md.Dz.cwiseAbs().maxCoeff() != 0)
    Bad(std::string(ControlModeName(mode)) + ": the controlled outputs must have no direct term (D_z = 0)");
  if (observer && py < 1) Bad(std::string(ControlModeName(mode)) + ": the model has no measured outputs");
  if (mode == ControlMode::kObserverIntegrators || mode == ControlMode::kDisturbanceObserver) {
    if (py < pz || !Near(md.Cy.topRows(pz), md.Cz))
      Bad(std::string(ControlModeName(mode)) + ": the first " + std::to_string(pz) +
          " measured outputs must be the controlled outputs (C_y's first rows = C_z)");
  }
  if (mode == ControlMode::kDisturbanceObserver && pz != m)
    Bad("disturbance observer: as many controlled outputs as inputs are needed (" + std::to_string(pz) +
        " controlled, " + std::to_string(m) + " inputs)");

  Controller c;
  c.spec_ = spec;
  DiscreteModel pm = md;  // the prediction model
  if (integrators) {
    // [x; x_i; r]: x_i(k+1) = x_i − C_z x + r; r constant over the horizon; cost on [z; x_i].
    const Eigen::Index na = n + 2 * pz;
    pm.A = Zero(na, na);
    pm.A.topLeftCorner(n, n) = md.A;
    pm.A.block(n, 0, pz, n) = -md.Cz;
    pm.A.block(n, n, pz, pz) = Eye(pz);
    pm.A.block(n, n + pz, pz, pz) = Eye(pz);
    pm.A.bottomRightCorner(pz, pz) = Eye(pz);
    pm.B = Zero(na, m);
    pm.B.topRows(n) = md.B;
    pm.Cy = Zero(py, na);
    pm.Cy.leftCols(n) = md.Cy;
    pm.Cz = Zero(2 * pz, na);
    pm.Cz.topLeftCorner(pz, n) = md.Cz;
    pm.Cz.block(pz, n, pz, pz) = Eye(pz);
    pm.Dz = Zero(2 * pz, m);
    pm.Cc = Zero(md.Cc.rows(), na);
    pm.Cc.leftCols(n) = md.Cc;
    for (Eigen::Index i = 0; i < pz; ++i) pm.states.push_back("integrator " + std::to_string(i));
    for (Eigen::Index i = 0; i < pz; ++i) pm.states.push_back("set point " + std::to_string(i));
    c.ni_ = pz;
  } else if (mode == ControlMode::kDisturbanceObserver) {
    // [x; v_a; d] (5.13): d a load disturbance on the inputs, v_a on the additional outputs.
    const Eigen::Index pa = spec.output_disturbances ? py - pz : 0;
    const Eigen::Index na = n + pa + m;
    pm.A = Zero(na, na);
    pm.A.topLeftCorner(n, n) = md.A;
    pm.A.block(n, n, pa, pa) = Eye(pa);
    pm.A.topRightCorner(n, m) = md.B;
    pm.A.bottomRightCorner(m, m) = Eye(m);
    pm.B = Zero(na, m);
    pm.B.topRows(n) = md.B;
    pm.Cy = Zero(py, na);
    pm.Cy.leftCols(n) = md.Cy;
    if (pa > 0) pm.Cy.block(pz, n, pa, pa) = Eye(pa);
    pm.Cz = Zero(pz, na);
    pm.Cz.leftCols(n) = md.Cz;
    pm.Cc = Zero(md.Cc.rows(), na);
    pm.Cc.leftCols(n) = md.Cc;
    for (Eigen::Index i = 0; i < pa; ++i) pm.states.push_back("output disturbance " + std::to_string(pz + i));
    for (Eigen::Index i = 0; i < m; ++i) pm.states.push_back("input disturbance " + std::to_string(i));
  }
  c.f_ = Formulation::Make(pm, spec.horizons, spec.weights, spec.limits);

  if (observer) {
    const DiscreteModel& om = mode == ControlMode::kDisturbanceObserver ? pm : md;
    c.Ao_ = om.A;
    c.Bo_ = om.B;
    c.Co_ = om.Cy;
    c.no_ = om.A.rows();
    if (spec.W.rows() != c.no_ || spec.W.cols() != c.no_)
      Bad(std::string(ControlModeName(mode)) + ": W is " + Size(spec.W) + ", needs " + std::to_string(c.no_) + "x" +
          std::to_string(c.no_) +
          (mode == ControlMode::kDisturbanceObserver ? " (the states, then the output and input disturbances)"
                                                     : " (the states)"));
    if (spec.V.rows() != py || spec.V.cols() != py)
      Bad(std::string(ControlModeName(mode)) + ": V is " + Size(spec.V) + ", needs " + std::to_string(py) + "x" +
          std::to_string(py) + " (the measured outputs)");
    c.K_ = DesignKalman(c.Ao_, c.Co_, spec.W, spec.V).K;
  }
  c.num_meas_ = observer ? py : n;
  c.xi_ = Eigen::VectorXd::Zero(c.no_ + c.ni_ + m);
  c.u_prev_ = Eigen::VectorXd::Zero(m);
  if (spec.solver == QpSolver::kActiveSet) {
    if (!c.as_.Setup(c.f_.H()) || !c.as_.SetConstraints(c.f_.Omega())) Bad("the QP's Hessian is not positive definite");
  } else if (!c.ip_.Setup(c.f_.H())) {
    Bad("the QP's Hessian is not positive definite");
  }

  // The softened problem: min ½θᵀHθ + gᵀθ + ρ Σ s + ½ μ sᵀs, Ω_z θ − s ≤ ω_z, the other rows
  // as they are, s ≥ 0. μ keeps the Hessian definite (it shrinks a violation by at most
  // μ s² against ρ s); ρ above the multipliers makes the penalty exact (the hard solution
  // whenever one exists).
  if (!(spec.soft_penalty > 0) || !std::isfinite(spec.soft_penalty)) Bad("soft_penalty must be a positive number");
  const auto& rows = c.f_.rows();
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].kind == ConstraintRow::Kind::kZMax || rows[i].kind == ConstraintRow::Kind::kZMin)
      c.z_rows_.push_back(static_cast<int>(i));
  const Eigen::Index nt = c.f_.num_moves(), nr = c.f_.num_rows();
  const auto ns = static_cast<Eigen::Index>(c.z_rows_.size());
  if (ns > 0) {
    Eigen::MatrixXd Hs = Zero(nt + ns, nt + ns);
    Hs.topLeftCorner(nt, nt) = c.f_.H();
    // (Much smaller and the range-space steps lose accuracy: the solver then cycles.)
    const double mu = 1e-4 * std::max(1.0, c.f_.H().diagonal().maxCoeff());
    Hs.bottomRightCorner(ns, ns) = mu * Eye(ns);
    c.soft_A_ = Zero(nr + ns, nt + ns);
    c.soft_A_.topLeftCorner(nr, nt) = c.f_.Omega();
    for (Eigen::Index j = 0; j < ns; ++j) {
      c.soft_A_(c.z_rows_[static_cast<std::size_t>(j)], nt + j) = -1;
      c.soft_A_(nr + j, nt + j) = -1;
    }
    if (!c.soft_.Setup(Hs) || !c.soft_.SetConstraints(c.soft_A_)) Bad("the softened QP's Hessian is not positive definite");
  }
  c.step_.u = Eigen::VectorXd::Zero(m);
  c.step_.theta = Eigen::VectorXd::Zero(nt);
  return c;
}

namespace {

/// The QP's state and reference for ξ = [x̂; x_i; u(k−1)], the measurement and r.
void QpPointOf(ControlMode mode, Eigen::Index no, Eigen::Index ni, const Eigen::VectorXd& xi,
               const Eigen::VectorXd& meas, const Eigen::VectorXd& r, Eigen::VectorXd* x, Eigen::VectorXd* ref) {
  const Eigen::Index pz = r.size();
  switch (mode) {
    case ControlMode::kStateFeedback:
      *x = meas;
      *ref = r;
      break;
    case ControlMode::kStateIntegrators:
      x->resize(meas.size() + ni + pz);
      *x << meas, xi.segment(no, ni), r;
      ref->setZero(2 * pz);
      ref->head(pz) = r;
      break;
    case ControlMode::kObserver:
    case ControlMode::kDisturbanceObserver:
      *x = xi.head(no);
      *ref = r;
      break;
    case ControlMode::kObserverIntegrators:
      x->resize(no + ni + pz);
      *x << xi.head(no), xi.segment(no, ni), r;
      ref->setZero(2 * pz);
      ref->head(pz) = r;
      break;
  }
}

}  // namespace

void Controller::Advance(const Eigen::VectorXd& meas, const Eigen::VectorXd& r, const Eigen::VectorXd& u,
                         Eigen::VectorXd* xi, AdvanceWork* work) const {
  // (In *work: no allocation once its vectors have their sizes.)
  Eigen::VectorXd &z = work->z, &xh0 = work->xh, &e = work->e;
  const Eigen::Index pz = spec_.model.Cz.rows();
  if (ni_ > 0) {
    if (spec_.mode == ControlMode::kStateIntegrators)
      z.noalias() = spec_.model.Cz * meas;
    else
      z = meas.head(pz);
    xi->segment(no_, ni_) += r - z;
  }
  if (no_ > 0) {
    xh0 = xi->head(no_);
    e = meas;
    e.noalias() -= Co_ * xh0;  // the innovation
    auto xh = xi->head(no_);
    xh.noalias() = Ao_ * xh0;
    xh.noalias() += Bo_ * u;
    xh.noalias() += K_ * e;
  }
  xi->tail(u.size()) = u;
}

void Controller::SolveSoftened(const Eigen::VectorXd& g, const Eigen::VectorXd& omega) {
  const Eigen::Index nt = f_.num_moves(), nr = f_.num_rows();
  const auto ns = static_cast<Eigen::Index>(z_rows_.size());
  if (ns == 0) return;  // nothing to soften: the input rows themselves are infeasible
  Eigen::VectorXd gs(nt + ns), bs(nr + ns);
  gs << g, Eigen::VectorXd::Constant(ns, spec_.soft_penalty);
  bs << omega, Eigen::VectorXd::Zero(ns);
  QpOptions o = spec_.qp;
  o.max_iterations = std::max(o.max_iterations, 4 * static_cast<int>(nt + ns + nr));
  // A feasible start: no moves (feasible for the input rows whenever u(k−1) is within its
  // bounds), each slack at its row's violation; no feasibility phase then.
  ActiveSetQp::Start start;
  start.x = Eigen::VectorXd::Zero(nt + ns);
  // Each output row in the working set: its slack's bound where it holds, the row itself
  // (at its violation) where it does not.
  for (Eigen::Index j = 0; j < ns; ++j) {
    const int row = z_rows_[static_cast<std::size_t>(j)];
    start.x(nt + j) = std::max(0.0, -omega(row));
    start.active.push_back(start.x(nt + j) > 0 ? row : static_cast<int>(nr + j));
  }
  const QpResult res = soft_.Solve(gs, bs, &start, o);
  if ((res.status != QpStatus::kOptimal && res.status != QpStatus::kIterationLimit) || !res.x.allFinite()) return;
  step_.fallback = ControlStep::Fallback::kSoftened;
  step_.theta = res.x.head(nt);
  step_.violation = ns > 0 ? res.x.tail(ns).maxCoeff() : 0.0;
  step_.iterations += res.iterations;
  step_.residual = res.residual;
  step_.active.clear();
  for (int i : res.active)
    if (i < nr) step_.active.push_back(i);
}

const ControlStep& Controller::Update(const Eigen::VectorXd& meas, const Eigen::VectorXd& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index m = spec_.model.B.cols(), pz = spec_.model.Cz.rows();
  if (meas.size() != num_meas_)
    Bad("the measurement has " + std::to_string(meas.size()) + " values, the controller needs " +
        std::to_string(num_meas_) + (no_ > 0 ? " (the measured outputs)" : " (the states)"));
  if (r.size() != pz)
    Bad("the set point has " + std::to_string(r.size()) + " values, the controller needs " + std::to_string(pz));
  step_.fallback = ControlStep::Fallback::kNone;
  step_.message.clear();
  step_.violation = 0;
  step_.iterations = 0;
  step_.residual = 0;
  step_.active.clear();

  auto hold = [&](std::string why) {
    step_.fallback = ControlStep::Fallback::kHeld;
    step_.message = std::move(why);
    step_.u = Clip(u_prev_, spec_.limits);
    step_.theta.setZero(f_.num_moves());
    step_.theta.head(m) = step_.u - u_prev_;
    have_start_ = false;
  };

  if (!meas.allFinite() || !r.allFinite()) {
    hold(!meas.allFinite() ? "a measurement is not a finite number" : "a set point is not a finite number");
    // The estimate runs on the model alone (no innovation); the integrators stand still.
    if (no_ > 0) {
      const Eigen::VectorXd xh = xi_.head(no_);
      xi_.head(no_) = Ao_ * xh + Bo_ * step_.u;
    }
    xi_.tail(m) = step_.u;
    u_prev_ = step_.u;
    step_.status = QpStatus::kInvalid;
    step_.z_pred.resize(0);
    step_.zc_pred.resize(0);
    step_.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return step_;
  }

  QpPointOf(spec_.mode, no_, ni_, xi_, meas, r, &x_qp_, &ref_qp_);
  f_.Sample(x_qp_, u_prev_, ref_qp_, &g_, &omega_);
  QpResult& res = res_;
  if (spec_.solver == QpSolver::kActiveSet)
    as_.Solve(g_, omega_, have_start_ ? &start_ : nullptr, spec_.qp, &res);
  else
    res = ip_.Solve(g_, f_.Omega(), omega_, spec_.qp);
  step_.status = res.status;
  const bool usable = (res.status == QpStatus::kOptimal ||
                       (res.status == QpStatus::kIterationLimit && spec_.solver == QpSolver::kActiveSet)) &&
                      res.x.allFinite();
  if (usable) {
    step_.theta = res.x;
    step_.iterations = res.iterations;
    step_.residual = res.residual;
    step_.active = res.active;
    if (spec_.solver == QpSolver::kActiveSet) {
      start_.x = res.x;
      start_.active = res.active;
      start_.factor = res.factor;
      have_start_ = true;
    }
  } else {
    step_.iterations = res.iterations;
    have_start_ = false;
    if (res.status == QpStatus::kInfeasible) SolveSoftened(g_, omega_);
    if (step_.fallback == ControlStep::Fallback::kSoftened) {
      step_.message = "the output constraints cannot be met: softened (largest violation " +
                      std::to_string(step_.violation) + ")";
    } else {
      hold(std::string("the QP has no solution (") + QpStatusName(res.status) +
           (res.message.empty() ? "" : ": " + res.message) + "): the last input is held");
    }
  }
  if (step_.fallback != ControlStep::Fallback::kHeld) {
    step_.u = u_prev_ + step_.theta.head(m);
    if (!step_.u.allFinite()) hold("the QP's solution is not finite: the last input is held");
  }
  f_.Predict(x_qp_, u_prev_, step_.theta, &step_.z_pred, &step_.zc_pred);
  Advance(meas, r, step_.u, &xi_, &advance_work_);
  u_prev_ = step_.u;
  step_.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return step_;
}

void Controller::Track(const Eigen::VectorXd& u_applied) {
  const Eigen::Index m = spec_.model.B.cols();
  if (u_applied.size() != m)
    Bad("the applied input has " + std::to_string(u_applied.size()) + " values, the plant has " + std::to_string(m));
  if (!u_applied.allFinite()) Bad("the applied input is not finite");
  const Eigen::VectorXd delta = u_applied - u_prev_;
  if (no_ > 0) xi_.head(no_) += Bo_ * delta;
  xi_.tail(m) = u_applied;
  u_prev_ = u_applied;
  have_start_ = false;
}

void Controller::Reset() {
  xi_.setZero();
  u_prev_.setZero();
  have_start_ = false;
}

void Controller::Reset(const Eigen::VectorXd& u_prev) {
  const Eigen::Index m = spec_.model.B.cols();
  if (u_prev.size() != m)
    Bad("the input has " + std::to_string(u_prev.size()) + " values, the plant has " + std::to_string(m));
  if (!u_prev.allFinite()) Bad("the input is not finite");
  Reset();
  xi_.tail(m) = u_prev;
  u_prev_ = u_prev;
}

Controller::State Controller::Save() const {
  State s;
  s.xi = xi_;
  s.warm = have_start_;
  if (have_start_) {
    s.start_x = start_.x;
    s.start_active = start_.active;
  }
  return s;
}

bool Controller::Fits(const State& s, std::string* why) const {
  auto no = [&](const std::string& w) {
    *why = w;
    return false;
  };
  if (s.xi.size() != xi_.size())
    return no("the state has " + std::to_string(s.xi.size()) + " values, the controller " + std::to_string(xi_.size()));
  if (!s.xi.allFinite()) return no("the state is not finite");
  if (s.warm) {
    if (s.start_x.size() != f_.H().rows())
      return no("the warm start has " + std::to_string(s.start_x.size()) + " moves, the QP " +
                std::to_string(f_.H().rows()));
    if (!s.start_x.allFinite()) return no("the warm start is not finite");
    const auto rows = static_cast<int>(f_.rows().size());
    for (int r : s.start_active)
      if (r < 0 || r >= rows) return no("the warm start's working set names row " + std::to_string(r) + " of " + std::to_string(rows));
  }
  return true;
}

void Controller::Restore(const State& s) {
  if (std::string why; !Fits(s, &why)) Bad(why);
  const Eigen::Index m = spec_.model.B.cols();
  xi_ = s.xi;
  u_prev_ = xi_.tail(m);
  have_start_ = s.warm;
  start_ = {};
  if (s.warm) {
    start_.x = s.start_x;
    start_.active = s.start_active;
  }
}

LinearController Controller::Linear() const {
  const Eigen::Index nx = xi_.size(), ny = num_meas_, nr = spec_.model.Cz.rows(), m = spec_.model.B.cols();
  // Ks's rows: the first move = K_r ref + K_u u(k−1) + K_x x (Formulation::Ks).
  const Eigen::MatrixXd& Ks = f_.Ks();
  const Eigen::Index nref = f_.model().Cz.rows();
  auto step = [&](const Eigen::VectorXd& xi, const Eigen::VectorXd& y, const Eigen::VectorXd& r,
                  Eigen::VectorXd* next, Eigen::VectorXd* u) {
    Eigen::VectorXd x, ref;
    QpPointOf(spec_.mode, no_, ni_, xi, y, r, &x, &ref);
    const Eigen::VectorXd up = xi.tail(m);
    *u = up + Ks.leftCols(nref) * ref + Ks.middleCols(nref, m) * up + Ks.rightCols(x.size()) * x;
    *next = xi;
    AdvanceWork work;
    Advance(y, r, *u, next, &work);
  };
  LinearController lc;
  lc.A.resize(nx, nx);
  lc.C.resize(m, nx);
  lc.By.resize(nx, ny);
  lc.Dy.resize(m, ny);
  lc.Br.resize(nx, nr);
  lc.Dr.resize(m, nr);
  Eigen::VectorXd next, u;
  const Eigen::VectorXd z_xi = Eigen::VectorXd::Zero(nx), z_y = Eigen::VectorXd::Zero(ny), z_r = Eigen::VectorXd::Zero(nr);
  for (Eigen::Index i = 0; i < nx; ++i) {
    step(Eigen::VectorXd::Unit(nx, i), z_y, z_r, &next, &u);
    lc.A.col(i) = next;
    lc.C.col(i) = u;
  }
  for (Eigen::Index i = 0; i < ny; ++i) {
    step(z_xi, Eigen::VectorXd::Unit(ny, i), z_r, &next, &u);
    lc.By.col(i) = next;
    lc.Dy.col(i) = u;
  }
  for (Eigen::Index i = 0; i < nr; ++i) {
    step(z_xi, z_y, Eigen::VectorXd::Unit(nr, i), &next, &u);
    lc.Br.col(i) = next;
    lc.Dr.col(i) = u;
  }
  return lc;
}

}  // namespace gradeflow::mpc

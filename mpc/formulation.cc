#include "mpc/formulation.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace gradeflow::mpc {

namespace {

[[noreturn]] void Bad(const std::string& why) { throw std::invalid_argument(why); }

std::vector<int> Samples(int first, int count, const std::vector<int>& blocking, const char* what) {
  if (count < 1) Bad(std::string(what) + ": the horizon needs at least one sample");
  if (blocking.empty()) Bad(std::string(what) + ": no blocking factors (give 1 for none)");
  for (int b : blocking)
    if (b < 1) Bad(std::string(what) + ": blocking factor " + std::to_string(b) + " is not a positive integer");
  std::vector<int> s;
  s.reserve(static_cast<std::size_t>(count));
  int t = first;
  for (int i = 0; i < count; ++i) {
    s.push_back(t);
    t += blocking[std::min<std::size_t>(static_cast<std::size_t>(i), blocking.size() - 1)];
  }
  return s;
}

/// A bound vector: empty is none (every entry `none`); otherwise of size `n`, no NaN.
Eigen::VectorXd Bound(const Eigen::VectorXd& v, Eigen::Index n, double none, const char* what) {
  if (v.size() == 0) return Eigen::VectorXd::Constant(n, none);
  if (v.size() != n)
    Bad(std::string(what) + " has " + std::to_string(v.size()) + " entries, needs " + std::to_string(n));
  for (Eigen::Index i = 0; i < n; ++i)
    if (std::isnan(v(i))) Bad(std::string(what) + "[" + std::to_string(i) + "] is not a number");
  return v;
}

bool Symmetric(const Eigen::MatrixXd& M) {
  return (M - M.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, M.cwiseAbs().maxCoeff());
}

}  // namespace

const char* ConstraintKindName(ConstraintRow::Kind k) {
  switch (k) {
    case ConstraintRow::Kind::kDuMax: return "du_max";
    case ConstraintRow::Kind::kDuMin: return "du_min";
    case ConstraintRow::Kind::kUMax: return "u_max";
    case ConstraintRow::Kind::kUMin: return "u_min";
    case ConstraintRow::Kind::kZMax: return "z_max";
    case ConstraintRow::Kind::kZMin: return "z_min";
  }
  return "?";
}

std::vector<int> CostSamples(const Horizons& h) {
  if (h.hw < 0) Bad("H_w must be 0 or more");
  return Samples(h.hw, h.hp, h.z_blocking, "prediction horizon");
}

std::vector<int> MoveSamples(const Horizons& h) { return Samples(0, h.hu, h.u_blocking, "control horizon"); }

Formulation Formulation::Make(const DiscreteModel& model, const Horizons& horizons,
                              const Weights& weights, const Limits& limits) {
  if (const std::string why = model.Check(); !why.empty()) Bad("model: " + why);
  Formulation f;
  f.model_ = model;
  f.ip_ = CostSamples(horizons);
  f.iu_ = MoveSamples(horizons);
  const Eigen::Index n = model.A.rows(), m = model.B.cols();
  const Eigen::Index pz = model.Cz.rows(), pc = model.Cc.rows();
  const auto np = static_cast<Eigen::Index>(f.ip_.size()), nu = static_cast<Eigen::Index>(f.iu_.size());
  if (m < 1) Bad("model: no inputs");
  if (weights.Q.rows() != pz || weights.Q.cols() != pz)
    Bad("Q is " + std::to_string(weights.Q.rows()) + "x" + std::to_string(weights.Q.cols()) + ", needs " +
        std::to_string(pz) + "x" + std::to_string(pz) + " (the controlled outputs)");
  if (weights.R.rows() != m || weights.R.cols() != m)
    Bad("R is " + std::to_string(weights.R.rows()) + "x" + std::to_string(weights.R.cols()) + ", needs " +
        std::to_string(m) + "x" + std::to_string(m) + " (the inputs)");
  if (!weights.Q.allFinite() || !Symmetric(weights.Q)) Bad("Q must be symmetric and finite");
  if (!weights.R.allFinite() || !Symmetric(weights.R)) Bad("R must be symmetric and finite");
  if (pz > 0 && Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(weights.Q).eigenvalues().minCoeff() < -1e-12)
    Bad("Q must be positive semidefinite");
  if (Eigen::LLT<Eigen::MatrixXd>(weights.R).info() != Eigen::Success) Bad("R must be positive definite");

  // A^t and S(t) = Σ_{s<t} A^s B for t up to the last cost sample.
  const int last = f.ip_.back();
  std::vector<Eigen::MatrixXd> pow(static_cast<std::size_t>(last) + 1), S(static_cast<std::size_t>(last) + 1);
  pow[0] = Eigen::MatrixXd::Identity(n, n);
  S[0] = Eigen::MatrixXd::Zero(n, m);
  for (int t = 1; t <= last; ++t) {
    pow[static_cast<std::size_t>(t)] = model.A * pow[static_cast<std::size_t>(t - 1)];
    S[static_cast<std::size_t>(t)] = S[static_cast<std::size_t>(t - 1)] + pow[static_cast<std::size_t>(t - 1)] * model.B;
  }
  auto predict = [&](const Eigen::MatrixXd& C, const Eigen::MatrixXd& D, Eigen::MatrixXd* psi,
                     Eigen::MatrixXd* gamma, Eigen::MatrixXd* theta) {
    const Eigen::Index p = C.rows();
    psi->setZero(np * p, n);
    gamma->setZero(np * p, m);
    theta->setZero(np * p, nu * m);
    for (Eigen::Index a = 0; a < np; ++a) {
      const int i = f.ip_[static_cast<std::size_t>(a)];
      psi->middleRows(a * p, p) = C * pow[static_cast<std::size_t>(i)];
      gamma->middleRows(a * p, p) = C * S[static_cast<std::size_t>(i)] + D;
      for (Eigen::Index j = 0; j < nu; ++j) {
        const int l = f.iu_[static_cast<std::size_t>(j)];
        if (l > i) break;
        theta->block(a * p, j * m, p, m) = C * S[static_cast<std::size_t>(i - l)] + D;
      }
    }
  };
  predict(model.Cz, model.Dz, &f.psi_, &f.gamma_, &f.theta_);
  predict(model.Cc, model.Dc, &f.psi_c_, &f.gamma_c_, &f.theta_c_);

  // The cost: H = 2 (Θᵀ Q̄ Θ + R̄); g = g_r r + g_x x + g_u u(k−1).
  Eigen::MatrixXd QT(np * pz, nu * m);  // Q̄ Θ
  for (Eigen::Index a = 0; a < np; ++a) QT.middleRows(a * pz, pz) = weights.Q * f.theta_.middleRows(a * pz, pz);
  f.H_ = 2 * (f.theta_.transpose() * QT);
  for (Eigen::Index j = 0; j < nu; ++j) f.H_.block(j * m, j * m, m, m) += 2 * weights.R;
  f.H_ = 0.5 * (f.H_ + f.H_.transpose());
  f.llt_.compute(f.H_);
  if (f.llt_.info() != Eigen::Success) Bad("the QP's Hessian is not positive definite");
  const Eigen::MatrixXd TQ = QT.transpose();  // Θᵀ Q̄
  Eigen::MatrixXd stack = Eigen::MatrixXd::Zero(np * pz, pz);
  for (Eigen::Index a = 0; a < np; ++a) stack.middleRows(a * pz, pz).setIdentity();
  f.g_r_ = -2 * TQ * stack;
  f.g_x_ = 2 * TQ * f.psi_;
  f.g_u_ = 2 * TQ * f.gamma_;
  Eigen::MatrixXd law(nu * m, pz + m + n);
  law << f.g_r_, f.g_u_, f.g_x_;
  f.ks_ = -f.llt_.solve(law).topRows(m);

  // The constraints (4.10): u at the moves, z_c at I_p, Δu at the moves; finite bounds only.
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd du_min = Bound(limits.du_min, m, -inf, "du_min"), du_max = Bound(limits.du_max, m, inf, "du_max");
  const Eigen::VectorXd u_min = Bound(limits.u_min, m, -inf, "u_min"), u_max = Bound(limits.u_max, m, inf, "u_max");
  const Eigen::VectorXd z_min = Bound(limits.z_min, pc, -inf, "z_min"), z_max = Bound(limits.z_max, pc, inf, "z_max");
  for (Eigen::Index q = 0; q < m; ++q) {
    if (du_min(q) > du_max(q)) Bad("du_min[" + std::to_string(q) + "] is above du_max");
    if (u_min(q) > u_max(q)) Bad("u_min[" + std::to_string(q) + "] is above u_max");
  }
  for (Eigen::Index c = 0; c < pc; ++c)
    if (z_min(c) > z_max(c)) Bad("z_min[" + std::to_string(c) + "] is above z_max");
  std::vector<Eigen::RowVectorXd> rows, rows_x, rows_u;
  std::vector<double> rhs;
  auto add = [&](ConstraintRow::Kind kind, int sample, Eigen::Index index, double sign, double bound,
                 const Eigen::RowVectorXd& a, const Eigen::RowVectorXd& ax, const Eigen::RowVectorXd& au) {
    if (!std::isfinite(bound)) return;
    rows.push_back(sign * a);
    rows_x.push_back(sign * ax);
    rows_u.push_back(sign * au);
    rhs.push_back(sign * bound);
    f.rows_.push_back({kind, sample, static_cast<int>(index)});
  };
  const Eigen::RowVectorXd zero_x = Eigen::RowVectorXd::Zero(n);
  for (Eigen::Index j = 0; j < nu; ++j)
    for (Eigen::Index q = 0; q < m; ++q) {
      Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(nu * m);
      for (Eigen::Index jj = 0; jj <= j; ++jj) a(jj * m + q) = 1;
      Eigen::RowVectorXd au = Eigen::RowVectorXd::Zero(m);
      au(q) = 1;
      const int l = f.iu_[static_cast<std::size_t>(j)];
      add(ConstraintRow::Kind::kUMax, l, q, 1, u_max(q), a, zero_x, au);
      add(ConstraintRow::Kind::kUMin, l, q, -1, u_min(q), a, zero_x, au);
    }
  for (Eigen::Index a = 0; a < np; ++a)
    for (Eigen::Index c = 0; c < pc; ++c) {
      const Eigen::Index r = a * pc + c;
      const int i = f.ip_[static_cast<std::size_t>(a)];
      add(ConstraintRow::Kind::kZMax, i, c, 1, z_max(c), f.theta_c_.row(r), f.psi_c_.row(r), f.gamma_c_.row(r));
      add(ConstraintRow::Kind::kZMin, i, c, -1, z_min(c), f.theta_c_.row(r), f.psi_c_.row(r), f.gamma_c_.row(r));
    }
  for (Eigen::Index j = 0; j < nu; ++j)
    for (Eigen::Index q = 0; q < m; ++q) {
      Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(nu * m);
      a(j * m + q) = 1;
      const int l = f.iu_[static_cast<std::size_t>(j)];
      add(ConstraintRow::Kind::kDuMax, l, q, 1, du_max(q), a, zero_x, Eigen::RowVectorXd::Zero(m));
      add(ConstraintRow::Kind::kDuMin, l, q, -1, du_min(q), a, zero_x, Eigen::RowVectorXd::Zero(m));
    }
  const auto nr = static_cast<Eigen::Index>(rows.size());
  f.omega_.resize(nr, nu * m);
  f.omega_x_.resize(nr, n);
  f.omega_u_.resize(nr, m);
  f.omega0_.resize(nr);
  for (Eigen::Index r = 0; r < nr; ++r) {
    f.omega_.row(r) = rows[static_cast<std::size_t>(r)];
    f.omega_x_.row(r) = rows_x[static_cast<std::size_t>(r)];
    f.omega_u_.row(r) = rows_u[static_cast<std::size_t>(r)];
    f.omega0_(r) = rhs[static_cast<std::size_t>(r)];
  }
  return f;
}

void Formulation::Sample(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev, const Eigen::VectorXd& r,
                         Eigen::VectorXd* g, Eigen::VectorXd* omega) const {
  if (x.size() != model_.A.rows() || u_prev.size() != model_.B.cols() || r.size() != model_.Cz.rows())
    Bad("Formulation::Sample: x, u(k-1) or r has the wrong size");
  g->noalias() = g_r_ * r;
  g->noalias() += g_x_ * x;
  g->noalias() += g_u_ * u_prev;
  *omega = omega0_;
  omega->noalias() -= omega_x_ * x;
  omega->noalias() -= omega_u_ * u_prev;
}

Eigen::VectorXd Formulation::PredictZ(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                                      const Eigen::VectorXd& theta) const {
  Eigen::VectorXd z, zc;
  Predict(x, u_prev, theta, &z, &zc);
  return z;
}

Eigen::VectorXd Formulation::PredictZc(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                                       const Eigen::VectorXd& theta) const {
  Eigen::VectorXd z, zc;
  Predict(x, u_prev, theta, &z, &zc);
  return zc;
}

void Formulation::Predict(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev, const Eigen::VectorXd& theta,
                          Eigen::VectorXd* z, Eigen::VectorXd* zc) const {
  z->noalias() = psi_ * x;
  z->noalias() += gamma_ * u_prev;
  z->noalias() += theta_ * theta;
  zc->noalias() = psi_c_ * x;
  zc->noalias() += gamma_c_ * u_prev;
  zc->noalias() += theta_c_ * theta;
}

}  // namespace gradeflow::mpc

#include "mpc/qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace gradeflow::mpc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string CheckProblem(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& A,
                         const Eigen::VectorXd& b) {
  const auto n = H.rows();
  if (H.size() == 0) return "the solver is not set up (no Hessian)";
  if (g.size() != n) return "g has " + std::to_string(g.size()) + " entries, H is " + std::to_string(n) + "x" + std::to_string(n);
  if (A.rows() != b.size()) return "A has " + std::to_string(A.rows()) + " rows, b " + std::to_string(b.size()) + " entries";
  if (A.rows() > 0 && A.cols() != n) return "A has " + std::to_string(A.cols()) + " columns, H is " + std::to_string(n) + "x" + std::to_string(n);
  if (!g.allFinite() || (A.size() > 0 && !A.allFinite())) return "g or A has an entry that is not finite";
  for (Eigen::Index i = 0; i < b.size(); ++i)
    if (std::isnan(b(i)) || b(i) == -kInf) return "b[" + std::to_string(i) + "] is not a number or -inf";
  return "";
}

QpResult Invalid(std::string why) {
  QpResult r;
  r.status = QpStatus::kInvalid;
  r.message = std::move(why);
  return r;
}

}  // namespace

const char* QpStatusName(QpStatus s) {
  switch (s) {
    case QpStatus::kOptimal: return "optimal";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kIterationLimit: return "iteration-limit";
    case QpStatus::kInvalid: return "invalid";
  }
  return "?";
}

double KktResidual(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& A,
                   const Eigen::VectorXd& b, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda) {
  Eigen::VectorXd rd = H * x + g;
  if (A.rows() == 0) return rd.lpNorm<Eigen::Infinity>();
  rd.noalias() += A.transpose() * lambda;
  double r = rd.lpNorm<Eigen::Infinity>();
  const Eigen::VectorXd ax = A * x;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    if (!std::isfinite(b(i))) continue;
    const double slack = ax(i) - b(i);
    r = std::max({r, slack, -lambda(i), std::abs(lambda(i) * slack)});
  }
  return r;
}

// ---- Active set ------------------------------------------------------------------------------

bool ActiveSetQp::Setup(const Eigen::MatrixXd& H) {
  if (H.rows() != H.cols() || H.size() == 0 || !H.allFinite()) return false;
  if ((H - H.transpose()).cwiseAbs().maxCoeff() > 1e-10 * std::max(1.0, H.cwiseAbs().maxCoeff())) return false;
  llt_.compute(H);
  if (llt_.info() != Eigen::Success) return false;
  H_ = H;
  L_ = llt_.matrixL();
  A_.resize(0, 0);
  At_.resize(0, 0);
  return true;
}

bool ActiveSetQp::SetConstraints(const Eigen::MatrixXd& A) {
  if (H_.size() == 0 || (A.rows() > 0 && A.cols() != H_.rows()) || !A.allFinite()) return false;
  A_ = A.rows() > 0 ? A : Eigen::MatrixXd(0, H_.rows());
  ++generation_;
  At_ = A_.transpose();
  if (At_.cols() > 0) L_.triangularView<Eigen::Lower>().solveInPlace(At_);  // L⁻¹ Aᵀ: the rows in w = Lᵀ x
  anorm_ = At_.colwise().norm().transpose();
  return true;
}

QpResult ActiveSetQp::Solve(const Eigen::VectorXd& g, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                            const Start* start, const QpOptions& options) const {
  if (const std::string why = CheckProblem(H_, g, A, b); !why.empty()) return Invalid(why);
  Eigen::MatrixXd At = A.transpose();
  if (At.cols() > 0) L_.triangularView<Eigen::Lower>().solveInPlace(At);
  return Run(g, A, At, b, start, options);
}

QpResult ActiveSetQp::Solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const Start* start,
                            const QpOptions& options) const {
  // A was checked by SetConstraints: only g and b here.
  if (H_.size() == 0) return Invalid("the solver is not set up (no Hessian)");
  if (At_.rows() != H_.rows()) return Invalid("SetConstraints was not called");
  if (g.size() != H_.rows()) return Invalid("g has " + std::to_string(g.size()) + " entries, H is " + std::to_string(H_.rows()) + "x" + std::to_string(H_.rows()));
  if (b.size() != A_.rows()) return Invalid("A has " + std::to_string(A_.rows()) + " rows, b " + std::to_string(b.size()) + " entries");
  if (!g.allFinite()) return Invalid("g has an entry that is not finite");
  for (Eigen::Index i = 0; i < b.size(); ++i)
    if (std::isnan(b(i)) || b(i) == -kInf) return Invalid("b[" + std::to_string(i) + "] is not a number or -inf");
  return Run(g, A_, At_, b, start, options);
}

namespace {

/// The working set's rows (columns of Āᵀ) as N = Q [R; 0], Q orthogonal, updated by Givens
/// rotations when a row enters or leaves (Gill, Golub, Murray and Saunders 1974): O(n²) each,
/// instead of a factorization per iteration.
class WorkingSet {
 public:
  explicit WorkingSet(Eigen::Index n) : Q_(Eigen::MatrixXd::Identity(n, n)), R_(Eigen::MatrixXd::Zero(n, n)), v_(n) {}
  void Load(const WorkingSetFactor& f) {
    Q_ = f.Q;
    R_ = f.R;
    rows_ = f.rows;
  }
  void Save(WorkingSetFactor* f) const {
    f->Q = Q_;
    f->R = R_;
    f->rows = rows_;
  }
  Eigen::Index size() const { return static_cast<Eigen::Index>(rows_.size()); }
  const std::vector<int>& rows() const { return rows_; }
  /// Adds row i (its column a of Āᵀ). @returns false, changing nothing of N, when a depends on
  /// the rows already in (its part outside their span is below `dep` ‖a‖).
  bool Add(int i, const Eigen::Ref<const Eigen::VectorXd>& a, double dep = 1e-10) {
    const Eigen::Index n = Q_.rows(), k = size();
    if (k >= n) return false;
    v_.noalias() = Q_.transpose() * a;
    for (Eigen::Index j = n - 1; j > k; --j) {
      if (v_(j) == 0) continue;
      Eigen::JacobiRotation<double> G;
      G.makeGivens(v_(j - 1), v_(j));
      v_.applyOnTheLeft(j - 1, j, G.adjoint());
      Q_.applyOnTheRight(j - 1, j, G);
      v_(j) = 0;
    }
    // (The rotations only mixed the null space's basis: N's factorization is unchanged.)
    if (std::abs(v_(k)) <= dep * a.norm()) return false;
    R_.col(k).head(k + 1) = v_.head(k + 1);
    rows_.push_back(i);
    return true;
  }
  /// Removes the row at position j of rows().
  void Remove(Eigen::Index j) {
    const Eigen::Index k = size();
    for (Eigen::Index c = j; c + 1 < k; ++c) R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
    R_.col(k - 1).setZero();
    rows_.erase(rows_.begin() + j);
    // R is upper Hessenberg from column j on: rotate the subdiagonal away.
    for (Eigen::Index c = j; c + 1 < k; ++c) {
      Eigen::JacobiRotation<double> G;
      G.makeGivens(R_(c, c), R_(c + 1, c));
      R_.rightCols(R_.cols() - c).applyOnTheLeft(c, c + 1, G.adjoint());
      Q_.applyOnTheRight(c, c + 1, G);
      R_(c + 1, c) = 0;
    }
  }
  /// The minimizer of ½ wᵀw + ḡᵀw with the working set's rows as equalities (= bW, in the order
  /// of rows()): Q₁ R⁻ᵀ bW − Z Zᵀ ḡ.
  void EqualityPoint(const Eigen::VectorXd& gb, const Eigen::VectorXd& bW, Eigen::VectorXd* w) {
    const Eigen::Index n = Q_.rows(), k = size();
    if (k > 0) {
      const Eigen::VectorXd y1 = R_.topLeftCorner(k, k).transpose().triangularView<Eigen::Lower>().solve(bW);
      w->noalias() = Q_.leftCols(k) * y1;
    } else {
      w->setZero(n);
    }
    if (k < n) {
      v_.head(n - k).noalias() = Q_.rightCols(n - k).transpose() * gb;
      w->noalias() -= Q_.rightCols(n - k) * v_.head(n - k);
    }
  }
  void Clear() {
    Q_.setIdentity();
    R_.setZero();
    rows_.clear();
  }
  /// −Z Zᵀ d: d's part orthogonal to the working set's rows, negated.
  void Project(const Eigen::VectorXd& d, Eigen::VectorXd* p) {
    const Eigen::Index n = Q_.rows(), k = size();
    if (k >= n) {
      p->setZero(n);
      return;
    }
    v_.head(n - k).noalias() = Q_.rightCols(n - k).transpose() * d;
    p->noalias() = -Q_.rightCols(n - k) * v_.head(n - k);
  }
  /// The least-squares multipliers μ of d ≈ N μ: R⁻¹ Q₁ᵀ d.
  void Multipliers(const Eigen::VectorXd& d, Eigen::VectorXd* mu) {
    const Eigen::Index k = size();
    mu->resize(k);
    if (k == 0) return;
    mu->noalias() = Q_.leftCols(k).transpose() * d;
    R_.topLeftCorner(k, k).triangularView<Eigen::Upper>().solveInPlace(*mu);
  }

 private:
  Eigen::MatrixXd Q_, R_;
  Eigen::VectorXd v_;
  std::vector<int> rows_;
};

}  // namespace

QpResult ActiveSetQp::Run(const Eigen::VectorXd& g, const Eigen::MatrixXd& A, const Eigen::MatrixXd& At,
                          const Eigen::VectorXd& b, const Start* start, const QpOptions& options) const {
  // In w = Lᵀ x the problem is min ½ wᵀw + ḡᵀw, Ā w ≤ b, with ḡ = L⁻¹ g and Āᵀ = At.
  const Eigen::Index n = H_.rows(), m = At.cols();
  if (start && start->x.size() != n) return Invalid("the start has " + std::to_string(start->x.size()) + " entries, not " + std::to_string(n));
  if (start && !start->x.allFinite()) return Invalid("the start is not finite");
  const double tol = options.tolerance;
  const double scale_b = 1 + (m > 0 ? b.cwiseAbs().cwiseMin(1e300).maxCoeff() : 0.0);
  const double feas_tol = tol * scale_b;
  const Eigen::VectorXd gb = L_.triangularView<Eigen::Lower>().solve(g);

  QpResult res;
  Eigen::VectorXd w = -gb;  // the unconstrained minimizer
  Eigen::VectorXd r(m);  // Ā w − b: ≤ 0 where satisfied
  if (m > 0) r.noalias() = At.transpose() * w;
  r -= b;
  std::vector<char> in(static_cast<std::size_t>(m), 0);
  WorkingSet ws(n);
  Eigen::VectorXd anorm_own;
  if (&At != &At_) anorm_own = At.colwise().norm().transpose();
  const Eigen::VectorXd& anorm = &At == &At_ ? anorm_ : anorm_own;

  // A start: first the minimizer with its working set's rows as equalities (the previous
  // sample's active set usually is this sample's, or nearly: then the optimality phase has
  // little or nothing left to do; an empty set gives the unconstrained minimizer, as without a
  // start); when that point is not feasible, the start's own point with the rows active there;
  // when that is not feasible either, the unconstrained minimizer (and the feasibility phase
  // from there).
  const bool fixed_a = &At == &At_;
  if (start && !start->active.empty()) {
    std::vector<double> bw;
    const WorkingSetFactor* f = start->factor.get();
    if (fixed_a && f && f->owner == this && f->generation == generation_ && f->rows.size() == start->active.size() &&
        f->Q.rows() == n && std::is_permutation(f->rows.begin(), f->rows.end(), start->active.begin())) {
      ws.Load(*f);  // the previous solution's factorization, as it was
      for (int i : f->rows) {
        in[static_cast<std::size_t>(i)] = 1;
        bw.push_back(b(i));
      }
    } else {
      for (int i : start->active) {
        if (i < 0 || i >= m || in[static_cast<std::size_t>(i)] || !std::isfinite(b(i))) continue;
        if (ws.Add(i, At.col(i))) {
          in[static_cast<std::size_t>(i)] = 1;
          bw.push_back(b(i));
        }
      }
    }
    Eigen::VectorXd weq(n);
    ws.EqualityPoint(gb, Eigen::Map<const Eigen::VectorXd>(bw.data(), static_cast<Eigen::Index>(bw.size())), &weq);
    Eigen::VectorXd req(m);
    if (m > 0) req.noalias() = At.transpose() * weq;
    req -= b;
    bool feasible = weq.allFinite();
    for (Eigen::Index i = 0; i < m && feasible; ++i) feasible = !(std::isfinite(b(i)) && req(i) > feas_tol);
    if (feasible) {
      w = weq;
      r = req;
    } else {
      ws.Clear();
      std::fill(in.begin(), in.end(), 0);
    }
  }
  if (start && !start->active.empty() && ws.size() == 0) {
    Eigen::VectorXd wx = L_.transpose() * start->x, rx(m);
    if (m > 0) rx.noalias() = At.transpose() * wx;
    rx -= b;
    bool feasible = true;
    for (Eigen::Index i = 0; i < m && feasible; ++i) feasible = !(std::isfinite(b(i)) && rx(i) > feas_tol);
    if (feasible) {
      w = wx;
      r = rx;
      for (int i : start->active) {
        if (i < 0 || i >= m || in[static_cast<std::size_t>(i)]) continue;
        if (!std::isfinite(b(i)) || std::abs(r(i)) > feas_tol) continue;
        if (ws.Add(i, At.col(i))) in[static_cast<std::size_t>(i)] = 1;
      }
    }
  }
  auto remove = [&](Eigen::Index j) {
    in[static_cast<std::size_t>(ws.rows()[static_cast<std::size_t>(j)])] = 0;
    ws.Remove(j);
  };
  auto finish = [&](QpStatus status, std::string message, int iterations, const Eigen::VectorXd& lambda_w) {
    res.status = status;
    res.message = std::move(message);
    res.x = L_.transpose().triangularView<Eigen::Upper>().solve(w);
    res.lambda = Eigen::VectorXd::Zero(m);
    for (Eigen::Index k = 0; k < lambda_w.size() && k < ws.size(); ++k)
      res.lambda(ws.rows()[static_cast<std::size_t>(k)]) = std::max(0.0, lambda_w(k));
    res.active = ws.rows();
    std::sort(res.active.begin(), res.active.end());
    res.iterations = iterations;
    // The KKT residual (KktResidual) from what the solver has: H x + g + Aᵀλ = L (w + ḡ + Āᵀλ),
    // with λ nonzero on the working set only; A x − b = Ā w − b, computed again.
    Eigen::VectorXd v = w + gb;
    for (int i : ws.rows()) v += res.lambda(i) * At.col(i);
    double rmax = (L_.triangularView<Eigen::Lower>() * v).lpNorm<Eigen::Infinity>();
    if (m > 0) {
      if (iterations > 0) {  // (else r was computed from this w)
        r.noalias() = At.transpose() * w;
        r -= b;
      }
      for (Eigen::Index i = 0; i < m; ++i)
        if (std::isfinite(b(i))) rmax = std::max({rmax, r(i), std::abs(res.lambda(i) * r(i))});
    }
    res.residual = rmax;
    (void)A;
    if (fixed_a && status == QpStatus::kOptimal) {
      auto f = std::make_shared<WorkingSetFactor>();
      ws.Save(f.get());
      f->owner = this;
      f->generation = generation_;
      res.factor = std::move(f);
    }
    return res;
  };

  Eigen::VectorXd p(n), ap(m), mu, c(n);
  // ---- Feasibility phase: minimize the sum of the violated constraints.
  int it = 0;
  for (;; ++it) {
    c.setZero();
    bool violated = false;
    for (Eigen::Index i = 0; i < m; ++i)
      if (std::isfinite(b(i)) && r(i) > feas_tol) {
        c += At.col(i);
        violated = true;
      }
    if (!violated) break;
    if (it >= options.max_iterations) {
      res.phase1_iterations = it;
      return finish(QpStatus::kIterationLimit,
                    "the feasibility phase did not find a feasible point within " +
                        std::to_string(options.max_iterations) + " iterations",
                    it, Eigen::VectorXd());
    }
    // The steepest descent of the sum in the working set's null space.
    ws.Project(c, &p);
    if (p.lpNorm<Eigen::Infinity>() <= 1e-12 * std::max(1.0, c.lpNorm<Eigen::Infinity>())) {
      // Stationary in the working set: leave the row whose multiplier says leaving it
      // descends; none: the sum of violations is at its minimum, and it is positive.
      ws.Multipliers(c, &mu);
      Eigen::Index j = -1;
      double best = 1e-12 * std::max(1.0, c.lpNorm<Eigen::Infinity>());
      for (Eigen::Index k = 0; k < mu.size(); ++k)
        if (mu(k) > best) best = mu(k), j = k;
      if (j < 0) {
        res.phase1_iterations = it + 1;
        return finish(QpStatus::kInfeasible, "no point satisfies the constraints (the sum of violations has a positive minimum)",
                      it + 1, Eigen::VectorXd());
      }
      remove(j);
      continue;
    }
    // Along p: stop where a satisfied row would be violated, or where the slope of the sum
    // (which rises as violated rows become satisfied) is no longer negative.
    if (m > 0) ap.noalias() = At.transpose() * p;
    const double pn = p.norm();
    double block_alpha = kInf;
    int block = -1;
    std::vector<std::pair<double, int>> breaks;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (!std::isfinite(b(i)) || in[static_cast<std::size_t>(i)]) continue;
      const double eps = 1e-10 * anorm(i) * pn;
      if (r(i) > feas_tol) {
        if (ap(i) < -eps) breaks.emplace_back(-r(i) / ap(i), static_cast<int>(i));
      } else if (ap(i) > eps) {
        const double a = std::max(-r(i), 0.0) / ap(i);
        if (a < block_alpha) block_alpha = a, block = static_cast<int>(i);
      }
    }
    std::sort(breaks.begin(), breaks.end());
    double slope = c.dot(p), alpha = block_alpha;
    int add = block;
    for (const auto& [a, i] : breaks) {
      if (a >= block_alpha) break;
      slope -= ap(i);
      if (slope >= 0) {
        alpha = a;
        add = i;
        break;
      }
    }
    if (!std::isfinite(alpha)) {  // only by rounding: go to the last breakpoint
      if (breaks.empty()) {
        res.phase1_iterations = it + 1;
        return finish(QpStatus::kInfeasible, "no point satisfies the constraints", it + 1, Eigen::VectorXd());
      }
      alpha = breaks.back().first;
      add = breaks.back().second;
    }
    w += alpha * p;
    r += alpha * ap;
    if (add >= 0 && ws.Add(add, At.col(add))) in[static_cast<std::size_t>(add)] = 1;
  }
  res.phase1_iterations = it;
  // The feasibility phase's working set holds the rows it stopped on, which have little to do
  // with the optimum's: the optimality phase starts from the feasible point without them (the
  // rows it lies on block the first steps at once if they must).
  if (res.phase1_iterations > 0) {
    ws.Clear();
    std::fill(in.begin(), in.end(), 0);
  }

  // ---- Optimality phase: feasible iterates, one equality-constrained step per iteration.
  Eigen::VectorXd grad(n), lam;
  for (;; ++it) {
    grad = w + gb;
    ws.Project(grad, &p);
    if (p.lpNorm<Eigen::Infinity>() <= tol * (1 + w.lpNorm<Eigen::Infinity>())) {
      ws.Multipliers(grad, &lam);
      lam = -lam;
      Eigen::Index j = -1;
      double most = -tol * (1 + grad.lpNorm<Eigen::Infinity>());
      for (Eigen::Index k = 0; k < lam.size(); ++k)
        if (lam(k) < most) most = lam(k), j = k;
      if (j < 0) return finish(QpStatus::kOptimal, "", it, lam);
      remove(j);
      continue;
    }
    if (it >= options.max_iterations) {
      ws.Multipliers(grad, &lam);
      return finish(QpStatus::kIterationLimit, "", it, -lam);
    }
    if (m > 0) ap.noalias() = At.transpose() * p;
    const double pn = p.norm();
    double alpha = 1;
    int block = -1;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (!std::isfinite(b(i)) || in[static_cast<std::size_t>(i)]) continue;
      // A row nearly orthogonal to p is nearly dependent on the working set: it does not block.
      if (ap(i) <= 1e-10 * anorm(i) * pn) continue;
      const double a = std::max(-r(i), 0.0) / ap(i);
      if (a < alpha) alpha = a, block = static_cast<int>(i);
    }
    w += alpha * p;
    r += alpha * ap;
    if (block >= 0 && ws.Add(block, At.col(block))) in[static_cast<std::size_t>(block)] = 1;
  }
}

// ---- Interior point ----------------------------------------------------------------------------

bool InteriorPointQp::Setup(const Eigen::MatrixXd& H) {
  if (H.rows() != H.cols() || H.size() == 0 || !H.allFinite()) return false;
  if (Eigen::LLT<Eigen::MatrixXd>(H).info() != Eigen::Success) return false;
  H_ = H;
  return true;
}

QpResult InteriorPointQp::Solve(const Eigen::VectorXd& g, const Eigen::MatrixXd& A_all,
                                const Eigen::VectorXd& b_all, const QpOptions& options) const {
  if (const std::string why = CheckProblem(H_, g, A_all, b_all); !why.empty()) return Invalid(why);
  const Eigen::Index n = H_.rows();
  // Rows with b = +inf bound nothing: left out.
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < A_all.rows(); ++i)
    if (std::isfinite(b_all(i))) keep.push_back(i);
  const auto m = static_cast<Eigen::Index>(keep.size());
  Eigen::MatrixXd A(m, n);
  Eigen::VectorXd b(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    A.row(k) = A_all.row(keep[static_cast<std::size_t>(k)]);
    b(k) = b_all(keep[static_cast<std::size_t>(k)]);
  }
  QpResult res;
  auto finish = [&](QpStatus status, const Eigen::VectorXd& x, const Eigen::VectorXd& lam, int it) {
    res.status = status;
    res.x = x;
    res.lambda = Eigen::VectorXd::Zero(A_all.rows());
    for (Eigen::Index k = 0; k < m; ++k) {
      res.lambda(keep[static_cast<std::size_t>(k)]) = lam(k);
      if (lam(k) > 1e-8 * (1 + lam.lpNorm<Eigen::Infinity>())) res.active.push_back(static_cast<int>(keep[static_cast<std::size_t>(k)]));
    }
    res.iterations = it;
    res.residual = KktResidual(H_, g, A_all, b_all, x, res.lambda);
    return res;
  };
  Eigen::VectorXd x = -H_.llt().solve(g);
  if (m == 0) return finish(QpStatus::kOptimal, x, Eigen::VectorXd(), 0);
  const double tol = options.tolerance;
  const double scale_g = 1 + g.lpNorm<Eigen::Infinity>(), scale_b = 1 + b.lpNorm<Eigen::Infinity>();
  // The start (Gertz and Wright's heuristic): from s = λ = 1, one affine-scaling step, then
  // s and λ moved away from zero.
  Eigen::VectorXd s = Eigen::VectorXd::Ones(m), lam = Eigen::VectorXd::Ones(m);
  {
    const Eigen::VectorXd rd = H_ * x + g + A.transpose() * lam, rp = A * x + s - b;
    Eigen::MatrixXd M = H_;
    M.noalias() += A.transpose() * A;  // λ/s = 1
    const Eigen::LDLT<Eigen::MatrixXd> f(M);
    const Eigen::VectorXd rc = s.cwiseProduct(lam);
    const Eigen::VectorXd dx = f.solve(-rd - A.transpose() * (rp - rc));
    const Eigen::VectorXd dl = A * dx + rp - rc;
    const Eigen::VectorXd ds = -(rc + dl);
    if (dx.allFinite() && dl.allFinite()) {
      x += dx;
      s = (s + ds).cwiseAbs().cwiseMax(1.0);
      lam = (lam + dl).cwiseAbs().cwiseMax(1.0);
    }
  }
  const double a_norm = std::max(1.0, A.cwiseAbs().maxCoeff());
  auto max_step = [](const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
    double a = 1;
    for (Eigen::Index i = 0; i < v.size(); ++i)
      if (dv(i) < 0) a = std::min(a, -v(i) / dv(i));
    return a;
  };
  for (int it = 0; it < options.max_iterations; ++it) {
    const Eigen::VectorXd rd = H_ * x + g + A.transpose() * lam;
    const Eigen::VectorXd rp = A * x + s - b;
    const double mu = s.dot(lam) / static_cast<double>(m);
    if (rd.lpNorm<Eigen::Infinity>() <= tol * scale_g && rp.lpNorm<Eigen::Infinity>() <= tol * scale_b &&
        mu <= tol * scale_b)
      return finish(QpStatus::kOptimal, x, lam, it);
    // Infeasibility: λ grows without bound along a ray y ≥ 0 with Aᵀy = 0 and bᵀy < 0 (Farkas).
    // A feasible point x̄ would give bᵀy ≥ x̄ᵀAᵀy ≥ −‖x̄‖ ‖Aᵀy‖: a bᵀy far below that is proof.
    if (lam.lpNorm<Eigen::Infinity>() > 1e8 * scale_g) {
      const Eigen::VectorXd y = lam / lam.lpNorm<1>();
      const double aty = (A.transpose() * y).lpNorm<1>();
      if (aty <= 1e-6 * a_norm && -b.dot(y) > 1e3 * aty * (1 + x.lpNorm<Eigen::Infinity>()) + 1e-9 * scale_b) {
        res.message = "no point satisfies the constraints (a Farkas certificate was found)";
        return finish(QpStatus::kInfeasible, x, lam, it);
      }
    }
    // The Newton system [H Aᵀ; A −D⁻¹] [dx; dλ] = [−r_d; −r_p + Λ⁻¹ r_c], D = Λ S⁻¹. First by
    // the normal equations (H + Aᵀ D A) dx = −r_d + Aᵀ D (−r_p + Λ⁻¹ r_c), dλ = D (A dx − …):
    // an n × n Cholesky factorization. When more rows are active than there are variables, λ/s
    // grows without bound on them and the normal equations lose accuracy: a direction whose
    // first block row of the augmented system is not met to 1e-9 is computed again from the
    // augmented system itself (an LU factorization of n + m rows).
    const Eigen::VectorXd d = lam.cwiseQuotient(s);
    Eigen::MatrixXd M = H_;
    M.noalias() += A.transpose() * d.asDiagonal() * A;
    const Eigen::LLT<Eigen::MatrixXd> normal(M);
    bool use_normal = normal.info() == Eigen::Success;
    std::unique_ptr<Eigen::PartialPivLU<Eigen::MatrixXd>> lu;
    auto augmented = [&]() -> const Eigen::PartialPivLU<Eigen::MatrixXd>& {
      if (!lu) {
        Eigen::MatrixXd K(n + m, n + m);
        K.topLeftCorner(n, n) = H_;
        K.topRightCorner(n, m) = A.transpose();
        K.bottomLeftCorner(m, n) = A;
        K.bottomRightCorner(m, m) = (-s.cwiseQuotient(lam)).asDiagonal();
        lu = std::make_unique<Eigen::PartialPivLU<Eigen::MatrixXd>>(K);
      }
      return *lu;
    };
    auto direction = [&](const Eigen::VectorXd& rc, Eigen::VectorXd* dx, Eigen::VectorXd* dl, Eigen::VectorXd* ds) {
      const Eigen::VectorXd r2 = -rp + rc.cwiseQuotient(lam);
      bool done = false;
      if (use_normal) {
        *dx = normal.solve(-rd + A.transpose() * d.cwiseProduct(r2));
        *dl = d.cwiseProduct(A * *dx - r2);
        const Eigen::VectorXd e = H_ * *dx + A.transpose() * *dl + rd;
        done = dx->allFinite() && dl->allFinite() &&
               e.lpNorm<Eigen::Infinity>() <= 1e-9 * (1 + rd.lpNorm<Eigen::Infinity>() + (A.transpose() * *dl).lpNorm<Eigen::Infinity>());
        if (!done) use_normal = false;  // for the corrector too
      }
      if (!done) {
        Eigen::VectorXd rhs(n + m);
        rhs.head(n) = -rd;
        rhs.tail(m) = r2;
        const Eigen::VectorXd sol = augmented().solve(rhs);
        *dx = sol.head(n);
        *dl = sol.tail(m);
      }
      *ds = -(rc + s.cwiseProduct(*dl)).cwiseQuotient(lam);
    };
    Eigen::VectorXd dx, dl, ds;
    direction(s.cwiseProduct(lam), &dx, &dl, &ds);  // the affine (predictor) step
    const double a_aff = std::min(max_step(s, ds), max_step(lam, dl));
    const double mu_aff = (s + a_aff * ds).dot(lam + a_aff * dl) / static_cast<double>(m);
    const double sigma = std::pow(mu_aff / mu, 3);
    const Eigen::VectorXd rc = s.cwiseProduct(lam) + ds.cwiseProduct(dl) - Eigen::VectorXd::Constant(m, sigma * mu);
    direction(rc, &dx, &dl, &ds);  // the corrector
    const double a = std::min(1.0, 0.995 * std::min(max_step(s, ds), max_step(lam, dl)));
    x += a * dx;
    s += a * ds;
    lam += a * dl;
    if (!x.allFinite() || !lam.allFinite()) {
      res.message = "the iterates are no longer finite";
      return finish(QpStatus::kIterationLimit, x, lam.cwiseMax(0.0).cwiseMin(1e300), it + 1);
    }
  }
  res.message = "no convergence within " + std::to_string(options.max_iterations) + " iterations";
  return finish(QpStatus::kIterationLimit, x, lam, options.max_iterations);
}

}  // namespace gradeflow::mpc

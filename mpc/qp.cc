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

/// What a solve works in, kept between solves so that it is allocated once: the working set's
/// factorization (Q, R and the rows in its order), the iterates and the two factors handed out
/// in turn as QpResult::factor.
struct ActiveSetQp::Workspace {
  Eigen::MatrixXd Q, R;
  Eigen::VectorXd v, y;
  std::vector<int> rows;
  bool changed{false};  ///< the working set changed since it was loaded from a start's factor
  Eigen::VectorXd gb, w, r, weq, req, p, ap, c, grad, lam, mu, vres, lvres;
  std::vector<char> in;
  std::vector<double> bw;
  std::vector<std::pair<double, int>> breaks;
  Eigen::MatrixXd At, Ab;  ///< Solve(g, A, b): this call's A, in w
  Eigen::VectorXd anorm;
  std::shared_ptr<WorkingSetFactor> slots[2];
};

void ActiveSetQp::WorkspaceDeleter::operator()(Workspace* w) const { delete w; }

ActiveSetQp::ActiveSetQp() : work_(new Workspace) {}
ActiveSetQp::~ActiveSetQp() = default;
ActiveSetQp::ActiveSetQp(const ActiveSetQp& o)
    : H_(o.H_), llt_(o.llt_), L_(o.L_), Li_(o.Li_), A_(o.A_), At_(o.At_), Ab_(o.Ab_), anorm_(o.anorm_), generation_(o.generation_),
      work_(new Workspace) {}
ActiveSetQp& ActiveSetQp::operator=(const ActiveSetQp& o) {
  if (this != &o) {
    H_ = o.H_;
    llt_ = o.llt_;
    L_ = o.L_;
    Li_ = o.Li_;
    A_ = o.A_;
    At_ = o.At_;
    Ab_ = o.Ab_;
    anorm_ = o.anorm_;
    generation_ = std::max(generation_, o.generation_) + 1;  // (no factor of the old constraints is used)
    work_.reset(new Workspace);
  }
  return *this;
}
ActiveSetQp::ActiveSetQp(ActiveSetQp&& o) noexcept = default;
ActiveSetQp& ActiveSetQp::operator=(ActiveSetQp&& o) noexcept = default;

bool ActiveSetQp::Setup(const Eigen::MatrixXd& H) {
  if (H.rows() != H.cols() || H.size() == 0 || !H.allFinite()) return false;
  if ((H - H.transpose()).cwiseAbs().maxCoeff() > 1e-10 * std::max(1.0, H.cwiseAbs().maxCoeff())) return false;
  llt_.compute(H);
  if (llt_.info() != Eigen::Success) return false;
  H_ = H;
  L_ = llt_.matrixL();
  Li_ = Eigen::MatrixXd::Identity(H.rows(), H.cols());
  L_.triangularView<Eigen::Lower>().solveInPlace(Li_);
  A_.resize(0, 0);
  At_.resize(0, 0);
  Ab_.resize(0, 0);
  if (!work_) work_.reset(new Workspace);
  return true;
}

bool ActiveSetQp::SetConstraints(const Eigen::MatrixXd& A) {
  if (H_.size() == 0 || (A.rows() > 0 && A.cols() != H_.rows()) || !A.allFinite()) return false;
  A_ = A.rows() > 0 ? A : Eigen::MatrixXd(0, H_.rows());
  ++generation_;
  At_ = A_.transpose();
  if (At_.cols() > 0) L_.triangularView<Eigen::Lower>().solveInPlace(At_);  // L⁻¹ Aᵀ: the rows in w = Lᵀ x
  Ab_ = At_.transpose();
  anorm_ = At_.colwise().norm().transpose();
  return true;
}

QpResult ActiveSetQp::Solve(const Eigen::VectorXd& g, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                            const Start* start, const QpOptions& options) const {
  if (const std::string why = CheckProblem(H_, g, A, b); !why.empty()) return Invalid(why);
  Workspace& k = *work_;
  k.At = A.transpose();
  if (k.At.cols() > 0) L_.triangularView<Eigen::Lower>().solveInPlace(k.At);
  k.Ab = k.At.transpose();
  k.anorm = k.At.colwise().norm().transpose();
  QpResult res;
  Run(g, k.At, k.Ab, k.anorm, false, b, start, options, &res);
  return res;
}

QpResult ActiveSetQp::Solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const Start* start,
                            const QpOptions& options) const {
  QpResult res;
  Solve(g, b, start, options, &res);
  return res;
}

void ActiveSetQp::Solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const Start* start,
                        const QpOptions& options, QpResult* out) const {
  // A was checked by SetConstraints: only g and b here.
  auto invalid = [&](std::string why) { *out = Invalid(std::move(why)); };
  if (H_.size() == 0) return invalid("the solver is not set up (no Hessian)");
  if (At_.rows() != H_.rows()) return invalid("SetConstraints was not called");
  if (g.size() != H_.rows())
    return invalid("g has " + std::to_string(g.size()) + " entries, H is " + std::to_string(H_.rows()) + "x" +
                   std::to_string(H_.rows()));
  if (b.size() != A_.rows())
    return invalid("A has " + std::to_string(A_.rows()) + " rows, b " + std::to_string(b.size()) + " entries");
  if (!g.allFinite()) return invalid("g has an entry that is not finite");
  for (Eigen::Index i = 0; i < b.size(); ++i)
    if (std::isnan(b(i)) || b(i) == -kInf) return invalid("b[" + std::to_string(i) + "] is not a number or -inf");
  Run(g, At_, Ab_, anorm_, true, b, start, options, out);
}

namespace {

/// The working set's rows (columns of Āᵀ) as N = Q [R; 0], Q orthogonal, updated by Givens
/// rotations when a row enters or leaves (Gill, Golub, Murray and Saunders 1974): O(n²) each,
/// instead of a factorization per iteration. It works in storage it is given (the solver's
/// workspace), so that it allocates nothing once that has its sizes.
class WorkingSet {
 public:
  WorkingSet(Eigen::Index n, Eigen::MatrixXd& Q, Eigen::MatrixXd& R, Eigen::VectorXd& v, Eigen::VectorXd& y,
             std::vector<int>& rows, bool& changed)
      : Q_(Q), R_(R), v_(v), y_(y), rows_(rows), changed_(changed) {
    Q_.resize(n, n);
    R_.resize(n, n);
    v_.resize(n);
    y_.resize(n);
    Clear();
  }
  void Load(const WorkingSetFactor& f) {
    Q_ = f.Q;
    R_ = f.R;
    rows_ = f.rows;
    changed_ = false;
    basis_ = true;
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
    if (!basis_) {  // (an empty set's basis is any orthogonal Q: made when the first row enters)
      Q_.setIdentity();
      R_.setZero();
      basis_ = true;
    }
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
    changed_ = true;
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
    changed_ = true;
  }
  /// The minimizer of ½ wᵀw + ḡᵀw with the working set's rows as equalities (= bW, in the order
  /// of rows()): Q₁ R⁻ᵀ bW − Z Zᵀ ḡ.
  void EqualityPoint(const Eigen::VectorXd& gb, const Eigen::Ref<const Eigen::VectorXd>& bW, Eigen::VectorXd* w) {
    const Eigen::Index n = Q_.rows(), k = size();
    if (k == 0) {
      *w = -gb;
      return;
    }
    {
      auto y1 = y_.head(k);
      y1 = bW;
      R_.topLeftCorner(k, k).transpose().triangularView<Eigen::Lower>().solveInPlace(y1);
      w->noalias() = Q_.leftCols(k) * y1;
    }
    if (k < n) {
      v_.head(n - k).noalias() = Q_.rightCols(n - k).transpose() * gb;
      w->noalias() -= Q_.rightCols(n - k) * v_.head(n - k);
    }
  }
  void Clear() {
    rows_.clear();
    changed_ = true;
    basis_ = false;
  }
  /// −Z Zᵀ d: d's part orthogonal to the working set's rows, negated.
  void Project(const Eigen::VectorXd& d, Eigen::VectorXd* p) {
    const Eigen::Index n = Q_.rows(), k = size();
    if (k >= n) {
      p->setZero(n);
      return;
    }
    if (k == 0) {  // Z Zᵀ = I
      *p = -d;
      return;
    }
    v_.head(n - k).noalias() = Q_.rightCols(n - k).transpose() * d;
    p->noalias() = -Q_.rightCols(n - k) * v_.head(n - k);
  }
  /// The least-squares multipliers μ of d ≈ N μ: R⁻¹ Q₁ᵀ d, in mu's first size() entries (mu
  /// keeps n entries, so that its storage is not made again as the set grows and shrinks).
  void Multipliers(const Eigen::VectorXd& d, Eigen::VectorXd* mu) {
    const Eigen::Index k = size();
    mu->resize(Q_.rows());
    if (k == 0) return;
    auto head = mu->head(k);
    head.noalias() = Q_.leftCols(k).transpose() * d;
    R_.topLeftCorner(k, k).triangularView<Eigen::Upper>().solveInPlace(head);
  }

 private:
  Eigen::MatrixXd& Q_;
  Eigen::MatrixXd& R_;
  Eigen::VectorXd& v_;
  Eigen::VectorXd& y_;
  std::vector<int>& rows_;
  bool& changed_;
  bool basis_{false};  ///< Q and R hold a factorization (else the set is empty: Q is made by Add)
};

/// r = Ā w − b (≤ 0 where a row holds).
void Slacks(const Eigen::MatrixXd& Ab, const Eigen::VectorXd& w, const Eigen::VectorXd& b, Eigen::VectorXd* r) {
  r->resize(b.size());
  if (b.size() > 0) r->noalias() = Ab * w;
  *r -= b;
}

}  // namespace

void ActiveSetQp::Run(const Eigen::VectorXd& g, const Eigen::MatrixXd& At, const Eigen::MatrixXd& Ab,
                      const Eigen::VectorXd& anorm, bool fixed_a, const Eigen::VectorXd& b, const Start* start,
                      const QpOptions& options, QpResult* out) const {
  // In w = Lᵀ x the problem is min ½ wᵀw + ḡᵀw, Ā w ≤ b, with ḡ = L⁻¹ g, Āᵀ = At and Ā = Ab.
  const Eigen::Index n = H_.rows(), m = At.cols();
  if (start && start->x.size() != n) {
    *out = Invalid("the start has " + std::to_string(start->x.size()) + " entries, not " + std::to_string(n));
    return;
  }
  if (start && !start->x.allFinite()) {
    *out = Invalid("the start is not finite");
    return;
  }
  Workspace& k = *work_;
  QpResult& res = *out;
  res.factor.reset();  // (before a slot is chosen: it may hold one)
  res.message.clear();
  res.phase1_iterations = 0;
  const double tol = options.tolerance;
  // (Rows with b = +inf bound nothing. Usually there are none: then the checks over all rows
  // are whole-vector operations.)
  const bool finite_b = b.allFinite();
  const double scale_b = 1 + (m == 0 ? 0.0 : finite_b ? b.cwiseAbs().maxCoeff() : b.cwiseAbs().cwiseMin(1e300).maxCoeff());
  const double feas_tol = tol * scale_b;
  Eigen::VectorXd& gb = k.gb;
  gb.noalias() = Li_.triangularView<Eigen::Lower>() * g;

  Eigen::VectorXd& w = k.w;
  Eigen::VectorXd& r = k.r;  // Ā w − b: ≤ 0 where satisfied
  w = -gb;  // the unconstrained minimizer
  Slacks(Ab, w, b, &r);
  std::vector<char>& in = k.in;
  in.assign(static_cast<std::size_t>(m), 0);
  WorkingSet ws(n, k.Q, k.R, k.v, k.y, k.rows, k.changed);
  auto feasible_at = [&](const Eigen::VectorXd& rr) {
    if (finite_b) return m == 0 || rr.maxCoeff() <= feas_tol;
    for (Eigen::Index i = 0; i < m; ++i)
      if (std::isfinite(b(i)) && rr(i) > feas_tol) return false;
    return true;
  };

  // A start: first the minimizer with its working set's rows as equalities (the previous
  // sample's active set usually is this sample's, or nearly: then the optimality phase has
  // little or nothing left to do; an empty set gives the unconstrained minimizer, as without a
  // start); when that point is not feasible, the start's own point with the rows active there;
  // when that is not feasible either, the unconstrained minimizer (and the feasibility phase
  // from there).
  const WorkingSetFactor* loaded = nullptr;
  if (start && !start->active.empty()) {
    std::vector<double>& bw = k.bw;
    bw.clear();
    const WorkingSetFactor* f = start->factor.get();
    if (fixed_a && f && f->owner == this && f->generation == generation_ && f->rows.size() == start->active.size() &&
        f->Q.rows() == n && std::is_permutation(f->rows.begin(), f->rows.end(), start->active.begin())) {
      ws.Load(*f);  // the previous solution's factorization, as it was
      loaded = f;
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
    ws.EqualityPoint(gb, Eigen::Map<const Eigen::VectorXd>(bw.data(), static_cast<Eigen::Index>(bw.size())), &k.weq);
    Slacks(Ab, k.weq, b, &k.req);
    if (k.weq.allFinite() && feasible_at(k.req)) {
      w.swap(k.weq);
      r.swap(k.req);
    } else {
      ws.Clear();
      loaded = nullptr;
      std::fill(in.begin(), in.end(), 0);
    }
  }
  if (start && !start->active.empty() && ws.size() == 0) {
    k.weq.noalias() = L_.transpose() * start->x;
    Slacks(Ab, k.weq, b, &k.req);
    if (feasible_at(k.req)) {
      w.swap(k.weq);
      r.swap(k.req);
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
  auto finish = [&](QpStatus status, std::string message, int iterations, const Eigen::VectorXd* lambda_w,
                    bool negate) {
    res.status = status;
    res.message = std::move(message);
    res.x.noalias() = Li_.transpose().triangularView<Eigen::Upper>() * w;
    res.lambda.setZero(m);
    const Eigen::Index nl = lambda_w ? lambda_w->size() : 0;
    for (Eigen::Index j = 0; j < nl && j < ws.size(); ++j) {
      const double l = negate ? -(*lambda_w)(j) : (*lambda_w)(j);
      res.lambda(ws.rows()[static_cast<std::size_t>(j)]) = std::max(0.0, l);
    }
    res.active = ws.rows();
    std::sort(res.active.begin(), res.active.end());
    res.iterations = iterations;
    // The KKT residual (KktResidual) from what the solver has: H x + g + Aᵀλ = L (w + ḡ + Āᵀλ),
    // with λ nonzero on the working set only; A x − b = Ā w − b, computed again.
    Eigen::VectorXd& v = k.vres;
    v = w + gb;
    for (int i : ws.rows()) v += res.lambda(i) * At.col(i);
    k.lvres.noalias() = L_.triangularView<Eigen::Lower>() * v;
    double rmax = k.lvres.lpNorm<Eigen::Infinity>();
    if (m > 0) {
      if (iterations > 0) Slacks(Ab, w, b, &r);  // (else r was computed from this w)
      if (finite_b) {
        rmax = std::max({rmax, r.maxCoeff(), res.lambda.cwiseProduct(r).cwiseAbs().maxCoeff()});
      } else {
        for (Eigen::Index i = 0; i < m; ++i)
          if (std::isfinite(b(i))) rmax = std::max({rmax, r(i), std::abs(res.lambda(i) * r(i))});
      }
    }
    res.residual = rmax;
    if (fixed_a && status == QpStatus::kOptimal && ws.size() > 0) {
      if (loaded && !k.changed) {
        res.factor = start->factor;  // the start's working set, unchanged
      } else {
        // A slot no one else holds is written again in place; else a new one.
        std::shared_ptr<WorkingSetFactor> f;
        for (auto& slot : k.slots) {
          if (!slot) slot = std::make_shared<WorkingSetFactor>();
          if (slot.use_count() == 1) {
            f = slot;
            break;
          }
        }
        if (!f) f = std::make_shared<WorkingSetFactor>();
        ws.Save(f.get());
        f->owner = this;
        f->generation = generation_;
        res.factor = std::move(f);
      }
    }
  };

  Eigen::VectorXd &p = k.p, &ap = k.ap, &mu = k.mu, &c = k.c;
  p.resize(n);
  ap.resize(m);
  c.resize(n);
  // ---- Feasibility phase: minimize the sum of the violated constraints.
  int it = 0;
  for (;; ++it) {
    if (feasible_at(r)) break;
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
                    it, nullptr, false);
    }
    // The steepest descent of the sum in the working set's null space.
    ws.Project(c, &p);
    if (p.lpNorm<Eigen::Infinity>() <= 1e-12 * std::max(1.0, c.lpNorm<Eigen::Infinity>())) {
      // Stationary in the working set: leave the row whose multiplier says leaving it
      // descends; none: the sum of violations is at its minimum, and it is positive.
      ws.Multipliers(c, &mu);
      Eigen::Index j = -1;
      double best = 1e-12 * std::max(1.0, c.lpNorm<Eigen::Infinity>());
      for (Eigen::Index q = 0; q < ws.size(); ++q)
        if (mu(q) > best) best = mu(q), j = q;
      if (j < 0) {
        res.phase1_iterations = it + 1;
        return finish(QpStatus::kInfeasible,
                      "no point satisfies the constraints (the sum of violations has a positive minimum)", it + 1,
                      nullptr, false);
      }
      remove(j);
      continue;
    }
    // Along p: stop where a satisfied row would be violated, or where the slope of the sum
    // (which rises as violated rows become satisfied) is no longer negative.
    if (m > 0) ap.noalias() = Ab * p;
    const double pn = p.norm();
    double block_alpha = kInf;
    int block = -1;
    auto& breaks = k.breaks;
    breaks.clear();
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
        return finish(QpStatus::kInfeasible, "no point satisfies the constraints", it + 1, nullptr, false);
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
  Eigen::VectorXd &grad = k.grad, &lam = k.lam;
  for (;; ++it) {
    grad = w + gb;
    ws.Project(grad, &p);
    if (p.lpNorm<Eigen::Infinity>() <= tol * (1 + w.lpNorm<Eigen::Infinity>())) {
      ws.Multipliers(grad, &lam);
      lam = -lam;
      Eigen::Index j = -1;
      double most = -tol * (1 + grad.lpNorm<Eigen::Infinity>());
      for (Eigen::Index q = 0; q < ws.size(); ++q)
        if (lam(q) < most) most = lam(q), j = q;
      if (j < 0) return finish(QpStatus::kOptimal, "", it, &lam, false);
      remove(j);
      continue;
    }
    if (it >= options.max_iterations) {
      ws.Multipliers(grad, &lam);
      return finish(QpStatus::kIterationLimit, "", it, &lam, true);
    }
    if (m > 0) ap.noalias() = Ab * p;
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

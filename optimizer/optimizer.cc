#include "optimizer/optimizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include <Eigen/Dense>
#include <nlopt.h>

#include "optimizer/nlopt_handle.h"
#include "optimizer/sensitivity.h"
#include "plants/registry.h"

namespace gradeflow::optimizer {

const char* StatusName(Status s) {
  switch (s) {
    case Status::kNotSolved: return "not solved";
    case Status::kConverged: return "converged";
    case Status::kNotConverged: return "not converged";
    case Status::kInfeasible: return "infeasible";
  }
  return "?";
}

const char* OptimizerVersion() { return "gradeflow-optimizer 0.1.0"; }

std::string Solution::BriefReport() const {
  char b[320];
  std::snprintf(b, sizeof b, "%s: cost %.8f, max terminal residual %.2e, %d evaluations, %ld integrations, %.3f s",
                StatusName(status), cost, max_residual, iterations, integrations, timings.total);
  return b;
}

namespace {

using internal::Evaluation;
using internal::Parameterization;
using internal::Simulator;

double Seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

/// The one place NLopt's return codes become text.
const char* NloptName(nlopt_result r) {
  switch (r) {
    case NLOPT_FAILURE: return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS: return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY: return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED: return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP: return "NLOPT_FORCED_STOP";
    case NLOPT_SUCCESS: return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: return "NLOPT_UNKNOWN";
  }
}

/// First-order optimality accepted as convergence when the solver stopped for another reason
/// (e.g. its evaluation limit while crawling along a flat valley): ‖∇L‖∞ in scaled variables.
constexpr double kKktTolerance = 1e-6;
/// The KKT residual at which a running NLopt solve is stopped as finished (Nlp::CheckFirstOrder):
/// the same. What SLSQP still gains from there is of order ‖∇L‖² — on Table 3.3's PWL-4, 1e-12
/// in cost against its own end one evaluation later (at 0.1·kKktTolerance it took that step).
constexpr double kKktStop = kKktTolerance;

/// The code of a name from NloptName (NLOPT_FAILURE for anything else).
nlopt_result NloptFromName(const std::string& name);

/// A normal stop: the solver believes it is at a (local) optimum.
bool NormalStop(nlopt_result r) {
  return r == NLOPT_SUCCESS || r == NLOPT_FTOL_REACHED || r == NLOPT_XTOL_REACHED ||
         r == NLOPT_STOPVAL_REACHED || r == NLOPT_ROUNDOFF_LIMITED;
}

nlopt_result NloptFromName(const std::string& name) {
  for (nlopt_result r : {NLOPT_FAILURE, NLOPT_INVALID_ARGS, NLOPT_OUT_OF_MEMORY, NLOPT_ROUNDOFF_LIMITED,
                         NLOPT_FORCED_STOP, NLOPT_SUCCESS, NLOPT_STOPVAL_REACHED, NLOPT_FTOL_REACHED,
                         NLOPT_XTOL_REACHED, NLOPT_MAXEVAL_REACHED, NLOPT_MAXTIME_REACHED})
    if (name == NloptName(r)) return r;
  return NLOPT_FAILURE;
}

/// The NLP in scaled variables y: values (v − lo)/(hi − lo) in [0, 1]; segment lengths
/// d/tf in [min_segment/tf, 1], whose sum is 1 per time group (an equality constraint); the
/// breakpoints are t_k = tf·Σ_{i<k} d_i / Σ_i d_i, smooth and ordered even where that sum is off.
class Nlp {
 public:
  Nlp(const plants::Plant& plant, const Problem& problem, const Parameterization& par, Simulator* sim,
      const Eigen::VectorXd& xf, const Eigen::VectorXd& u_old, const SolveOptions& options)
      : problem_(problem), par_(par), sim_(sim), xf_(xf), options_(options) {
    const double tf = par.horizon();
    p_fixed_ = par.NaiveStart(u_old);
    for (int j = 0; j < par.num_controls(); ++j) {
      const auto& c = par.control(j);
      for (int i = 0; i < c.num_values; ++i) {
        const int pi = c.value_offset + i;
        if (problem.u0_fixed && i == 0) {
          p_fixed_(pi) = std::clamp(u_old(j), c.lo, c.hi);
          continue;
        }
        const double vs = (c.hi - c.lo) * ValueScale();
        value_vars_.push_back({pi, static_cast<int>(lo_.size()), c.lo, c.hi, vs});
        lo_.push_back(0);
        hi_.push_back((c.hi - c.lo) / vs);
      }
    }
    for (const auto& g : par.groups()) {
      GroupVars gv;
      gv.first = static_cast<int>(lo_.size());
      bool steps = true;
      for (int j : g.controls) steps = steps && par.control(j).order == 0;
      gv.ts = steps ? kStepTimeScale : 1.0;
      gv.segments = g.segments;
      gv.offset = g.offset;
      for (int k = 0; k < g.segments; ++k) {
        lo_.push_back(gv.ts * std::min(problem.min_segment / tf, 1.0 / g.segments));
        hi_.push_back(gv.ts);
      }
      groups_.push_back(gv);
    }
    ny_ = static_cast<int>(lo_.size());
    for (int i = 0; i < plant.num_states(); ++i) {
      bool on = problem.terminal_states.empty();
      for (const auto& s : problem.terminal_states) on = on || s == plant.states()[i].name;
      if (on) terminal_.push_back(i);
    }
    // Continuity of ramps with jumps, if asked: end of segment k = start of segment k+1.
    if (problem.continuity_constraints)
      for (int j = 0; j < par.num_controls(); ++j) {
        const auto& c = par.control(j);
        if (c.order != 1 || c.continuous) continue;
        for (int k = 0; k + 1 < c.segments; ++k) {
          int a = 0, b = 0, a2 = 0, b2 = 0;
          par.SegmentValueIndex(j, k, &a, &b);
          par.SegmentValueIndex(j, k + 1, &a2, &b2);
          continuity_.push_back({VarOfParam(b), VarOfParam(a2)});
        }
      }
  }

  int size() const { return ny_; }
  bool free_times() const { return !groups_.empty(); }
  const std::vector<double>& lower() const { return lo_; }
  const std::vector<double>& upper() const { return hi_; }
  const std::vector<int>& terminal() const { return terminal_; }

  /// y from physical parameters p.
  std::vector<double> ToScaled(const Eigen::VectorXd& p) const {
    std::vector<double> y(static_cast<std::size_t>(ny_));
    for (const auto& v : value_vars_) y[v.var] = std::clamp((p(v.param) - v.lo) / v.scale, 0.0, hi_[v.var]);
    const double tf = par_.horizon();
    for (const auto& g : groups_) {
      double prev = 0;
      for (int k = 0; k < g.segments; ++k) {
        const double t = k + 1 < g.segments ? p(g.offset + k) : tf;
        y[g.first + k] = std::max(g.ts * (t - prev) / tf, lo_[g.first + k]);
        prev = t;
      }
    }
    return y;
  }

  /// p and dp/dy from y.
  Eigen::VectorXd ToPhysical(const double* y, Eigen::MatrixXd* jac) const {
    Eigen::VectorXd p = p_fixed_;
    if (jac) jac->setZero(par_.size(), ny_);
    for (const auto& v : value_vars_) {
      p(v.param) = v.lo + v.scale * y[v.var];
      if (jac) (*jac)(v.param, v.var) = v.scale;
    }
    const double tf = par_.horizon();
    for (const auto& g : groups_) {
      double D = 0;
      for (int k = 0; k < g.segments; ++k) D += y[g.first + k];
      double C = 0;
      for (int k = 1; k < g.segments; ++k) {
        C += y[g.first + k - 1];
        p(g.offset + k - 1) = tf * C / D;
        if (jac)
          for (int i = 0; i < g.segments; ++i)
            (*jac)(g.offset + k - 1, g.first + i) = tf * ((i < k ? D : 0.0) - C) / (D * D);
      }
    }
    return p;
  }

  /// Simulates at y (cached: the objective and the constraints share one simulation).
  const Evaluation& At(const double* y, bool gradients) {
    const bool same = have_ && std::equal(y, y + ny_, y_.begin()) && (have_grad_ || !gradients);
    if (same) return eval_;
    if (tighten_next_) Tighten();
    y_.assign(y, y + ny_);
    p_ = ToPhysical(y, &jac_);
    eval_ = sim_->Evaluate(p_, gradients);
    have_ = true;
    have_grad_ = gradients && eval_.ok;
    ++evaluations_;
    if (eval_.ok) {
      double viol = 0;
      for (int i : terminal_) viol = std::max(viol, std::abs(eval_.x_final(i) - xf_(i)));
      for (const auto& g : groups_) {
        double D = 0;
        for (int k = 0; k < g.segments; ++k) D += y[g.first + k];
        viol = std::max(viol, std::abs(D / g.ts - 1) * par_.horizon());
      }
      last_violation_ = viol;
      if (loose_ && viol < LooseUntil()) tighten_next_ = true;  // from the next new point on
      Track(viol);
      if (options_.progress && !options_.progress({start_, evaluations_, eval_.cost, viol})) stop_ = true;
    }
    return eval_;
  }

  /// The best point so far: the cheapest within tolerance, else the least violating.
  void Track(double viol) {
    const bool feasible = viol <= problem_.terminal_tolerance;
    const bool better = !best_.valid || (feasible && !best_.feasible) ||
                        (feasible == best_.feasible && (feasible ? eval_.cost < best_.cost : viol < best_.violation));
    if (better) best_ = {true, feasible, eval_.cost, viol, y_};
  }

  static double Objective(unsigned n, const double* y, double* grad, void* data) {
    auto* s = static_cast<Nlp*>(data);
    const Evaluation& e = s->At(y, grad != nullptr);
    if (s->stop_) s->ForceStop();
    if (!e.ok) {
      s->failures_++;
      if (grad) std::fill(grad, grad + n, 0.0);
      return std::numeric_limits<double>::max() / 4;  // a failed integration: reject the point
    }
    if (grad) {
      const Eigen::VectorXd g = s->jac_.transpose() * e.dcost;
      for (unsigned i = 0; i < n; ++i) grad[i] = g(i);
      s->CheckFirstOrder();
    }
    return e.cost;
  }

  static void Terminal(unsigned m, double* result, unsigned n, const double* y, double* grad, void* data) {
    auto* s = static_cast<Nlp*>(data);
    const Evaluation& e = s->At(y, grad != nullptr);
    for (unsigned r = 0; r < m; ++r) {
      const int i = s->terminal_[r];
      result[r] = e.ok ? e.x_final(i) - s->xf_(i) : 1e3;
      if (grad) {
        if (e.ok) {
          const Eigen::VectorXd g = s->jac_.transpose() * e.dx_final.row(i).transpose();
          for (unsigned c = 0; c < n; ++c) grad[r * n + c] = g(c);
        } else {
          std::fill(grad + r * n, grad + (r + 1) * n, 0.0);
        }
      }
    }
  }

  struct GroupVars {
    double ts{1};
    int first{0};
    int segments{1};
    int offset{0};
  };
  struct Sum {
    const GroupVars* g;
  };
  static double GroupSum(unsigned n, const double* y, double* grad, void* data) {
    const auto* g = static_cast<const GroupVars*>(data);
    double s = -g->ts;
    if (grad) std::fill(grad, grad + n, 0.0);
    for (int k = 0; k < g->segments; ++k) {
      s += y[g->first + k];
      if (grad) grad[g->first + k] = 1;
    }
    return s;
  }
  struct Link {
    int a{-1}, b{-1};
  };
  static double Continuity(unsigned n, const double* y, double* grad, void* data) {
    const auto* l = static_cast<const Link*>(data);
    if (grad) {
      std::fill(grad, grad + n, 0.0);
      grad[l->a] = 1;
      grad[l->b] = -1;
    }
    return y[l->a] - y[l->b];
  }

  /// Runs one local (or global) solve from y0. @returns the NLopt code; y0 holds the result.
  nlopt_result Run(std::vector<double>* y, int max_evaluations, std::string* error) {
    const nlopt_algorithm alg = [&] {
      switch (problem_.algorithm) {
        case Algorithm::kSlsqp: return NLOPT_LD_SLSQP;
        case Algorithm::kAuglag: return NLOPT_AUGLAG_EQ;
        case Algorithm::kAuglagLbfgs: return NLOPT_AUGLAG;
        case Algorithm::kCobyla: return NLOPT_LN_COBYLA;
        case Algorithm::kIsres: return NLOPT_GN_ISRES;
      }
      return NLOPT_LD_SLSQP;
    }();
    // Owned by the NLP while it runs, so that a callback can stop it (CheckFirstOrder, ForceStop).
    opt_ = NloptHandle(alg, static_cast<unsigned>(ny_));
    if (!opt_) {
      *error = "NLopt could not create the solver";
      return NLOPT_FAILURE;
    }
    nlopt_opt opt = opt_.get();
    nlopt_set_lower_bounds(opt, lo_.data());
    nlopt_set_upper_bounds(opt, hi_.data());
    nlopt_set_min_objective(opt, &Nlp::Objective, this);
    const std::vector<double> tol(terminal_.size(), problem_.terminal_tolerance * 1e-2);
    if (!terminal_.empty())
      nlopt_add_equality_mconstraint(opt, static_cast<unsigned>(terminal_.size()), &Nlp::Terminal, this,
                                     tol.data());
    for (auto& g : groups_) nlopt_add_equality_constraint(opt, &Nlp::GroupSum, &g, 1e-12);
    for (auto& l : continuity_) nlopt_add_equality_constraint(opt, &Nlp::Continuity, &l, 1e-10);
    nlopt_set_ftol_rel(opt, 1e-12);
    nlopt_set_xtol_rel(opt, 1e-10);
    nlopt_set_maxeval(opt, std::max(1, max_evaluations));
    if (problem_.algorithm == Algorithm::kAuglag || problem_.algorithm == Algorithm::kAuglagLbfgs) {
      const NloptHandle local(problem_.algorithm == Algorithm::kAuglag ? NLOPT_LD_SLSQP : NLOPT_LD_LBFGS,
                              static_cast<unsigned>(ny_));
      if (!local) {
        opt_.Reset();
        *error = "NLopt could not create the local solver";
        return NLOPT_FAILURE;
      }
      nlopt_set_ftol_rel(local.get(), 1e-12);
      nlopt_set_xtol_rel(local.get(), 1e-10);
      nlopt_set_maxeval(local.get(), problem_.max_evaluations);
      nlopt_set_local_optimizer(opt, local.get());  // NLopt keeps a copy
    }
    if (problem_.algorithm == Algorithm::kIsres) nlopt_set_population(opt, 0);
    double f = 0;
    const nlopt_result r = nlopt_optimize(opt, y->data(), &f);
    opt_.Reset();
    return r;
  }

  /// Cost gradient g and the Jacobian A and values c of every equality constraint at y.
  bool Linearize(const std::vector<double>& y, double* f, Eigen::VectorXd* g, Eigen::MatrixXd* A,
                 Eigen::VectorXd* c) {
    const Evaluation& e = At(y.data(), true);
    if (!e.ok) return false;
    const int mc = static_cast<int>(terminal_.size() + groups_.size() + continuity_.size());
    *f = e.cost;
    *g = jac_.transpose() * e.dcost;
    A->setZero(mc, ny_);
    c->setZero(mc);
    int r = 0;
    for (int i : terminal_) {
      A->row(r) = (jac_.transpose() * e.dx_final.row(i).transpose()).transpose();
      (*c)(r++) = e.x_final(i) - xf_(i);
    }
    for (const auto& gv : groups_) {
      double sum = -gv.ts;
      for (int k = 0; k < gv.segments; ++k) {
        (*A)(r, gv.first + k) = 1;
        sum += y[gv.first + k];
      }
      (*c)(r++) = sum;
    }
    for (const auto& l : continuity_) {
      (*A)(r, l.a) = 1;
      (*A)(r, l.b) = -1;
      (*c)(r++) = y[l.a] - y[l.b];
    }
    return true;
  }

  /// Variables strictly inside their bounds (the others are taken as active).
  std::vector<int> FreeVariables(const std::vector<double>& y) const {
    std::vector<int> free;
    for (int i = 0; i < ny_; ++i)
      if (y[i] > lo_[i] + 1e-9 && y[i] < hi_[i] - 1e-9) free.push_back(i);
    return free;
  }

  /// First-order optimality: min over λ of ‖g + Aᵀλ‖∞ on the variables off their bounds
  /// (scaled variables). @returns infinity when the point cannot be evaluated.
  double KktResidual(const std::vector<double>& y) {
    double f = 0;
    Eigen::VectorXd g, c;
    Eigen::MatrixXd A;
    if (!Linearize(y, &f, &g, &A, &c)) return std::numeric_limits<double>::infinity();
    const std::vector<int> free = FreeVariables(y);
    if (free.empty()) return 0;
    Eigen::VectorXd gf(static_cast<Eigen::Index>(free.size()));
    Eigen::MatrixXd Af(A.rows(), static_cast<Eigen::Index>(free.size()));
    for (std::size_t k = 0; k < free.size(); ++k) {
      gf(static_cast<Eigen::Index>(k)) = g(free[k]);
      Af.col(static_cast<Eigen::Index>(k)) = A.col(free[k]);
    }
    if (A.rows() == 0) return gf.cwiseAbs().maxCoeff();
    const Eigen::VectorXd lambda = Af.transpose().completeOrthogonalDecomposition().solve(-gf);
    return (gf + Af.transpose() * lambda).cwiseAbs().maxCoeff();
  }

  /// Newton steps onto the equality constraints (least-norm corrections on the free
  /// variables, kept inside the bounds): removes the small residual SLSQP may leave.
  /// @returns the largest terminal residual at the result.
  double Polish(std::vector<double>* y, int steps) {
    for (int it = 0; it < steps; ++it) {
      double f = 0;
      Eigen::VectorXd g, c;
      Eigen::MatrixXd A;
      if (!Linearize(*y, &f, &g, &A, &c) || c.size() == 0) break;
      const double before = c.cwiseAbs().maxCoeff();
      if (before < 1e-12) break;
      const std::vector<int> free = FreeVariables(*y);
      if (free.empty()) break;
      Eigen::MatrixXd Af(A.rows(), static_cast<Eigen::Index>(free.size()));
      for (std::size_t k = 0; k < free.size(); ++k) Af.col(static_cast<Eigen::Index>(k)) = A.col(free[k]);
      const Eigen::VectorXd d = Af.completeOrthogonalDecomposition().solve(-c);
      std::vector<double> trial = *y;
      for (std::size_t k = 0; k < free.size(); ++k)
        trial[free[k]] = std::clamp(trial[free[k]] + d(static_cast<Eigen::Index>(k)), lo_[free[k]], hi_[free[k]]);
      const Evaluation& e = At(trial.data(), false);
      if (!e.ok) break;
      double after = 0;
      for (int i : terminal_) after = std::max(after, std::abs(e.x_final(i) - xf_(i)));
      double tv = 0;
      for (int r = 0; r < static_cast<int>(terminal_.size()); ++r) tv = std::max(tv, std::abs(c(r)));
      if (!(after < tv)) break;
      *y = trial;
    }
    const Evaluation& e = At(y->data(), false);
    double v = e.ok ? 0 : std::numeric_limits<double>::infinity();
    if (e.ok)
      for (int i : terminal_) v = std::max(v, std::abs(e.x_final(i) - xf_(i)));
    return v;
  }

  /// Newton (SQP) steps on the KKT system in the reduced space of the free variables, for when
  /// SLSQP stalls in a flat valley: exact constraint Jacobians, a forward-difference Hessian of
  /// the Lagrangian from the exact gradients, a null-space step with the reduced Hessian's
  /// eigenvalues floored positive (descent on the constraints' tangent space) inside a trust
  /// region. A trial point is projected back onto the terminal constraints (Polish) and taken
  /// when it lowers the cost (equal costs within the integration noise: the KKT residual).
  /// Stops at the KKT residual target, after `steps` steps, or before the evaluation count
  /// would pass max_evaluations. @returns the KKT residual at the result; y changes only by
  /// accepted steps.
  double NewtonKkt(std::vector<double>* y, int steps, double target, int max_evaluations) {
    double kkt = KktResidual(*y);
    double radius = 0.05;
    for (int it = 0; it < steps && kkt > target && !stop_; ++it) {
      double f = 0;
      Eigen::VectorXd g, c;
      Eigen::MatrixXd A;
      if (!Linearize(*y, &f, &g, &A, &c)) break;
      const std::vector<int> free = FreeVariables(*y);
      const auto nf = static_cast<Eigen::Index>(free.size());
      if (nf == 0) break;
      const Eigen::Index mc = A.rows();
      Eigen::VectorXd gf(nf);
      Eigen::MatrixXd Af(mc, nf);
      for (Eigen::Index k = 0; k < nf; ++k) {
        gf(k) = g(free[static_cast<std::size_t>(k)]);
        Af.col(k) = A.col(free[static_cast<std::size_t>(k)]);
      }
      const Eigen::VectorXd lambda =
          mc > 0 ? Eigen::VectorXd(Af.transpose().completeOrthogonalDecomposition().solve(-gf)) : Eigen::VectorXd();
      // ∇L on the free variables at y + h·e_j: forward differences (inside the bounds).
      auto grad_lagrangian = [&](const std::vector<double>& yy, Eigen::VectorXd* out) {
        double ff = 0;
        Eigen::VectorXd gg, cc;
        Eigen::MatrixXd AA;
        if (!Linearize(yy, &ff, &gg, &AA, &cc)) return false;
        if (mc > 0) gg += AA.transpose() * lambda;
        out->resize(nf);
        for (Eigen::Index k = 0; k < nf; ++k) (*out)(k) = gg(free[static_cast<std::size_t>(k)]);
        return true;
      };
      if (evaluations_ + nf + 8 > max_evaluations) break;  // a Hessian and a step must fit
      Eigen::VectorXd g0;
      bool ok = grad_lagrangian(*y, &g0);
      Eigen::MatrixXd H(nf, nf);
      for (Eigen::Index j = 0; j < nf && ok; ++j) {
        const int v = free[static_cast<std::size_t>(j)];
        double h = 1e-5 * std::max(1.0, std::abs((*y)[v]));
        if ((*y)[v] + h > hi_[v]) h = -h;
        std::vector<double> yp = *y;
        yp[v] += h;
        Eigen::VectorXd gp;
        ok = grad_lagrangian(yp, &gp);
        if (ok) H.col(j) = (gp - g0) / h;
      }
      if (!ok || stop_) break;
      H = 0.5 * (H + H.transpose()).eval();
      // Null-space step: normal part onto the linearized constraints, tangential Newton part.
      Eigen::VectorXd dn = Eigen::VectorXd::Zero(nf);
      Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(nf, nf);
      if (mc > 0) {
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(Af, Eigen::ComputeFullV);
        const Eigen::VectorXd sv = svd.singularValues();
        Eigen::Index rank = 0;
        for (Eigen::Index k = 0; k < sv.size(); ++k)
          if (sv(k) > 1e-10 * sv(0)) ++rank;
        Z = svd.matrixV().rightCols(nf - rank);
        dn = Af.completeOrthogonalDecomposition().solve(-c);
      }
      Eigen::VectorXd d = dn;
      if (Z.cols() > 0) {
        const Eigen::MatrixXd Hr = Z.transpose() * H * Z;
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Hr + Hr.transpose()));
        const Eigen::VectorXd ev = es.eigenvalues();
        const double floor = std::max(1e-8, 1e-6 * ev.cwiseAbs().maxCoeff());
        const Eigen::VectorXd rhs = es.eigenvectors().transpose() * (Z.transpose() * (gf + H * dn));
        Eigen::VectorXd t(rhs.size());
        for (Eigen::Index k = 0; k < rhs.size(); ++k) t(k) = -rhs(k) / std::max(std::abs(ev(k)), floor);
        d += Z * (es.eigenvectors() * t);
      }
      // A trust region on the step (∞-norm, scaled variables): the reduced Hessian is nearly
      // singular along the switching times, and the constraints are nonlinear.
      const double dmax = d.cwiseAbs().maxCoeff();
      if (dmax > radius) d *= radius / dmax;
      bool accepted = false;
      for (double alpha = 1; alpha > 0.05 && !accepted && evaluations_ + 5 <= max_evaluations; alpha *= 0.5) {
        std::vector<double> trial = *y;
        for (Eigen::Index k = 0; k < nf; ++k) {
          const int v = free[static_cast<std::size_t>(k)];
          trial[v] = std::clamp(trial[v] + alpha * d(k), lo_[v], hi_[v]);
        }
        if (Polish(&trial, 3) > problem_.terminal_tolerance) continue;  // back onto the constraints
        const double kt = KktResidual(trial);
        const Evaluation& e = At(trial.data(), false);
        // Feasible points on both sides: the cost is the merit (equal costs: the KKT residual).
        if (!e.ok || !(e.cost < f - 1e-13 || (e.cost <= f + 1e-10 && kt < kkt))) continue;
        *y = trial;
        kkt = kt;
        accepted = true;
        radius = alpha == 1 ? std::min(2 * radius, 1.0) : alpha * radius;
      }
      if (!accepted) break;
    }
    return kkt;
  }

  /// At a point with gradients: when it is feasible to well within the tolerance (1 % of it,
  /// NLopt's own constraint tolerance) and first-order optimal (KKT residual at most
  /// kKktStop), the solve has its answer: NLopt is stopped there instead of polishing the cost
  /// below the integration accuracy (SLSQP otherwise spends a third of its evaluations on
  /// Table 3.3's step problems at a point that no longer changes).
  void CheckFirstOrder() {
    if (stop_ || kkt_stop_ || !eval_.ok || !opt_ || loose_) return;
    if (last_violation_ > 1e-2 * problem_.terminal_tolerance) return;
    const std::vector<double> y = y_;
    if (KktResidual(y) <= kKktStop) {
      kkt_stop_ = true;
      kkt_y_ = y;
      nlopt_force_stop(opt_.get());
    }
  }
  /// NLopt was stopped at a verified first-order optimum (CheckFirstOrder): kkt_point().
  bool kkt_stopped() const { return kkt_stop_; }
  const std::vector<double>& kkt_point() const { return kkt_y_; }

  void ForceStop() {
    if (opt_) nlopt_force_stop(opt_.get());
  }

  void BeginStart(int index) {
    start_ = index;
    kkt_stop_ = false;
    best_ = {};
    have_ = false;
    Loosen();
  }

  /// Adaptive accuracy. While the terminal constraints are violated by more than LooseUntil()
  /// (far from any solution: SLSQP's first iterations from the naive start) the simulations
  /// run at loose tolerances (relative and absolute LooseTolerance(), or the problem's when
  /// those are looser); from the first new point after one closer than that, at the problem's
  /// tolerances, which every later step, the KKT test and every reported value use.
  /// At 1e-7 the simulated x(tf) is off by about 1e-6 cm, four orders below the violations
  /// the loose phase ends at; on Table 3.3's PWC-2 the loose phase takes 26 of 30 evaluations
  /// and a third fewer integrator steps overall, with the same iterates to 1e-9 in cost.
  static constexpr double LooseTolerance() { return 1e-7; }
  static constexpr double LooseUntil() { return 1e-2; }
  void Loosen() {
    if (!options_.adaptive_accuracy) return;
    const double r = std::max(problem_.rtol, LooseTolerance()), a = std::max(problem_.atol, LooseTolerance());
    if (r == problem_.rtol && a == problem_.atol) return;
    sim_->SetTolerances(r, a);
    loose_ = true;
    tighten_next_ = false;
    have_ = false;
  }
  /// The problem's tolerances from now on (the cached evaluation is dropped).
  void Tighten() {
    tighten_next_ = false;
    if (!loose_) return;
    sim_->SetTolerances(problem_.rtol, problem_.atol);
    loose_ = false;
    have_ = false;
  }
  bool stopped() const { return stop_; }
  int evaluations() const { return evaluations_; }

  struct Best {
    bool valid{false};
    bool feasible{false};
    double cost{0};
    double violation{0};
    std::vector<double> y;
  };
  const Best& best() const { return best_; }

  /// A random start: values uniform in their bounds, lengths uniform then normalized.
  std::vector<double> RandomStart(std::mt19937_64* rng) const {
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<double> y(static_cast<std::size_t>(ny_));
    for (const auto& v : value_vars_) y[v.var] = U(*rng) * hi_[v.var];
    for (const auto& g : groups_) {
      double D = 0;
      for (int k = 0; k < g.segments; ++k) D += (y[g.first + k] = 0.2 + U(*rng));
      for (int k = 0; k < g.segments; ++k) y[g.first + k] = std::max(g.ts * y[g.first + k] / D, lo_[g.first + k]);
    }
    return y;
  }

 private:
  int VarOfParam(int p) const {
    for (const auto& v : value_vars_)
      if (v.param == p) return v.var;
    return -1;
  }

  struct ValueVar {
    int param{0}, var{0};
    double lo{0}, hi{1};
    double scale{1};  ///< y = (v − lo) / scale
  };
  /// Values are scaled by this fraction of their bound range (0.3: 3 V for 0..10 V). Measured
  /// on Table 3.3: SLSQP needs about half the evaluations of the [0, 1] scaling for ramps
  /// (docs/optimizer.md "Scaling").
  static constexpr double ValueScale() { return 0.3; }
  const Problem& problem_;
  const Parameterization& par_;
  Simulator* sim_;
  Eigen::VectorXd xf_;
  const SolveOptions& options_;
  /// Time variables are ts·d/tf per group (their scale against the values): 1 for groups
  /// with ramps; for groups of steps only kStepTimeScale. Measured on Table 3.3's PWC-2 (one
  /// free switching time per control), SLSQP from the naive start needs 22–31 evaluations at
  /// 0.15 (with the KKT stop) against 26–91 at 1 (docs/optimizer.md "Numerics"); with ramps
  /// 1 is better.
  static constexpr double kStepTimeScale = 0.15;
  Eigen::VectorXd p_fixed_;
  std::vector<ValueVar> value_vars_;
  std::vector<GroupVars> groups_;
  std::vector<Link> continuity_;
  std::vector<double> lo_, hi_;
  std::vector<int> terminal_;
  int ny_{0};

  bool have_{false}, have_grad_{false};
  std::vector<double> y_;
  Eigen::VectorXd p_;
  Eigen::MatrixXd jac_;
  Evaluation eval_;
  double last_violation_{0};
  int evaluations_{0};
  int failures_{0};
  int start_{0};
  bool stop_{false};
  bool loose_{false};         // simulating at the loose tolerances (Loosen)
  bool tighten_next_{false};  // a point within LooseUntil() was seen: tighten at the next new one
  bool kkt_stop_{false};  // NLopt stopped by CheckFirstOrder at kkt_y_
  std::vector<double> kkt_y_;
  NloptHandle opt_;  ///< the solver while Run() runs, else null
  Best best_;
};

std::vector<double> ToStd(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

bool Solve(const Problem& problem, const SolveOptions& options, Solution* solution, std::string* error) {
  std::unique_ptr<plants::Plant> plant;
  try {
    plant = plants::MakePlant(problem.plant, problem.config);
  } catch (const std::exception& e) {
    *error = std::string(problem.plant != "" && std::string(e.what()).find("config") != std::string::npos ? "config: " : "plant: ") + e.what();
    return false;
  }
  return Solve(*plant, problem, options, solution, error);
}

namespace {

// ---- Solve's phases ----

/// The first start: the given one, else naive (u = the new grade's u, equal segments).
Eigen::VectorXd FirstStart(const plants::Plant& plant, const Problem& problem, const Parameterization& par,
                           const Eigen::VectorXd& u_new) {
  Eigen::VectorXd p0 = par.NaiveStart(u_new);
  for (const auto& st : problem.start) {
    const int j = plant.FindInput(st.input);
    const auto& c = par.control(j);
    for (int i = 0; i < c.num_values; ++i) p0(c.value_offset + i) = std::clamp(st.values[i], c.lo, c.hi);
    if (!st.breakpoints.empty())
      for (int k = 1; k < c.segments; ++k) {
        const int pi = par.BreakpointIndex(j, k);
        if (pi >= 0) p0(pi) = st.breakpoints[k];
      }
  }
  return p0;
}

/// The equal-segment solve of a problem with free switching times of long ramps, and what it
/// cost (counted into the solution's totals).
struct Stage {
  bool have{false};  ///< it converged within the terminal tolerance: p is a feasible point
  Eigen::VectorXd p;
  double cost{0};
  long integrations{0}, steps{0};
  int evaluations{0};
  double integration_time{0}, sens_time{0};
};

/// Free switching times of long ramps: also solve with equal fixed segments. With ramps the
/// switching times are nearly flat directions near the optimum, SLSQP from the naive start
/// crawls and can end above the equal-segment optimum; that optimum is a feasible point of the
/// free problem, reported when it is better. (Starting the free solve from it does worse: SLSQP
/// then trades feasibility for tiny cost changes and makes no progress.)
Stage SolveStage(const plants::Plant& plant, const Problem& problem, const Parameterization& par,
                 const Eigen::VectorXd& u_new, const SolveOptions& options) {
  Stage stage;
  bool long_free_ramps = false;
  for (int j = 0; j < par.num_controls(); ++j)
    long_free_ramps = long_free_ramps || (par.control(j).order == 1 && par.control(j).group >= 0 &&
                                          par.control(j).segments >= 3);
  if (!problem.start.empty() || !long_free_ramps || !problem.staged) return stage;
  Problem fixed = problem;
  fixed.common_times = false;
  fixed.multistart = 0;
  fixed.staged = false;
  for (auto& c : fixed.controls) c.times = Times::kFixed;
  SolveOptions o1;
  o1.trajectories = false;
  o1.progress = options.progress;
  Solution s1;
  std::string e1;
  if (Solve(plant, fixed, o1, &s1, &e1) && s1.max_residual <= problem.terminal_tolerance) {
    stage.p = par.NaiveStart(u_new);  // equal breakpoints
    for (int j = 0; j < par.num_controls(); ++j) {
      const auto& c = par.control(j);
      const auto& segs = s1.controls[j].segments;
      int i = c.value_offset;
      for (int k = 0; k < c.segments; ++k) {
        stage.p(i++) = segs[k].start_value;
        if (c.order == 1 && !c.continuous) stage.p(i++) = segs[k].end_value;
      }
      if (c.order == 1 && c.continuous) stage.p(i) = segs.back().end_value;
    }
    stage.have = true;
    stage.cost = s1.cost;
  }
  stage.integrations = s1.integrations;
  stage.steps = s1.integrator_steps;
  stage.evaluations = s1.iterations;
  stage.integration_time = s1.timings.integration;
  stage.sens_time = s1.timings.sensitivities;
  return stage;
}

/// The largest terminal violation at a point (infinite where the simulation fails).
double ViolationAt(Nlp& nlp, const std::vector<double>& y, const Eigen::VectorXd& xf) {
  const Evaluation& ev = nlp.At(y.data(), false);
  if (!ev.ok) return std::numeric_limits<double>::infinity();
  double v = 0;
  for (int i : nlp.terminal()) v = std::max(v, std::abs(ev.x_final(i) - xf(i)));
  return v;
}

/// One start of the NLP from *y: SLSQP (restarted while it stops off the constraints), Newton
/// steps onto the terminal constraints, the best point seen if better, and Newton steps on the
/// KKT system when SLSQP stopped short. *y ends at the start's reported point.
StartResult RunStart(Nlp& nlp, const Problem& problem, const Eigen::VectorXd& xf, int start,
                     std::vector<double>* yp, std::string* error) {
  std::vector<double>& y = *yp;
  nlp.BeginStart(start);
  const int evals_before = nlp.evaluations();
  // With free switching times SLSQP can crawl along their flat directions to its limit: part
  // of the budget is kept for the Newton steps below.
  const int newton_reserve = problem.algorithm == Algorithm::kSlsqp && nlp.free_times()
                                 ? std::min(problem.max_evaluations / 2, 20 * (nlp.size() + 8))
                                 : 0;
  const int slsqp_budget = problem.max_evaluations - newton_reserve;
  nlopt_result r = nlp.Run(&y, slsqp_budget, error);
  const bool kkt_stop = nlp.kkt_stopped();
  if (kkt_stop) y = nlp.kkt_point();
  // SLSQP can stop early (or claim success) off the constraints: restart it from where it
  // stopped, a few times, while that keeps improving the residual.
  for (int again = 0; again < 3 && !nlp.stopped(); ++again) {
    const Evaluation& e = nlp.At(y.data(), false);
    double viol = 0;
    if (e.ok)
      for (int i : nlp.terminal()) viol = std::max(viol, std::abs(e.x_final(i) - xf(i)));
    if (e.ok && viol <= problem.terminal_tolerance && NormalStop(r)) break;
    if (r == NLOPT_MAXEVAL_REACHED || r == NLOPT_FORCED_STOP || r == NLOPT_INVALID_ARGS) break;
    r = nlp.Run(&y, slsqp_budget, error);
  }
  nlp.Tighten();  // what follows, and every reported value, at the problem's tolerances
  // The reported point: NLopt's after Newton steps onto the terminal constraints, or the best
  // point seen if that is better (feasible and cheaper, or less violating). A KKT stop's point
  // is feasible to 1 % of the tolerance and verified first-order optimal: it is reported as it
  // is.
  double viol = nlp.stopped() || kkt_stop ? ViolationAt(nlp, y, xf) : nlp.Polish(&y, 3);
  const auto best = nlp.best();
  if (!kkt_stop && best.valid && best.y != y) {
    std::vector<double> yb = best.y;
    const double vb = nlp.stopped() ? ViolationAt(nlp, yb, xf) : nlp.Polish(&yb, 3);
    const double cb = nlp.At(yb.data(), false).cost;
    const Evaluation& ey = nlp.At(y.data(), false);
    const bool fy = ey.ok && viol <= problem.terminal_tolerance, fb = vb <= problem.terminal_tolerance;
    if ((fb && !fy) || (fb && fy && cb < ey.cost - 1e-12) || (!fb && !fy && vb < viol)) {
      y = yb;
      viol = vb;
    }
  }
  double kkt = nlp.stopped() ? std::numeric_limits<double>::infinity() : nlp.KktResidual(y);
  // SLSQP stopped short (typically its evaluation limit while crawling along flat switching-time
  // directions) at a feasible point: Newton steps on the KKT system, kept when they reach a
  // point that is feasible, no more expensive and closer to first-order optimality.
  if (!nlp.stopped() && !NormalStop(r) && kkt > kKktTolerance && viol <= problem.terminal_tolerance) {
    std::vector<double> yn = y;
    const double cost0 = nlp.At(y.data(), false).cost;
    nlp.NewtonKkt(&yn, 20, 0.1 * kKktTolerance, evals_before + problem.max_evaluations);
    const double vn = nlp.stopped() ? ViolationAt(nlp, yn, xf) : nlp.Polish(&yn, 3);
    const double kn = nlp.stopped() ? std::numeric_limits<double>::infinity() : nlp.KktResidual(yn);
    const Evaluation& en = nlp.At(yn.data(), false);
    if (en.ok && vn <= problem.terminal_tolerance && kn < kkt && en.cost <= cost0 + 1e-9) {
      y = yn;
      viol = vn;
      kkt = kn;
    }
  }
  StartResult sr;
  sr.index = start;
  sr.kkt_residual = kkt;
  sr.evaluations = nlp.evaluations() - evals_before;
  sr.nlopt_result = NloptName(r);
  sr.first_order_stop = kkt_stop;
  const Evaluation& ef = nlp.At(y.data(), false);
  sr.cost = ef.ok ? ef.cost : std::numeric_limits<double>::quiet_NaN();
  sr.max_residual = viol;
  const bool feasible = viol <= problem.terminal_tolerance;
  sr.status = feasible && (NormalStop(r) || kkt <= kKktTolerance) ? Status::kConverged
              : NormalStop(r) && !nlp.stopped()                  ? Status::kInfeasible
                                                                  : Status::kNotConverged;
  return sr;
}

/// How starts compare: converged first, then feasible, then the rest.
int Rank(const StartResult& r, const Problem& problem) {
  return r.status == Status::kConverged ? 0 : r.max_residual <= problem.terminal_tolerance ? 1 : 2;
}

/// Whether start a is better than b: a better rank, or the same rank and cheaper (converged,
/// feasible) or less violating.
bool Better(const StartResult& a, const StartResult& b, const Problem& problem) {
  const int ra = Rank(a, problem), rb = Rank(b, problem);
  return ra < rb || (ra == rb && (ra < 2 ? a.cost < b.cost : a.max_residual < b.max_residual));
}

/// The solution's message for its status.
std::string StatusMessage(const StartResult& best, Status status, bool stage_reported, bool stopped) {
  switch (status) {
    case Status::kConverged:
      return best.first_order_stop
                 ? "converged: first-order optimality verified (KKT residual within 1e-6); the solver was "
                   "stopped there"
             : NormalStop(NloptFromName(best.nlopt_result))
                 ? "converged (" + best.nlopt_result + ")"
                 : "converged: first-order optimality verified (KKT residual within 1e-6) after " +
                       best.nlopt_result;
    case Status::kInfeasible:
      return "the solver stopped (" + best.nlopt_result +
             ") at a point that violates the terminal constraints: the problem may be infeasible "
             "(a longer horizon or wider bounds may help); the least-violating point is reported";
    default:
      if (stage_reported)
        return "not converged (" + best.nlopt_result +
               "); the equal-segment optimum is reported: it is better than the free-time solver's point";
      return stopped ? "stopped on request; the best point so far is reported"
                     : "not converged (" + best.nlopt_result + "); the best point is reported";
  }
}

/// The segments of every control at physical parameters p.
std::vector<ControlSolution> ControlsAt(const plants::Plant& plant, const Parameterization& par,
                                        const Eigen::VectorXd& p) {
  std::vector<ControlSolution> out;
  std::vector<double> bp;
  for (int j = 0; j < par.num_controls(); ++j) {
    ControlSolution cs;
    cs.input = plant.inputs()[j].name;
    cs.order = par.control(j).order;
    par.Breakpoints(p.data(), j, &bp);
    for (int k = 0; k < par.control(j).segments; ++k) {
      Segment sg;
      sg.start = bp[k];
      sg.duration = bp[k + 1] - bp[k];
      par.SegmentValues(p.data(), j, k, &sg.start_value, &sg.end_value);
      cs.segments.push_back(sg);
    }
    out.push_back(std::move(cs));
  }
  return out;
}

/// Sampled trajectories with the plant's names.
Trajectories TrajectoriesOf(const plants::Plant& plant, const internal::Samples& smp) {
  Trajectories tr;
  for (const auto& q : plant.states()) tr.state_names.push_back(q.name);
  for (const auto& q : plant.outputs()) tr.output_names.push_back(q.name);
  for (const auto& q : plant.inputs()) tr.input_names.push_back(q.name);
  tr.t = smp.t;
  for (std::size_t i = 0; i < smp.t.size(); ++i) {
    tr.x.push_back(ToStd(smp.x[i]));
    tr.y.push_back(ToStd(smp.y[i]));
    tr.u.push_back(ToStd(smp.u[i]));
  }
  return tr;
}

}  // namespace

bool Solve(const plants::Plant& plant, const Problem& given, const SolveOptions& options, Solution* solution,
           std::string* error) {
  const auto t_start = std::chrono::steady_clock::now();
  *solution = Solution();
  Problem problem = given;
  if (!ResolveControls(plant, &problem, error) || !CheckProblem(plant, problem, error)) return false;
  if (!(options.sample_period > 0)) {
    *error = "sample_period: must be > 0";
    return false;
  }
  plants::Grade from, to;
  try {
    from = plant.SolveGrade(plant.grade_spec(problem.from));
    to = plant.SolveGrade(plant.grade_spec(problem.to));
  } catch (const std::exception& e) {
    *error = std::string("grades: ") + e.what();
    return false;
  }
  Solution& s = *solution;
  s.problem_hash = ProblemHash(given);
  s.algorithm = AlgorithmName(problem.algorithm);
  s.x0 = ToStd(from.x);
  s.xf = ToStd(to.x);
  s.u0 = ToStd(to.u);
  s.u_old = ToStd(from.u);

  const Parameterization par(plant, problem);
  std::unique_ptr<Simulator> sim;
  try {
    sim = std::make_unique<Simulator>(plant, problem, par, from.x, to.x, to.u);
  } catch (const std::exception& e) {
    *error = std::string("integrator setup: ") + e.what();
    return false;
  }
  Nlp nlp(plant, problem, par, sim.get(), to.x, from.u, options);
  for (int i : nlp.terminal()) s.terminal_states.push_back(plant.states()[i].name);
  const Eigen::VectorXd p0 = FirstStart(plant, problem, par, to.u);
  s.timings.setup = Seconds(t_start);

  // The NLP: the equal-segment stage, then every start; the best start is kept.
  const auto t_nlp = std::chrono::steady_clock::now();
  const Stage stage = SolveStage(plant, problem, par, to.u, options);
  if (!sim->CostWithoutIntegration(p0, &s.initial_cost)) {
    const Evaluation e0 = sim->Evaluate(p0, false);
    if (e0.ok) s.initial_cost = e0.cost;
  }
  std::mt19937_64 rng(problem.seed);
  std::vector<double> best_y;
  StartResult best_start;
  bool have_best = false;
  for (int start = 0; start <= problem.multistart && !nlp.stopped(); ++start) {
    std::vector<double> y = start == 0 ? nlp.ToScaled(p0) : nlp.RandomStart(&rng);
    const StartResult sr = RunStart(nlp, problem, to.x, start, &y, error);
    s.starts.push_back(sr);
    if (options.start_done) options.start_done(sr);
    if (!have_best || Better(sr, best_start, problem)) {
      have_best = true;
      best_start = sr;
      best_y = y;
    }
  }
  bool stage_reported = false;
  if (stage.have && (Rank(best_start, problem) == 2 || stage.cost < best_start.cost - 1e-12)) {
    best_y = nlp.ToScaled(stage.p);
    const Evaluation& es = nlp.At(best_y.data(), false);
    if (es.ok) {
      stage_reported = true;
      best_start.first_order_stop = false;
      best_start.cost = es.cost;
      best_start.max_residual = 0;
      for (int i : nlp.terminal()) best_start.max_residual = std::max(best_start.max_residual, std::abs(es.x_final(i) - to.x(i)));
      best_start.kkt_residual = nlp.KktResidual(best_y);
      if (best_start.kkt_residual <= kKktTolerance && best_start.max_residual <= problem.terminal_tolerance)
        best_start.status = Status::kConverged;
    }
  }
  s.timings.nlp = Seconds(t_nlp);

  // The result at the best start's point: from the run that samples the trajectories (one
  // integration for both), or a run of its own.
  Eigen::MatrixXd jac;
  const Eigen::VectorXd p = nlp.ToPhysical(best_y.data(), &jac);
  internal::Samples smp;
  std::string sample_error;
  Evaluation e;
  bool sampled = false;
  if (options.trajectories) {
    const auto t_sample = std::chrono::steady_clock::now();
    sampled = sim->Sample(p, options.sample_period, &smp, &sample_error, &e);
    s.timings.sampling = Seconds(t_sample);
  }
  if (!sampled) e = sim->Evaluate(p, false);
  if (!e.ok) {
    s.status = Status::kNotConverged;
    s.message = "the final simulation failed: " + e.message;
  } else {
    s.cost = e.cost;
    s.max_residual = 0;
    for (int i : nlp.terminal()) {
      s.terminal_residual.push_back(e.x_final(i) - to.x(i));
      s.max_residual = std::max(s.max_residual, std::abs(e.x_final(i) - to.x(i)));
    }
    s.status = best_start.status;
    s.kkt_residual = best_start.kkt_residual;
    s.nlopt_result = best_start.nlopt_result;
    s.message = StatusMessage(best_start, s.status, stage_reported, nlp.stopped());
  }
  s.controls = ControlsAt(plant, par, p);
  if (sampled) s.trajectories = TrajectoriesOf(plant, smp);
  const auto& st = sim->stats();
  s.iterations = nlp.evaluations() + stage.evaluations;
  s.integrations = st.simulations + stage.integrations;
  s.integrator_steps = st.steps + stage.steps;
  s.timings.integration = st.seconds + stage.integration_time;
  s.timings.sensitivities = st.seconds_sens + stage.sens_time;
  s.timings.total = Seconds(t_start);
  return true;
}

nlohmann::ordered_json SolutionToJson(const Problem& problem, const Solution& s) {
  nlohmann::ordered_json j;
  nlohmann::ordered_json sum;
  sum["status"] = StatusName(s.status);
  sum["message"] = s.message;
  sum["cost"] = s.cost;
  sum["initial_cost"] = s.initial_cost;
  nlohmann::ordered_json res = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < s.terminal_states.size() && i < s.terminal_residual.size(); ++i)
    res[s.terminal_states[i]] = s.terminal_residual[i];
  sum["terminal_residual"] = res;
  sum["max_terminal_residual"] = s.max_residual;
  sum["kkt_residual"] = s.kkt_residual;
  sum["iterations"] = s.iterations;
  sum["integrations"] = s.integrations;
  sum["integrator_steps"] = s.integrator_steps;
  sum["algorithm"] = s.algorithm;
  sum["nlopt_result"] = s.nlopt_result;
  sum["time"] = {{"setup", s.timings.setup},       {"integration", s.timings.integration},
                 {"sensitivities", s.timings.sensitivities}, {"nlp", s.timings.nlp},
                 {"sampling", s.timings.sampling}, {"total", s.timings.total}};
  if (s.starts.size() > 1) {
    nlohmann::ordered_json starts = nlohmann::ordered_json::array();
    for (const auto& r : s.starts)
      starts.push_back({{"index", r.index}, {"status", StatusName(r.status)}, {"cost", r.cost},
                        {"max_terminal_residual", r.max_residual}, {"kkt_residual", r.kkt_residual},
                        {"evaluations", r.evaluations},
                        {"nlopt_result", r.nlopt_result}});
    sum["starts"] = starts;
  }
  sum["problem_hash"] = s.problem_hash;
  j["summary"] = sum;
  j["problem"] = ProblemToJson(problem);
  nlohmann::ordered_json sol;
  sol["grades"] = {{"from", {{"name", problem.from}, {"x", s.x0}, {"u", s.u_old}}},
                   {"to", {{"name", problem.to}, {"x", s.xf}, {"u", s.u0}}}};
  nlohmann::ordered_json controls = nlohmann::ordered_json::array();
  for (const auto& c : s.controls) {
    nlohmann::ordered_json segs = nlohmann::ordered_json::array();
    for (const auto& g : c.segments)
      segs.push_back({{"start", g.start}, {"duration", g.duration}, {"start_value", g.start_value},
                      {"end_value", g.end_value}});
    controls.push_back({{"input", c.input}, {"order", c.order}, {"segments", segs}});
  }
  sol["controls"] = controls;
  const auto& tr = s.trajectories;
  if (!tr.t.empty()) {
    nlohmann::ordered_json t;
    t["t"] = tr.t;
    auto columns = [&](const std::vector<std::string>& names, const std::vector<std::vector<double>>& rows) {
      nlohmann::ordered_json o = nlohmann::ordered_json::object();
      for (std::size_t i = 0; i < names.size(); ++i) {
        std::vector<double> col;
        for (const auto& r : rows) col.push_back(r[i]);
        o[names[i]] = col;
      }
      return o;
    };
    t["states"] = columns(tr.state_names, tr.x);
    t["outputs"] = columns(tr.output_names, tr.y);
    t["inputs"] = columns(tr.input_names, tr.u);
    sol["trajectories"] = t;
  }
  j["solution"] = sol;
  return j;
}

}  // namespace gradeflow::optimizer

#include "optimizer/sensitivity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "optimizer/fast_nvector.h"
#include "plants/integrator.h"

namespace gradeflow::optimizer::internal {

// ---- Parameterization ----

Parameterization::Parameterization(const plants::Plant& plant, const Problem& problem)
    : tf_(problem.horizon) {
  const int m = plant.num_inputs();
  int offset = 0;
  for (int j = 0; j < m; ++j) {
    const ControlSpec& s = problem.controls[j];
    Control c;
    c.order = s.order;
    c.segments = s.segments;
    c.continuous = s.order == 0 || s.continuous;
    c.num_values = s.order == 0 ? s.segments : (c.continuous ? s.segments + 1 : 2 * s.segments);
    c.value_offset = offset;
    c.lo = s.min.value_or(plant.inputs()[j].min);
    c.hi = s.max.value_or(plant.inputs()[j].max);
    offset += c.num_values;
    controls_.push_back(c);
  }
  if (problem.common_times) {
    Group g;
    g.segments = problem.controls[0].segments;
    for (int j = 0; j < m; ++j) g.controls.push_back(j);
    groups_.push_back(g);
  } else {
    for (int j = 0; j < m; ++j)
      if (problem.controls[j].times == Times::kFree) {
        Group g;
        g.segments = problem.controls[j].segments;
        g.controls.push_back(j);
        groups_.push_back(g);
      }
  }
  for (int g = 0; g < static_cast<int>(groups_.size()); ++g) {
    groups_[g].offset = offset;
    offset += groups_[g].segments - 1;
    for (int j : groups_[g].controls) controls_[j].group = g;
  }
  size_ = offset;
}

void Parameterization::Breakpoints(const double* p, int j, std::vector<double>* bp) const {
  const Control& c = controls_[j];
  bp->resize(static_cast<std::size_t>(c.segments + 1));
  for (int k = 0; k <= c.segments; ++k) {
    const int i = BreakpointIndex(j, k);
    (*bp)[k] = i >= 0 ? p[i] : tf_ * static_cast<double>(k) / c.segments;
  }
  (*bp)[0] = 0;
  (*bp)[c.segments] = tf_;
}

void Parameterization::SegmentValueIndex(int j, int k, int* start, int* end) const {
  const Control& c = controls_[j];
  if (c.order == 0) {
    *start = *end = c.value_offset + k;
  } else if (c.continuous) {
    *start = c.value_offset + k;
    *end = c.value_offset + k + 1;
  } else {
    *start = c.value_offset + 2 * k;
    *end = c.value_offset + 2 * k + 1;
  }
}

void Parameterization::SegmentValues(const double* p, int j, int k, double* start, double* end) const {
  int a = 0, b = 0;
  SegmentValueIndex(j, k, &a, &b);
  *start = p[a];
  *end = p[b];
}

int Parameterization::BreakpointIndex(int j, int k) const {
  const Control& c = controls_[j];
  if (c.group < 0 || k <= 0 || k >= c.segments) return -1;
  return groups_[c.group].offset + k - 1;
}

Eigen::VectorXd Parameterization::NaiveStart(const Eigen::VectorXd& u) const {
  Eigen::VectorXd p(size_);
  for (int j = 0; j < num_controls(); ++j) {
    const Control& c = controls_[j];
    for (int i = 0; i < c.num_values; ++i) p(c.value_offset + i) = std::clamp(u(j), c.lo, c.hi);
  }
  for (const Group& g : groups_)
    for (int k = 1; k < g.segments; ++k) p(g.offset + k - 1) = tf_ * static_cast<double>(k) / g.segments;
  return p;
}

// ---- Simulator ----

namespace {

/// One control on one piece of the grid.
struct Piece {
  int k{0};            // segment
  double t0{0}, len{1};
  double a{0}, b{0};   // start and end value of the segment
  int ia{0}, ib{0};    // their indices in p
  int itk{-1}, itk1{-1};  // indices of the segment's start and end breakpoints (or -1)
};

/// A breakpoint parameter that sits at a grid point, with the controls that switch there.
struct Jump {
  int param{0};
  std::vector<int> controls;
};

/// A breakpoint of control j (its k-th) at time t.
struct Mark {
  double t;
  int j, k;
};

// The SUNDIALS objects are owned by the one wrapper set, plants/integrator.h.
using plants::sundials::CvodeMemory;
using plants::sundials::NonlinearSolver;
using plants::sundials::VectorArray;

double Seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

/// The absolute tolerance of the sensitivities in the error test (the relative one is the
/// states'). The gradients serve the NLP: 1e-6 absolute keeps them accurate to far better
/// than the KKT tolerances ask (the gradient test checks them against central differences)
/// and takes 15–40 % fewer steps than the states' 1e-10 on Table 3.3 (docs/optimizer.md
/// "Sensitivities"); the state, the cost and so every reported value keep their tolerances.
constexpr double kSensitivityAtol = 1e-6;

}  // namespace

struct Simulator::Impl {
  Impl(const plants::Plant& pl, const Problem& pr, const Parameterization& pa, const Eigen::VectorXd& x0_,
       const Eigen::VectorXd& xf_, const Eigen::VectorXd& u0_)
      : plant(pl), par(pa), n(pl.num_states()), m(pl.num_inputs()), np(pa.size()), x0(x0_), xf(xf_),
        u0(u0_), scale(pr.cost_scale), rtol(pr.rtol), atol(pr.atol) {
    r = pr.r.empty() ? Eigen::VectorXd::Ones(m) : Eigen::Map<const Eigen::VectorXd>(pr.r.data(), m).eval();
    q = pr.q.empty() ? Eigen::VectorXd::Zero(n) : Eigen::Map<const Eigen::VectorXd>(pr.q.data(), n).eval();
    has_q = q.cwiseAbs().maxCoeff() > 0;
    exact_cost = !has_q;
    x.resize(n);
    u.resize(m);
    dx.resize(n);
    fx.resize(n, n);
    fu.resize(n, m);
    du.resize(m, np);
    pieces.resize(static_cast<std::size_t>(m));
    y = plants::sundials::Vector(n + 1, ctx);
    jac = plants::sundials::DenseMatrix(n + 1, n + 1, ctx);
    ls = plants::sundials::DenseLinearSolver(y, jac, ctx);
    // The quadruple tank and the like are not stiff, and the tolerances are tight: Adams
    // methods (orders up to 12) with fixed-point iteration take about half the steps of BDF
    // and need no linear solves (measured: docs/optimizer.md "Sensitivities").
    const bool bdf = pr.integrator_bdf;
    N_VEnableFusedOps_Serial(y.get(), SUNTRUE);  // fused operations on the sensitivity arrays
    InstallFastVectorOps(y.get());
    mem = std::make_unique<CvodeMemory>(ctx, bdf ? CV_BDF : CV_ADAMS);
    yS = std::make_unique<VectorArray>(np, y.get());
    for (int i = 0; i <= n; ++i) y.data()[i] = 0;
    Check(CVodeInit(mem->get(), &Impl::Rhs, 0.0, y.get()), "CVodeInit");
    Check(CVodeSetUserData(mem->get(), this), "CVodeSetUserData");
    Check(CVodeSStolerances(mem->get(), rtol, atol), "CVodeSStolerances");
    if (!bdf) {
      nls = std::make_unique<NonlinearSolver>(SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get()));
      Check(CVodeSetNonlinearSolver(mem->get(), nls->get()), "CVodeSetNonlinearSolver");
    } else {
      Check(CVodeSetLinearSolver(mem->get(), ls.get(), jac.get()), "CVodeSetLinearSolver");
      Check(CVodeSetJacFn(mem->get(), &Impl::Jac), "CVodeSetJacFn");
    }
    Check(CVodeSetMaxNumSteps(mem->get(), 200000), "CVodeSetMaxNumSteps");
    if (np > 0) {
      for (int i = 0; i < np; ++i) N_VConst(0.0, yS->get()[i]);
      ism = CV_SIMULTANEOUS;
      Check(CVodeSensInit(mem->get(), np, ism, &Impl::SensRhs, yS->get()), "CVodeSensInit");
      if (!bdf) {
        nls_sens = std::make_unique<NonlinearSolver>(ism == CV_SIMULTANEOUS ? SUNNonlinSol_FixedPointSens(np + 1, y.get(), 0, ctx.get()) : SUNNonlinSol_FixedPointSens(np, y.get(), 0, ctx.get()));
        if (ism == CV_SIMULTANEOUS) Check(CVodeSetNonlinearSolverSensSim(mem->get(), nls_sens->get()), "CVodeSetNonlinearSolverSensSim");
        else Check(CVodeSetNonlinearSolverSensStg(mem->get(), nls_sens->get()), "CVodeSetNonlinearSolverSensStg");
      }
      abstol_s.assign(static_cast<std::size_t>(np), std::max(atol, kSensitivityAtol));
      Check(CVodeSensSStolerances(mem->get(), rtol, abstol_s.data()), "CVodeSensSStolerances");
      // The sensitivities take part in the error test, with an absolute tolerance of
      // kSensitivityAtol (the gradient test checks them against central differences).
      Check(CVodeSetSensErrCon(mem->get(), SUNTRUE), "CVodeSetSensErrCon");
    }
    augmented = np > 0 && pr.sensitivity == SensitivityMethod::kAugmented;
    bdf_ = bdf;
    rows = exact_cost ? n : n + 1;
    work.assign(static_cast<std::size_t>(rows * (1 + np)), 0.0);
    col_slot.assign(static_cast<std::size_t>(np), -1);
    augs.resize(static_cast<std::size_t>(np + 1));
  }

  /// The augmented system with k sensitivity columns: one ODE holding the state (and the cost,
  /// unless it is exact) and k sensitivity columns, in one contiguous vector — far less
  /// per-step overhead than 1+k small ones. Its CVODES memory is made when first needed (the
  /// vector length is fixed per memory).
  struct AugSystem {
    plants::sundials::Vector y, atol;
    plants::sundials::DenseMatrix jac;
    plants::sundials::DenseLinearSolver ls;
    std::unique_ptr<CvodeMemory> mem;
    std::unique_ptr<NonlinearSolver> nls;
  };
  AugSystem& Aug(int k) {
    auto& slot = augs[static_cast<std::size_t>(k)];
    if (slot) return *slot;
    auto a = std::make_unique<AugSystem>();
    const int na = rows * (1 + k);
    a->y = plants::sundials::Vector(na, ctx);
    for (int i = 0; i < na; ++i) a->y.data()[i] = 0;
    N_VEnableFusedOps_Serial(a->y.get(), SUNTRUE);  // one pass for the Nordsieck updates
    InstallFastVectorOps(a->y.get());
    a->mem = std::make_unique<CvodeMemory>(ctx, bdf_ ? CV_BDF : CV_ADAMS);
    Check(CVodeInit(a->mem->get(), &Impl::AugRhs, 0.0, a->y.get()), "CVodeInit");
    Check(CVodeSetUserData(a->mem->get(), this), "CVodeSetUserData");
    // The same tolerances as the cvodes form: the states' on the state and the cost, the
    // sensitivities' on every sensitivity column.
    a->atol = plants::sundials::Vector(na, ctx);
    SetAugTolerances(*a, na);
    Check(CVodeSetMaxNumSteps(a->mem->get(), 200000), "CVodeSetMaxNumSteps");
    if (bdf_) {
      a->jac = plants::sundials::DenseMatrix(na, na, ctx);
      a->ls = plants::sundials::DenseLinearSolver(a->y, a->jac, ctx);
      Check(CVodeSetLinearSolver(a->mem->get(), a->ls.get(), a->jac.get()), "CVodeSetLinearSolver");
    } else {
      a->nls = std::make_unique<NonlinearSolver>(SUNNonlinSol_FixedPoint(a->y.get(), 0, ctx.get()));
      Check(CVodeSetNonlinearSolver(a->mem->get(), a->nls->get()), "CVodeSetNonlinearSolver");
    }
    slot = std::move(a);
    return *slot;
  }

  void SetAugTolerances(AugSystem& a, int na) {
    for (int i = 0; i < na; ++i) a.atol.data()[i] = i < rows ? atol : std::max(atol, kSensitivityAtol);
    Check(CVodeSVtolerances(a.mem->get(), rtol, a.atol.get()), "CVodeSVtolerances");
  }

  /// New tolerances for every later run (every CVODES memory made so far, and those to come).
  void SetTolerances(double new_rtol, double new_atol) {
    if (new_rtol == rtol && new_atol == atol) return;
    rtol = new_rtol;
    atol = new_atol;
    Check(CVodeSStolerances(mem->get(), rtol, atol), "CVodeSStolerances");
    if (np > 0) {
      abstol_s.assign(static_cast<std::size_t>(np), std::max(atol, kSensitivityAtol));
      Check(CVodeSensSStolerances(mem->get(), rtol, abstol_s.data()), "CVodeSensSStolerances");
    }
    for (std::size_t k = 0; k < augs.size(); ++k)
      if (augs[k]) SetAugTolerances(*augs[k], rows * (1 + static_cast<int>(k)));
  }

  static int AugRhs(double t, N_Vector yv, N_Vector ydot, void* ud) {
    auto* s = static_cast<Impl*>(ud);
    const double* yd = N_VGetArrayPointer_Serial(yv);
    double* dd = N_VGetArrayPointer_Serial(ydot);
    const int n = s->n, nr = s->rows;
    s->Load(t, yd);
    s->plant.CalcDerivatives(s->x, s->u, &s->dx);
    for (int i = 0; i < n; ++i) dd[i] = s->dx(i);
    if (nr > n) dd[n] = s->Running();
    ++s->rhs_evals;
    if (s->active == 0) return 0;
    s->plant.CalcJacobians(s->x, s->u, &s->fx, &s->fu);
    s->InputSensitivity(t);
    for (int c = 0; c < s->active; ++c)
      s->SensitivityRhs(s->col_order[static_cast<std::size_t>(c)], yd + nr * (1 + c), dd + nr * (1 + c), nr > n);
    return 0;
  }

  /// d/dt of column i of the sensitivities, (∂x/∂p_i, ∂c/∂p_i), at the point loaded last (x, u,
  /// fx, fu, du current): the variational equation and the running cost's derivative. Shared
  /// by the augmented ODE and CVODES's sensitivity right-hand side.
  void SensitivityRhs(int i, const double* S, double* dS, bool cost_row) const {
    for (int rr = 0; rr < n; ++rr) {
      double v = 0;
      for (int c = 0; c < n; ++c) v += fx(rr, c) * S[c];
      for (int j = 0; j < m; ++j) v += fu(rr, j) * du(j, i);
      dS[rr] = v;
    }
    if (!cost_row) return;
    double dc = 0;
    for (int j = 0; j < m; ++j) dc += 2 * scale * r(j) * (u(j) - u0(j)) * du(j, i);
    if (has_q)
      for (int c = 0; c < n; ++c) dc += 2 * scale * q(c) * (x(c) - xf(c)) * S[c];
    dS[n] = dc;
  }

  /// Column i of the sensitivities (∂(x, c)/∂p_i) of the current run; nullptr for a column of
  /// the augmented system that never became active (identically zero).
  double* SensColumn(int i) {
    if (!aug_run) return yS->data(i);
    const int slot = col_slot[static_cast<std::size_t>(i)];
    return slot < 0 ? nullptr : work.data() + rows * (1 + slot);
  }
  /// The state (x, c) of the current run.
  double* StateData() { return aug_run ? work.data() : y.data(); }

  static void Check(int flag, const char* call) {
    if (flag < 0)
      throw std::runtime_error(std::string(call) + " failed: " + plants::CvodeMessage(flag));
  }

  // x, u at time t from the state vector.
  void Load(double t, const double* yd) {
    for (int i = 0; i < n; ++i) x(i) = yd[i];
    InputAt(t);
  }

  void InputAt(double t) {
    for (int j = 0; j < m; ++j) {
      const Piece& c = pieces[j];
      if (par.control(j).order == 0) {
        u(j) = c.a;
      } else {
        const double s = (t - c.t0) / c.len;
        u(j) = c.a + (c.b - c.a) * s;
      }
    }
  }

  double Running() const {
    double L = 0;
    for (int j = 0; j < m; ++j) L += r(j) * (u(j) - u0(j)) * (u(j) - u0(j));
    if (has_q)
      for (int i = 0; i < n; ++i) L += q(i) * (x(i) - xf(i)) * (x(i) - xf(i));
    return scale * L;
  }

  static int Rhs(double t, N_Vector yv, N_Vector ydot, void* ud) {
    auto* s = static_cast<Impl*>(ud);
    const double* yd = N_VGetArrayPointer_Serial(yv);
    double* dd = N_VGetArrayPointer_Serial(ydot);
    s->Load(t, yd);
    s->plant.CalcDerivatives(s->x, s->u, &s->dx);
    for (int i = 0; i < s->n; ++i) dd[i] = s->dx(i);
    dd[s->n] = s->Running();
    ++s->rhs_evals;
    return 0;
  }

  static int Jac(double t, N_Vector yv, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
    auto* s = static_cast<Impl*>(ud);
    s->Load(t, N_VGetArrayPointer_Serial(yv));
    s->plant.CalcJacobians(s->x, s->u, &s->fx, &s->fu);
    const int n1 = s->n + 1;
    for (int c = 0; c < n1; ++c)
      for (int rr = 0; rr < n1; ++rr) {
        double v = 0;
        if (rr < s->n && c < s->n) v = s->fx(rr, c);
        else if (rr == s->n && c < s->n && s->has_q) v = 2 * s->scale * s->q(c) * (s->x(c) - s->xf(c));
        SM_ELEMENT_D(J, rr, c) = v;
      }
    return 0;
  }

  // ∂u/∂p on the current piece at time t (only the nonzero entries are touched).
  void InputSensitivity(double t) {
    du.setZero();
    for (int j = 0; j < m; ++j) {
      const Piece& c = pieces[j];
      if (par.control(j).order == 0) {
        du(j, c.ia) = 1;
        continue;
      }
      const double s = (t - c.t0) / c.len;
      du(j, c.ia) += 1 - s;
      du(j, c.ib) += s;
      const double slope = (c.b - c.a) / c.len;
      if (c.itk >= 0) du(j, c.itk) += -slope * (1 - s);
      if (c.itk1 >= 0) du(j, c.itk1) += -slope * s;
    }
  }

  static int SensRhs(int ns, double t, N_Vector yv, N_Vector, N_Vector* yS_, N_Vector* ySdot, void* ud,
                     N_Vector, N_Vector) {
    auto* s = static_cast<Impl*>(ud);
    s->Load(t, N_VGetArrayPointer_Serial(yv));
    s->plant.CalcJacobians(s->x, s->u, &s->fx, &s->fu);
    s->InputSensitivity(t);
    for (int i = 0; i < ns; ++i)
      s->SensitivityRhs(i, N_VGetArrayPointer_Serial(yS_[i]), N_VGetArrayPointer_Serial(ySdot[i]), true);
    return 0;
  }

  // The grid of p: interior points with their jumps, and the breakpoints of every control.
  void BuildGrid(const double* p) {
    const double tf = par.horizon();
    const double eps = 1e-10 * tf;
    bps.resize(static_cast<std::size_t>(m));
    marks.clear();
    for (int j = 0; j < m; ++j) {
      par.Breakpoints(p, j, &bps[j]);
      for (int k = 1; k < par.control(j).segments; ++k) marks.push_back({bps[j][k], j, k});
    }
    std::sort(marks.begin(), marks.end(), [](const Mark& a, const Mark& b) { return a.t < b.t; });
    grid.assign(1, 0.0);
    jumps.assign(1, {});
    for (const Mark& mk : marks) {
      const double t = std::clamp(mk.t, 0.0, tf);
      if (t - grid.back() > eps && tf - t > eps) {
        grid.push_back(t);
        jumps.emplace_back();
      }
      if (grid.size() == 1 || tf - t <= eps) continue;  // at 0 or tf: no interval to move
      const int param = par.BreakpointIndex(mk.j, mk.k);
      if (param < 0) continue;
      auto& js = jumps.back();
      auto it = std::find_if(js.begin(), js.end(), [&](const Jump& jq) { return jq.param == param; });
      if (it == js.end()) js.push_back({param, {mk.j}});
      else it->controls.push_back(mk.j);
    }
    grid.push_back(tf);
    jumps.emplace_back();
  }

  // The pieces of every control on grid interval [a, b].
  void SetPieces(const double* p, double a, double b) {
    const double mid = 0.5 * (a + b);
    for (int j = 0; j < m; ++j) {
      const auto& bp = bps[j];
      const int N = par.control(j).segments;
      int k = 0;
      while (k + 1 < N && bp[k + 1] <= mid) ++k;
      Piece& c = pieces[j];
      c.k = k;
      c.t0 = bp[k];
      c.len = std::max(bp[k + 1] - bp[k], 1e-300);
      par.SegmentValueIndex(j, k, &c.ia, &c.ib);
      c.a = p[c.ia];
      c.b = p[c.ib];
      c.itk = par.BreakpointIndex(j, k);
      c.itk1 = par.BreakpointIndex(j, k + 1);
    }
  }

  // F = (f, L) at x and the current u.
  void Augmented(Eigen::VectorXd* F) {
    plant.CalcDerivatives(x, u, &dx);
    F->head(n) = dx;
    (*F)(n) = Running();
  }

  /// Integrates over the horizon. With `sens`, sensitivities; with `samples`, sampling.
  bool Run(const Eigen::VectorXd& pv, bool sens, double period, Samples* samples, std::string* error) {
    const double* p = pv.data();
    sens = sens && np > 0;
    if (sens && augmented && !samples) return RunAugmented(p, error);
    aug_run = false;
    void* cm = mem->get();
    N_Vector yv = y.get();
    BuildGrid(p);
    double* yd = StateData();
    for (int i = 0; i < n; ++i) yd[i] = x0(i);
    yd[n] = 0;
    if (sens)
      for (int i = 0; i < np; ++i)
        for (int k = 0; k <= n; ++k) SensColumn(i)[k] = 0;
    Eigen::VectorXd uleft(m);
    const double tf = par.horizon();
    double next_sample = 0;
    auto record = [&](double t) {
      samples->t.push_back(t);
      samples->x.push_back(x);
      samples->u.push_back(u);
      Eigen::VectorXd yo;
      plant.CalcOutputs(x, &yo);
      samples->y.push_back(yo);
    };
    for (std::size_t gi = 0; gi + 1 < grid.size(); ++gi) {
      const double a = grid[gi], b = grid[gi + 1];
      SetPieces(p, a, b);
      if (sens) ApplyJumps(gi, yd, uleft, n + 1);
      if (samples && gi == 0) {
        Load(a, yd);
        record(a);
        next_sample = period;
      }
      Check(CVodeReInit(cm, a, yv), "CVodeReInit");
      if (np > 0) {
        if (sens) Check(CVodeSensReInit(cm, ism, yS->get()), "CVodeSensReInit");
        else Check(CVodeSensToggleOff(cm), "CVodeSensToggleOff");
      }
      Check(CVodeSetStopTime(cm, b), "CVodeSetStopTime");
      double tret = a;
      if (samples) {
        while (next_sample < b - 1e-9 * tf) {
          const int flag = CVode(cm, next_sample, yv, &tret, CV_NORMAL);
          if (flag < 0) return Fail(flag, tret, error);
          Load(tret, yd);
          record(tret);
          next_sample += period;
        }
      }
      const int flag = CVode(cm, b, yv, &tret, CV_NORMAL);
      if (flag < 0) return Fail(flag, tret, error);
      long nst = 0;
      CVodeGetNumSteps(cm, &nst);
      steps += nst;
      if (sens) Check(CVodeGetSens(cm, &tret, yS->get()), "CVodeGetSens");
      LeftLimits(b, &uleft);
      if (samples) {
        for (int i = 0; i < n; ++i) x(i) = yd[i];
        if (gi + 2 < grid.size()) {
          SetPieces(p, b, grid[gi + 2]);
          InputAt(b);
        } else {
          u = uleft;
        }
        record(b);
        if (std::abs(next_sample - b) <= 1e-9 * tf) next_sample += period;
      }
    }
    return true;
  }

  /// Jump conditions (thesis 3.6) at grid point gi, before its interval is integrated, on the
  /// state `state` and the first `nrows` rows of each column: ΔS_τ = F(x, u(τ⁻)) − F(x, u(τ⁺))
  /// for the controls switching at τ (the others keep their right values). The pieces of the
  /// interval starting there must be set (SetPieces); `uleft` holds the inputs' left limits.
  void ApplyJumps(std::size_t gi, const double* state, const Eigen::VectorXd& uleft, int nrows) {
    if (jumps[gi].empty()) return;
    Eigen::VectorXd Fl(n + 1), Fr(n + 1);
    for (int i = 0; i < n; ++i) x(i) = state[i];
    InputAt(grid[gi]);
    const Eigen::VectorXd uright = u;
    Augmented(&Fr);
    for (const Jump& jp : jumps[gi]) {
      u = uright;
      for (int j : jp.controls) u(j) = uleft(j);
      Augmented(&Fl);
      double* S = SensColumn(jp.param);
      for (int i = 0; i < nrows; ++i) S[i] += Fl(i) - Fr(i);
    }
    u = uright;
  }

  /// The inputs' left limits at the end b of the current pieces (for the jumps there).
  void LeftLimits(double b, Eigen::VectorXd* uleft) const {
    for (int j = 0; j < m; ++j) {
      const Piece& c = pieces[j];
      (*uleft)(j) = par.control(j).order == 0 ? c.a : c.a + (c.b - c.a) * (b - c.t0) / c.len;
    }
  }

  /// The order in which the sensitivity columns become nonzero along the grid of p (col_order,
  /// col_slot) and how many are nonzero on each grid interval (active_count). A column is zero
  /// until its parameter first moves an input (∂u/∂p ≠ 0 on an interval) or its switching time
  /// jumps (thesis 3.6): a step's later values and switching times, a ramp's later nodes. Those
  /// columns are left out of the ODE until then.
  void BuildActivation(const double* p) {
    col_order.clear();
    std::fill(col_slot.begin(), col_slot.end(), -1);
    active_count.assign(grid.size() > 0 ? grid.size() - 1 : 0, 0);
    auto add = [&](int i) {
      if (i < 0 || col_slot[static_cast<std::size_t>(i)] >= 0) return;
      col_slot[static_cast<std::size_t>(i)] = static_cast<int>(col_order.size());
      col_order.push_back(i);
    };
    for (std::size_t gi = 0; gi + 1 < grid.size(); ++gi) {
      for (const Jump& jp : jumps[gi]) add(jp.param);
      SetPieces(p, grid[gi], grid[gi + 1]);
      for (int j = 0; j < m; ++j) {
        const Piece& c = pieces[j];
        add(c.ia);
        if (par.control(j).order == 1) {
          add(c.ib);
          add(c.itk);
          add(c.itk1);
        }
      }
      active_count[gi] = static_cast<int>(col_order.size());
    }
  }

  /// The augmented integration (SensitivityMethod::kAugmented): on each grid interval an ODE
  /// of the state and the columns active there (BuildActivation); the full state lives in
  /// `work` (columns in activation order) between intervals.
  bool RunAugmented(const double* p, std::string* error) {
    aug_run = true;
    BuildGrid(p);
    BuildActivation(p);
    std::fill(work.begin(), work.end(), 0.0);
    for (int i = 0; i < n; ++i) work[static_cast<std::size_t>(i)] = x0(i);
    Eigen::VectorXd uleft(m);
    for (std::size_t gi = 0; gi + 1 < grid.size(); ++gi) {
      const double a = grid[gi], b = grid[gi + 1];
      SetPieces(p, a, b);
      ApplyJumps(gi, work.data(), uleft, rows);
      active = active_count[gi];
      AugSystem& sys = Aug(active);
      const std::size_t len = static_cast<std::size_t>(rows * (1 + active));
      double* yd = sys.y.data();
      std::copy(work.begin(), work.begin() + static_cast<std::ptrdiff_t>(len), yd);
      void* cm = sys.mem->get();
      Check(CVodeReInit(cm, a, sys.y.get()), "CVodeReInit");
      Check(CVodeSetStopTime(cm, b), "CVodeSetStopTime");
      double tret = a;
      const int flag = CVode(cm, b, sys.y.get(), &tret, CV_NORMAL);
      if (flag < 0) return Fail(flag, tret, error);
      long nst = 0;
      CVodeGetNumSteps(cm, &nst);
      steps += nst;
      std::copy(yd, yd + len, work.begin());
      LeftLimits(b, &uleft);
    }
    return true;
  }

  /// The running cost when it weighs the inputs only (Q = 0): on every segment a polynomial in
  /// t, so its integral and gradient are exact — scale·R_j·L·(α²+αβ+β²)/3 for a ramp from u0+α
  /// to u0+β over a length L (L·α² for a step) — and the cost is no part of the ODE.
  void ExactCost(const double* p, double* cost, Eigen::VectorXd* grad) {
    *cost = 0;
    if (grad) grad->setZero(np);
    std::vector<double>& bp = exact_bp;
    for (int j = 0; j < m; ++j) {
      const auto& c = par.control(j);
      par.Breakpoints(p, j, &bp);
      const double w = scale * r(j);
      double prev_I = 0;
      for (int k = 0; k < c.segments; ++k) {
        int ia = 0, ib = 0;
        par.SegmentValueIndex(j, k, &ia, &ib);
        const double al = p[ia] - u0(j), be = p[ib] - u0(j);
        const double L = bp[k + 1] - bp[k];
        const double I = c.order == 0 ? al * al : (al * al + al * be + be * be) / 3;
        *cost += w * L * I;
        if (grad) {
          if (c.order == 0) {
            (*grad)(ia) += w * L * 2 * al;
          } else {
            (*grad)(ia) += w * L * (2 * al + be) / 3;
            (*grad)(ib) += w * L * (al + 2 * be) / 3;
          }
          // Breakpoint k ends segment k−1 and starts segment k.
          const int ik = par.BreakpointIndex(j, k);
          if (ik >= 0) (*grad)(ik) += w * (prev_I - I);
        }
        prev_I = I;
      }
    }
  }

  bool Fail(int flag, double t, std::string* error) {
    *error = "the integration failed at t = " + std::to_string(t) + " s: " + plants::CvodeMessage(flag);
    return false;
  }

  const plants::Plant& plant;
  const Parameterization& par;
  const int n, m, np;
  const Eigen::VectorXd x0, xf, u0;
  const double scale;
  double rtol, atol;  // the tolerances in use (SetTolerances)
  Eigen::VectorXd r, q;
  bool has_q{false};
  bool exact_cost{false};  // Q = 0: the cost is integrated exactly (ExactCost), not by CVODES

  plants::sundials::Context ctx;
  plants::sundials::Vector y;
  plants::sundials::DenseMatrix jac;
  plants::sundials::DenseLinearSolver ls;
  std::unique_ptr<CvodeMemory> mem;
  std::unique_ptr<NonlinearSolver> nls, nls_sens;
  // The augmented systems (SensitivityMethod::kAugmented), by number of active columns.
  bool augmented{false};
  bool aug_run{false};  // the current run integrates the augmented system
  bool bdf_{false};
  int rows{0};          // rows of the state and of each column: n, or n + 1 with the cost
  std::vector<std::unique_ptr<AugSystem>> augs;
  std::vector<double> work;        // the state and every active column, in activation order
  std::vector<int> col_order;      // activation order: slot -> parameter
  std::vector<int> col_slot;       // parameter -> slot, -1 while inactive
  std::vector<int> active_count;   // active columns per grid interval
  int active{0};                   // active columns of the interval being integrated
  std::vector<double> exact_bp;
  std::unique_ptr<VectorArray> yS;
  std::vector<double> abstol_s;
  int ism{CV_SIMULTANEOUS};

  Eigen::VectorXd x, u, dx;
  Eigen::MatrixXd fx, fu, du;
  std::vector<Piece> pieces;
  std::vector<std::vector<double>> bps;
  std::vector<Mark> marks;
  std::vector<double> grid;
  std::vector<std::vector<Jump>> jumps;
  long steps{0}, rhs_evals{0};
};

Simulator::Simulator(const plants::Plant& plant, const Problem& problem, const Parameterization& par,
                     const Eigen::VectorXd& x0, const Eigen::VectorXd& xf, const Eigen::VectorXd& u0)
    : impl_(std::make_unique<Impl>(plant, problem, par, x0, xf, u0)) {}

Simulator::~Simulator() = default;

Evaluation Simulator::Evaluate(const Eigen::VectorXd& p, bool sensitivities) {
  const auto start = std::chrono::steady_clock::now();
  Evaluation e;
  Impl& s = *impl_;
  const long steps0 = s.steps, rhs0 = s.rhs_evals;
  try {
    e.ok = s.Run(p, sensitivities, 0, nullptr, &e.message);
  } catch (const std::exception& ex) {
    e.ok = false;
    e.message = ex.what();
  }
  ++stats_.simulations;
  stats_.steps += s.steps - steps0;
  stats_.rhs_evals += s.rhs_evals - rhs0;
  if (e.ok) {
    const double* yd = s.StateData();
    e.x_final = Eigen::Map<const Eigen::VectorXd>(yd, s.n);
    const bool grads = sensitivities && s.np > 0;
    if (grads) {
      e.dcost.resize(s.np);
      e.dx_final.resize(s.n, s.np);
      for (int i = 0; i < s.np; ++i) {
        const double* S = s.SensColumn(i);
        for (int r = 0; r < s.n; ++r) e.dx_final(r, i) = S ? S[r] : 0.0;
        e.dcost(i) = S && !s.exact_cost ? S[s.n] : 0.0;
      }
    } else if (sensitivities) {
      e.dcost.resize(0);
      e.dx_final.resize(s.n, 0);
    }
    if (s.exact_cost) s.ExactCost(p.data(), &e.cost, grads ? &e.dcost : nullptr);
    else e.cost = yd[s.n];
  }
  const double sec = Seconds(start);
  stats_.seconds += sec;
  if (sensitivities) {
    ++stats_.with_sensitivities;
    stats_.seconds_sens += sec;
  }
  return e;
}

bool Simulator::Sample(const Eigen::VectorXd& p, double period, Samples* out, std::string* error,
                       Evaluation* result) {
  const auto start = std::chrono::steady_clock::now();
  *out = Samples();
  bool ok = false;
  Impl& s = *impl_;
  const long steps0 = s.steps, rhs0 = s.rhs_evals;
  try {
    ok = s.Run(p, false, period, out, error);
  } catch (const std::exception& ex) {
    *error = ex.what();
  }
  ++stats_.simulations;
  stats_.steps += s.steps - steps0;
  stats_.rhs_evals += s.rhs_evals - rhs0;
  if (result) {
    *result = Evaluation();
    result->ok = ok;
    if (!ok) result->message = *error;
    if (ok) {
      const double* yd = s.StateData();
      result->x_final = Eigen::Map<const Eigen::VectorXd>(yd, s.n);
      if (s.exact_cost) s.ExactCost(p.data(), &result->cost, nullptr);
      else result->cost = yd[s.n];
    }
  }
  stats_.seconds += Seconds(start);
  return ok;
}

void Simulator::SetTolerances(double rtol, double atol) { impl_->SetTolerances(rtol, atol); }

bool Simulator::CostWithoutIntegration(const Eigen::VectorXd& p, double* cost) {
  if (!impl_->exact_cost) return false;
  impl_->ExactCost(p.data(), cost, nullptr);
  return true;
}

Eigen::VectorXd Simulator::Input(const Eigen::VectorXd& p, double t) const {
  const Parameterization& par = impl_->par;
  Eigen::VectorXd u(par.num_controls());
  std::vector<double> bp;
  for (int j = 0; j < par.num_controls(); ++j) {
    par.Breakpoints(p.data(), j, &bp);
    const int N = par.control(j).segments;
    int k = 0;
    while (k + 1 < N && bp[k + 1] <= t) ++k;
    double a = 0, b = 0;
    par.SegmentValues(p.data(), j, k, &a, &b);
    const double len = std::max(bp[k + 1] - bp[k], 1e-300);
    u(j) = par.control(j).order == 0 ? a : a + (b - a) * std::clamp((t - bp[k]) / len, 0.0, 1.0);
  }
  return u;
}

}  // namespace gradeflow::optimizer::internal

#include "plants/plant.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gradeflow::plants {
namespace {

constexpr double kGradeTolerance = 1e-10;  // max |f| at a grade (the documented contract)
constexpr int kMaxNewtonIterations = 100;

int FindIn(const std::vector<Quantity>& qs, std::string_view n) {
  for (std::size_t i = 0; i < qs.size(); ++i) {
    if (qs[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

std::string Names(const std::vector<Quantity>& qs) {
  std::string s;
  for (const auto& q : qs) s += (s.empty() ? "" : ", ") + q.name;
  return s;
}

void CheckNew(const std::vector<Quantity>& qs, const Quantity& q, const char* kind) {
  if (q.name.empty()) throw std::logic_error(std::string("plant ") + kind + " without a name");
  if (FindIn(qs, q.name) >= 0) {
    throw std::logic_error(std::string("duplicate plant ") + kind + " '" + q.name + "'");
  }
  if (!(q.min <= q.max)) {
    throw std::logic_error(std::string("plant ") + kind + " '" + q.name + "': min > max");
  }
}

// The start of Newton's method: the middle of a finite range, else its finite end, else 0.
double Start(const Quantity& q) {
  const bool lo = std::isfinite(q.min), hi = std::isfinite(q.max);
  if (lo && hi) return 0.5 * (q.min + q.max);
  if (lo) return q.min;
  if (hi) return q.max;
  return 0;
}

// Appends "name = v unit < min" style messages for values outside their bounds.
void CheckBounds(const std::vector<Quantity>& qs, const Eigen::VectorXd& v, std::string* out) {
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const auto& q = qs[i];
    const double x = v(static_cast<Eigen::Index>(i));
    std::ostringstream s;
    s.precision(6);
    if (x < q.min - 1e-9 * std::max(1.0, std::abs(q.min))) {
      s << q.name << " = " << x << " " << q.unit << " < min " << q.min;
    } else if (x > q.max + 1e-9 * std::max(1.0, std::abs(q.max))) {
      s << q.name << " = " << x << " " << q.unit << " > max " << q.max;
    } else {
      continue;
    }
    *out += (out->empty() ? "" : ", ") + s.str();
  }
}

}  // namespace

std::string Plant::Label() const { return name_ + " (" + config_ + ")"; }

void Plant::CheckSizes(const char* where, const Eigen::VectorXd& x, const Eigen::VectorXd* u,
                       const void* out) const {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument(Label() + ": " + where + ": " + what);
  };
  if (out == nullptr) fail("null output");
  if (x.size() != num_states()) {
    fail("x has " + std::to_string(x.size()) + " entries, expected " +
         std::to_string(num_states()) + " (" + Names(states_) + ")");
  }
  if (u != nullptr && u->size() != num_inputs()) {
    fail("u has " + std::to_string(u->size()) + " entries, expected " +
         std::to_string(num_inputs()) + " (" + Names(inputs_) + ")");
  }
}

void Plant::CalcDerivatives(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                            Eigen::VectorXd* dx) const {
  CheckSizes("CalcDerivatives", x, &u, dx);
  dx->resize(num_states());
  DoCalcDerivatives(x, u, dx);
}

void Plant::CalcJacobians(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                          Eigen::MatrixXd* dfdx, Eigen::MatrixXd* dfdu) const {
  CheckSizes("CalcJacobians", x, &u, dfdx);
  CheckSizes("CalcJacobians", x, &u, dfdu);
  dfdx->resize(num_states(), num_states());
  dfdu->resize(num_states(), num_inputs());
  DoCalcJacobians(x, u, dfdx, dfdu);
}

void Plant::CalcOutputs(const Eigen::VectorXd& x, Eigen::VectorXd* y) const {
  CheckSizes("CalcOutputs", x, nullptr, y);
  y->resize(num_outputs());
  DoCalcOutputs(x, y);
}

void Plant::CalcOutputJacobian(const Eigen::VectorXd& x, Eigen::MatrixXd* dhdx) const {
  CheckSizes("CalcOutputJacobian", x, nullptr, dhdx);
  dhdx->resize(num_outputs(), num_states());
  DoCalcOutputJacobian(x, dhdx);
}

int Plant::DeclareState(Quantity q, StateLimits limits) {
  CheckNew(states_, q, "state");
  limits.lower.value = q.min;
  limits.upper.value = q.max;
  if (!std::isfinite(q.min)) limits.lower.behavior = LimitBehavior::kNone;
  if (!std::isfinite(q.max)) limits.upper.behavior = LimitBehavior::kNone;
  for (const StateLimit* l : {&limits.lower, &limits.upper}) {
    if (l->behavior == LimitBehavior::kHoldAndAlarm && l->alarm.empty()) {
      throw std::logic_error("plant state '" + q.name + "': a kHoldAndAlarm limit needs an alarm");
    }
  }
  states_.push_back(std::move(q));
  state_limits_.push_back(std::move(limits));
  return num_states() - 1;
}

int Plant::DeclareInput(Quantity q) {
  CheckNew(inputs_, q, "input");
  inputs_.push_back(std::move(q));
  return num_inputs() - 1;
}

int Plant::DeclareOutput(Quantity q) {
  CheckNew(outputs_, q, "output");
  outputs_.push_back(std::move(q));
  return num_outputs() - 1;
}

int Plant::DeclareParameter(Parameter p) {
  for (const auto& e : parameters_) {
    if (e.name == p.name) throw std::logic_error("duplicate plant parameter '" + p.name + "'");
  }
  parameters_.push_back(std::move(p));
  return static_cast<int>(parameters_.size()) - 1;
}

void Plant::DeclareGrade(GradeSpec g) {
  for (const auto& e : grade_specs_) {
    if (e.name == g.name) throw std::logic_error("duplicate grade '" + g.name + "'");
  }
  grade_specs_.push_back(std::move(g));
}

void Plant::ScaleParameter(std::string_view n, double factor) {
  for (auto& p : parameters_) {
    if (p.name == n) {
      p.value *= factor;
      scalings_.push_back({p.name, factor});
      return;
    }
  }
  throw std::out_of_range(Label() + ": no parameter '" + std::string(n) + "'");
}

int Plant::FindState(std::string_view n) const { return FindIn(states_, n); }
int Plant::FindInput(std::string_view n) const { return FindIn(inputs_, n); }
int Plant::FindOutput(std::string_view n) const { return FindIn(outputs_, n); }

double Plant::parameter(std::string_view n) const {
  for (const auto& p : parameters_) {
    if (p.name == n) return p.value;
  }
  std::string known;
  for (const auto& p : parameters_) known += (known.empty() ? "" : ", ") + p.name;
  throw std::out_of_range(Label() + ": no parameter '" + std::string(n) + "' (parameters: " +
                          known + ")");
}

const GradeSpec& Plant::grade_spec(std::string_view n) const {
  for (const auto& g : grade_specs_) {
    if (g.name == n) return g;
  }
  std::string known;
  for (const auto& g : grade_specs_) known += (known.empty() ? "" : ", ") + g.name;
  throw std::out_of_range(Label() + ": no grade '" + std::string(n) + "' (grades: " +
                          (known.empty() ? "none" : known) + ")");
}

Grade Plant::SolveGrade(const GradeSpec& spec) const {
  const int n = num_states(), m = num_inputs();
  const std::string where = Label() + ": grade '" + spec.name + "'";
  if (static_cast<int>(spec.values.size()) != m) {
    throw std::invalid_argument(where + " gives " + std::to_string(spec.values.size()) +
                                " values; a grade needs exactly " + std::to_string(m) +
                                " (one per input)");
  }
  const bool by_outputs = spec.by == GradeSpec::By::kOutputs;
  std::vector<int> index;  // output or input index of each spec value
  for (const auto& [qname, value] : spec.values) {
    const int i = by_outputs ? FindOutput(qname) : FindInput(qname);
    if (i < 0) {
      throw std::invalid_argument(where + ": no " + (by_outputs ? "output" : "input") + " '" +
                                  qname + "' (" + (by_outputs ? "outputs: " : "inputs: ") +
                                  Names(by_outputs ? outputs_ : inputs_) + ")");
    }
    if (std::find(index.begin(), index.end(), i) != index.end()) {
      throw std::invalid_argument(where + ": '" + qname + "' given twice");
    }
    if (!std::isfinite(value)) throw std::invalid_argument(where + ": '" + qname + "' not finite");
    index.push_back(i);
  }

  // Unknowns z = (x, u); equations F(z) = (f(x, u), spec(z)).
  Eigen::VectorXd x(n), u(m), f(n), y(num_outputs());
  for (int i = 0; i < n; ++i) x(i) = Start(states_[static_cast<std::size_t>(i)]);
  for (int j = 0; j < m; ++j) u(j) = Start(inputs_[static_cast<std::size_t>(j)]);
  if (!by_outputs) {
    for (int k = 0; k < m; ++k) u(index[static_cast<std::size_t>(k)]) = spec.values[static_cast<std::size_t>(k)].second;
  }
  auto residual = [&](const Eigen::VectorXd& xx, const Eigen::VectorXd& uu, Eigen::VectorXd* r) {
    r->resize(n + m);
    CalcDerivatives(xx, uu, &f);
    r->head(n) = f;
    if (by_outputs) CalcOutputs(xx, &y);
    for (int k = 0; k < m; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const int i = index[ks];
      (*r)(n + k) = (by_outputs ? y(i) : uu(i)) - spec.values[ks].second;
    }
  };

  Eigen::VectorXd r, r_new, x_new(n), u_new(m), dz;
  Eigen::MatrixXd J(n + m, n + m), dfdx, dfdu, dhdx;
  residual(x, u, &r);
  int iter = 0;
  for (; iter < kMaxNewtonIterations; ++iter) {
    if (r.lpNorm<Eigen::Infinity>() <= 1e-15) break;
    CalcJacobians(x, u, &dfdx, &dfdu);
    J.setZero();
    J.topLeftCorner(n, n) = dfdx;
    J.topRightCorner(n, m) = dfdu;
    if (by_outputs) CalcOutputJacobian(x, &dhdx);
    for (int k = 0; k < m; ++k) {
      const int i = index[static_cast<std::size_t>(k)];
      if (by_outputs) {
        J.row(n + k).head(n) = dhdx.row(i);
      } else {
        J(n + k, n + i) = 1;
      }
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
    if (!lu.isInvertible()) {
      throw std::runtime_error(where + ": the stationary-point equations are singular (the spec " +
                               "does not determine the grade)");
    }
    dz = lu.solve(-r);
    // Backtracking on |F|_2 (Armijo); a tiny accepted decrease ends the loop at round-off.
    const double r0 = r.norm();
    bool accepted = false;
    for (double lambda = 1; lambda >= 1e-10; lambda *= 0.5) {
      x_new = x + lambda * dz.head(n);
      u_new = u + lambda * dz.tail(m);
      residual(x_new, u_new, &r_new);
      if (r_new.allFinite() && r_new.norm() < (1 - 1e-4 * lambda) * r0) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;  // no more progress: round-off level, or stalled (checked below)
    x = x_new;
    u = u_new;
    r = r_new;
  }

  Grade g;
  g.name = spec.name;
  g.description = spec.description;
  CalcDerivatives(x, u, &f);
  g.residual = f.lpNorm<Eigen::Infinity>();
  g.iterations = iter;
  const double spec_residual = r.tail(m).lpNorm<Eigen::Infinity>();
  if (!(g.residual <= kGradeTolerance) || !(spec_residual <= kGradeTolerance)) {
    std::ostringstream s;
    s << where << ": Newton's method did not converge (max |f| = " << g.residual
      << ", spec residual = " << spec_residual << " after " << iter << " iterations)";
    throw std::runtime_error(s.str());
  }
  CalcOutputs(x, &y);
  std::string out;
  CheckBounds(states_, x, &out);
  CheckBounds(inputs_, u, &out);
  CheckBounds(outputs_, y, &out);
  if (!out.empty()) {
    throw std::runtime_error(where + ": the stationary point is outside the declared bounds: " + out);
  }
  g.x = x;
  g.u = u;
  g.y = y;
  return g;
}

std::vector<Grade> Plant::SolveGrades() const {
  std::vector<Grade> grades;
  grades.reserve(grade_specs_.size());
  for (const auto& s : grade_specs_) grades.push_back(SolveGrade(s));
  return grades;
}

}  // namespace gradeflow::plants

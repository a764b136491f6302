#include "mpc/model.h"

#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace gradeflow::mpc {

namespace {

bool Finite(const Eigen::MatrixXd& m) { return m.size() == 0 || m.allFinite(); }

std::string Size(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

}  // namespace

std::string DiscreteModel::Check() const {
  const auto nn = A.rows(), mm = B.cols();
  if (A.cols() != nn) return "A is " + Size(A) + ", not square";
  if (B.rows() != nn) return "B is " + Size(B) + ", A is " + Size(A);
  struct Pair {
    const char* c;
    const char* d;
    const Eigen::MatrixXd& C;
    const Eigen::MatrixXd* D;
  };
  for (const Pair& p : {Pair{"Cy", nullptr, Cy, nullptr}, Pair{"Cz", "Dz", Cz, &Dz}, Pair{"Cc", "Dc", Cc, &Dc}}) {
    if (p.C.cols() != nn) return std::string(p.c) + " is " + Size(p.C) + ", A is " + Size(A);
    if (p.D && (p.D->rows() != p.C.rows() || p.D->cols() != mm))
      return std::string(p.d) + " is " + Size(*p.D) + ", needs " + std::to_string(p.C.rows()) + "x" +
             std::to_string(mm);
  }
  for (const auto* M : {&A, &B, &Cy, &Cz, &Dz, &Cc, &Dc})
    if (!Finite(*M)) return "a matrix has an entry that is not finite";
  if (!(h > 0) || !std::isfinite(h)) return "the sample h must be a positive number of seconds";
  return "";
}

void DiscretizeZoh(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& Bc, double h,
                   Eigen::MatrixXd* A, Eigen::MatrixXd* B) {
  if (!(h > 0) || !std::isfinite(h))
    throw std::invalid_argument("the sample h must be a positive number of seconds");
  const auto n = Ac.rows(), m = Bc.cols();
  if (Ac.cols() != n || Bc.rows() != n)
    throw std::invalid_argument("Ac is " + Size(Ac) + " and Bc " + Size(Bc) + ": they do not agree");
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = Ac * h;
  M.topRightCorner(n, m) = Bc * h;
  const Eigen::MatrixXd E = M.exp();
  *A = E.topLeftCorner(n, n);
  *B = E.topRightCorner(n, m);
}

DiscreteModel Linearize(const plants::Plant& plant, const plants::Grade& grade, double h,
                        const OutputSelection& sel) {
  const auto p = static_cast<int>(plant.outputs().size());
  auto rows = [&](const std::vector<int>& idx, const char* what, const Eigen::MatrixXd& C) {
    Eigen::MatrixXd R(static_cast<Eigen::Index>(idx.size()), C.cols());
    for (std::size_t i = 0; i < idx.size(); ++i) {
      if (idx[i] < 0 || idx[i] >= p)
        throw std::invalid_argument(std::string(what) + " output " + std::to_string(idx[i]) +
                                    ": the plant has outputs 0.." + std::to_string(p - 1));
      R.row(static_cast<Eigen::Index>(i)) = C.row(idx[i]);
    }
    return R;
  };
  Eigen::MatrixXd fx, fu, hx;
  plant.CalcJacobians(grade.x, grade.u, &fx, &fu);
  plant.CalcOutputJacobian(grade.x, &hx);
  if (!fx.allFinite() || !fu.allFinite() || !hx.allFinite())
    throw std::invalid_argument("the plant's Jacobians at grade " + grade.name + " are not finite");
  DiscreteModel md;
  md.h = h;
  DiscretizeZoh(fx, fu, h, &md.A, &md.B);
  md.Cy = rows(sel.measured, "measured", hx);
  md.Cz = rows(sel.controlled, "controlled", hx);
  md.Cc = rows(sel.constrained, "constrained", hx);
  md.Dz = Eigen::MatrixXd::Zero(md.Cz.rows(), fu.cols());
  md.Dc = Eigen::MatrixXd::Zero(md.Cc.rows(), fu.cols());
  md.x0 = grade.x;
  md.u0 = grade.u;
  md.y0 = grade.y;
  for (const auto& q : plant.states()) md.states.push_back(q.name);
  for (const auto& q : plant.inputs()) md.inputs.push_back(q.name);
  for (const auto& q : plant.outputs()) md.outputs.push_back(q.name);
  return md;
}

}  // namespace gradeflow::mpc

#include "mpc/analysis.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gradeflow::mpc {

namespace {

/// ‖M‖₂ by the power iteration on MᴴM, to a relative 1e-10 (a small matrix; an SVD would cost
/// this file most of its build time).
double LargestSingularValue(const Eigen::MatrixXcd& M) {
  if (M.size() == 0) return 0;
  const Eigen::MatrixXcd G = M.adjoint() * M;
  Eigen::VectorXcd v = Eigen::VectorXcd::Ones(G.cols()) / std::sqrt(static_cast<double>(G.cols()));
  double lambda = 0;
  for (int it = 0; it < 500; ++it) {
    Eigen::VectorXcd w = G * v;
    const double norm = w.norm();
    if (norm == 0) return 0;
    v = w / norm;
    const double next = norm;
    const bool done = std::abs(next - lambda) <= 1e-10 * next;
    lambda = next;
    if (done) break;
  }
  return std::sqrt(lambda);
}

}  // namespace

LoopAnalysis AnalyzeLoop(const Controller& c, const DiscreteModel& plant, int points, double w_min) {
  const LinearController lc = c.Linear();
  const Eigen::Index n = plant.A.rows(), m = plant.B.cols(), p = plant.Cy.rows(), nc = lc.A.rows();
  if (plant.A.cols() != n || plant.B.rows() != n || plant.Cy.cols() != n)
    throw std::invalid_argument("the plant's matrices do not agree");
  if (m != lc.C.rows() || p != lc.By.cols())
    throw std::invalid_argument("the plant has " + std::to_string(m) + " inputs and " + std::to_string(p) +
                                " measurements; the controller " + std::to_string(lc.C.rows()) + " and " +
                                std::to_string(lc.By.cols()));
  if (points < 2) throw std::invalid_argument("at least 2 frequencies");
  if (!(plant.h > 0)) throw std::invalid_argument("the plant's sample must be positive");

  LoopAnalysis a;
  // The closed loop: x+ = A x + B u, u = Cc ξ + Dy y, ξ+ = Ac ξ + By y, y = Cy x (+ v).
  Eigen::MatrixXd Acl(n + nc, n + nc);
  Acl << plant.A + plant.B * lc.Dy * plant.Cy, plant.B * lc.C, lc.By * plant.Cy, lc.A;
  a.poles = Acl.eigenvalues();
  a.controller_poles = nc > 0 ? Eigen::VectorXcd(lc.A.eigenvalues()) : Eigen::VectorXcd();
  a.stable = a.poles.size() == 0 || a.poles.cwiseAbs().maxCoeff() < 1;
  using C = std::complex<double>;
  const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(p, p);
  auto at = [&](C z, FrequencyPoint* f) {
    const Eigen::MatrixXcd P =
        plant.Cy.cast<C>() * (z * Eigen::MatrixXcd::Identity(n, n) - plant.A.cast<C>()).partialPivLu().solve(plant.B.cast<C>());
    Eigen::MatrixXcd K = lc.Dy.cast<C>();
    if (nc > 0)
      K += lc.C.cast<C>() * (z * Eigen::MatrixXcd::Identity(nc, nc) - lc.A.cast<C>()).partialPivLu().solve(lc.By.cast<C>());
    f->L = -P * K;
    f->S = (I + f->L).partialPivLu().inverse();
    f->T = I - f->S;
  };
  if (a.stable) {
    // S(1) from the closed loop's state space (no division by a pole at z = 1 of the
    // controller's integrators): S(1) = I + C_cl (I − A_cl)⁻¹ B_v.
    Eigen::MatrixXd Bv(n + nc, p), Ccl(p, n + nc);
    Bv << plant.B * lc.Dy, lc.By;
    Ccl << plant.Cy, Eigen::MatrixXd::Zero(p, nc);
    a.S0 = Ccl * (Eigen::MatrixXd::Identity(n + nc, n + nc) - Acl).partialPivLu().solve(Bv) + Eigen::MatrixXd::Identity(p, p);
  }
  const double w_max = M_PI / plant.h;
  const double w0 = w_min > 0 ? std::min(w_min, w_max / 10) : w_max / 1000;
  a.response.resize(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    FrequencyPoint& f = a.response[static_cast<std::size_t>(i)];
    f.w = w0 * std::pow(w_max / w0, static_cast<double>(i) / (points - 1));
    at(std::polar(1.0, f.w * plant.h), &f);
    const double peak = LargestSingularValue(f.S);
    if (peak > a.sensitivity_peak) a.sensitivity_peak = peak, a.sensitivity_peak_w = f.w;
  }
  return a;
}

DiscreteModel DesignLoopPlant(const Controller& c) {
  DiscreteModel md = c.spec().model;
  if (c.spec().mode == ControlMode::kStateFeedback || c.spec().mode == ControlMode::kStateIntegrators)
    md.Cy = Eigen::MatrixXd::Identity(md.n(), md.n());
  return md;
}

}  // namespace gradeflow::mpc

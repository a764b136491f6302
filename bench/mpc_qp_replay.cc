// The QPs of `gradeflow mpc qp --dump DIR` solved again by gradeflow's solvers (mpc/qp.h), for
// the comparison with other solvers on the same problems (bench/mpc_peers.sh): each sample's QP
// min ½xᵀHx + gᵀx, Ax ≤ b, timed alone (the whole solve, nothing of the simulation), `repeats`
// times; prints per solver the median of the per-sample medians and the worst, in µs, and the
// objective of each sample's solution to OUT (one row per sample, one column per solver). The
// active set solves into the result it wrote before (ActiveSetQp::Solve(..., QpResult*)), as
// the MPC controller does, so that its storage is reused.
//
//   BUILD/bench/mpc_qp_replay DIR [REPEATS] [OUT.csv]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mpc/qp.h"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::vector<std::vector<double>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "mpc_qp_replay: cannot read %s\n", path.c_str());
    std::exit(1);
  }
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(std::move(r));
  }
  return rows;
}

MatrixXd ToMatrix(const std::vector<std::vector<double>>& rows) {
  MatrixXd M(static_cast<Eigen::Index>(rows.size()), rows.empty() ? 0 : static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c) M(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
  return M;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR [REPEATS] [OUT.csv]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 20;
  const MatrixXd H = ToMatrix(ReadCsv(dir + "/H.csv")), A = ToMatrix(ReadCsv(dir + "/A.csv"));
  const MatrixXd G = ToMatrix(ReadCsv(dir + "/g.csv")), B = ToMatrix(ReadCsv(dir + "/b.csv"));
  const Eigen::Index samples = G.rows();
  gradeflow::mpc::ActiveSetQp as;
  gradeflow::mpc::InteriorPointQp ip;
  if (!as.Setup(H) || !as.SetConstraints(A) || !ip.Setup(H)) {
    std::fprintf(stderr, "mpc_qp_replay: H is not positive definite\n");
    return 1;
  }
  const char* names[] = {"active-set warm", "active-set cold", "interior-point"};
  std::vector<std::vector<double>> objective(3, std::vector<double>(static_cast<std::size_t>(samples)));
  for (int solver = 0; solver < 3; ++solver) {
    std::vector<double> per_sample;
    gradeflow::mpc::QpResult prev;
    for (Eigen::Index k = 0; k < samples; ++k) {
      const VectorXd g = G.row(k).transpose(), b = B.row(k).transpose();
      gradeflow::mpc::ActiveSetQp::Start start{prev.x, prev.active, prev.factor};
      const bool warm = solver == 0 && k > 0;
      std::vector<double> t;
      gradeflow::mpc::QpResult res;
      for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        if (solver == 2)
          res = ip.Solve(g, A, b);
        else
          as.Solve(g, b, warm ? &start : nullptr, {}, &res);  // (into the last result, as the controller does)
        t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      }
      if (res.status != gradeflow::mpc::QpStatus::kOptimal) {
        std::fprintf(stderr, "mpc_qp_replay: %s: sample %ld: %s %s\n", names[solver], static_cast<long>(k),
                     gradeflow::mpc::QpStatusName(res.status), res.message.c_str());
        return 1;
      }
      per_sample.push_back(Median(t));
      objective[static_cast<std::size_t>(solver)][static_cast<std::size_t>(k)] = 0.5 * res.x.dot(H * res.x) + g.dot(res.x);
      prev = res;
    }
    std::printf("%-18s median %9.2f us  worst %9.2f us  (%ld QPs, %d repeats)\n", names[solver], Median(per_sample),
                *std::max_element(per_sample.begin(), per_sample.end()), static_cast<long>(samples), repeats);
  }
  if (argc > 3) {
    std::ofstream out(argv[3]);
    out.precision(17);
    for (Eigen::Index k = 0; k < samples; ++k)
      out << objective[0][static_cast<std::size_t>(k)] << "," << objective[1][static_cast<std::size_t>(k)] << ","
          << objective[2][static_cast<std::size_t>(k)] << "\n";
  }
  return 0;
}

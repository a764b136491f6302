#pragma once
/// @file
/// `gradeflow mpc` (docs/mpc.md): the MPC tools of thesis chapter 4 on a controller file.
///   gradeflow mpc check CONTROLLER.json          the controller as designed (sizes, K_s, poles)
///   gradeflow mpc sim --controller FILE ...      MPCSim: closed loop with the plant
///   gradeflow mpc qp --controller FILE --dump DIR   each sample's QP, for other solvers
///   gradeflow mpc analyze CONTROLLER.json        MPCfrsp: poles, S and T, Bode plots

#include <CLI/CLI.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace gradeflow::cli {

struct MpcArgs {
  CLI::App* check{nullptr};
  CLI::App* sim{nullptr};
  CLI::App* qp{nullptr};
  CLI::App* analyze{nullptr};
  int points{200};
  std::string csv, svg;
  std::string controller;
  std::string plant, config;              ///< the plant simulated (default: the controller's)
  std::vector<std::string> mismatch;      ///< PARAM*FACTOR on the simulated plant
  bool linear{false};
  std::optional<double> until;
  std::vector<std::string> set_points, disturbances;
  std::string scenario;
  std::string solver;
  std::string trend, predictions, dump;
  bool json{false};
};

CLI::App* AddMpcCommand(CLI::App* app, MpcArgs* args);
/// @returns the exit code: 0, 1 (a controller file or scenario refused), 2 (usage), 3 (the
/// plant's integration failed, or an output file could not be written), 4 (analyze: the
/// closed loop is unstable).
int MpcCommand(const MpcArgs& args, std::ostream& out, std::ostream& err);

}  // namespace gradeflow::cli

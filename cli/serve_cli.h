#pragma once
/// @file
/// `gradeflow serve`: the live host (control loop, plant, DCS, charts) behind the REST API,
/// the WebSocket push and the browser UI (docs/api.md, docs/cli.md).

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "cli/plant_cli.h"

namespace gradeflow::cli {

struct ServeArgs {
  PlantArgs plant;
  std::string library;             ///< --library DIR: the grade-change library folder
  std::vector<std::string> charts; ///< --chart FILE: more charts to offer
  std::string bind{"127.0.0.1"};
  unsigned short port{8080};
  double speed{1};
  double period{0.01};
  int threads{1};
  bool realtime{false};
  std::string static_dir;          ///< default: web/static
  double deviation_band{1.0};
  double write_rate{50}, read_rate{2000};
};

/// Adds the `serve` subcommand. @returns it.
CLI::App* AddServeCommand(CLI::App* app, ServeArgs* args);

/// Runs the server until SIGINT or SIGTERM. @returns the exit code.
int ServeCommand(const ServeArgs& args);

}  // namespace gradeflow::cli

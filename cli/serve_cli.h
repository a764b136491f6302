#pragma once
/// @file
/// `gradeflow serve`: the live host (control loop, plant, DCS, charts) behind the REST API,
/// the WebSocket push and the browser UI (docs/api.md, docs/cli.md).

#include <CLI/CLI.hpp>
#include <cstddef>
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
  std::string store;               ///< --store FILE: durable records (docs/recovery.md)
  std::string audit_key;           ///< --audit-key FILE (default: FILE.key beside the store)
  bool discard_journal{false};     ///< --discard-journal: discard a journal that does not fit
  bool init_store{false};       ///< --init: a new store although its key file exists
  std::string tls_cert, tls_key;   ///< --tls-cert/--tls-key: HTTPS and WSS (docs/security.md)
  std::vector<std::string> allow_hosts;  ///< --allow-host NAME: more names the Host header may give
  std::size_t max_connections{1024};     ///< --max-connections
  std::size_t max_connections_per_address{64};  ///< --max-connections-per-address
  int request_timeout{10};               ///< --request-timeout: s for a connection's first request
  std::string io;                  ///< --io modbus: the plant is a device (docs/io.md)
  std::string io_map;              ///< --map FILE: the device's map
  std::string modbus_listen;       ///< --modbus-listen ADDR:PORT: a Modbus TCP server for a SCADA
  std::string modbus_map;          ///< --modbus-map FILE: what it exposes (a server map, docs/io.md)
};

/// Adds the `serve` subcommand. @returns it.
CLI::App* AddServeCommand(CLI::App* app, ServeArgs* args);

/// Runs the server until SIGINT or SIGTERM. @returns the exit code.
int ServeCommand(const ServeArgs& args);

}  // namespace gradeflow::cli

#pragma once
/// @file
/// The plant side of the command line (docs/cli.md, docs/plants.md): the options every
/// subcommand that uses a plant accepts (--plant, --config, --dcs, --grade, --mismatch,
/// --disturb, --noise, --seed, --rtol, --atol), building a plant + DCS simulation from them, and
/// the subcommands `gradeflow plant` and `gradeflow simulate`.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "host/plant_setup.h"
#include "plants/dcs.h"
#include "plants/plant.h"
#include "plants/simulator.h"
#include "tags/tag_table.h"

namespace gradeflow::cli {

/// The plant options and the simulation built from them live in the host library
/// (host/plant_setup.h); the command line uses them under these names.
using PlantArgs = host::PlantArgs;

/// Adds --plant (unless `positional_plant`), --config and --dcs to a subcommand; with
/// `simulation` also --grade, --mismatch, --disturb, --noise, --seed, --rtol and --atol.
/// @returns the --plant option (or nullptr).
CLI::Option* AddPlantOptions(CLI::App* app, PlantArgs* args, bool simulation);

using PlantSetup = host::PlantSetup;
using host::BuildPlant;

/// `gradeflow plant [NAME] [--config C] [--dcs D] [--grades] [--json]`. @returns the exit code.
int PlantCommand(const PlantArgs& args, bool grades, bool json, std::ostream& out,
                 std::ostream& err);

struct SimulateArgs {
  std::optional<double> until;
  double period{0.01};
  double speedup{0};
  std::vector<std::string> sets;
  std::string script;
  std::string trend;
  std::optional<double> every;
  bool json{false};
  std::string modbus_listen;  ///< ADDR:PORT: serve the plant as a Modbus TCP device
  std::string modbus_map;     ///< the tags it exposes
};

/// `gradeflow simulate --plant NAME ... --until T`: the plant and its DCS without a chart.
/// @returns the exit code.
int SimulateCommand(const PlantArgs& args, const SimulateArgs& s, std::ostream& out,
                    std::ostream& err);

/// Applies --set TAG=VALUE (numbers, true, false) to a table at time t.
/// @returns false with a message naming the bad assignment.
bool ApplySets(const std::vector<std::string>& sets, double t, tags::TagTable* table,
               std::string* error);

/// Trend CSV: header "t,<every tag in table order>", then one row per sample.
void WriteTrendHeader(std::ostream& out, const tags::TagTable& table);
void WriteTrendRow(std::ostream& out, double t, const tags::TagTable& table);

}  // namespace gradeflow::cli

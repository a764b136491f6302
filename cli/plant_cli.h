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

#include "plants/dcs.h"
#include "plants/plant.h"
#include "plants/simulator.h"
#include "tags/tag_table.h"

namespace gradeflow::cli {

/// The plant options, as given on the command line.
struct PlantArgs {
  std::string plant;                  ///< --plant NAME
  std::string config;                 ///< --config NAME: the plant configuration
  std::string dcs;                    ///< --dcs NAME|FILE: the DCS configuration
  std::string grade;                  ///< --grade NAME: start at this stationary point
  std::vector<std::string> mismatch;  ///< --mismatch PARAM=FACTOR (or PARAM*FACTOR)
  std::vector<std::string> disturb;   ///< --disturb TARGET:step|ramp:TIME:AMOUNT[:DURATION]
  std::vector<std::string> noise;     ///< --noise TAG=SIGMA or SIGMA (every state)
  std::uint64_t seed{1};              ///< --seed N
  std::optional<double> rtol, atol;   ///< --rtol, --atol: override the DCS file's tolerances
};

/// Adds --plant (unless `positional_plant`), --config and --dcs to a subcommand; with
/// `simulation` also --grade, --mismatch, --disturb, --noise, --seed, --rtol and --atol.
/// @returns the --plant option (or nullptr).
CLI::Option* AddPlantOptions(CLI::App* app, PlantArgs* args, bool simulation);

/// Everything a plant simulation needs, built from PlantArgs.
struct PlantSetup {
  std::unique_ptr<plants::Plant> nominal;  ///< the model: grades, DCS tuning
  std::unique_ptr<plants::Plant> truth;    ///< the simulated plant (nominal, or scaled)
  plants::DcsConfig dcs;
  std::string dcs_source;                  ///< where the DCS configuration came from
  plants::Grade grade;                     ///< the start: a grade of the nominal model
  std::unique_ptr<plants::Simulator> sim;
  std::vector<std::string> warnings;
};

/// Resolves the plant, its configuration (default: the DCS file's plant_config, else the
/// plant's default), the DCS configuration (default: the built-in one named after the plant,
/// if any; else no loops) and, with `simulate`, the grade (default: the plant's first), the
/// mismatch, disturbances and noise; declares the tags in *table and starts the simulation at
/// the grade at t = 0.
/// @returns false with the reasons (for the user) in *errors.
bool BuildPlant(const PlantArgs& args, bool simulate, tags::TagTable* table, PlantSetup* out,
                std::vector<std::string>* errors);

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

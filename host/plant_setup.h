#pragma once
/// @file
/// Building a plant + DCS simulation from the plant options (--plant, --config, --dcs, --grade,
/// --mismatch, --disturb, --noise, --seed, --rtol, --atol; docs/cli.md, docs/plants.md): used
/// by the command line (`gradeflow run`, `simulate`, `plant`, `validate`) and by the live host
/// (`gradeflow serve`).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plants/dcs.h"
#include "plants/plant.h"
#include "plants/simulator.h"
#include "tags/tag_table.h"

namespace gradeflow::host {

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

}  // namespace gradeflow::host

#include "host/plant_setup.h"

#include <cmath>
#include <stdexcept>

#include "base/text.h"
#include "mpc/dcs_block.h"
#include "plants/registry.h"

namespace gradeflow::host {

bool BuildPlant(const PlantArgs& a, bool simulate, tags::TagTable* table, PlantSetup* out,
                std::vector<std::string>* errors) {
  const std::size_t before = errors->size();
  if (a.plant.empty()) {
    errors->push_back("no plant given (--plant NAME; plants: " + JoinNames(plants::PlantNames()) + ")");
    return false;
  }
  try {
    plants::Configs(a.plant);  // unknown plant: the message lists the known ones
  } catch (const std::invalid_argument& e) {
    errors->push_back(e.what());
    return false;
  }

  // The DCS configuration: given, or the built-in one named after the plant, or none.
  if (!a.dcs.empty()) {
    if (!plants::FindDcsConfig(a.dcs, &out->dcs, errors)) return false;
    out->dcs_source = plants::BuiltinDcsConfig(a.dcs) ? "plants/config/" + a.dcs + ".json (built in)" : a.dcs;
  } else if (plants::BuiltinDcsConfig(a.plant)) {
    if (!plants::FindDcsConfig(a.plant, &out->dcs, errors)) return false;
    out->dcs_source = "plants/config/" + a.plant + ".json (built in)";
  } else {
    out->dcs = {};
    out->dcs.name = "none";
    out->dcs.plant = a.plant;
    out->dcs_source = "none: no loops (every input is written by the chart or an operator)";
  }
  const std::string config = a.config.empty() ? out->dcs.plant_config : a.config;
  if (!a.config.empty() && !out->dcs.plant_config.empty() && a.config != out->dcs.plant_config)
    out->warnings.push_back("warning: DCS configuration '" + out->dcs.name + "' was tuned for " +
                            a.plant + " (" + out->dcs.plant_config + "), not (" + a.config + ")");
  if (a.rtol) out->dcs.integrator.rtol = *a.rtol;
  if (a.atol) out->dcs.integrator.atol = *a.atol;

  std::vector<plants::ParameterScaling> scalings;
  for (std::string m : a.mismatch) {
    if (auto eq = m.find('='); eq != std::string::npos) m[eq] = '*';
    try {
      scalings.push_back(plants::ParseScaling(m));
    } catch (const std::invalid_argument& e) {
      errors->push_back(std::string("--mismatch: ") + e.what() + " (also PARAM=FACTOR)");
    }
  }
  try {
    out->nominal = plants::MakePlant(a.plant, config);
    out->truth = plants::MakePlant(a.plant, config, scalings);
  } catch (const std::invalid_argument& e) {
    errors->push_back(e.what());
    return false;
  }
  if (errors->size() != before) return false;

  plants::SimulatorOptions so;
  so.integrator = out->dcs.integrator;
  so.seed = a.seed;
  so.blocks = mpc::MakeDcsBlock;  // the DCS configuration's MPC blocks
  if (simulate) {
    const auto& specs = out->nominal->grade_specs();
    if (specs.empty() && a.grade.empty()) {
      errors->push_back("plant '" + a.plant + "' (" + out->nominal->config() +
                        ") declares no grades to start at");
      return false;
    }
    try {
      const std::string g = a.grade.empty() ? specs.front().name : a.grade;
      out->grade = out->nominal->SolveGrade(out->nominal->grade_spec(g));
    } catch (const std::exception& e) {
      errors->push_back(e.what());
      return false;
    }
    for (const auto& d : a.disturb) {
      try {
        so.disturbances.push_back(plants::ParseDisturbance(d));
      } catch (const std::invalid_argument& e) {
        errors->push_back(std::string("--disturb: ") + e.what());
      }
    }
    for (const auto& n : a.noise) {
      const auto eq = n.find('=');
      double sigma = 0;
      if (!ParseNumber(eq == std::string::npos ? n : n.substr(eq + 1), &sigma) || sigma < 0) {
        errors->push_back("--noise " + n + ": expected TAG=SIGMA or SIGMA (a number >= 0)");
        continue;
      }
      if (eq == std::string::npos) {
        for (const auto& q : out->nominal->states()) so.noise.push_back({q.name, sigma});
      } else {
        so.noise.push_back({n.substr(0, eq), sigma});
      }
    }
    if (errors->size() != before) return false;
  }
  try {
    out->sim = std::make_unique<plants::Simulator>(*out->truth, out->dcs, so, table);
  } catch (const std::invalid_argument& e) {
    errors->push_back(e.what());
    return false;
  }
  if (simulate) out->sim->Start(0, out->grade);
  return true;
}

}  // namespace gradeflow::host

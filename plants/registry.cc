#include "plants/registry.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "base/text.h"
#include "plants/double_integrator.h"
#include "plants/helicopter.h"
#include "plants/quadtank.h"

namespace gradeflow::plants {

namespace internal {
class PlantScaler {
 public:
  static void Scale(Plant* p, const ParameterScaling& s) { p->ScaleParameter(s.parameter, s.factor); }
};
}  // namespace internal

namespace {

template <class P>
std::unique_ptr<Plant> Make(std::string_view config) {
  return std::make_unique<P>(config);
}

struct Entry {
  const char* name;
  const std::vector<std::string>& (*configs)();
  std::unique_ptr<Plant> (*make)(std::string_view config);
};

// Adding a plant: one line here (see plants/README.md).
const Entry kPlants[] = {
    {QuadTank::kName, &QuadTank::ConfigNames, &Make<QuadTank>},
    {Helicopter::kName, &Helicopter::ConfigNames, &Make<Helicopter>},
    {DoubleIntegrator::kName, &DoubleIntegrator::ConfigNames, &Make<DoubleIntegrator>},
};

const Entry& Find(std::string_view name) {
  for (const Entry& e : kPlants) {
    if (name == e.name) return e;
  }
  throw std::invalid_argument("unknown plant '" + std::string(name) + "' (plants: " +
                              JoinNames(PlantNames()) + ")");
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::vector<std::string> PlantNames() {
  std::vector<std::string> names;
  for (const Entry& e : kPlants) names.emplace_back(e.name);
  return names;
}

std::vector<std::string> Configs(std::string_view name) { return Find(name).configs(); }

std::unique_ptr<Plant> MakePlant(std::string_view name, std::string_view config,
                                 const std::vector<ParameterScaling>& scalings) {
  const Entry& e = Find(name);
  const auto& configs = e.configs();
  if (config.empty()) config = configs.front();
  if (std::find(configs.begin(), configs.end(), config) == configs.end()) {
    throw std::invalid_argument("plant '" + std::string(name) + "' has no configuration '" +
                                std::string(config) + "' (configurations: " + JoinNames(configs) + ")");
  }
  std::unique_ptr<Plant> plant = e.make(config);
  for (const auto& s : scalings) {
    const auto& ps = plant->parameters();
    if (std::none_of(ps.begin(), ps.end(), [&](const Parameter& p) { return p.name == s.parameter; })) {
      std::string known;
      for (const auto& p : ps) known += (known.empty() ? "" : ", ") + p.name;
      throw std::invalid_argument("plant '" + std::string(name) + "' (" + std::string(config) +
                                  ") has no parameter '" + s.parameter + "' to scale (parameters: " +
                                  known + ")");
    }
    if (!std::isfinite(s.factor)) {
      throw std::invalid_argument("plant '" + std::string(name) + "': scaling of '" +
                                  s.parameter + "' is not a finite number");
    }
    internal::PlantScaler::Scale(plant.get(), s);
  }
  return plant;
}

ParameterScaling ParseScaling(std::string_view text) {
  auto fail = [&](const char* why) -> ParameterScaling {
    throw std::invalid_argument("bad parameter scaling '" + std::string(text) + "': " + why +
                                " (expected NAME*FACTOR, e.g. a1*1.05)");
  };
  const auto star = text.find('*');
  if (star == std::string_view::npos) return fail("no '*'");
  const std::string_view name = Trim(text.substr(0, star));
  const std::string factor(Trim(text.substr(star + 1)));
  if (name.empty()) return fail("no parameter name");
  if (factor.empty()) return fail("no factor");
  char* end = nullptr;
  const double f = std::strtod(factor.c_str(), &end);
  if (end != factor.c_str() + factor.size()) return fail("the factor is not a number");
  if (!std::isfinite(f)) return fail("the factor is not finite");
  return {std::string(name), f};
}

}  // namespace gradeflow::plants

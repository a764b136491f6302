#include "host/block_view.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include <nlohmann/json.hpp>

#include "mpc/analysis.h"
#include "mpc/config.h"
#include "mpc/controller.h"

namespace gradeflow::host {

BlockView MakeBlockView(const plants::DcsBlockConfig& b) {
  const nlohmann::json j = nlohmann::json::parse(b.json);
  const nlohmann::json& c = j.at("controller");
  const mpc::MpcConfig cfg = c.is_string() ? mpc::LoadMpcConfig(c.get<std::string>())
                                           : mpc::MpcConfigFromJson(c, b.where + ": controller");
  const mpc::Controller ctl = mpc::Controller::Make(cfg.spec);
  BlockView v;
  v.name = b.name;
  v.type = b.type;
  v.description = j.value("description", "");
  v.controller = cfg.name;
  v.mode = std::string(mpc::ControlModeName(cfg.spec.mode)) + " (mode " +
           std::to_string(static_cast<int>(cfg.spec.mode)) + ")";
  v.sample = cfg.spec.model.h;
  v.hp = cfg.spec.horizons.hp;
  v.hu = cfg.spec.horizons.hu;
  v.inputs = cfg.inputs;
  v.controlled = cfg.controlled;
  const mpc::DiscreteModel plant = mpc::DesignLoopPlant(ctl);
  const mpc::LoopAnalysis an = mpc::AnalyzeLoop(ctl, plant, 120);
  v.measured = cfg.measured;
  if (v.measured.empty())
    for (const auto& s : plant.states) v.measured.push_back(s);
  v.stable = an.stable;
  v.largest_pole = an.poles.size() ? an.poles.cwiseAbs().maxCoeff() : 0.0;
  const Eigen::Index p = an.S0.rows();
  for (Eigen::Index i = 0; i < p; ++i) v.s0.push_back(an.S0(i, i));
  v.s_db.assign(static_cast<std::size_t>(p), {});
  v.t_db.assign(static_cast<std::size_t>(p), {});
  auto db = [](std::complex<double> z) { return 20 * std::log10(std::max(std::abs(z), 1e-300)); };
  for (const auto& f : an.response) {
    v.w.push_back(f.w);
    for (Eigen::Index i = 0; i < p; ++i) {
      v.s_db[static_cast<std::size_t>(i)].push_back(db(f.S(i, i)));
      v.t_db[static_cast<std::size_t>(i)].push_back(db(f.T(i, i)));
    }
  }
  v.sensitivity_peak_db = 20 * std::log10(std::max(an.sensitivity_peak, 1e-300));
  v.sensitivity_peak_w = an.sensitivity_peak_w;
  return v;
}

}  // namespace gradeflow::host

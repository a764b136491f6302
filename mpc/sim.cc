#include "mpc/sim.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "base/file.h"
#include "base/text.h"
#include "plants/integrator.h"
#include "plants/registry.h"

namespace gradeflow::mpc {

SetPointChange ParseSetPointChange(std::string_view text) {
  const std::string t(text);
  auto bad = [&](const std::string& why) -> SetPointChange {
    throw std::invalid_argument("set point change '" + t + "': " + why + " (NAME:TIME:VALUE, e.g. y1:60:+3)");
  };
  const auto a = t.find(':');
  const auto b = a == std::string::npos ? a : t.find(':', a + 1);
  if (b == std::string::npos || t.find(':', b + 1) != std::string::npos) return bad("needs three parts");
  SetPointChange c;
  c.output = t.substr(0, a);
  if (c.output.empty()) return bad("no output name");
  if (!ParseNumber(t.substr(a + 1, b - a - 1), &c.time) || !(c.time >= 0)) return bad("the time is not a number of seconds");
  const std::string v = t.substr(b + 1);
  c.relative = !v.empty() && (v[0] == '+' || v[0] == '-');
  if (!ParseNumber(c.relative && v[0] == '+' ? v.substr(1) : v, &c.value) || !std::isfinite(c.value))
    return bad("the value is not a number");
  return c;
}

MpcScenario LoadMpcScenario(const std::string& path) {
  std::string text, why;
  if (!ReadTextFile(path, &text, &why)) throw std::invalid_argument(path + ": " + why);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(path + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument(path + ": must be a JSON object");
  MpcScenario s;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string k = it.key();
    const auto& v = it.value();
    auto fail = [&](const std::string& msg) { throw std::invalid_argument(path + ": " + k + ": " + msg); };
    if (k == "until") {
      if (!v.is_number() || !(v.get<double>() > 0) || !std::isfinite(v.get<double>())) fail("must be a positive number of seconds");
      s.until = v.get<double>();
    } else if (k == "plant") {
      if (!v.is_string() || (v != "nonlinear" && v != "linear")) fail("must be \"nonlinear\" or \"linear\"");
      s.linear = v == "linear";
    } else if (k == "set_points" || k == "disturbances") {
      if (!v.is_array()) fail("must be an array of strings");
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_string()) fail("[" + std::to_string(i) + "] must be a string");
        try {
          if (k == "set_points") s.set_points.push_back(ParseSetPointChange(v[i].get<std::string>()));
          else s.disturbances.push_back(plants::ParseDisturbance(v[i].get<std::string>()));
        } catch (const std::invalid_argument& e) {
          fail("[" + std::to_string(i) + "]: " + e.what());
        }
      }
    } else {
      fail("unknown field (known: until, plant, set_points, disturbances)");
    }
  }
  return s;
}

MpcSimResult SimulateMpc(const MpcConfig& cfg, const MpcScenario& sc, const plants::Plant* given,
                         const std::function<void(const Controller&)>& observe) {
  const ControllerSpec& spec = cfg.spec;
  const DiscreteModel& md = spec.model;
  const Eigen::Index m = md.m(), pz = md.Cz.rows();
  const bool state_feedback = spec.mode == ControlMode::kStateFeedback || spec.mode == ControlMode::kStateIntegrators;
  if (!(sc.until > 0) || !std::isfinite(sc.until)) throw std::invalid_argument("the simulation's end must be a positive time");

  // Set point changes and disturbances by index.
  std::vector<std::pair<Eigen::Index, SetPointChange>> changes;
  for (const auto& c : sc.set_points) {
    const auto it = std::find(cfg.controlled.begin(), cfg.controlled.end(), c.output);
    if (it == cfg.controlled.end())
      throw std::invalid_argument("set point change of '" + c.output + "': not a controlled output (" +
                                  [&] { std::string s; for (const auto& n : cfg.controlled) s += (s.empty() ? "" : ", ") + n; return s; }() + ")");
    changes.emplace_back(it - cfg.controlled.begin(), c);
  }
  std::stable_sort(changes.begin(), changes.end(), [](const auto& a, const auto& b) { return a.second.time < b.second.time; });
  std::vector<std::pair<Eigen::Index, plants::Disturbance>> dist;
  for (const auto& d : sc.disturbances) {
    const auto it = std::find(cfg.inputs.begin(), cfg.inputs.end(), d.target);
    if (it == cfg.inputs.end())
      throw std::invalid_argument("disturbance on '" + d.target + "': mpc sim takes disturbances on the inputs only");
    dist.emplace_back(it - cfg.inputs.begin(), d);
  }

  std::unique_ptr<plants::Plant> own;
  const plants::Plant* plant = given;
  if (!sc.linear && !plant) {
    if (cfg.plant.empty()) throw std::invalid_argument("the controller's model is given as matrices: simulate it with the linear plant");
    own = plants::MakePlant(cfg.plant, cfg.config);
    plant = own.get();
  }
  std::unique_ptr<plants::Integrator> integ;
  Eigen::VectorXd x;  // linear: deviation; nonlinear: the plant's state
  Eigen::VectorXd u_lo = Eigen::VectorXd::Constant(m, -std::numeric_limits<double>::infinity());
  Eigen::VectorXd u_hi = -u_lo;
  if (!sc.linear) {
    if (plant->num_inputs() != static_cast<int>(m))
      throw std::invalid_argument("the plant has " + std::to_string(plant->num_inputs()) + " inputs, the controller " + std::to_string(m));
    for (Eigen::Index i = 0; i < m; ++i) {
      if (plant->FindInput(cfg.inputs[static_cast<std::size_t>(i)]) != static_cast<int>(i))
        throw std::invalid_argument("the plant's input " + std::to_string(i + 1) + " is not '" + cfg.inputs[static_cast<std::size_t>(i)] + "'");
      u_lo(i) = plant->inputs()[static_cast<std::size_t>(i)].min;
      u_hi(i) = plant->inputs()[static_cast<std::size_t>(i)].max;
    }
    integ = std::make_unique<plants::Integrator>(*plant, plants::IntegratorOptions{});
    const Eigen::VectorXd x0 = md.x0.size() == plant->num_states() ? md.x0 : Eigen::VectorXd(Eigen::VectorXd::Zero(plant->num_states()));
    integ->Reset(0, x0);
  } else {
    x = Eigen::VectorXd::Zero(md.n());
  }

  Controller c = Controller::Make(spec);
  MpcSimResult res;
  Eigen::VectorXd r_dev = Eigen::VectorXd::Zero(pz);
  std::size_t next_change = 0;
  const double h = md.h;
  const auto samples = static_cast<long>(std::floor(sc.until / h + 1e-9));
  res.samples.reserve(static_cast<std::size_t>(samples) + 1);
  for (long k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) * h;
    while (next_change < changes.size() && changes[next_change].second.time <= t + 1e-9) {
      const auto& [i, ch] = changes[next_change++];
      r_dev(i) = ch.relative ? ch.value : ch.value - cfg.z_op(i);
    }
    MpcSample s;
    s.t = t;
    // The plant's measurement (deviations for the controller).
    Eigen::VectorXd meas, y_dev, z_dev;
    if (sc.linear) {
      y_dev = md.Cy * x;
      z_dev = md.Cz * x;
      s.x = md.x0.size() == x.size() ? Eigen::VectorXd(x + md.x0) : x;
      meas = state_feedback ? x : y_dev;
    } else {
      const Eigen::VectorXd& xp = integ->state();
      s.x = xp;
      y_dev = Pick(*plant, cfg.measured, cfg.measured_is_state, xp) - cfg.y_op;
      z_dev = Pick(*plant, cfg.controlled, cfg.controlled_is_state, xp) - cfg.z_op;
      meas = state_feedback ? Eigen::VectorXd(xp - md.x0) : y_dev;
    }
    s.y = y_dev + cfg.y_op;
    s.z = z_dev + cfg.z_op;
    s.r = r_dev + cfg.z_op;
    s.step = c.Update(meas, r_dev);
    if (observe) observe(c);
    // The input the plant gets: the controller's, plus the disturbances, saturated.
    Eigen::VectorXd u = s.step.u + cfg.u_op;
    for (const auto& [i, d] : dist) {
      if (t + 1e-9 < d.time) continue;
      u(i) += d.kind == plants::Disturbance::Kind::kStep ? d.amount : d.amount * std::min(t - d.time, d.duration);
    }
    u = u.cwiseMax(u_lo).cwiseMin(u_hi);
    s.u = u;
    res.samples.push_back(std::move(s));
    if (k == samples) break;
    if (sc.linear) {
      x = md.A * x + md.B * (u - cfg.u_op);
    } else {
      const plants::AdvanceStatus st = integ->AdvanceTo(t + h, u);
      if (!st.ok) {
        res.error = "the plant's integration failed at t = " + FormatSignificant(st.time, 6) + " s: " + st.message;
        break;
      }
    }
  }
  return res;
}

}  // namespace gradeflow::mpc

#include "cli/mpc_cli.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/file.h"
#include "base/text.h"
#include "mpc/analysis.h"
#include "mpc/config.h"
#include "mpc/sim.h"
#include "plants/registry.h"

namespace gradeflow::cli {

namespace {

using nlohmann::ordered_json;

std::string Num(double v) { return FormatSignificant(v, 10); }

ordered_json Vec(const Eigen::VectorXd& v) {
  ordered_json a = ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

ordered_json Mat(const Eigen::MatrixXd& M) {
  ordered_json a = ordered_json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) a.push_back(Vec(M.row(r).transpose()));
  return a;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

/// The closed loop's pole moduli, largest first.
Eigen::VectorXd PoleModuli(const mpc::LoopAnalysis& a) {
  Eigen::VectorXd mod = a.poles.cwiseAbs();
  std::sort(mod.data(), mod.data() + mod.size(), std::greater<double>());
  return mod;
}

int Check(const MpcArgs& a, const mpc::MpcConfig& cfg, std::ostream& out) {
  const mpc::Controller c = mpc::Controller::Make(cfg.spec);
  const mpc::Formulation& f = c.formulation();
  const Eigen::VectorXd poles = PoleModuli(mpc::AnalyzeLoop(c, mpc::DesignLoopPlant(c), 2));
  if (a.json) {
    ordered_json j;
    j["name"] = cfg.name;
    j["plant"] = cfg.plant;
    j["config"] = cfg.config;
    j["grade"] = cfg.grade;
    j["mode"] = static_cast<int>(cfg.spec.mode);
    j["mode_name"] = mpc::ControlModeName(cfg.spec.mode);
    j["sample"] = cfg.spec.model.h;
    j["states"] = cfg.spec.model.n();
    j["prediction_states"] = c.prediction_model().n();
    j["inputs"] = cfg.inputs;
    j["measured"] = cfg.measured;
    j["controlled"] = cfg.controlled;
    j["constrained"] = cfg.constrained;
    j["cost_samples"] = f.cost_samples();
    j["move_samples"] = f.move_samples();
    j["moves"] = f.num_moves();
    j["constraint_rows"] = f.num_rows();
    j["Ks"] = Mat(f.Ks());
    j["kalman_gain"] = Mat(c.kalman_gain());
    j["closed_loop_pole_moduli"] = Vec(poles);
    out << j.dump(2) << "\n";
    return 0;
  }
  out << (cfg.name.empty() ? a.controller : cfg.name) << ": mode " << static_cast<int>(cfg.spec.mode) << " ("
      << mpc::ControlModeName(cfg.spec.mode) << "), h = " << Num(cfg.spec.model.h) << " s";
  if (!cfg.plant.empty()) out << ", " << cfg.plant << " (" << cfg.config << ") at " << cfg.grade;
  out << "\n  " << cfg.spec.model.n() << " states (" << c.prediction_model().n() << " predicted), " << cfg.inputs.size()
      << " inputs, " << cfg.measured.size() << " measured, " << cfg.controlled.size() << " controlled, "
      << cfg.constrained.size() << " constrained\n  QP: " << f.num_moves() << " moves, " << f.num_rows()
      << " constraint rows; cost samples";
  for (int s : f.cost_samples()) out << " " << s;
  out << "; moves at";
  for (int s : f.move_samples()) out << " " << s;
  out << "\n  nominal closed loop, largest pole moduli:";
  for (Eigen::Index i = 0; i < std::min<Eigen::Index>(4, poles.size()); ++i) out << " " << Num(poles(i));
  out << "\n";
  return 0;
}

std::unique_ptr<plants::Plant> SimulatedPlant(const MpcArgs& a, const mpc::MpcConfig& cfg);

/// Bode magnitude plots, one panel per function (|S_ii| and |T_ii| of each measured output, in
/// dB, against ω on a log axis), as a self-contained SVG.
std::string BodeSvg(const std::string& title, const std::vector<std::string>& outputs, const mpc::LoopAnalysis& a) {
  const double W = 820, panel_h = 260, left = 70, right = 20, top = 40, gap = 60;
  const double pw = W - left - right;
  const double w0 = a.response.front().w, w1 = a.response.back().w;
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  auto db = [](std::complex<double> v) { return 20 * std::log10(std::max(std::abs(v), 1e-12)); };
  std::ostringstream o;
  const double H = top + 2 * panel_h + gap + 50;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << left << "\" y=\"22\" font-size=\"15\">" << title << "</text>\n";
  for (int panel = 0; panel < 2; ++panel) {
    const double y0 = top + panel * (panel_h + gap);
    double lo = 1e300, hi = -1e300;
    for (const auto& f : a.response)
      for (Eigen::Index i = 0; i < f.S.rows(); ++i) {
        const double v = db(panel == 0 ? f.S(i, i) : f.T(i, i));
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    lo = std::max(std::floor(lo / 10) * 10, -120.0);
    hi = std::max(std::ceil(hi / 10) * 10, lo + 10);
    auto X = [&](double w) { return left + pw * std::log10(w / w0) / std::log10(w1 / w0); };
    auto Y = [&](double v) { return y0 + panel_h * (hi - std::max(v, lo)) / (hi - lo); };
    o << "<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << pw << "\" height=\"" << panel_h
      << "\" fill=\"none\" stroke=\"#444\"/>\n";
    for (double d = std::ceil(std::log10(w0)); d <= std::log10(w1) + 1e-9; d += 1) {
      const double x = X(std::pow(10.0, d));
      o << "<line x1=\"" << x << "\" y1=\"" << y0 << "\" x2=\"" << x << "\" y2=\"" << y0 + panel_h
        << "\" stroke=\"#ddd\"/><text x=\"" << x << "\" y=\"" << y0 + panel_h + 15 << "\" text-anchor=\"middle\">1e" << d << "</text>\n";
    }
    const double step = hi - lo > 60 ? 20 : 10;
    for (double v = lo; v <= hi + 1e-9; v += step)
      o << "<line x1=\"" << left << "\" y1=\"" << Y(v) << "\" x2=\"" << left + pw << "\" y2=\"" << Y(v)
        << "\" stroke=\"#eee\"/><text x=\"" << left - 6 << "\" y=\"" << Y(v) + 4 << "\" text-anchor=\"end\">" << v << "</text>\n";
    o << "<text x=\"" << left + 6 << "\" y=\"" << y0 + 16 << "\">" << (panel == 0 ? "sensitivity |S_ii| (dB)" : "complementary sensitivity |T_ii| (dB)")
      << "</text>\n";
    for (Eigen::Index i = 0; i < a.response.front().S.rows(); ++i) {
      o << "<polyline fill=\"none\" stroke-width=\"1.6\" stroke=\"" << colors[i % 6] << "\" points=\"";
      for (const auto& f : a.response) o << X(f.w) << "," << Y(db(panel == 0 ? f.S(i, i) : f.T(i, i))) << " ";
      o << "\"/>\n<text x=\"" << left + pw - 6 << "\" y=\"" << y0 + 16 + 14 * static_cast<double>(i) << "\" text-anchor=\"end\" fill=\""
        << colors[i % 6] << "\">" << outputs[static_cast<std::size_t>(i)] << "</text>\n";
    }
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 12 << "\" text-anchor=\"middle\">frequency (rad/s)</text>\n</svg>\n";
  return o.str();
}

int Analyze(const MpcArgs& a, const mpc::MpcConfig& cfg, std::ostream& out, std::ostream& err) {
  const mpc::Controller c = mpc::Controller::Make(cfg.spec);
  const bool state = cfg.spec.mode == mpc::ControlMode::kStateFeedback || cfg.spec.mode == mpc::ControlMode::kStateIntegrators;
  mpc::DiscreteModel plant = mpc::DesignLoopPlant(c);
  std::string on = "the design model";
  if (!a.plant.empty() || !a.mismatch.empty()) {
    const auto p = SimulatedPlant(a, cfg);
    plant = mpc::LinearizeForController(cfg, *p);
    on = (a.plant.empty() ? cfg.plant : a.plant) + (a.mismatch.empty() ? "" : " with model error");
  }
  const mpc::LoopAnalysis an = mpc::AnalyzeLoop(c, plant, a.points);
  std::vector<std::string> meas = cfg.measured;
  if (state) {
    meas.clear();
    for (Eigen::Index i = 0; i < plant.n(); ++i)
      meas.push_back(i < static_cast<Eigen::Index>(plant.states.size()) ? plant.states[static_cast<std::size_t>(i)] : "x" + std::to_string(i + 1));
  }
  std::string why;
  if (!a.csv.empty()) {
    std::ostringstream o;
    o << "w";
    for (const char* fn : {"S", "T", "L"})
      for (const auto& yi : meas)
        for (const auto& yj : meas) o << "," << fn << "_" << yi << "_" << yj << "_db," << fn << "_" << yi << "_" << yj << "_deg";
    o << "\n";
    for (const auto& f : an.response) {
      o << Num(f.w);
      for (const Eigen::MatrixXcd* M : {&f.S, &f.T, &f.L})
        for (Eigen::Index i = 0; i < M->rows(); ++i)
          for (Eigen::Index j = 0; j < M->cols(); ++j)
            o << "," << Num(20 * std::log10(std::max(std::abs((*M)(i, j)), 1e-300))) << "," << Num(std::arg((*M)(i, j)) * 180 / M_PI);
      o << "\n";
    }
    if (!WriteFileAtomically(a.csv, o.str(), &why)) {
      err << "gradeflow mpc: " << why << "\n";
      return 3;
    }
  }
  if (!a.svg.empty() && !WriteFileAtomically(a.svg, BodeSvg((cfg.name.empty() ? a.controller : cfg.name) + " on " + on, meas, an), &why)) {
    err << "gradeflow mpc: " << why << "\n";
    return 3;
  }
  const Eigen::VectorXd mod = PoleModuli(an);
  const double peak_s = an.sensitivity_peak, w_peak = an.sensitivity_peak_w;
  if (a.json) {
    ordered_json j;
    j["controller"] = cfg.name;
    j["plant"] = on;
    j["stable"] = an.stable;
    ordered_json poles = ordered_json::array();
    for (Eigen::Index i = 0; i < an.poles.size(); ++i) poles.push_back({an.poles(i).real(), an.poles(i).imag()});
    j["closed_loop_poles"] = poles;
    j["largest_pole_modulus"] = mod.size() ? mod(0) : 0.0;
    j["Ks"] = Mat(c.formulation().Ks());
    j["measured"] = meas;
    j["static_sensitivity"] = an.S0.size() ? Mat(an.S0) : ordered_json(nullptr);
    j["sensitivity_peak"] = {{"value", peak_s}, {"db", 20 * std::log10(std::max(peak_s, 1e-300))}, {"w", w_peak}};
    out << j.dump(2) << "\n";
  } else {
    out << "mpc analyze: " << (cfg.name.empty() ? a.controller : cfg.name) << " on " << on << ": closed loop "
        << (an.stable ? "stable" : "UNSTABLE") << ", largest pole modulus " << Num(mod.size() ? mod(0) : 0.0) << "\n";
    out << "  sensitivity peak " << Num(20 * std::log10(std::max(peak_s, 1e-300))) << " dB at " << Num(w_peak) << " rad/s\n";
    if (an.S0.size()) {
      out << "  static sensitivity S(0), rows and columns " ;
      for (const auto& n : meas) out << n << " ";
      out << "\n";
      for (Eigen::Index i = 0; i < an.S0.rows(); ++i) {
        out << "   ";
        for (Eigen::Index k = 0; k < an.S0.cols(); ++k) out << " " << Num(an.S0(i, k));
        out << "\n";
      }
    }
  }
  return an.stable ? 0 : 4;
}

std::unique_ptr<plants::Plant> SimulatedPlant(const MpcArgs& a, const mpc::MpcConfig& cfg) {
  std::vector<plants::ParameterScaling> scalings;
  for (const auto& s : a.mismatch) scalings.push_back(plants::ParseScaling(s));
  const std::string name = a.plant.empty() ? cfg.plant : a.plant;
  const std::string config = a.plant.empty() && a.config.empty() ? cfg.config : a.config;
  if (name.empty()) throw std::invalid_argument("the controller's model is given as matrices: give --plant, or --linear");
  return plants::MakePlant(name, config, scalings);
}

bool WriteTrend(const std::string& path, const mpc::MpcConfig& cfg, const mpc::MpcSimResult& res,
                const plants::Plant* plant, std::string* why) {
  std::ostringstream o;
  o << "t";
  for (const auto& n : cfg.controlled) o << ",r_" << n;
  for (const auto& n : cfg.controlled) o << "," << n;
  for (const auto& n : cfg.measured)
    if (std::find(cfg.controlled.begin(), cfg.controlled.end(), n) == cfg.controlled.end()) o << "," << n;
  for (const auto& n : cfg.inputs) o << "," << n;
  const auto nx = res.samples.empty() ? 0 : res.samples.front().x.size();
  for (Eigen::Index i = 0; i < nx; ++i)
    o << "," << (plant ? plant->states()[static_cast<std::size_t>(i)].name : "x" + std::to_string(i + 1));
  o << ",qp_iterations,qp_us,active_rows,fallback\n";
  for (const auto& s : res.samples) {
    o << Num(s.t);
    for (Eigen::Index i = 0; i < s.r.size(); ++i) o << "," << Num(s.r(i));
    for (Eigen::Index i = 0; i < s.z.size(); ++i) o << "," << Num(s.z(i));
    for (std::size_t i = 0; i < cfg.measured.size(); ++i)
      if (std::find(cfg.controlled.begin(), cfg.controlled.end(), cfg.measured[i]) == cfg.controlled.end())
        o << "," << Num(s.y(static_cast<Eigen::Index>(i)));
    for (Eigen::Index i = 0; i < s.u.size(); ++i) o << "," << Num(s.u(i));
    for (Eigen::Index i = 0; i < s.x.size(); ++i) o << "," << Num(s.x(i));
    o << "," << s.step.iterations << "," << Num(s.step.solve_seconds * 1e6) << "," << s.step.active.size() << ","
      << mpc::FallbackName(s.step.fallback) << "\n";
  }
  return WriteFileAtomically(path, o.str(), why);
}

/// One JSON line per sample: the predicted controlled and constrained outputs at I_p (plant
/// units), from that sample.
bool WritePredictions(const std::string& path, const mpc::MpcConfig& cfg, const mpc::Controller& c,
                      const mpc::MpcSimResult& res, std::string* why) {
  const auto& ip = c.formulation().cost_samples();
  const Eigen::Index pz = static_cast<Eigen::Index>(cfg.controlled.size()), pc = static_cast<Eigen::Index>(cfg.constrained.size());
  const bool integrators = c.prediction_model().Cz.rows() != pz;
  std::ostringstream o;
  for (const auto& s : res.samples) {
    ordered_json j;
    j["t"] = s.t;
    ordered_json times = ordered_json::array();
    for (int i : ip) times.push_back(s.t + i * cfg.spec.model.h);
    j["times"] = times;
    ordered_json z = ordered_json::object(), zc = ordered_json::object();
    const Eigen::Index pzp = integrators ? 2 * pz : pz;
    for (Eigen::Index q = 0; q < pz; ++q) {
      ordered_json a = ordered_json::array();
      for (std::size_t k = 0; k < ip.size() && s.step.z_pred.size(); ++k)
        a.push_back(s.step.z_pred(static_cast<Eigen::Index>(k) * pzp + q) + cfg.z_op(q));
      z[cfg.controlled[static_cast<std::size_t>(q)]] = a;
    }
    for (Eigen::Index q = 0; q < pc; ++q) {
      ordered_json a = ordered_json::array();
      for (std::size_t k = 0; k < ip.size() && s.step.zc_pred.size(); ++k)
        a.push_back(s.step.zc_pred(static_cast<Eigen::Index>(k) * pc + q) + cfg.zc_op(q));
      zc[cfg.constrained[static_cast<std::size_t>(q)]] = a;
    }
    j["controlled"] = z;
    j["constrained"] = zc;
    o << j.dump() << "\n";
  }
  return WriteFileAtomically(path, o.str(), why);
}

std::string CsvRow(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? "," : "") + FormatSignificant(v(i), 17);
  return s + "\n";
}

int Sim(const MpcArgs& a, const mpc::MpcConfig& cfg, std::ostream& out, std::ostream& err) {
  mpc::MpcScenario sc;
  if (!a.scenario.empty()) sc = mpc::LoadMpcScenario(a.scenario);
  if (a.until) sc.until = *a.until;
  if (a.linear) sc.linear = true;
  for (const auto& s : a.set_points) sc.set_points.push_back(mpc::ParseSetPointChange(s));
  for (const auto& d : a.disturbances) sc.disturbances.push_back(plants::ParseDisturbance(d));
  std::unique_ptr<plants::Plant> plant;
  if (!sc.linear) plant = SimulatedPlant(a, cfg);

  // qp --dump: the constant H and Ω once, g, ω and this solver's θ per sample.
  std::ostringstream g_csv, b_csv;
  std::function<void(const mpc::Controller&)> observe;
  if (!a.dump.empty()) {
    observe = [&](const mpc::Controller& c) {
      g_csv << CsvRow(c.qp_g());
      b_csv << CsvRow(c.qp_omega());
    };
  }
  const mpc::MpcSimResult res = mpc::SimulateMpc(cfg, sc, plant.get(), observe);
  const mpc::Controller c = mpc::Controller::Make(cfg.spec);
  std::string why;
  if (!a.trend.empty() && !WriteTrend(a.trend, cfg, res, plant.get(), &why)) {
    err << "gradeflow mpc: " << why << "\n";
    return 3;
  }
  if (!a.predictions.empty() && !WritePredictions(a.predictions, cfg, c, res, &why)) {
    err << "gradeflow mpc: " << why << "\n";
    return 3;
  }
  if (!a.dump.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.dump, ec);
    if (ec) {
      err << "gradeflow mpc: cannot create " << a.dump << ": " << ec.message() << "\n";
      return 3;
    }
    const mpc::Formulation& f = c.formulation();
    std::string h_csv, a_csv, x_csv;
    for (Eigen::Index r = 0; r < f.H().rows(); ++r) h_csv += CsvRow(f.H().row(r).transpose());
    for (Eigen::Index r = 0; r < f.Omega().rows(); ++r) a_csv += CsvRow(f.Omega().row(r).transpose());
    for (const auto& s : res.samples) x_csv += CsvRow(s.step.theta);
    for (const auto& [name, text] : {std::pair<std::string, std::string>{"H.csv", h_csv}, {"A.csv", a_csv},
                                     {"g.csv", g_csv.str()}, {"b.csv", b_csv.str()}, {"x.csv", x_csv}}) {
      if (!WriteFileAtomically((std::filesystem::path(a.dump) / name).string(), text, &why)) {
        err << "gradeflow mpc: " << why << "\n";
        return 3;
      }
    }
  }

  // The summary.
  std::vector<double> its, us;
  int softened = 0, held = 0;
  Eigen::VectorXd zc_max, zc_pred_max;
  const Eigen::Index pc = static_cast<Eigen::Index>(cfg.constrained.size());
  for (const auto& s : res.samples) {
    its.push_back(s.step.iterations);
    us.push_back(s.step.solve_seconds * 1e6);
    softened += s.step.fallback == mpc::ControlStep::Fallback::kSoftened;
    held += s.step.fallback == mpc::ControlStep::Fallback::kHeld;
    if (pc > 0 && s.step.zc_pred.size() == pc * static_cast<Eigen::Index>(c.formulation().cost_samples().size())) {
      const Eigen::VectorXd m = s.step.zc_pred.reshaped(pc, s.step.zc_pred.size() / pc).rowwise().maxCoeff() + cfg.zc_op;
      zc_pred_max = zc_pred_max.size() ? Eigen::VectorXd(zc_pred_max.cwiseMax(m)) : m;
    }
  }
  // The constrained variables as the plant had them.
  if (pc > 0 && !res.samples.empty()) {
    zc_max = Eigen::VectorXd::Constant(pc, -std::numeric_limits<double>::infinity());
    for (const auto& s : res.samples) {
      Eigen::VectorXd v = sc.linear ? Eigen::VectorXd(cfg.spec.model.Cc * (s.x - (cfg.spec.model.x0.size() ? cfg.spec.model.x0 : Eigen::VectorXd::Zero(s.x.size()))) + cfg.zc_op)
                                    : mpc::Pick(*plant, cfg.constrained, cfg.constrained_is_state, s.x);
      zc_max = zc_max.cwiseMax(v);
    }
  }
  const auto& last = res.samples.back();
  if (a.json) {
    ordered_json j;
    j["controller"] = cfg.name;
    j["plant"] = sc.linear ? "linear" : (a.plant.empty() ? cfg.plant : a.plant);
    j["samples"] = res.samples.size();
    j["until"] = last.t;
    ordered_json fin = ordered_json::object();
    for (std::size_t q = 0; q < cfg.controlled.size(); ++q)
      fin[cfg.controlled[q]] = {{"set_point", last.r(static_cast<Eigen::Index>(q))},
                                {"value", last.z(static_cast<Eigen::Index>(q))},
                                {"error", last.z(static_cast<Eigen::Index>(q)) - last.r(static_cast<Eigen::Index>(q))}};
    j["final"] = fin;
    ordered_json cons = ordered_json::object();
    for (Eigen::Index q = 0; q < pc; ++q)
      cons[cfg.constrained[static_cast<std::size_t>(q)]] = {
          {"max", zc_max(q)},
          {"predicted_max", zc_pred_max.size() ? ordered_json(zc_pred_max(q)) : ordered_json(nullptr)},
          {"bound", std::isfinite(cfg.spec.limits.z_max(q)) ? ordered_json(cfg.spec.limits.z_max(q) + cfg.zc_op(q)) : ordered_json(nullptr)}};
    j["constrained"] = cons;
    j["qp"] = {{"solver", mpc::QpSolverName(cfg.spec.solver)},
               {"iterations_median", Median(its)},
               {"iterations_max", *std::max_element(its.begin(), its.end())},
               {"solve_us_median", Median(us)},
               {"solve_us_max", *std::max_element(us.begin(), us.end())}};
    j["fallbacks"] = {{"softened", softened}, {"held", held}};
    if (!res.error.empty()) j["error"] = res.error;
    out << j.dump(2) << "\n";
  } else {
    out << "mpc sim: " << res.samples.size() << " samples to t = " << Num(last.t) << " s on the "
        << (sc.linear ? "linearized model" : (a.plant.empty() ? cfg.plant : a.plant) + " plant") << "\n";
    for (std::size_t q = 0; q < cfg.controlled.size(); ++q)
      out << "  " << cfg.controlled[q] << ": " << Num(last.z(static_cast<Eigen::Index>(q))) << " (set point "
          << Num(last.r(static_cast<Eigen::Index>(q))) << ", error "
          << Num(last.z(static_cast<Eigen::Index>(q)) - last.r(static_cast<Eigen::Index>(q))) << ")\n";
    for (Eigen::Index q = 0; q < pc; ++q)
      out << "  " << cfg.constrained[static_cast<std::size_t>(q)] << " at most " << Num(zc_max(q))
          << (zc_pred_max.size() ? ", predicted at most " + Num(zc_pred_max(q)) : std::string())
          << (std::isfinite(cfg.spec.limits.z_max(q)) ? " (bound " + Num(cfg.spec.limits.z_max(q) + cfg.zc_op(q)) + ")" : std::string())
          << "\n";
    out << "  QP (" << mpc::QpSolverName(cfg.spec.solver) << "): median " << Num(Median(its)) << " iterations, "
        << Num(Median(us)) << " us; worst " << Num(*std::max_element(its.begin(), its.end())) << " iterations, "
        << Num(*std::max_element(us.begin(), us.end())) << " us\n";
    if (softened || held)
      out << "  fallbacks: " << softened << " sample(s) with the output constraints softened, " << held
          << " with the input held\n";
  }
  if (!res.error.empty()) {
    err << "gradeflow mpc: " << res.error << "\n";
    return 3;
  }
  return 0;
}

}  // namespace

CLI::App* AddMpcCommand(CLI::App* app, MpcArgs* a) {
  CLI::App* mpc = app->add_subcommand("mpc", "Model predictive control tools (docs/mpc.md)");
  mpc->require_subcommand(1);
  a->check = mpc->add_subcommand("check", "Read a controller file and describe the controller");
  a->check->add_option("controller", a->controller, "Controller file (JSON)")->required();
  a->check->add_flag("--json", a->json, "Print JSON");
  auto sim_options = [&](CLI::App* s) {
    s->add_option("--controller", a->controller, "Controller file (JSON)")->required();
    s->add_option("--plant", a->plant, "The plant simulated (default: the controller's)");
    s->add_option("--config", a->config, "Its configuration");
    s->add_option("--mismatch", a->mismatch, "Scale a parameter of the simulated plant: PARAM*FACTOR (model error)");
    s->add_flag("--linear", a->linear, "Simulate the controller's linearized model instead of the plant");
    s->add_option("--until", a->until, "End time (s)")->check(CLI::PositiveNumber);
    s->add_option("--set", a->set_points, "Set point change NAME:TIME:VALUE (+/- relative to the operating point)");
    s->add_option("--disturb", a->disturbances, "Input disturbance INPUT:step:TIME:AMOUNT or INPUT:ramp:TIME:RATE[:DURATION]");
    s->add_option("--scenario", a->scenario, "Scenario file (JSON: until, plant, set_points, disturbances)");
    s->add_option("--solver", a->solver, "active-set or interior-point (default: the controller file's)");
    s->add_flag("--json", a->json, "Print a JSON summary");
  };
  a->sim = mpc->add_subcommand("sim", "Simulate the controller in closed loop (MPCSim)");
  sim_options(a->sim);
  a->sim->add_option("--trend", a->trend, "Write every sample (CSV)");
  a->sim->add_option("--predictions", a->predictions, "Write each sample's predicted trajectories (JSON lines)");
  a->analyze = mpc->add_subcommand("analyze", "The unconstrained controller's loop: poles, S, T, Bode plots (MPCfrsp)");
  a->analyze->add_option("controller", a->controller, "Controller file (JSON)")->required();
  a->analyze->add_option("--plant", a->plant, "The plant the controller is put on (default: its design model)");
  a->analyze->add_option("--config", a->config, "Its configuration");
  a->analyze->add_option("--mismatch", a->mismatch, "Scale a parameter of that plant: PARAM*FACTOR (model error)");
  a->analyze->add_option("--points", a->points, "Frequencies (default 200)")->check(CLI::Range(2, 100000));
  a->analyze->add_option("--csv", a->csv, "Write the frequency responses of S, T and L (dB, degrees)");
  a->analyze->add_option("--svg", a->svg, "Write Bode plots of S and T (SVG)");
  a->analyze->add_flag("--json", a->json, "Print JSON");
  a->qp = mpc->add_subcommand("qp", "Simulate and write each sample's QP (CSV) for other solvers");
  sim_options(a->qp);
  a->qp->add_option("--dump", a->dump, "Directory for H.csv, A.csv, g.csv, b.csv, x.csv")->required();
  return mpc;
}

int MpcCommand(const MpcArgs& a, std::ostream& out, std::ostream& err) {
  try {
    mpc::MpcConfig cfg = mpc::LoadMpcConfig(a.controller);
    if (!a.solver.empty()) {
      if (a.solver == "active-set") cfg.spec.solver = mpc::QpSolver::kActiveSet;
      else if (a.solver == "interior-point") cfg.spec.solver = mpc::QpSolver::kInteriorPoint;
      else throw std::invalid_argument("--solver: must be active-set or interior-point, not " + a.solver);
    }
    if (a.check && *a.check) return Check(a, cfg, out);
    if (a.analyze && *a.analyze) return Analyze(a, cfg, out, err);
    return Sim(a, cfg, out, err);
  } catch (const std::exception& e) {
    err << "gradeflow mpc: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace gradeflow::cli

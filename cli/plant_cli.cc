#include "cli/plant_cli.h"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <thread>

#include "base/text.h"
#include "cli/headless.h"
#include "io/modbus_map.h"
#include "io/modbus_server.h"
#include "mpc/dcs_block.h"
#include "plants/registry.h"

namespace gradeflow::cli {

namespace {

using Json = nlohmann::ordered_json;
using plants::Plant;
using plants::Quantity;

Json Bound(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

const char* BehaviorName(plants::LimitBehavior b) {
  switch (b) {
    case plants::LimitBehavior::kNone: return "none";
    case plants::LimitBehavior::kHold: return "hold";
    case plants::LimitBehavior::kHoldAndAlarm: return "hold-and-alarm";
  }
  return "none";
}

// Who writes a tag (docs/plants.md "Tags").
std::string Writer(const std::string& name, const plants::Simulator& sim) {
  const auto dot = name.find('.');
  if (dot != std::string::npos) {
    const std::string field = name.substr(dot + 1);
    // A loop's L.pv, L.alarm and a block's status tags are the DCS's alone (read-only).
    const auto k = sim.table().Find(name);
    if (field == "pv" || field == "alarm" || (k && !sim.table().read_only(*k).empty())) return "dcs";
    const bool out = field == "out" || (field.size() > 4 && field.compare(field.size() - 4, 4, "_out") == 0);
    if (out) return "dcs (auto); operator or chart (manual)";
    return "chart or operator";
  }
  const Plant& p = sim.plant();
  if (int j = p.FindInput(name); j >= 0)
    return sim.dcs().driver(j) >= 0 ? "plant (the output of " + sim.dcs().driver_name(j) + ")" : "chart or operator";
  return "plant";
}

Json QuantityJson(const Quantity& q) {
  Json j;
  j["name"] = q.name;
  j["unit"] = q.unit;
  j["description"] = q.description;
  j["min"] = Bound(q.min);
  j["max"] = Bound(q.max);
  return j;
}

Json Named(const std::vector<Quantity>& qs, const Eigen::VectorXd& v) {
  Json j = Json::object();
  for (std::size_t i = 0; i < qs.size(); ++i) j[qs[i].name] = v(static_cast<Eigen::Index>(i));
  return j;
}

std::string Range(double lo, double hi) {
  if (!std::isfinite(lo) && !std::isfinite(hi)) return "";
  return "[" + (std::isfinite(lo) ? FormatSignificant(lo, 6) : std::string("-inf")) + ", " +
         (std::isfinite(hi) ? FormatSignificant(hi, 6) : std::string("inf")) + "]";
}

}  // namespace

CLI::Option* AddPlantOptions(CLI::App* app, PlantArgs* a, bool simulation) {
  CLI::Option* plant = app->add_option("--plant", a->plant, "Plant model (gradeflow plant lists them)");
  app->add_option("--config", a->config,
                  "Plant configuration (default: the one the DCS file was tuned for)");
  app->add_option("--dcs", a->dcs,
                  "DCS configuration: a built-in name or a .json file (default: the plant's name)");
  if (simulation) {
    app->add_option("--grade", a->grade, "Start at this grade's stationary point (default: the first)");
    app->add_option("--mismatch", a->mismatch,
                    "PARAM=FACTOR: the simulated plant's parameter times FACTOR (model mismatch)");
    app->add_option("--disturb", a->disturb,
                    "TARGET:step:TIME:AMOUNT or TARGET:ramp:TIME:RATE[:DURATION] (input or state)");
    app->add_option("--noise", a->noise,
                    "TAG=SIGMA: Gaussian noise on a measured tag; SIGMA alone: on every state");
    app->add_option("--seed", a->seed, "Seed of the measurement noise")->capture_default_str();
    app->add_option("--rtol", a->rtol, "CVODE relative tolerance (default: the DCS file's)")
        ->check(CLI::PositiveNumber);
    app->add_option("--atol", a->atol, "CVODE absolute tolerance (default: the DCS file's)")
        ->check(CLI::PositiveNumber);
  }
  return plant;
}

bool ApplySets(const std::vector<std::string>& sets, double t, tags::TagTable* table,
               std::string* error) {
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    double v = 0;
    const std::string num = eq == std::string::npos ? "" : s.substr(eq + 1);
    bool ok = eq != std::string::npos;
    if (ok) {
      if (num == "true" || num == "false") {
        v = num == "true" ? 1 : 0;
      } else {
        ok = ParseNumber(num, &v);
      }
    }
    if (!ok) {
      *error = "--set " + s + ": expected TAG=NUMBER";
      return false;
    }
    auto idx = table->Find(s.substr(0, eq));
    if (!idx) {
      *error = "--set " + s + ": unknown tag '" + s.substr(0, eq) + "'";
      return false;
    }
    table->Write(*idx, v, t, "--set");
  }
  return true;
}

void WriteTrendHeader(std::ostream& out, const tags::TagTable& table) {
  out << "t";
  for (std::size_t i = 0; i < table.size(); ++i) out << "," << table.info(i).name;
  out << "\n";
}

void WriteTrendRow(std::ostream& out, double t, const tags::TagTable& table) {
  out << FormatSignificant(t, 6);
  for (std::size_t i = 0; i < table.size(); ++i) out << "," << FormatSignificant(table.value(i), 10);
  out << "\n";
}

int PlantCommand(const PlantArgs& a, bool grades, bool json, std::ostream& out, std::ostream& err) {
  if (a.plant.empty()) {  // the catalogue
    if (json) {
      Json j;
      Json ps = Json::array();
      for (const auto& n : plants::PlantNames()) ps.push_back({{"name", n}, {"configs", plants::Configs(n)}});
      j["plants"] = ps;
      j["dcs_configs"] = plants::BuiltinDcsConfigNames();
      out << j.dump(2) << "\n";
    } else {
      out << "plants:\n";
      for (const auto& n : plants::PlantNames())
        out << "  " << n << "  (configurations: " << JoinNames(plants::Configs(n)) << ")\n";
      out << "DCS configurations (built in): " << JoinNames(plants::BuiltinDcsConfigNames()) << "\n";
    }
    return kExitOk;
  }
  tags::TagTable table;
  PlantSetup ps;
  std::vector<std::string> errors;
  if (!BuildPlant(a, false, &table, &ps, &errors)) {
    for (const auto& e : errors) err << "gradeflow plant: " << e << "\n";
    return kExitInvalidInput;
  }
  for (const auto& w : ps.warnings) err << w << "\n";
  const Plant& p = *ps.nominal;
  std::vector<plants::Grade> solved;
  if (grades) {
    try {
      solved = p.SolveGrades();
    } catch (const std::exception& e) {
      err << "gradeflow plant: " << e.what() << "\n";
      return kExitInvalidInput;
    }
  }
  // The values of every plant and loop tag at a grade, as the simulator starts there.
  auto grade_tags = [&](const plants::Grade& g) {
    tags::TagTable t;
    plants::SimulatorOptions so;
    so.integrator = ps.dcs.integrator;
    so.blocks = mpc::MakeDcsBlock;
    plants::Simulator sim(p, ps.dcs, so, &t);
    sim.Start(0, g);
    return t;
  };

  if (json) {
    Json j;
    j["plant"] = p.name();
    j["config"] = p.config();
    j["configs"] = plants::Configs(p.name());
    Json d;
    d["name"] = ps.dcs.name;
    d["source"] = ps.dcs_source;
    d["description"] = ps.dcs.description;
    d["plant_config"] = ps.dcs.plant_config;
    d["tuned_at"] = ps.dcs.tuned_at;
    d["period"] = ps.dcs.period;
    Json loops = Json::array();
    for (std::size_t k = 0; k < ps.dcs.loops.size(); ++k) {
      const auto& l = ps.dcs.loops[k];
      loops.push_back({{"name", l.name},          {"description", l.description},
                       {"pv", l.pv},              {"output", l.output},
                       {"kp", l.kp},              {"ti", l.ti},
                       {"td", l.td},              {"out_min", ps.sim->dcs().out_min(k)},
                       {"out_max", ps.sim->dcs().out_max(k)},
                       {"mode", plants::LoopModeName(l.mode)},
                       {"deviation_alarm", Bound(l.deviation_alarm)}});
    }
    d["loops"] = loops;
    d["integrator"] = {{"rtol", ps.dcs.integrator.rtol}, {"atol", ps.dcs.integrator.atol}};
    j["dcs"] = d;
    Json states = Json::array();
    for (std::size_t i = 0; i < p.states().size(); ++i) {
      Json q = QuantityJson(p.states()[i]);
      const auto& lim = p.state_limits()[i];
      q["lower"] = BehaviorName(lim.lower.behavior);
      q["upper"] = BehaviorName(lim.upper.behavior);
      for (const auto* l : {&lim.lower, &lim.upper})
        if (!l->alarm.empty()) q["alarm"] = l->alarm;
      states.push_back(q);
    }
    j["states"] = states;
    Json inputs = Json::array(), outputs = Json::array(), params = Json::array();
    for (const auto& q : p.inputs()) inputs.push_back(QuantityJson(q));
    for (const auto& q : p.outputs()) outputs.push_back(QuantityJson(q));
    for (const auto& q : p.parameters())
      params.push_back({{"name", q.name}, {"unit", q.unit}, {"value", q.value}, {"description", q.description}});
    j["inputs"] = inputs;
    j["outputs"] = outputs;
    j["parameters"] = params;
    Json tj = Json::array();
    for (std::size_t i = 0; i < table.size(); ++i) {
      const auto& info = table.info(i);
      tj.push_back({{"name", info.name},
                    {"type", charts::ValueTypeName(info.type)},
                    {"unit", info.unit},
                    {"min", info.min ? Json(*info.min) : Json(nullptr)},
                    {"max", info.max ? Json(*info.max) : Json(nullptr)},
                    {"writer", Writer(info.name, *ps.sim)},
                    {"description", info.description}});
    }
    j["tags"] = tj;
    if (grades) {
      Json gs = Json::array();
      for (const auto& g : solved) {
        Json gj;
        gj["name"] = g.name;
        gj["description"] = g.description;
        gj["x"] = Named(p.states(), g.x);
        gj["u"] = Named(p.inputs(), g.u);
        gj["y"] = Named(p.outputs(), g.y);
        gj["residual"] = g.residual;
        const tags::TagTable t = grade_tags(g);
        Json tv = Json::object();
        for (std::size_t i = 0; i < t.size(); ++i) tv[t.info(i).name] = t.value(i);
        gj["tags"] = tv;
        gs.push_back(gj);
      }
      j["grades"] = gs;
    }
    out << j.dump(2) << "\n";
    return kExitOk;
  }

  out << "plant " << p.name() << " (" << p.config() << "); configurations: "
      << JoinNames(plants::Configs(p.name())) << "\n";
  out << "DCS: " << ps.dcs.name << " — " << ps.dcs_source << "\n";
  if (!ps.dcs.loops.empty()) {
    out << "  loops every " << (ps.dcs.period > 0 ? FormatSignificant(ps.dcs.period, 6) + " s" : "base scan")
        << ", tuned at grade " << (ps.dcs.tuned_at.empty() ? "-" : ps.dcs.tuned_at) << ":\n";
    for (std::size_t k = 0; k < ps.dcs.loops.size(); ++k) {
      const auto& l = ps.dcs.loops[k];
      char buf[256];
      std::snprintf(buf, sizeof buf, "  %-6s %s -> %s  kp %g ti %g td %g  out %s  %s  %s\n",
                    l.name.c_str(), l.pv.c_str(), l.output.c_str(), l.kp, l.ti, l.td,
                    Range(ps.sim->dcs().out_min(k), ps.sim->dcs().out_max(k)).c_str(),
                    plants::LoopModeName(l.mode), l.description.c_str());
      out << buf;
    }
  }
  out << "integration: CVODES BDF, rtol " << FormatSignificant(ps.dcs.integrator.rtol, 6) << ", atol "
      << FormatSignificant(ps.dcs.integrator.atol, 6) << "\n";
  out << "tags:\n";
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& info = table.info(i);
    char buf[320];
    std::snprintf(buf, sizeof buf, "  %-13s %-4s %-3s %-14s %-40s %s\n", info.name.c_str(),
                  charts::ValueTypeName(info.type), info.unit.c_str(),
                  Range(info.min.value_or(-INFINITY), info.max.value_or(INFINITY)).c_str(),
                  Writer(info.name, *ps.sim).c_str(), info.description.c_str());
    out << buf;
  }
  out << "parameters:";
  for (const auto& q : p.parameters()) out << " " << q.name << " = " << FormatSignificant(q.value, 6) << " " << q.unit << ";";
  out << "\n";
  if (grades) {
    out << "grades (stationary points of the model):\n";
    for (const auto& g : solved) {
      out << "  " << g.name << ": " << g.description << "\n    ";
      for (int i = 0; i < p.num_states(); ++i)
        out << p.states()[static_cast<std::size_t>(i)].name << " = " << FormatFixed(g.x(i), 4) << "  ";
      for (int j2 = 0; j2 < p.num_inputs(); ++j2)
        out << p.inputs()[static_cast<std::size_t>(j2)].name << " = " << FormatFixed(g.u(j2), 4) << "  ";
      for (int k = 0; k < p.num_outputs(); ++k)
        out << p.outputs()[static_cast<std::size_t>(k)].name << " = " << FormatFixed(g.y(k), 4) << "  ";
      out << "(max |f| = " << FormatScientific(g.residual, 1) << ")\n";
      if (!ps.dcs.loops.empty()) {
        const tags::TagTable t = grade_tags(g);
        out << "    ";
        for (const auto& l : ps.dcs.loops)
          for (const char* f : {".sp", ".ff"}) {
            const std::string n = l.name + f;
            out << n << " = " << FormatFixed(t.value(*t.Find(n)), 4) << "  ";
          }
        out << "\n";
      }
    }
  }
  return kExitOk;
}

int SimulateCommand(const PlantArgs& a, const SimulateArgs& s, std::ostream& out,
                    std::ostream& err) {
  tags::TagTable table;
  PlantSetup ps;
  std::vector<std::string> errors;
  if (!BuildPlant(a, true, &table, &ps, &errors)) {
    for (const auto& e : errors) err << "gradeflow simulate: " << e << "\n";
    return kExitInvalidInput;
  }
  for (const auto& w : ps.warnings) err << w << "\n";
  std::string why;
  if (!ApplySets(s.sets, 0, &table, &why)) {
    err << "gradeflow simulate: " << why << "\n";
    return kExitInvalidInput;
  }
  std::vector<engine::Command> script;
  if (!s.script.empty()) {
    std::vector<std::string> script_errors;
    if (!LoadScript(s.script, &script, &script_errors)) {
      for (const auto& e : script_errors) err << e << "\n";
      return kExitInvalidInput;
    }
    for (const auto& c : script) {
      if (c.kind != engine::CommandKind::kSet) {
        err << s.script << ": gradeflow simulate runs no chart: only \"set\" commands (found \""
            << engine::CommandName(c.kind) << "\")\n";
        return kExitInvalidInput;
      }
    }
  }
  std::ofstream trend;
  if (!s.trend.empty()) {
    trend.open(s.trend);
    if (!trend) {
      err << s.trend << ": cannot write\n";
      return kExitInvalidInput;
    }
    WriteTrendHeader(trend, table);
  }
  std::unique_ptr<io::ModbusServer> device;
  double speedup = s.speedup;
  if (!s.modbus_listen.empty()) {
    // The plant as a Modbus TCP device (docs/io.md): paced by the wall clock (real time unless
    // --speedup), requests answered between the scans.
    std::string address;
    int port = -1;
    if (!io::ParseListenAddress(s.modbus_listen, &address, &port)) {
      err << "gradeflow simulate: --modbus-listen " << s.modbus_listen << ": expected ADDRESS:PORT (e.g. 127.0.0.1:1502)\n";
      return kExitUsage;
    }
    io::ModbusMap map;
    std::vector<std::string> map_errors;
    if (!io::LoadModbusMap(s.modbus_map, io::MapRole::kServer, &map, &map_errors)) {
      for (const auto& e : map_errors) err << "gradeflow simulate: " << e << "\n";
      return kExitInvalidInput;
    }
    std::string listen_error;
    device = io::ModbusServer::Listen(address, port, std::move(map), &table, "modbus",
                                      &listen_error);
    if (!device) {
      err << "gradeflow simulate: " << listen_error << "\n";
      return kExitInvalidInput;
    }
    device->set_on_refusal([&err](const std::string& what) { err << "gradeflow simulate: refused a Modbus write: " << what << "\n"; });
    if (speedup == 0) speedup = 1;
    err << "gradeflow simulate: Modbus TCP device on " << address << ":" << device->port()
        << ", speedup " << FormatSignificant(speedup, 6) << "\n";
    err.flush();
  }
  const double every = s.every.value_or(1.0);
  const double until = *s.until;
  const double h = s.period, half = h / 2;
  plants::Simulator& sim = *ps.sim;
  const auto wall0 = std::chrono::steady_clock::now();
  std::int64_t k = 0, next_sample = 0;
  double last_sample = -1, now = 0;
  std::size_t next_cmd = 0;
  int code = kExitOk;
  std::string reason = "reached --until";
  for (;; ++k) {
    now = static_cast<double>(k) * h;
    while (next_cmd < script.size() && *script[next_cmd].at <= now + half) {
      const auto& c = script[next_cmd++];
      std::string msg;
      if (table.CheckedWrite(c.tag, c.value, now, c.user.empty() ? "script" : c.user, c.takeover,
                             &msg) != tags::TagTable::WriteStatus::kOk)
        err << std::setw(10) << FormatFixed(now, 3) << " s  refused set: " << msg << "\n";
    }
    sim.Control();
    if (device) device->Publish();
    if (trend.is_open() && now + half >= static_cast<double>(next_sample) * every) {
      WriteTrendRow(trend, now, table);
      last_sample = now;
      while (static_cast<double>(next_sample) * every <= now + half) ++next_sample;
    }
    if (now >= until - half) break;
    if (speedup > 0) {
      const auto next = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(static_cast<double>(k + 1) * h / speedup));
      if (device)
        device->Serve(next, now);  // (what a client writes is in the tags before the next Control)
      else
        std::this_thread::sleep_until(next);
    }
    const auto st = sim.Advance(static_cast<double>(k + 1) * h);
    if (!st.ok) {
      code = kExitRuntimeError;
      reason = std::string("plant: ") + st.message;
      break;
    }
  }
  if (trend.is_open() && last_sample != now) WriteTrendRow(trend, now, table);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const auto& stats = sim.integrator().stats();
  if (s.json) {
    Json j;
    j["plant"] = ps.truth->name();
    j["config"] = ps.truth->config();
    j["dcs"] = ps.dcs.name;
    j["grade"] = ps.grade.name;
    j["end_time"] = now;
    j["reason"] = reason;
    j["exit_code"] = code;
    j["base_scans"] = k + 1;
    j["wall_time_s"] = wall;
    j["simulated_per_wall_s"] = wall > 0 ? now / wall : 0.0;
    j["state"] = Named(ps.truth->states(), sim.state());
    Json tv = Json::object();
    for (std::size_t i = 0; i < table.size(); ++i) tv[table.info(i).name] = table.value(i);
    j["tags"] = tv;
    j["integrator"] = {{"steps", stats.steps},           {"rhs_evals", stats.rhs_evals},
                       {"jac_evals", stats.jac_evals},   {"reinits", stats.reinits},
                       {"limit_events", stats.limit_events}};
    out << j.dump(2) << "\n";
  } else {
    out << "gradeflow simulate: " << reason << " at t = " << FormatSignificant(now, 6) << " s (" << k + 1
        << " scans, " << FormatFixed(wall > 0 ? now / wall : 0.0, 0) << " simulated s per wall s)\n  ";
    for (int i = 0; i < ps.truth->num_states(); ++i)
      out << ps.truth->states()[static_cast<std::size_t>(i)].name << " = "
          << FormatFixed(sim.state()(i), 4) << "  ";
    for (int j2 = 0; j2 < ps.truth->num_inputs(); ++j2)
      out << ps.truth->inputs()[static_cast<std::size_t>(j2)].name << " = "
          << FormatFixed(sim.inputs()(j2), 4) << "  ";
    out << "\n";
  }
  return code;
}

}  // namespace gradeflow::cli

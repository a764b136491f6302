// gradeflow: the command-line program (docs/cli.md).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "charts/xml.h"
#include "base/text.h"
#include "cli/headless.h"
#include "io/modbus_client.h"
#include "io/modbus_map.h"
#include "cli/interop.h"
#include "cli/mpc_cli.h"
#include "cli/optimize_cli.h"
#include "cli/plant_cli.h"
#include "cli/serve_cli.h"
#include "cli/library_cli.h"
#include "cli/records.h"
#include "engine/json.h"
#include "tags/tag_table.h"

namespace {

using namespace gradeflow;

void PrintProblems(const std::vector<charts::Problem>& problems, bool warnings) {
  for (const auto& p : problems)
    if (warnings || p.severity == charts::Problem::Severity::kError)
      std::cerr << p.ToString() << "\n";
}

int CountErrors(const std::vector<charts::Problem>& problems) {
  int n = 0;
  for (const auto& p : problems) n += p.severity == charts::Problem::Severity::kError;
  return n;
}

int Validate(const std::vector<std::string>& files, const std::string& tags_file,
             const cli::PlantArgs& plant_args) {
  tags::TagTable table;
  charts::TagCatalog catalog;
  const bool with_plant = !plant_args.plant.empty();
  if (with_plant) {  // check the charts against the plant's and the DCS's tags
    cli::PlantSetup plant;
    std::vector<std::string> errors;
    if (!cli::BuildPlant(plant_args, false, &table, &plant, &errors)) {
      for (const auto& e : errors) std::cerr << "gradeflow validate: " << e << "\n";
      return cli::kExitInvalidInput;
    }
    catalog = table.Catalog();
  } else if (!tags_file.empty()) {
    std::vector<std::string> errors;
    if (!tags::LoadTagFile(tags_file, &table, &errors)) {
      for (const auto& e : errors) std::cerr << e << "\n";
      return cli::kExitInvalidInput;
    }
    catalog = table.Catalog();
  }
  int bad = 0;
  for (const auto& f : files) {
    std::vector<charts::Problem> problems;
    charts::ChartBuilder::Options opt;
    opt.catalog = tags_file.empty() && !with_plant ? nullptr : &catalog;
    auto chart = charts::LoadChartFile(f, opt, &problems);
    PrintProblems(problems, true);
    if (!chart) {
      ++bad;
      std::cerr << f << ": " << CountErrors(problems) << " error(s)\n";
    } else {
      std::cout << f << ": ok (" << chart->num_steps() << " steps, " << chart->num_transitions()
                << " transitions, " << chart->tags().size() << " tags)\n";
    }
  }
  return bad ? cli::kExitInvalidInput : cli::kExitOk;
}

struct RunArgs {
  std::string chart;
  std::string tags;
  std::optional<double> until;
  double limit{86400};
  double period{0.01};
  std::string mode{"auto"};
  std::vector<std::string> sets;
  std::string script;
  std::string events;
  std::string trend;
  std::optional<double> every;
  bool json{false};
  bool quiet{false};
  bool no_start{false};
  std::string save_state;
  double speedup{0};
  cli::PlantArgs plant;  ///< --plant ...: run the chart against a simulated plant and its DCS
  std::string io;        ///< --io modbus: run the chart against a device (docs/io.md)
  std::string io_map;    ///< --map FILE: the device's map
};

int Run(const RunArgs& a) {
  tags::TagTable table;
  charts::TagCatalog catalog;
  cli::PlantSetup plant;
  const bool with_plant = !a.plant.plant.empty();
  const bool with_io = !a.io.empty();
  io::ModbusMap io_map;
  if (with_io) {
    // The chart's tags are the map's points, and the client's status (docs/io.md).
    std::vector<std::string> errors;
    if (a.io != "modbus") {
      std::cerr << "gradeflow run: --io " << a.io << ": the only field I/O is \"modbus\" (Modbus TCP)\n";
      return cli::kExitUsage;
    }
    if (a.io_map.empty()) {
      std::cerr << "gradeflow run: --io modbus needs --map FILE (the device and its registers)\n";
      return cli::kExitUsage;
    }
    if (!io::LoadModbusMap(a.io_map, io::MapRole::kClient, &io_map, &errors) ||
        !io::DeclareTags(io_map, &table, &errors)) {
      for (const auto& e : errors) std::cerr << "gradeflow run: " << e << "\n";
      return cli::kExitInvalidInput;
    }
    io::DeclareStatusTags(&table);
    catalog = table.Catalog();
  } else if (with_plant) {
    // The chart's tags are the plant's and the DCS's tag table (docs/plants.md "Tags").
    std::vector<std::string> errors;
    if (!cli::BuildPlant(a.plant, true, &table, &plant, &errors)) {
      for (const auto& e : errors) std::cerr << "gradeflow run: " << e << "\n";
      return cli::kExitInvalidInput;
    }
    for (const auto& w : plant.warnings) std::cerr << w << "\n";
    catalog = table.Catalog();
  } else if (!a.tags.empty()) {
    std::vector<std::string> errors;
    if (!tags::LoadTagFile(a.tags, &table, &errors)) {
      for (const auto& e : errors) std::cerr << e << "\n";
      return cli::kExitInvalidInput;
    }
    catalog = table.Catalog();
  }
  std::vector<charts::Problem> problems;
  charts::ChartBuilder::Options opt;
  opt.catalog = a.tags.empty() && !with_plant && !with_io ? nullptr : &catalog;
  auto chart = charts::LoadChartFile(a.chart, opt, &problems);
  PrintProblems(problems, !a.json);
  if (!chart) {
    std::cerr << a.chart << ": " << CountErrors(problems) << " error(s)\n";
    return cli::kExitInvalidInput;
  }
  if (a.tags.empty() && !with_plant && !with_io)
    for (const auto& t : chart->tags()) table.Declare({t.name, charts::ValueType::kReal, "", "", {}, {}, 0});

  for (const auto& s : a.sets) {
    auto eq = s.find('=');
    double v = 0;
    std::optional<std::size_t> idx;
    if (eq != std::string::npos) {
      idx = table.Find(s.substr(0, eq));
      const std::string num = s.substr(eq + 1);
      if (num == "true" || num == "false") {
        v = num == "true" ? 1 : 0;
      } else {
        auto r = std::from_chars(num.data(), num.data() + num.size(), v);
        if (num.empty() || r.ec != std::errc() || r.ptr != num.data() + num.size())
          eq = std::string::npos;
      }
    }
    if (eq == std::string::npos || !std::isfinite(v)) {
      std::cerr << "--set " << s << ": expected TAG=NUMBER\n";
      return cli::kExitInvalidInput;
    }
    if (!idx) {
      std::cerr << "--set " << s << ": unknown tag '" << s.substr(0, eq) << "'\n";
      return cli::kExitInvalidInput;
    }
    table.Write(*idx, v, 0, "--set");
  }

  cli::HeadlessOptions ho;
  ho.period = a.period;
  ho.until = a.until;
  ho.limit = a.limit;
  ho.start = !a.no_start;
  ho.mode = *charts::ParseMode(a.mode);
  ho.trend_every = a.every;
  ho.speedup = a.speedup;
  if (with_io && ho.speedup == 0) ho.speedup = 1;  // a device keeps the wall clock's time
  if (!a.script.empty()) {
    std::vector<std::string> errors;
    if (!cli::LoadScript(a.script, &ho.script, &errors)) {
      for (const auto& e : errors) std::cerr << e << "\n";
      return cli::kExitInvalidInput;
    }
  }

  std::unique_ptr<engine::Instance> instance;
  try {
    engine::Instance::Options io;
    io.name = "chart:" + chart->name();
    instance = std::make_unique<engine::Instance>(chart, &table, io);
  } catch (const std::invalid_argument& e) {
    std::cerr << a.chart << ": " << e.what() << "\n";
    return cli::kExitInvalidInput;
  }

  std::ofstream events_out, trend_out;
  if (!a.events.empty()) {
    events_out.open(a.events);
    if (!events_out) {
      std::cerr << a.events << ": cannot write\n";
      return cli::kExitInvalidInput;
    }
  }
  if (!a.trend.empty()) {
    trend_out.open(a.trend);
    if (!trend_out) {
      std::cerr << a.trend << ": cannot write\n";
      return cli::kExitInvalidInput;
    }
    trend_out << "t";
    for (std::size_t i = 0; i < table.size(); ++i) trend_out << "," << table.info(i).name;
    trend_out << "\n";
  }
  cli::HeadlessSinks sinks;
  const bool trace = !a.json && !a.quiet;
  sinks.event = [&](const engine::Instance& in, const engine::Event& e) {
    if (events_out.is_open()) events_out << engine::EventToJson(in, e).dump() << "\n";
    if (trace) std::cout << cli::FormatEvent(in, e) << "\n";
  };
  if (trend_out.is_open()) {
    sinks.trend = [&](double t, const tags::TagTable& tt) {
      trend_out << FormatSignificant(t, 6);
      for (std::size_t i = 0; i < tt.size(); ++i) trend_out << "," << FormatSignificant(tt.value(i), 10);
      trend_out << "\n";
    };
  }
  std::optional<live::SimulatedProcess> process;
  if (with_plant) {
    process.emplace(plant.sim.get());
    sinks.process = &*process;
  }
  std::unique_ptr<io::ModbusClient> io_client;
  std::optional<io::FieldProcess> io_process;
  if (with_io) {
    io_client = std::make_unique<io::ModbusClient>(io_map);
    io_client->Start();
    io_process.emplace(io_client.get(), &table, [&](double t, const std::string& what) {
      std::cerr << std::setw(10) << FormatFixed(t, 3) << " s  io: " << what << "\n";
    });
    sinks.process = &*io_process;
  }
  auto result = cli::RunHeadless(instance.get(), ho, sinks);
  if (io_client) {
    // The last scan's writes go out before the connection closes; what the device never got
    // is said.
    io_client->Stop();
    for (const auto& tag : io_client->Unconfirmed())
      std::cerr << "gradeflow run: io: the write of " << tag << " was not confirmed by the device before the end\n";
  }

  if (!a.save_state.empty()) {
    std::ofstream st(a.save_state);
    st << engine::StateToJson(instance->state()).dump() << "\n";
  }
  if (a.json) {
    auto j = engine::Snapshot(*instance);
    nlohmann::ordered_json out;
    out["end_time"] = result.end_time;
    out["reason"] = result.reason;
    out["exit_code"] = result.exit_code;
    out["base_scans"] = result.base_scans;
    out["events"] = result.events;
    out["run_state"] = j["run_state"];
    out["mode"] = j["mode"];
    nlohmann::ordered_json active = nlohmann::ordered_json::array();
    for (const auto& s : j["active_steps"]) active.push_back(s["id"]);
    out["active_steps"] = active;
    nlohmann::ordered_json tv = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < table.size(); ++i) tv[table.info(i).name] = table.value(i);
    out["tags"] = tv;
    out["variables"] = j["variables"];
    out["requests"] = j["requests"];
    out["alarms"] = j["alarms"];
    if (with_plant) {
      nlohmann::ordered_json pj;
      pj["name"] = plant.truth->name();
      pj["config"] = plant.truth->config();
      pj["dcs"] = plant.dcs.name;
      pj["grade"] = plant.grade.name;
      nlohmann::ordered_json xs = nlohmann::ordered_json::object();
      for (int i = 0; i < plant.truth->num_states(); ++i)
        xs[plant.truth->states()[static_cast<std::size_t>(i)].name] = plant.sim->state()(i);
      pj["state"] = xs;
      const auto& st = plant.sim->integrator().stats();
      pj["integrator"] = {{"steps", st.steps}, {"rhs_evals", st.rhs_evals},
                          {"jac_evals", st.jac_evals}, {"reinits", st.reinits},
                          {"limit_events", st.limit_events}};
      out["plant"] = pj;
    }
    std::cout << out.dump(2) << "\n";
  } else {
    std::cerr << "gradeflow run: " << result.reason << " at t = " << result.end_time << " s ("
              << result.base_scans << " scans, state "
              << engine::RunStateName(instance->state().run_state) << ")\n";
  }
  return result.exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gradeflow: operator-supervised grade changes with Grafcet charts"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gradeflow 0.1.0");

  // Only the command named first on the command line is registered: registering all of them
  // is 0.7 ms of every process (docs/benchmarks.md "Process start-up"), and `library build`
  // runs `gradeflow optimize` once per grade pair. Without a command name first (--help,
  // --version, a typo) every command is registered, for the help and the error message.
  const std::string first = argc > 1 ? argv[1] : "";
  static constexpr const char* kCommands[] = {"validate", "run",    "plant",  "simulate", "optimize", "serve",
                                              "library",  "import", "export", "users",    "audit",    "approve", "mpc"};
  const bool named = std::find(std::begin(kCommands), std::end(kCommands), first) != std::end(kCommands);
  auto wanted = [&](std::initializer_list<std::string_view> names) {
    return !named || std::find(names.begin(), names.end(), first) != names.end();
  };

  std::vector<std::string> validate_files;
  std::string validate_tags;
  cli::PlantArgs va;
  CLI::App* validate = nullptr;
  if (wanted({"validate"})) {
    validate = app.add_subcommand("validate", "Check charts; list every problem");
    validate->add_option("files", validate_files, "Chart XML files")->required();
    validate->add_option("--tags", validate_tags, "Tag table (JSON); unknown tags become errors");
    cli::AddPlantOptions(validate, &va, false)->excludes(validate->get_option("--tags"));
  }

  RunArgs ra;
  CLI::App* run = nullptr;
  if (wanted({"run"})) {
    run = app.add_subcommand("run", "Run a chart headless in simulated time");
    run->add_option("chart", ra.chart, "Chart XML file")->required();
    run->add_option("--tags", ra.tags, "Tag table (JSON)");
    run->add_option("--until", ra.until, "Run until this simulated time (s)")->check(CLI::NonNegativeNumber);
    run->add_option("--limit", ra.limit, "Without --until: stop after this time (s)")
        ->check(CLI::PositiveNumber)->capture_default_str();
    run->add_option("--period", ra.period, "Base scan period (s)")->check(CLI::PositiveNumber)
        ->capture_default_str();
    run->add_option("--mode", ra.mode, "Execution mode")
        ->check(CLI::IsMember({"auto", "semi", "manual"}))->capture_default_str();
    run->add_option("--set", ra.sets, "TAG=VALUE applied before the first scan");
    run->add_option("--script", ra.script, "Timed commands, one JSON object per line");
    run->add_option("--events", ra.events, "Write the event log (JSON lines)");
    auto* trend = run->add_option("--trend", ra.trend, "Write a trend (CSV)");
    run->add_option("--every", ra.every, "Trend sampling period (s)")->check(CLI::PositiveNumber)
        ->needs(trend);
    run->add_flag("--json", ra.json, "Print a JSON summary instead of the trace");
    run->add_flag("--quiet", ra.quiet, "Print no trace");
    run->add_flag("--no-start", ra.no_start, "Do not start the chart at t = 0 (the script does)");
    run->add_option("--save-state", ra.save_state, "Write the final instance state (JSON)");
    run->add_option("--speedup", ra.speedup,
                    "Pace by the wall clock, this many simulated seconds per second (0: as fast as possible)")
        ->check(CLI::NonNegativeNumber);
    auto* run_plant = cli::AddPlantOptions(run, &ra.plant, true);
    run_plant->excludes(run->get_option("--tags"));
    auto* run_io = run->add_option("--io", ra.io, "Field I/O instead of a simulated plant: modbus (docs/io.md)")
                       ->check(CLI::IsMember({"modbus"}));
    run_io->excludes(run_plant)->excludes(run->get_option("--tags"));
    run->add_option("--map", ra.io_map, "With --io: the device and its registers (JSON, docs/io.md)")->needs(run_io);
  }

  cli::PlantArgs pa;
  bool plant_grades = false, plant_json = false;
  CLI::App* plant_cmd = nullptr;
  if (wanted({"plant"})) {
    plant_cmd = app.add_subcommand("plant", "Describe a plant: tags, bounds, DCS loops, grades");
    plant_cmd->add_option("name", pa.plant, "Plant (without: list the plants)");
    cli::AddPlantOptions(plant_cmd, &pa, false)->excludes(plant_cmd->get_option("name"));
    plant_cmd->add_flag("--grades", plant_grades, "Also print every grade's full stationary point");
    plant_cmd->add_flag("--json", plant_json, "Print JSON");
  }

  cli::PlantArgs sa;
  cli::SimulateArgs ss;
  CLI::App* simulate = nullptr;
  if (wanted({"simulate"})) {
    simulate = app.add_subcommand("simulate", "Run a plant and its DCS loops without a chart");
    cli::AddPlantOptions(simulate, &sa, true)->required();
    simulate->add_option("--until", ss.until, "Simulated time to run (s)")
        ->required()->check(CLI::NonNegativeNumber);
    simulate->add_option("--period", ss.period, "Base scan period (s)")->check(CLI::PositiveNumber)
        ->capture_default_str();
    simulate->add_option("--speedup", ss.speedup,
                         "Pace by the wall clock, this many simulated seconds per second (0: as fast as possible)")
        ->check(CLI::NonNegativeNumber);
    simulate->add_option("--set", ss.sets, "TAG=VALUE applied at t = 0 (e.g. LC1.sp=7.5)");
    simulate->add_option("--script", ss.script, "Timed \"set\" commands, one JSON object per line");
    auto* sim_trend = simulate->add_option("--trend", ss.trend, "Write a trend of every tag (CSV)");
    simulate->add_option("--every", ss.every, "Trend sampling period (s, default 1)")
        ->check(CLI::PositiveNumber)->needs(sim_trend);
    simulate->add_flag("--json", ss.json, "Print a JSON summary");
    auto* listen = simulate->add_option("--modbus-listen", ss.modbus_listen,
                                        "Serve the plant as a Modbus TCP device on ADDR:PORT (docs/io.md)");
    simulate->add_option("--map", ss.modbus_map, "With --modbus-listen: the tags it exposes (JSON)")->needs(listen);
    listen->needs(simulate->get_option("--map"));
  }

  cli::OptimizeArgs oa;
  CLI::App* optimize = nullptr;
  if (wanted({"optimize"})) {
    optimize = app.add_subcommand("optimize", "Compute a grade change (docs/optimizer.md)");
    cli::AddOptimizeOptions(optimize, &oa);
  }

  cli::ServeArgs serve_args;
  CLI::App* serve = wanted({"serve"}) ? cli::AddServeCommand(&app, &serve_args) : nullptr;
  cli::LibraryArgs library_args;
  CLI::App* library = wanted({"library"}) ? cli::AddLibraryCommand(&app, &library_args) : nullptr;
  cli::InteropArgs interop_args;
  if (wanted({"import", "export"})) cli::AddInteropCommands(&app, &interop_args);
  cli::RecordsArgs records_args;
  if (wanted({"users", "audit", "approve"})) cli::AddRecordsCommands(&app, &records_args);

  cli::MpcArgs mpc_args;
  CLI::App* mpc = wanted({"mpc"}) ? cli::AddMpcCommand(&app, &mpc_args) : nullptr;

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : gradeflow::cli::kExitUsage;
  }
  if (!ra.trend.empty() && !ra.every) ra.every = 1.0;
  if (validate && *validate) return Validate(validate_files, validate_tags, va);
  if (run && *run) return Run(ra);
  if (plant_cmd && *plant_cmd) return gradeflow::cli::PlantCommand(pa, plant_grades, plant_json, std::cout, std::cerr);
  if (simulate && *simulate) return gradeflow::cli::SimulateCommand(sa, ss, std::cout, std::cerr);
  if (serve && *serve) return gradeflow::cli::ServeCommand(serve_args);
  if (optimize && *optimize) return gradeflow::cli::OptimizeCommand(oa, std::cout, std::cerr);
  if (mpc && *mpc) return gradeflow::cli::MpcCommand(mpc_args, std::cout, std::cerr);
  if (library && *library) return gradeflow::cli::LibraryCommand(*library, library_args, std::cout, std::cerr);
  if (cli::InteropChosen(interop_args)) return cli::InteropCommand(interop_args, std::cout, std::cerr);
  if (int rc = gradeflow::cli::RecordsCommand(records_args, std::cout, std::cerr); rc >= 0) return rc;
  return gradeflow::cli::kExitUsage;
}

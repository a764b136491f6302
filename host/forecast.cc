#include "host/forecast.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <optional>

#include "live/stepper.h"
#include "tags/tag_table.h"

namespace gradeflow::host {

Forecast RunForecast(const ForecastInput& in) {
  const auto t_wall = std::chrono::steady_clock::now();
  Forecast out;
  try {
    if (!in.chart) {
      out.error = "no chart";
      return out;
    }
    // The nominal plant and DCS, in a table of its own.
    PlantArgs args = in.plant;
    args.mismatch.clear();
    args.disturb.clear();
    args.noise.clear();
    tags::TagTable table;
    PlantSetup setup;
    std::vector<std::string> errors;
    if (!BuildPlant(args, true, &table, &setup, &errors)) {
      out.error = errors.empty() ? "the plant model could not be built" : errors.front();
      return out;
    }
    // The live plant's state without what the model does not have: no disturbance offsets.
    plants::SimulatorState s = in.sim;
    s.offset.assign(s.offset.size(), 0.0);
    s.disturbances_applied.clear();
    setup.sim->Restore(s);
    // The run as it is, in automatic mode: nothing waits for a person (requests are
    // withdrawn and their transitions fire when true), no macro step overrides that.
    engine::InstanceState st = in.state;
    // The plan, not the engineer's test: no breakpoints.
    st.break_step.assign(st.break_step.size(), 0);
    st.break_transition.assign(st.break_transition.size(), 0);
    st.advance = 0;
    if (!in.what_if) {
      st.mode = charts::Mode::kAuto;
      for (std::size_t k = 0; k < st.macro_mode.size(); ++k)
        if (in.chart->step(static_cast<charts::Index>(k)).kind == charts::StepKind::kMacro)
          st.macro_mode[k] = static_cast<std::uint8_t>(1 + static_cast<int>(charts::Mode::kAuto));
    }
    engine::Instance::Options io;
    io.name = in.owner;
    io.event_capacity = 64;
    engine::Instance run(in.chart, &table, io);
    run.Restore(st);
    if (in.what_if && in.command) {
      const auto res = run.Apply(*in.command);
      if (!res.accepted()) {
        out.error = "refused: " + res.message;
        return out;
      }
    }
    // What-if: after the scan the action takes effect in, the chart takes over in automatic
    // mode, the instance and every macro step that has a mode of its own.
    auto to_auto = [&] {
      engine::Command m;
      m.kind = engine::CommandKind::kMode;
      m.mode = charts::Mode::kAuto;
      m.confirm = true;
      run.Apply(m);
      for (std::size_t k = 0; k < in.chart->num_steps(); ++k) {
        const auto& step = in.chart->step(static_cast<charts::Index>(k));
        if (step.kind != charts::StepKind::kMacro) continue;
        m.macro = in.chart->step_id(static_cast<charts::Index>(k));
        run.Apply(m);
      }
      run.ClearEvents();
    };

    std::vector<std::size_t> index;
    for (const auto& name : in.tags) {
      auto i = table.Find(name);
      if (!i) {
        out.error = "the model has no tag '" + name + "'";
        return out;
      }
      index.push_back(*i);
      out.tables.push_back({name, "forecast", {}});
    }
    auto sample = [&](double t) {
      for (std::size_t j = 0; j < index.size(); ++j)
        out.tables[j].points.emplace_back(t, table.value(index[j]));
      out.end = t;
    };
    live::SimulatedProcess process(setup.sim.get());
    live::Stepper stepper(in.period, &process, in.scan);
    stepper.SetChart(&run);
    sample(stepper.TimeOfScan(in.scan));
    // Then at whole multiples of `every` (as the trend samples), and at the end.
    double next = (std::floor(stepper.TimeOfScan(in.scan) / in.every + 1e-9) + 1) * in.every;
    for (std::int64_t k = in.scan + 1;; ++k) {
      const double t = stepper.TimeOfScan(k);
      if (t > in.until + 1e-9) break;
      if (in.cancel && in.cancel->load(std::memory_order_relaxed)) {
        out.error = "cancelled";
        break;
      }
      if (!stepper.Begin(k)) {
        out.error = std::string("the model failed at t = ") + std::to_string(t) + " s: " +
                    stepper.failure();
        break;
      }
      stepper.ScanCharts([](engine::Instance& i, engine::RunState) { i.ClearEvents(); });
      stepper.End();
      if (in.what_if && in.follow && k == in.scan + 1) to_auto();
      const engine::RunState now = run.state().run_state;
      const bool ended = now == engine::RunState::kComplete || now == engine::RunState::kStopped ||
                         now == engine::RunState::kAborted;
      if (t + 1e-9 >= next || ended) {
        sample(t);
        next += in.every;
      }
      if (ended) {
        out.completed = now == engine::RunState::kComplete;
        break;
      }
    }
  } catch (const std::exception& e) {
    out.tables.clear();
    out.error = e.what();
  }
  out.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_wall).count();
  return out;
}

}  // namespace gradeflow::host

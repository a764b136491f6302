// Tests of the grade-change sequence and the chart generator (charts/sequence.h): the checks of
// the value, the generated chart (valid, readable, laid out, round trip through XML), and the
// generated chart run headless by the engine against the simulated quadruple tank and its DCS
// loops: nominal, and with pump gains off by 5 % and measurement noise.

#include "charts/sequence.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "charts/xml.h"
#include "cli/headless.h"
#include "host/plant_setup.h"
#include "engine/instance.h"
#include "plants/registry.h"

namespace gradeflow::charts {
namespace {

// The 4-segment piecewise-linear optimum of the change A -> B (tf = 50 s, equal segments, u(0)
// free; cost 1.2148), as in examples/quadtank-a-to-b.xml: u1 drives LC2.ff, u2 drives LC1.ff.
constexpr double kTf = 50;
const double kU1[5] = {0.4179, 0.9419, 1.7857, 3.0475, 4.7562};
const double kU2[5] = {5.4993, 5.1481, 4.3130, 2.8097, 0.0356};

ControlTrack Pwl(const std::string& name, const std::string& tag, const double* v) {
  ControlTrack c;
  c.name = name;
  c.tag = tag;
  c.label = name + " feedforward";
  c.unit = "V";
  for (int k = 0; k < 4; ++k)
    c.segments.push_back({12.5 * k, 12.5, v[k], v[k + 1], 1});
  return c;
}

struct Prediction {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x;
  /// Linear interpolation of state i at time s.
  double At(int i, double s) const {
    if (s <= t.front()) return x.front()(i);
    if (s >= t.back()) return x.back()(i);
    auto it = std::upper_bound(t.begin(), t.end(), s);
    const std::size_t k = static_cast<std::size_t>(it - t.begin()) - 1;
    const double w = (s - t[k]) / (t[k + 1] - t[k]);
    return (1 - w) * x[k](i) + w * x[k + 1](i);
  }
};

/// The open-loop prediction of the nominal model under the sequence's controls (RK4, 10 ms):
/// what an optimizer reports as the predicted trajectory.
Prediction Predict(const plants::Plant& p, const Eigen::VectorXd& x0, const ControlTrack& u1,
                   const ControlTrack& u2) {
  Prediction out;
  const double h = 0.01;
  Eigen::VectorXd x = x0, k1, k2, k3, k4, u(2);
  auto f = [&](double t, const Eigen::VectorXd& xs, Eigen::VectorXd* dx) {
    u << ControlValueAt(u1, t), ControlValueAt(u2, t);
    p.CalcDerivatives(xs, u, dx);
  };
  const int n = static_cast<int>(std::lround(kTf / h));
  out.t.push_back(0);
  out.x.push_back(x);
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    // Controls are evaluated inside the step (right-continuous at switching times, which fall
    // on the grid).
    f(t, x, &k1);
    f(t + h / 2, x + h / 2 * k1, &k2);
    f(t + h / 2, x + h / 2 * k2, &k3);
    f(t + h - 1e-12, x + h * k3, &k4);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    out.t.push_back((k + 1) * h);
    out.x.push_back(x);
  }
  return out;
}

struct Fixture {
  std::unique_ptr<plants::Plant> plant;
  plants::Grade a, b;
  Prediction prediction;
  Sequence seq;
};

/// The A -> B sequence on the quadruple tank, as the library builds it.
Fixture AToB(double start_tolerance = 0.07) {
  Fixture f;
  f.plant = plants::MakePlant("quadtank", "thesis-ch3");
  for (const auto& g : f.plant->SolveGrades()) {
    if (g.name == "A") f.a = g;
    if (g.name == "B") f.b = g;
  }
  Sequence& s = f.seq;
  s.plant = "quadtank";
  s.plant_config = "thesis-ch3";
  s.from_grade = "A";
  s.to_grade = "B";
  s.horizon = kTf;
  s.controls.push_back(Pwl("u1", "LC2.ff", kU1));
  s.controls.push_back(Pwl("u2", "LC1.ff", kU2));
  f.prediction = Predict(*f.plant, f.a.x, s.controls[0], s.controls[1]);
  for (int i : {0, 1}) {
    ReferenceTrack r;
    r.name = "x" + std::to_string(i + 1);
    r.tag = i == 0 ? "LC1.sp" : "LC2.sp";
    r.label = r.name + " setpoint (predicted level)";
    r.unit = "cm";
    for (int k = 0; k <= 20; ++k) r.points.push_back({2.5 * k, f.prediction.At(i, 2.5 * k)});
    r.points.back().value = f.b.x(i);  // the terminal constraint: exactly grade B
    s.references.push_back(r);
  }
  for (int i = 0; i < 4; ++i)
    s.start_check.values.push_back({"x" + std::to_string(i + 1), f.a.x(i), start_tolerance, "cm"});
  s.start_check.modes = {{"LC1", true}, {"LC2", true}};
  s.hand_over.values = {{"LC1.ff", f.b.u(1), "V"}, {"LC2.ff", f.b.u(0), "V"},
                        {"LC1.sp", f.b.x(0), "cm"}, {"LC2.sp", f.b.x(1), "cm"},
                        {"LC1.mode", 1, ""},       {"LC2.mode", 1, ""}};
  s.abort.hold = {"LC2.ff", "LC1.ff", "LC1.sp", "LC2.sp"};
  s.abort.set = {{"LC1.mode", 1, ""}, {"LC2.mode", 1, ""}};
  s.provenance.cost = 1.2148;
  s.provenance.parameterization = "pwl-4";
  s.metadata_xml = "<problem kind=\"test\"><note>A &amp; B</note></problem>";
  return f;
}

TagCatalog PlantCatalog(tags::TagTable* table, host::PlantSetup* setup, host::PlantArgs args) {
  std::vector<std::string> errors;
  if (!host::BuildPlant(args, true, table, setup, &errors)) {
    for (const auto& e : errors) ADD_FAILURE() << e;
  }
  return table->Catalog();
}

host::PlantArgs Args(const std::string& grade) {
  host::PlantArgs a;
  a.plant = "quadtank";
  a.grade = grade;
  return a;
}

std::string Problems(const std::vector<Problem>& ps) {
  std::string s;
  for (const auto& p : ps) s += p.ToString() + "\n";
  return s;
}

const StepDef* FindStep(const ChartDef& d, const std::string& id) {
  for (const auto& s : d.steps)
    if (s.id == id) return &s;
  return nullptr;
}
const TransitionDef* FindTransition(const ChartDef& d, const std::string& id) {
  for (const auto& t : d.transitions)
    if (t.id == id) return &t;
  return nullptr;
}

TEST(Sequence, ControlValueAt) {
  ControlTrack c = Pwl("u1", "LC2.ff", kU1);
  EXPECT_DOUBLE_EQ(ControlValueAt(c, -1), kU1[0]);
  EXPECT_DOUBLE_EQ(ControlValueAt(c, 0), kU1[0]);
  EXPECT_NEAR(ControlValueAt(c, 6.25), (kU1[0] + kU1[1]) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(ControlValueAt(c, 12.5), kU1[1]);
  EXPECT_DOUBLE_EQ(ControlValueAt(c, 50), kU1[4]);
  EXPECT_DOUBLE_EQ(ControlValueAt(c, 80), kU1[4]);
  c.segments[1].order = 0;
  EXPECT_DOUBLE_EQ(ControlValueAt(c, 20), kU1[1]);
  EXPECT_TRUE(std::isnan(ControlValueAt(ControlTrack{}, 1)));
}

TEST(Sequence, CheckNamesWhatIsWrong) {
  Fixture f = AToB();
  EXPECT_EQ(Problems(CheckSequence(f.seq)), "");
  Sequence s = f.seq;
  s.controls[1].segments[2].start = 26;  // gap
  s.controls[0].segments[1].duration = -1;
  s.controls[0].segments[3].order = 2;
  s.references[1].tag = "LC2.ff";  // driven twice
  s.to_grade = "A";
  s.start_check.values[0].tolerance = 0;
  s.horizon = 40;  // segments end after it
  const std::string text = Problems(CheckSequence(s));
  EXPECT_NE(text.find("[controls[1] (u2): segment 3] starts at 26 s, but the previous segment ends at 25 s"),
            std::string::npos) << text;
  EXPECT_NE(text.find("[controls[0] (u1): segment 2] duration must be > 0 s"), std::string::npos) << text;
  EXPECT_NE(text.find("[controls[0] (u1): segment 4] order must be 0 (step) or 1 (ramp)"), std::string::npos) << text;
  EXPECT_NE(text.find("[references[1] (x2)] tag 'LC2.ff' is driven twice"), std::string::npos) << text;
  EXPECT_NE(text.find("from-grade and to-grade are the same"), std::string::npos) << text;
  EXPECT_NE(text.find("[start_check.values[0] (x1)] the tolerance must be"), std::string::npos) << text;
  EXPECT_NE(text.find("after the horizon 40 s"), std::string::npos) << text;
  std::vector<Problem> problems;
  EXPECT_FALSE(SequenceToChartDef(s, {}, &problems));
  EXPECT_EQ(problems.size(), CheckSequence(s).size());

  Sequence bad_md = f.seq;
  bad_md.metadata_xml = "<unclosed>";
  problems.clear();
  EXPECT_FALSE(SequenceToChartDef(bad_md, {}, &problems));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].message.find("not well formed"), std::string::npos);
}

TEST(Sequence, ChartIsValidReadableAndLaidOut) {
  Fixture f = AToB();
  tags::TagTable table;
  host::PlantSetup setup;
  const TagCatalog catalog = PlantCatalog(&table, &setup, Args("A"));
  ChartBuilder::Options opt;
  opt.catalog = &catalog;
  opt.file = "a-b.xml";
  std::vector<Problem> problems;
  auto chart = BuildSequenceChart(f.seq, opt, &problems);
  ASSERT_TRUE(chart) << Problems(problems);
  EXPECT_EQ(Problems(problems), "");  // not even a warning
  const ChartDef& d = chart->def();
  EXPECT_EQ(d.name, "quadtank: grade A to grade B");
  ASSERT_EQ(chart->initial_steps().size(), 1u);
  EXPECT_EQ(chart->step_id(chart->initial_steps()[0]), "Grade_A");
  // The ends of the sequence are final steps: the new grade and every refused start.
  EXPECT_EQ(d.version, "1.2");
  EXPECT_TRUE(chart->has_final_steps());
  for (std::size_t i = 0; i < chart->num_steps(); ++i) {
    const auto& id = chart->step_id(static_cast<Index>(i));
    const bool end = id == "Grade_B" || id.rfind("Refused_", 0) == 0 || id == "Aborted";
    EXPECT_EQ(chart->step(static_cast<Index>(i)).final, end) << id;
  }

  // Readable labels.
  ASSERT_TRUE(FindStep(d, "u1_1"));
  EXPECT_EQ(FindStep(d, "u1_1")->label, "u1 to 0.4179 V, then ramp to 0.9419 V in 12.5 s");
  EXPECT_EQ(FindStep(d, "u1_2")->label, "ramp u1 to 1.7857 V in 12.5 s");
  EXPECT_EQ(FindStep(d, "u1_end")->label, "u1 feedforward at grade B's 2.6209 V");
  EXPECT_EQ(FindStep(d, "Refused_x3")->label.substr(0, 38), "start refused: x3 is not within 0.07 c");
  EXPECT_EQ(FindStep(d, "Refused_LC2_mode")->label, "start refused: loop LC2 is not in automatic mode");
  // The jump of u(0) is the S action of the first ramp; later ramps start where the last ended.
  ASSERT_EQ(FindStep(d, "u1_1")->actions.size(), 1u);
  EXPECT_EQ(FindStep(d, "u1_1")->actions[0].text, "LC2.ff = 0.4179");
  EXPECT_TRUE(FindStep(d, "u1_2")->actions.empty());
  EXPECT_EQ(FindStep(d, "u2_4")->value, "0.0356");
  EXPECT_EQ(FindStep(d, "u2_4")->duration, "12.5");
  // Inner transitions do not ask for acknowledgement; the start and the hand-over do.
  for (const auto& t : d.transitions) {
    if (t.parent == "Change" || t.id.rfind("Refuse_", 0) == 0) {
      EXPECT_FALSE(t.confirm) << t.id;
    }
  }
  EXPECT_TRUE(FindTransition(d, "Start")->confirm);
  EXPECT_TRUE(FindTransition(d, "Hand_over")->confirm);
  EXPECT_EQ(FindTransition(d, "u1_3_done")->condition, "u1_3.t >= 12.5");
  EXPECT_EQ(FindTransition(d, "Change_split")->to,
            (std::vector<std::string>{"u1_1", "u2_1", "SP_x1", "SP_x2"}));
  EXPECT_EQ(FindTransition(d, "Change_join")->from,
            (std::vector<std::string>{"u1_end", "u2_end", "SP_x1_end", "SP_x2_end"}));
  // Every element has layout coordinates; no two steps of one level share a position.
  std::vector<std::pair<std::string, std::pair<double, double>>> seen;
  for (const auto& s : d.steps) {
    ASSERT_TRUE(s.layout.x && s.layout.y) << s.id;
    for (const auto& [parent, xy] : seen)
      EXPECT_FALSE(parent == s.parent && xy == std::make_pair(*s.layout.x, *s.layout.y)) << s.id;
    seen.push_back({s.parent, {*s.layout.x, *s.layout.y}});
  }
  for (const auto& t : d.transitions) EXPECT_TRUE(t.layout.x && t.layout.y) << t.id;
  // Provenance.
  EXPECT_NE(d.metadata.find("<grades from=\"A\" to=\"B\"/>"), std::string::npos) << d.metadata;
  EXPECT_NE(d.metadata.find("<cost>1.2148</cost>"), std::string::npos);
  EXPECT_NE(d.metadata.find("<note>A &amp; B</note>"), std::string::npos) << d.metadata;
  // Abort: hold the present values, loops back in automatic.
  const StepDef* change = FindStep(d, "Change");
  ASSERT_EQ(change->actions.size(), 1u);
  EXPECT_EQ(change->actions[0].qualifier, Qualifier::kA);
  EXPECT_EQ(change->actions[0].text,
            "LC2.ff = LC2.ff; LC1.ff = LC1.ff; LC1.sp = LC1.sp; LC2.sp = LC2.sp; LC1.mode = 1; LC2.mode = 1");
}

TEST(Sequence, RoundTripThroughXml) {
  for (const bool with_abort : {false, true}) {
    Fixture f = AToB();
    if (with_abort) {
      f.seq.abort.condition = "LC1.alarm or LC2.alarm";
      f.seq.controls[0].segments[2].order = 0;  // a step in the middle, then a jump
      f.seq.controls[0].segments[2].end_value = f.seq.controls[0].segments[2].start_value;
      f.seq.start_check.delay = 5;
      f.seq.hand_over.condition = "abs(x1 - 9) < 0.05";
    }
    std::vector<Problem> problems;
    auto def = SequenceToChartDef(f.seq, {}, &problems);
    ASSERT_TRUE(def) << Problems(problems);
    const std::string xml = WriteChartXml(*def);
    auto back = ParseChartXml(xml, "written.xml", &problems);
    ASSERT_TRUE(back) << Problems(problems) << xml;
    EXPECT_TRUE(*back == *def) << xml;
    EXPECT_EQ(WriteChartXml(*back), xml);
    ChartBuilder::Options opt;
    auto chart = LoadChartXml(xml, opt, &problems);
    EXPECT_TRUE(chart) << Problems(problems);
    EXPECT_EQ(Problems(problems), "");
    if (with_abort) {
      const TransitionDef* ab = FindTransition(*back, "Abort");
      ASSERT_TRUE(ab);
      EXPECT_TRUE(ab->exception);
      EXPECT_EQ(FindStep(*back, "u1_3")->kind, StepKind::kStepChange);
      ASSERT_EQ(FindStep(*back, "u1_4")->actions.size(), 1u);  // the jump after the step
      EXPECT_EQ(FindTransition(*back, "Start")->condition.substr(0, 20), "Grade_A.t >= 5 and a");
    }
  }
}

// ---- Closed loop against the plant ------------------------------------------------------------

struct ClosedLoop {
  int exit_code{-1};
  std::vector<std::string> final_steps;
  double change_start{-1};
  double max_dev_pred{0};  ///< max over the change of |x_i - predicted x_i| (true state), i = 1..4
  double max_dev_sp{0};    ///< max over the change of |x_i - setpoint| for the two loops
  double rel_at_tf{0};     ///< max_i |x_i(tf) - x_B,i| / x_B,i
  double rel_after{0};     ///< the same, max over [tf, end]
  double rel_end{0};       ///< the same, at the end of the run
  double rel12_after{0};   ///< max over [tf, end] of the controlled levels x1, x2
  double settled{-1};      ///< last time after tf (s since the change began) with rel > 1 %
  Eigen::Vector4d dev_at_tf{Eigen::Vector4d::Zero()};  ///< x_i(tf) - x_B,i
  int requests{0};
  std::vector<double> tags_at_abort;
  std::vector<double> tags_at_end;  ///< LC2.ff, LC1.ff, LC1.sp, LC2.sp, LC1.mode, LC2.mode
};

/// Runs the chart of f.seq against the plant from t = 0 to `until`; with `start_at` > 0 the
/// plant runs at its grade with the loops in auto until the chart is started then.
ClosedLoop RunClosedLoop(const Fixture& f, host::PlantArgs args, charts::Mode mode = Mode::kAuto,
                         const std::string& script = "", double until = kTf + 300,
                         double start_at = 0) {
  ClosedLoop r;
  tags::TagTable table;
  host::PlantSetup setup;
  const TagCatalog catalog = PlantCatalog(&table, &setup, args);
  if (!setup.sim) return r;
  ChartBuilder::Options opt;
  opt.catalog = &catalog;
  std::vector<Problem> problems;
  auto chart = BuildSequenceChart(f.seq, opt, &problems);
  EXPECT_TRUE(chart) << Problems(problems);
  if (!chart) return r;
  engine::Instance instance(chart, &table, {});
  cli::HeadlessOptions ho;
  ho.period = 0.01;
  ho.until = until;
  ho.mode = mode;
  std::string commands = script;
  if (start_at > 0) {
    ho.start = false;
    commands = "{\"t\":" + std::to_string(start_at) + ",\"cmd\":\"start\"}\n" + commands;
  }
  if (!commands.empty()) {
    std::vector<std::string> errors;
    EXPECT_TRUE(cli::ParseScript(commands, "script", &ho.script, &errors)) << errors.front();
  }
  plants::Simulator* sim = setup.sim.get();
  const Index change = chart->FindStep("Change");
  const auto x1sp = table.Find("LC1.sp"), x2sp = table.Find("LC2.sp");
  cli::HeadlessSinks sinks;
  sinks.event = [&](const engine::Instance&, const engine::Event& e) {
    if (e.type == engine::EventType::kActivated && e.element == change) r.change_start = e.time;
    if (e.type == engine::EventType::kRequest) ++r.requests;
    if (e.type == engine::EventType::kAborted && e.element == change)
      for (const char* t : {"LC2.ff", "LC1.ff", "LC1.sp", "LC2.sp"})
        r.tags_at_abort.push_back(table.value(*table.Find(t)));
  };
  live::SimulatedProcess process(sim);
  sinks.process = &process;
  sinks.scanned = [&](double now) {
    if (r.change_start >= 0) {
      const double tau = now - r.change_start;
      const Eigen::VectorXd& x = sim->state();
      if (tau <= kTf) {
        for (int i = 0; i < 4; ++i)
          r.max_dev_pred = std::max(r.max_dev_pred, std::abs(x(i) - f.prediction.At(i, tau)));
        r.max_dev_sp = std::max({r.max_dev_sp, std::abs(x(0) - table.value(*x1sp)),
                                 std::abs(x(1) - table.value(*x2sp))});
      }
      if (tau >= kTf - 1e-9) {
        double rel = 0;
        for (int i = 0; i < 4; ++i) rel = std::max(rel, std::abs(x(i) - f.b.x(i)) / f.b.x(i));
        if (r.rel_at_tf == 0) {
          r.rel_at_tf = rel;
          for (int i = 0; i < 4; ++i) r.dev_at_tf(i) = x(i) - f.b.x(i);
        }
        r.rel_after = std::max(r.rel_after, rel);
        r.rel_end = rel;
        for (int i = 0; i < 2; ++i)
          r.rel12_after = std::max(r.rel12_after, std::abs(x(i) - f.b.x(i)) / f.b.x(i));
        if (rel > 0.01) r.settled = tau;
      }
    }
  };
  auto res = cli::RunHeadless(&instance, ho, sinks);
  r.exit_code = res.exit_code;
  for (Index i : instance.state().active_list) r.final_steps.push_back(chart->step_id(i));
  for (const char* t : {"LC2.ff", "LC1.ff", "LC1.sp", "LC2.sp", "LC1.mode", "LC2.mode"})
    r.tags_at_end.push_back(table.value(*table.Find(t)));
  return r;
}

void Report(const char* what, const ClosedLoop& r) {
  std::printf("%s: max |x - x_predicted| over the change %.4f cm, max |x - sp| %.4f cm; "
              "x(tf) - x_B = (%.4f, %.4f, %.4f, %.4f) cm, max rel %.3f %%; after tf max %.3f %%, "
              "at the end %.3f %%; within 1 %% from tau = %.1f s on\n",
              what, r.max_dev_pred, r.max_dev_sp, r.dev_at_tf(0), r.dev_at_tf(1), r.dev_at_tf(2),
              r.dev_at_tf(3), 100 * r.rel_at_tf, 100 * r.rel_after, 100 * r.rel_end,
              r.settled < 0 ? kTf : r.settled);
  testing::Test::RecordProperty(std::string(what) + "_max_dev_pred_cm", std::to_string(r.max_dev_pred));
}

TEST(SequenceClosedLoop, NominalPlantReachesGradeB) {
  Fixture f = AToB();
  ClosedLoop r = RunClosedLoop(f, Args("A"));
  EXPECT_EQ(r.exit_code, cli::kExitOk);
  EXPECT_EQ(r.final_steps, std::vector<std::string>{"Grade_B"});
  EXPECT_GE(r.change_start, 0);
  EXPECT_LT(r.change_start, 0.05);  // the start check passed at once
  Report("nominal", r);
  EXPECT_LT(r.rel_at_tf, 0.01);
  EXPECT_LT(r.rel_after, 0.01);
  EXPECT_LT(r.max_dev_pred, 0.05);  // the chart reproduces the prediction
}

TEST(SequenceClosedLoop, MismatchedNoisyPlantIsAbsorbedByTheLoops) {
  // Pump gains off by 5 % (both ways, and both up) and 0.05 cm of noise on every level
  // measurement. The plant has run at grade A for 600 s with its loops in auto (their integral
  // action holds the correction of the mismatch there) when the change starts.
  constexpr double kSettle = 600;
  for (const auto& mismatch : std::vector<std::vector<std::string>>{{"k1=1.05", "k2=0.95"},
                                                                     {"k1=0.95", "k2=1.05"},
                                                                     {"k1=1.05", "k2=1.05"}}) {
    Fixture f = AToB(0.25);  // the start check tolerates the noise (5 sigma)
    host::PlantArgs a = Args("A");
    a.mismatch = mismatch;
    a.noise = {"0.05"};
    a.seed = 7;
    const double until = kSettle + kTf + 300;
    ClosedLoop r = RunClosedLoop(f, a, Mode::kAuto, "", until, kSettle);
    const std::string what = mismatch[0] + " " + mismatch[1] + ", noise 0.05 cm";
    EXPECT_EQ(r.exit_code, cli::kExitOk) << what;
    EXPECT_EQ(r.final_steps, std::vector<std::string>{"Grade_B"}) << what;
    EXPECT_NEAR(r.change_start, kSettle, 0.05) << what;
    Report(what.c_str(), r);
    // The feedback absorbs the mismatch. Gains off in opposite directions: at tf every level
    // within 1 % of grade B, and staying there. Both 5 % up: the upper tanks, which no loop
    // controls, are 2 % off at tf and within 1 % some 20 s later.
    const bool opposite = mismatch[0].substr(3) != mismatch[1].substr(3);
    EXPECT_LT(r.rel_at_tf, opposite ? 0.01 : 0.025) << what;
    EXPECT_LT(r.settled, opposite ? kTf : kTf + 30) << what;
    EXPECT_LT(r.rel_end, 0.005) << what;

    // The same sequence as pure feedforward (the loops in manual, the chart writing the pump
    // outputs): the mismatch is not corrected.
    Fixture g = AToB(0.25);
    g.seq.references.clear();
    g.seq.controls[0].tag = "LC2.out";
    g.seq.controls[1].tag = "LC1.out";
    g.seq.start_check = {};
    g.seq.hand_over.values = {{"LC1.out", f.b.u(1), "V"}, {"LC2.out", f.b.u(0), "V"}};
    g.seq.abort = {};
    host::PlantArgs open = a;
    open.noise.clear();
    ClosedLoop o = RunClosedLoop(g, open, Mode::kAuto,
                                 "{\"t\":0,\"cmd\":\"set\",\"tag\":\"LC1.mode\",\"value\":0}\n"
                                 "{\"t\":0,\"cmd\":\"set\",\"tag\":\"LC2.mode\",\"value\":0}\n",
                                 kTf + 300);
    EXPECT_EQ(o.final_steps, std::vector<std::string>{"Grade_B"}) << what;
    Report((what + ", feedforward only (loops in manual)").c_str(), o);
    EXPECT_GT(o.rel_end, 0.05) << what;
    EXPECT_LT(r.rel_at_tf, o.rel_at_tf) << what;
  }
}

TEST(SequenceClosedLoop, StartIsRefusedWithTheReason) {
  Fixture f = AToB();
  ClosedLoop at_b = RunClosedLoop(f, Args("B"), Mode::kAuto, "", 5);
  EXPECT_EQ(at_b.final_steps, std::vector<std::string>{"Refused_x1"});
  EXPECT_LT(at_b.change_start, 0);
  ClosedLoop manual = RunClosedLoop(
      f, Args("A"), Mode::kAuto, "{\"t\":0,\"cmd\":\"set\",\"tag\":\"LC2.mode\",\"value\":0,\"takeover\":true}\n", 5);
  EXPECT_EQ(manual.final_steps, std::vector<std::string>{"Refused_LC2_mode"});
}

TEST(SequenceClosedLoop, SemiAutomaticAsksOnlyToStartAndToHandOver) {
  Fixture f = AToB();
  ClosedLoop r = RunClosedLoop(f, Args("A"), Mode::kSemi,
                               "{\"t\":1,\"cmd\":\"acknowledge\",\"request\":1}\n"
                               "{\"t\":60,\"cmd\":\"acknowledge\",\"request\":2}\n",
                               80);
  EXPECT_EQ(r.requests, 2);
  EXPECT_EQ(r.final_steps, std::vector<std::string>{"Grade_B"});
  EXPECT_NEAR(r.change_start, 1, 0.02);
}

TEST(SequenceClosedLoop, AbortHoldsThePresentValues) {
  Fixture f = AToB();
  ClosedLoop r = RunClosedLoop(f, Args("A"), Mode::kAuto, "{\"t\":20,\"cmd\":\"abort\"}\n", 30);
  ASSERT_EQ(r.tags_at_abort.size(), 4u);
  // At the abort u1 is on its second ramp: 0.9419 + (1.7857 - 0.9419) * (20 - 12.5) / 12.5.
  EXPECT_NEAR(r.tags_at_abort[0], 0.9419 + (1.7857 - 0.9419) * 0.6, 0.01);
  EXPECT_TRUE(r.final_steps.empty());
  ASSERT_EQ(r.tags_at_end.size(), 6u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(r.tags_at_end[i], r.tags_at_abort[i]) << i;
  EXPECT_EQ(r.tags_at_end[4], 1);
  EXPECT_EQ(r.tags_at_end[5], 1);
}

}  // namespace
}  // namespace gradeflow::charts

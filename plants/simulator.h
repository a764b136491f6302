#pragma once
/// @file
/// The plant + DCS simulation behind the tag table. A Simulator owns the simulation state of
/// one plant (a const Plant: the description) and its DCS loops, and exchanges everything
/// through a tags::TagTable — the only surface the engine, the web server and the REST API
/// read and write (docs/plants.md "Tags").
///
/// One base scan at time t, after the chart's scan (which read the tags and wrote
/// setpoints and feedforwards):
///  1. Control(): the DCS loops, when due, read their tags and compute their outputs; the plant
///     inputs are the loop outputs (or, for an input no loop drives, its tag), plus input
///     disturbances, saturated at the input's range; their tags are written.
///  2. Advance(t_next): the plant is integrated over [t, t_next] with those inputs held
///     (CVODE, plants/integrator.h), state disturbances are applied at their exact times, and
///     the measured tags (states, outputs, limit alarms; with optional seeded noise) are
///     written stamped t_next.
///
/// Tags (names from the plant and the DCS configuration): every state (x1..x4 [cm]), input
/// (u1, u2 [V]) and output (y1, y2 [V]); a bool alarm per kHoldAndAlarm limit (x1_overflow ..
/// x4_overflow: raised while the tank is full and spilling); and per loop L.sp, L.pv, L.ff,
/// L.out, L.mode, L.alarm (plants/dcs.h).

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "plants/dcs.h"
#include "plants/integrator.h"
#include "plants/plant.h"
#include "tags/tag_table.h"

namespace gradeflow::plants {

/// An injected disturbance, for robustness tests.
///
/// On an input: the applied input is (loop output or tag) + d(t), then saturated, with
/// d = amount from `time` on (step) or d = amount · min(t − time, duration) (ramp, sampled at
/// each base scan). On a state: a step makes the state jump by `amount` at `time` (exactly,
/// clamped to its limits); a ramp adds `amount` to its derivative (an extra inflow or a leak,
/// in state units per second) from `time` for `duration` seconds.
struct Disturbance {
  enum class Kind : std::uint8_t { kStep, kRamp };
  std::string target;  ///< an input or state name: u1, x3
  Kind kind{Kind::kStep};
  double time{0};      ///< when it starts [s]
  double amount{0};    ///< step: its size; ramp: its rate per second
  double duration{std::numeric_limits<double>::infinity()};  ///< ramp: how long it lasts [s]
};

/// Parses TARGET:step:TIME:AMOUNT or TARGET:ramp:TIME:RATE[:DURATION], e.g. "u1:step:100:+0.2"
/// or "x3:ramp:50:-0.01:60". @throws std::invalid_argument naming the text and what is wrong.
Disturbance ParseDisturbance(std::string_view text);
std::string ToString(const Disturbance& d);

/// Measurement noise on one measured tag (a state or an output): zero-mean Gaussian.
struct Noise {
  std::string tag;
  double sigma{0};  ///< standard deviation, in the tag's unit
};

/// One tag of the table, as saved with the simulator.
struct SavedTag {
  std::string name;
  double value{0};
  double timestamp{0};
  tags::Quality quality{tags::Quality::kGood};
  std::string writer;    ///< the last writer
  std::string claimant;  ///< who owns it ("" nobody)
  bool operator==(const SavedTag&) const = default;
};

/// The whole simulation between two base scans, as a plain value (for the recovery journal):
/// the plant's integrator, the DCS, the applied inputs, the disturbances already applied, the
/// noise generator, and every tag of the table. Restoring it into a simulator built the same
/// way (plant, DCS configuration, options) and continuing reproduces the saved run.
struct SimulatorState {
  bool started{false};
  double time{0};
  double hold{0};                       ///< the inputs are held until then (0: next scan)
  std::vector<double> inputs;           ///< applied inputs over the present scan
  std::vector<double> offset;           ///< derivative offset per state (ramp disturbances)
  std::vector<std::uint8_t> disturbances_applied;  ///< per disturbance: a state step was applied
  std::vector<std::uint64_t> noise_state;          ///< the generator's four words
  double noise_spare{0};
  bool noise_has_spare{false};
  IntegratorState integrator;
  DcsState dcs;
  std::vector<SavedTag> tags;           ///< every tag of the table, in table order
  bool operator==(const SimulatorState&) const = default;
};

struct SimulatorOptions {
  /// Integration options (tolerances, policy); the DCS configuration's by default (the CLI
  /// copies DcsConfig::integrator here).
  IntegratorOptions integrator;
  std::vector<Disturbance> disturbances;
  std::vector<Noise> noise;
  /// Seed of the noise generator: the same seed gives the same noise on every platform.
  std::uint64_t seed{1};
  /// Owner name of the plant tags (the DCS tags are owned by Dcs::kOwner).
  std::string owner{"plant"};
  /// Makes the DCS configuration's controller blocks (the MPC: mpc::MakeDcsBlock); without
  /// it a configuration with blocks is refused.
  DcsBlockFactory blocks;
};

/// How a base scan of the simulator went.
struct SimulatorStatus {
  bool ok{true};
  const char* message{"ok"};  ///< on failure: the integrator's message (static text)
};

class Simulator {
 public:
  /// Declares the plant's and the DCS's tags in *table (in that order) and sets up the
  /// integrator and the loops. The plant (possibly with scaled parameters: the "true" plant of
  /// a mismatch test) must outlive the simulator; the table too.
  /// @throws std::invalid_argument for a DCS configuration that does not fit the plant, an
  ///   unknown disturbance or noise target, a tag that exists already, or bad options.
  Simulator(const Plant& plant, const DcsConfig& dcs, SimulatorOptions options,
            tags::TagTable* table);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Starts at time t in state x with inputs u: writes every plant tag, and puts every loop at
  /// rest there (sp = its measurement, ff = out = its input, I = 0; plants/dcs.h). When (x, u)
  /// is a stationary point of the plant, the plant and the DCS hold it.
  /// @throws std::invalid_argument for wrong sizes or non-finite values.
  void Start(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u);
  /// Start(t, grade.x, grade.u).
  void Start(double t, const Grade& grade);

  /// Part 1 of a base scan at time(): the loops (when due) and the plant inputs.
  void Control();
  /// Part 2: integrates to t_next > time() and writes the measurements at t_next. On failure
  /// the measured tags get quality kBad and the simulator must be started again.
  SimulatorStatus Advance(double t_next);
  /// Control(), then Advance(t_next).
  SimulatorStatus Step(double t_next) {
    Control();
    return Advance(t_next);
  }

  /// The state between scans (after Advance, or after Control: save after Advance, before the
  /// next scan's Control, to continue with the same scan sequence).
  SimulatorState Save() const;
  /// Continues from a saved state. @throws std::invalid_argument naming what does not fit (the
  /// tags, the number of states, inputs, loops or disturbances); nothing is changed then.
  void Restore(const SimulatorState& state);

  double time() const { return t_; }
  /// The true state (no noise), inside the physical limits.
  const Eigen::VectorXd& state() const { return integrator_.state(); }
  /// The inputs applied over the present scan (after disturbances and saturation).
  const Eigen::VectorXd& inputs() const { return u_; }
  const Plant& plant() const { return plant_; }
  const Dcs& dcs() const { return dcs_; }
  const Integrator& integrator() const { return integrator_; }
  const SimulatorOptions& options() const { return options_; }
  tags::TagTable& table() const { return *table_; }

  /// Tag indices of the plant's states, inputs and outputs.
  std::size_t state_tag(int i) const { return tags_.state[static_cast<std::size_t>(i)]; }
  std::size_t input_tag(int j) const { return tags_.input[static_cast<std::size_t>(j)]; }
  std::size_t output_tag(int k) const { return tags_.output[static_cast<std::size_t>(k)]; }

  /// Declares the plant's tags (as the constructor does) without a simulator, e.g. to list them.
  /// @throws std::invalid_argument for a tag that exists already.
  static void DeclarePlantTags(const Plant& plant, tags::TagTable* table);

 private:
  struct Normal;  // the seeded noise generator
  struct AlarmTag {
    std::size_t tag;
    int state;
    int side;  // -1 lower, +1 upper
  };
  struct PlantTags {
    std::vector<std::size_t> state, input, output;
    std::vector<AlarmTag> alarms;
  };
  static PlantTags Declare(const Plant& plant, tags::TagTable* table);
  void WriteMeasurements(double t, bool noise);
  double NextStateEvent(double after) const;  // next state-disturbance time after `after`

  const Plant& plant_;
  SimulatorOptions options_;
  tags::TagTable* table_;
  PlantTags tags_;
  Dcs dcs_;
  Integrator integrator_;

  struct Target {
    bool input{false};
    int index{0};
  };
  std::vector<Target> dist_target_;   // per disturbance
  std::vector<std::uint8_t> applied_; // per disturbance: a state step has been applied
  std::vector<double> sigma_x_, sigma_y_;  // noise per state and output (0: none)
  std::unique_ptr<Normal> normal_;

  double t_{0};
  double hold_{0};  // Control(): the inputs stay as they are until then (0: the next scan)
  bool started_{false};
  Eigen::VectorXd u_, x_, y_, offset_;
};

}  // namespace gradeflow::plants

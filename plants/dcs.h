#pragma once
/// @file
/// The DCS simulation: local PI(D) loops, configured per plant in a small JSON file
/// (plants/config/<name>.json, docs/plants.md "DCS configuration"), that run on the tag table.
///
/// Each loop reads its setpoint `L.sp`, feedforward `L.ff` and mode `L.mode` (written by a
/// chart or an operator) and its measured value from a plant tag (a state or output, e.g.
/// `x1`), and writes `L.pv`, `L.out` and `L.alarm`. Its output is the feedforward plus the PID
/// correction (thesis section 3.3: the chart supplies u as feedforward and y as reference), so
/// at a stationary point with sp = pv and ff = u the correction is zero. Loops never call the
/// plant or each other; the simulator (plants/simulator.h) applies `L.out` to the plant input
/// the loop drives.
///
/// The controller is the position-form PID of Åström & Hägglund, "Advanced PID Control" (2006),
/// section 3.6, executed every `period` seconds with the actual time h since the last execution:
///
///     P = kp (b sp − pv)
///     D = td/(td + n h) · D − kp td n/(td + n h) · (pv − pv_prev)      (filtered, on pv)
///     v = ff + P + I + D,   out = clamp(v, out_min, out_max)
///     I ← I + kp h/ti (sp − pv) + h/tt (out − v)                       (back-calculation)
///
/// Manual mode: `out` is the operator's `L.out`, clamped to the limits, and I tracks it
/// exactly, I = out − (ff + P + D), so the switch back to auto is bumpless (the first automatic
/// output equals the last manual one unless sp, pv or ff moved). Auto → manual is bumpless too:
/// `L.out` holds the last automatic output until someone writes it.

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "plants/integrator.h"
#include "plants/plant.h"
#include "tags/tag_table.h"

namespace gradeflow::plants {

/// A loop's mode, as the tag `L.mode` holds it: 0 manual, 1 auto.
enum class LoopMode : std::uint8_t { kManual = 0, kAuto = 1 };
const char* LoopModeName(LoopMode m);
std::optional<LoopMode> ParseLoopMode(std::string_view s);

/// One PID loop. Gains are in the units of the tags: kp in (output unit)/(pv unit).
struct LoopConfig {
  std::string name;         ///< tag prefix, e.g. "LC1" (tags LC1.sp, LC1.pv, ...)
  std::string description;
  std::string pv;           ///< the measured plant quantity: a state or output name, e.g. "x1"
  std::string output;       ///< the plant input the loop drives, e.g. "u2"
  double kp{1};             ///< proportional gain; negative for a direct-acting loop
  double ti{0};             ///< integral time [s]; 0: no integral action
  double td{0};             ///< derivative time [s]; 0: no derivative action
  double n{10};             ///< derivative filter: the filter time constant is td / n
  double tt{0};             ///< anti-windup tracking time [s]; 0: ti (PI) or √(ti·td) (PID)
  double b{1};              ///< setpoint weight in the proportional term
  /// Output limits; NaN: the driven input's range (Quantity::min / max).
  double out_min{std::numeric_limits<double>::quiet_NaN()};
  double out_max{std::numeric_limits<double>::quiet_NaN()};
  LoopMode mode{LoopMode::kAuto};  ///< the mode at start
  /// `L.alarm` is raised while |sp − pv| exceeds this [pv unit]; infinity: never.
  double deviation_alarm{std::numeric_limits<double>::infinity()};
};

/// A controller block of the DCS beside the PI loops, e.g. a model predictive controller
/// (`"mpc"`, mpc/dcs_block.h). The DCS configuration keeps its JSON as text; the program part
/// that can run it turns it into a DcsBlock (SimulatorOptions::blocks).
struct DcsBlockConfig {
  std::string type;  ///< the key it was given under: "mpc"
  std::string name;  ///< its tag prefix, e.g. "MPC"
  std::string json;  ///< the block's whole object, as JSON text
  std::string where; ///< the file and position, for messages: "quadtank-mpc.json: mpc[0]"
};

/// The DCS configuration of a plant (one JSON file).
struct DcsConfig {
  std::string name;          ///< the configuration's name (the file name without .json)
  std::string description;
  std::string plant;         ///< the plant it is for
  std::string plant_config;  ///< the plant configuration it was tuned for (empty: any)
  std::string tuned_at;      ///< the grade the loops were tuned at (documentation)
  /// Loop execution period [s]; 0: every base scan. The loops execute at the first base scan
  /// at or after each multiple of the period (counted from the start).
  double period{0};
  std::vector<LoopConfig> loops;
  /// Controller blocks beside the loops (`"mpc": [...]`), each executed at its own sample.
  std::vector<DcsBlockConfig> blocks;
  /// Integration tolerances for this plant (atol is in the units of its states).
  IntegratorOptions integrator;
};

/// Parses a DCS configuration (docs/plants.md "DCS configuration").
/// @returns false with every problem, prefixed by `file`, in *errors.
bool ParseDcsConfig(std::string_view json, const std::string& file, DcsConfig* out,
                    std::vector<std::string>* errors);
/// Reads a DCS configuration file; its name defaults to the file's base name.
bool LoadDcsConfig(const std::string& path, DcsConfig* out, std::vector<std::string>* errors);

/// The configurations compiled into the program from plants/config/*.json, by name.
/// @returns the JSON text, or nullopt.
std::optional<std::string_view> BuiltinDcsConfig(std::string_view name);
std::vector<std::string> BuiltinDcsConfigNames();

/// Loads a configuration by name (a built-in one) or path (a file that exists, or anything
/// ending in .json). @returns false with messages in *errors.
bool FindDcsConfig(const std::string& name_or_path, DcsConfig* out, std::vector<std::string>* errors);

/// Checks a configuration against a plant: every pv names a state or output, every output an
/// input, no two loops drive one input, loop names are unique tag prefixes, gains and limits are
/// finite and consistent. @returns false with every problem in *errors.
bool CheckDcsConfig(const DcsConfig& config, const Plant& plant, std::vector<std::string>* errors);

/// The dynamic state of one PID loop (a value: it can be saved and restored).
struct PidState {
  double integral{0};    ///< I (output unit)
  double derivative{0};  ///< D (output unit)
  double pv_prev{0};
  bool started{false};   ///< pv_prev is valid
  bool operator==(const PidState&) const = default;
};

/// What one PID execution reads.
struct PidInputs {
  double sp{0};
  double pv{0};
  double ff{0};
  double manual_out{0};  ///< the operator's output, used in manual mode
  LoopMode mode{LoopMode::kAuto};
  double h{0};           ///< time since the last execution [s] (0 at the first)
};

/// What one PID execution produced.
struct PidOutputs {
  double out{0};          ///< the output, within the limits
  double unlimited{0};    ///< v = ff + P + I + D before the limits (auto), or the manual output
  bool saturated{false};  ///< the output is at a limit
};

/// One execution of the controller of the file comment. `lo`, `hi` are the output limits.
/// Pure: no tags, no allocation.
PidOutputs PidStep(const LoopConfig& c, double lo, double hi, const PidInputs& in, PidState* s);

/// The dynamic state of the DCS between two base scans, as a plain value (for the recovery
/// journal). The loops' modes, setpoints, feedforwards and manual outputs are tags: the tag
/// table holds them (SimulatorState::tags).
struct DcsState {
  bool started{false};
  double last{0};            ///< time of the last execution
  double start{0};           ///< time of Start(): due times count from it
  std::int64_t count{0};     ///< executions counted for the due times
  double next_due{0};
  std::vector<PidState> loops;   ///< per loop: integral, derivative filter, previous pv
  std::vector<double> out;       ///< per loop: the output at the last execution
  std::vector<std::string> blocks;  ///< per block: its state as JSON text (DcsBlock::Save)
  bool operator==(const DcsState&) const = default;
};

/// A controller block of the DCS (DcsBlockConfig), bound to a plant and a tag table. It reads
/// its tags and the plant's measured tags when due and computes the inputs it drives; the
/// simulator applies them like a loop's output. It declares its tags when it is made.
class DcsBlock {
 public:
  virtual ~DcsBlock() = default;
  virtual const std::string& name() const = 0;
  /// The plant inputs it drives (indices), in the order of output().
  virtual const std::vector<int>& driven_inputs() const = 0;
  /// At rest at time t with the plant inputs `inputs`: its set points at the present
  /// measurements, its outputs at the inputs, its mode the configured one.
  virtual void Start(double t, const Eigen::VectorXd& inputs) = 0;
  virtual bool Due(double t) const = 0;
  /// One execution at time t (only when Due): reads its tags, writes them stamped t.
  virtual void Execute(double t) = 0;
  /// The time it is next due.
  virtual double next_due() const = 0;
  /// The value of its k-th driven input, as of the last execution.
  virtual double output(std::size_t k) const = 0;
  /// Its state between scans as JSON text; Restore continues from it (after the tags were
  /// restored). @throws std::invalid_argument when the state does not fit (nothing changed).
  virtual std::string Save() const = 0;
  virtual void Restore(const std::string& state) = 0;
  /// Its alarm tag (a bool: raised while it needs attention) and, while raised, why.
  virtual std::size_t alarm_tag() const = 0;
  virtual std::string alarm_message() const = 0;
  /// Whether Restore would take `state`; if not, why. Changes nothing.
  virtual bool Fits(const std::string& state, std::string* why) const = 0;
};

/// Makes the block of a configuration, declaring its tags in *table. @throws
/// std::invalid_argument naming the problems (its configuration, a tag that exists already).
using DcsBlockFactory = std::function<std::unique_ptr<DcsBlock>(const DcsBlockConfig&, const Plant&,
                                                                 tags::TagTable*)>;

/// The loops of a DCS configuration, bound to a plant and a tag table.
class Dcs {
 public:
  /// Tag indices of one loop.
  struct LoopTags {
    std::size_t sp{0}, pv{0}, ff{0}, out{0}, mode{0}, alarm{0};
    std::size_t measured{0};  ///< the plant tag the pv is read from
    std::string out_lock;     ///< why L.out cannot be written while the loop is in auto
  };

  /// Checks the configuration (CheckDcsConfig) and declares each loop's tags in *table:
  /// L.sp, L.pv [pv unit], L.ff, L.out [output unit], L.mode (int 0/1), L.alarm (bool). The
  /// plant tags the loops measure (a state or output name) must be declared in *table already.
  /// @throws std::invalid_argument listing the problems, or for a tag that exists already.
  /// The configuration's blocks are made by `blocks` after the loops' tags are declared; a
  /// configuration with blocks and no factory is refused (std::invalid_argument).
  Dcs(const DcsConfig& config, const Plant& plant, tags::TagTable* table,
      const DcsBlockFactory& blocks = {});

  /// Puts every loop at rest at time t: for each loop sp = pv = the present value of its
  /// measured tag, ff = out = `inputs(j)` of its driven input j, mode = the configured mode, and
  /// I = D = 0. Writes the loop tags stamped t.
  void Start(double t, const Eigen::VectorXd& inputs);

  /// True when the loops are due at time t (always, with period 0).
  bool Due(double t) const;
  /// Executes every loop at time t: reads L.sp, L.ff, L.mode, L.out (manual) and the measured
  /// tag; writes L.pv, L.out and L.alarm stamped t. Does not allocate.
  void Execute(double t);
  /// The time the loops are next due (with period 0: the time of the last execution, since they
  /// are due at every scan).
  double next_due() const { return next_due_; }
  /// True when the loops or a block are due at time t.
  bool AnyDue(double t) const;
  /// Executes what is due at time t: the loops (when they are), then each block that is.
  void ExecuteDue(double t);
  /// Until when the inputs the DCS drives stay as they are: the earliest next due time of the
  /// loops (when there are any) and the blocks; 0 when something is due at every scan.
  double hold_until() const;

  /// The state between scans (see DcsState).
  DcsState Save() const;
  /// Continues from a saved state; the output locks follow the `L.mode` tags, which must have
  /// been restored first. @throws std::invalid_argument when the loop count or a value does
  /// not fit (nothing is changed then).
  void Restore(const DcsState& state);

  const DcsConfig& config() const { return config_; }
  std::size_t num_loops() const { return config_.loops.size(); }
  const LoopTags& tags(std::size_t loop) const { return tags_[loop]; }
  const PidState& state(std::size_t loop) const { return state_[loop]; }
  /// The output of a loop at its last execution; for a driver() index ≥ num_loops(), the
  /// value a block computed for the input.
  double output(std::size_t driver) const;
  /// The loop driving plant input j (< num_loops()), a block's output (≥ num_loops()), or -1.
  int driver(int input) const { return driver_[static_cast<std::size_t>(input)]; }
  /// The name of the loop or block that drives input j, or "".
  std::string driver_name(int input) const;
  std::size_t num_blocks() const { return blocks_.size(); }
  const DcsBlock& block(std::size_t k) const { return *blocks_[k]; }
  /// The plant input a loop drives.
  int driven_input(std::size_t loop) const { return input_[loop]; }
  double out_min(std::size_t loop) const { return lo_[loop]; }
  double out_max(std::size_t loop) const { return hi_[loop]; }

  static constexpr const char* kOwner = "dcs";  ///< the owner of the tags the DCS writes

 private:
  /// L.out is locked (only the DCS writes it) while the loop is in auto.
  void UpdateOutputLock(std::size_t k, LoopMode mode);

  DcsConfig config_;
  tags::TagTable* table_;
  std::vector<LoopTags> tags_;
  std::vector<PidState> state_;
  std::vector<double> out_, lo_, hi_;
  std::vector<int> input_, driver_;
  std::vector<std::unique_ptr<DcsBlock>> blocks_;
  /// Per driver index ≥ num_loops(): the block and its output.
  std::vector<std::pair<std::size_t, std::size_t>> block_outputs_;
  double last_{0};
  double start_{0};
  std::int64_t count_{0};
  double next_due_{0};
  bool started_{false};
};

}  // namespace gradeflow::plants

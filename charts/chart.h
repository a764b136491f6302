#pragma once
/// @file
/// The chart model: an immutable Grafcet/SFC definition. A Chart is made by ChartBuilder (from
/// XML by the reader, from a sequence by the chart generator, or by tests) which checks it whole;
/// once built it never changes and is shared, as `const Chart&`, by every instance that runs it.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/value_type.h"
#include "charts/expression.h"

namespace gradeflow::charts {

/// Index of a step or transition within its chart (document order, all macro levels).
using Index = std::int32_t;
inline constexpr Index kNone = -1;

/// Action qualifiers: JGrafchart's (S, X, P, N, A) in charts with ActionSemantics::kGrafchart,
/// IEC 61131-3's (N, R, S, L, D, P, P1, P0, SD, DS, SL) in charts with ActionSemantics::kIec.
enum class Qualifier : std::uint8_t {
  kS,  ///< once on activation (stored / enter action)
  kX,  ///< once on deactivation (exit action)
  kP,  ///< every scan while active (periodic)
  kN,  ///< a boolean tag or variable is true while the step is active
  kA,  ///< once when the step is aborted
  // IEC 61131-3 qualifiers, valid only in charts with ChartOptions::actions == kIec (where N, S
  // and P take their IEC meaning too: N non-stored, S set (stored), P pulse). docs/semantics.md.
  kP1,  ///< pulse on activation
  kP0,  ///< pulse on deactivation
  kR,   ///< reset (overriding)
  kL,   ///< time limited (duration)
  kD,   ///< time delayed (duration)
  kSD,  ///< stored and time delayed (duration)
  kDS,  ///< delayed and stored (duration)
  kSL,  ///< stored and time limited (duration)
};
const char* QualifierName(Qualifier q);
std::optional<Qualifier> ParseQualifier(std::string_view s);
/// IEC L, D, SD, DS, SL: the qualifiers that take a duration.
bool IsTimeQualifier(Qualifier q);
/// P1, P0, R, L, D, SD, DS, SL: valid only in IEC charts.
bool IsIecOnlyQualifier(Qualifier q);

enum class StepKind : std::uint8_t { kStep, kStepChange, kRamp, kFunctionTable, kMacro };
const char* StepKindName(StepKind k);

enum class Mode : std::uint8_t { kAuto, kSemi, kManual };
const char* ModeName(Mode m);
std::optional<Mode> ParseMode(std::string_view s);

enum class AlternativePolicy : std::uint8_t { kFireAll, kLeftToRight, kPriority };
const char* AlternativePolicyName(AlternativePolicy p);
enum class EvolutionPolicy : std::uint8_t { kOneHop, kUntilStable };
const char* EvolutionPolicyName(EvolutionPolicy p);

enum class TimeoutAction : std::uint8_t { kAlarm, kBlock };

/// How action qualifiers are read: gradeflow's (JGrafchart's S, X, P, N, A) or IEC 61131-3's.
enum class ActionSemantics : std::uint8_t { kGrafchart, kIec };
const char* ActionSemanticsName(ActionSemantics a);

/// Where an element came from, for messages.
struct SourceLocation {
  int line{0};
};

/// Layout coordinates for drawing; absent when not given.
struct Layout {
  std::optional<double> x;
  std::optional<double> y;
  bool operator==(const Layout&) const = default;
};

/// An action as written: qualifier and source text. Compiled form in CompiledAction.
struct ActionDef {
  Qualifier qualifier{Qualifier::kS};
  std::string text;
  /// IEC charts: the name of the chart action (NamedActionDef) this block associates with the
  /// step; then `text` is empty. Empty for an inline action.
  std::string action;
  /// IEC L, D, SD, DS, SL: the time (expression, seconds). Empty otherwise.
  std::string duration;
  SourceLocation where;
  bool operator==(const ActionDef& o) const {
    return qualifier == o.qualifier && text == o.text && action == o.action &&
           duration == o.duration;
  }
};

/// IEC charts: a named action, associated with steps by action blocks (ActionDef::action).
/// Its activity combines every association as IEC 61131-3 says (docs/semantics.md).
struct NamedActionDef {
  std::string name;
  /// Statements run while the action is active (and once more in its final scan). Empty: `name`
  /// is a boolean variable or tag that is 1 while the action is active and 0 otherwise.
  std::string body;
  SourceLocation where;
  bool operator==(const NamedActionDef& o) const { return name == o.name && body == o.body; }
};

/// A point of a function table: time since activation (s) and value.
struct TablePoint {
  double t{0};
  double value{0};
  bool operator==(const TablePoint&) const = default;
};

/// A step of any kind, as written.
struct StepDef {
  std::string id;
  StepKind kind{StepKind::kStep};
  bool initial{false};
  bool enter{false};  ///< enter step of the enclosing macro step
  bool exit{false};   ///< exit step of the enclosing macro step
  /// A final step: the sequence ends here (top level only; no outgoing transitions). A chart
  /// with final steps completes when every active top-level step is final.
  bool final{false};
  std::string label;
  Layout layout;
  std::vector<ActionDef> actions;
  /// Supervision: raise an alarm after this many seconds active.
  std::optional<double> max_time;
  TimeoutAction on_timeout{TimeoutAction::kAlarm};
  /// stepchange, ramp, functiontable: the tag they drive.
  std::string tag;
  /// stepchange: value; ramp: target (expressions).
  std::string value;
  /// ramp: duration in seconds (expression).
  std::string duration;
  /// functiontable.
  std::vector<TablePoint> table;
  /// macro: mode override, and the id of the macro step that contains this step (empty at top).
  std::optional<Mode> mode;
  std::string parent;
  SourceLocation where;
  bool operator==(const StepDef& o) const {
    return id == o.id && kind == o.kind && initial == o.initial && enter == o.enter &&
           exit == o.exit && final == o.final && label == o.label && layout == o.layout && actions == o.actions &&
           max_time == o.max_time && on_timeout == o.on_timeout && tag == o.tag &&
           value == o.value && duration == o.duration && table == o.table && mode == o.mode &&
           parent == o.parent;
  }
};

struct TransitionDef {
  std::string id;
  std::vector<std::string> from;
  std::vector<std::string> to;
  std::string condition{"true"};
  std::optional<std::int64_t> priority;
  bool exception{false};
  bool confirm{true};
  std::string label;
  Layout layout;
  std::string parent;  ///< enclosing macro step id (empty at top level)
  SourceLocation where;
  bool operator==(const TransitionDef& o) const {
    return id == o.id && from == o.from && to == o.to && condition == o.condition &&
           priority == o.priority && exception == o.exception && confirm == o.confirm &&
           label == o.label && layout == o.layout && parent == o.parent;
  }
};

using gradeflow::ValueType;  // base/value_type.h
using gradeflow::ValueTypeName;

struct VariableDef {
  std::string name;
  ValueType type{ValueType::kReal};
  double initial{0};
  SourceLocation where;
  bool operator==(const VariableDef& o) const {
    return name == o.name && type == o.type && initial == o.initial;
  }
};

/// Chart-level settings.
struct ChartOptions {
  AlternativePolicy alternatives{AlternativePolicy::kFireAll};
  EvolutionPolicy evolution{EvolutionPolicy::kOneHop};
  int max_iterations{100};
  int scan_multiple{1};
  ActionSemantics actions{ActionSemantics::kGrafchart};
  bool operator==(const ChartOptions&) const = default;
};

/// The whole chart as written: what the reader fills, the writer prints and the builder checks.
/// Elements are in document order (depth first: a macro step, then its inside).
struct ChartDef {
  std::string version{"1.0"};
  std::string name;
  ChartOptions options;
  std::string metadata;  ///< inner XML of <metadata>, canonical text; empty when absent
  /// Namespace declarations on <chart> other than the chart's own (prefix, URI), for metadata.
  std::vector<std::pair<std::string, std::string>> namespaces;
  std::vector<VariableDef> variables;
  std::vector<NamedActionDef> named_actions;  ///< IEC charts only
  std::vector<StepDef> steps;
  std::vector<TransitionDef> transitions;
  bool operator==(const ChartDef& o) const {
    return version == o.version && name == o.name && options == o.options &&
           metadata == o.metadata && namespaces == o.namespaces && variables == o.variables &&
           named_actions == o.named_actions && steps == o.steps &&
           transitions == o.transitions;
  }
};

/// A problem found while building a chart.
struct Problem {
  enum class Severity : std::uint8_t { kError, kWarning };
  Severity severity{Severity::kError};
  std::string file;
  int line{0};
  std::string element;  ///< id of the element concerned (may be empty)
  std::string message;
  /// "file:line: error: [id] message"
  std::string ToString() const;
};

/// A tag the chart refers to. When built against a tag table, only the table's tags exist;
/// otherwise every name that is not a variable or a step becomes a tag.
struct TagRef {
  std::string name;
  bool written{false};  ///< some action, element or N action writes it
};

using gradeflow::TagCatalog;  // known tags, for validation against a tag table

// ---- Compiled chart --------------------------------------------------------------------------

/// IEC charts: one action control (IEC 61131-3 ACTION_CONTROL), for a named action or for an
/// inline body (an anonymous action associated only with its step). docs/semantics.md.
struct IecAction {
  std::int32_t named{-1};   ///< index in ChartDef::named_actions; -1 for an inline body
  Index step{kNone};        ///< inline body: its step
  std::int32_t block{-1};   ///< inline body: index of its ActionDef in the step
  bool boolean{false};      ///< a boolean action: `target` follows Q
  expr::Slot target{0};     ///< boolean action: the variable or tag
  std::vector<expr::Assignment> body;  ///< body action: runs while A (IEC) is true
  std::vector<std::int32_t> associations;  ///< indices in Chart::associations(), document order
};

/// IEC charts: one action block, associating an action with a step under a qualifier.
struct IecAssociation {
  Index step{kNone};
  Qualifier qualifier{Qualifier::kN};
  std::int32_t action{0};   ///< index in Chart::iec_actions()
  expr::Program duration;   ///< L, D, SD, DS, SL: seconds, evaluated when the step is activated
};

/// A compiled action: for N, the target slot; otherwise statements.
struct CompiledAction {
  Qualifier qualifier{Qualifier::kS};
  expr::Slot n_target{0};
  std::vector<expr::Assignment> statements;
};

/// Slot layout of an instance (see engine): [tags][variables][step x][step t][step n]
/// [action q] (the last only in IEC charts: the Q flag of each IecAction, `Name.q`).
struct SlotLayout {
  std::uint32_t tags_begin{0};
  std::uint32_t variables_begin{0};
  std::uint32_t x_begin{0};
  std::uint32_t t_begin{0};
  std::uint32_t n_begin{0};
  std::uint32_t q_begin{0};
  std::uint32_t size{0};
};

struct Step {
  StepKind kind{StepKind::kStep};
  Index parent{kNone};     ///< enclosing macro step
  Index enter{kNone};      ///< macro: its enter step
  Index exit{kNone};       ///< macro: its exit step
  Index inside_end{kNone}; ///< macro: steps [self+1, inside_end) are inside it (document order)
  int depth{0};            ///< number of enclosing macro steps
  bool initial{false};
  bool final{false};
  std::vector<CompiledAction> on_enter, on_exit, periodic, on_abort;
  std::vector<expr::Slot> n_targets;
  std::vector<std::int32_t> associations;  ///< IEC charts: this step's IecAssociations
  std::vector<Index> out;        ///< ordinary outgoing transitions, document order
  std::vector<Index> exceptions; ///< macro: exception transitions
  std::vector<Index> in;         ///< incoming transitions
  std::optional<double> max_time;
  TimeoutAction on_timeout{TimeoutAction::kAlarm};
  // Grade-change elements.
  expr::Slot tag{0};
  expr::Program value;     ///< stepchange value, ramp target
  expr::Program duration;  ///< ramp duration
  std::vector<TablePoint> table;
  std::optional<Mode> mode;
};

struct Transition {
  std::vector<Index> from;
  std::vector<Index> to;
  expr::Program condition;
  bool condition_constant_true{false};
  std::int64_t priority{0};
  bool has_priority{false};
  bool exception{false};
  bool confirm{true};
  Index parent{kNone};
};

/// An immutable, checked, compiled chart. Made only by ChartBuilder.
class Chart {
 public:
  const ChartDef& def() const { return def_; }
  const std::string& name() const { return def_.name; }
  const ChartOptions& options() const { return def_.options; }

  std::size_t num_steps() const { return steps_.size(); }
  std::size_t num_transitions() const { return transitions_.size(); }
  const Step& step(Index i) const { return steps_[static_cast<std::size_t>(i)]; }
  const Transition& transition(Index i) const {
    return transitions_[static_cast<std::size_t>(i)];
  }
  const std::string& step_id(Index i) const { return def_.steps[static_cast<std::size_t>(i)].id; }
  const std::string& transition_id(Index i) const {
    return def_.transitions[static_cast<std::size_t>(i)].id;
  }
  Index FindStep(std::string_view id) const;
  Index FindTransition(std::string_view id) const;

  const std::vector<TagRef>& tags() const { return tags_; }
  const SlotLayout& layout() const { return layout_; }
  const std::vector<Index>& initial_steps() const { return initial_; }
  /// True when some step is marked final: the run completes only on final steps
  /// (docs/semantics.md, phase 10); otherwise by the structural fallback rule.
  bool has_final_steps() const { return has_final_; }
  /// IEC charts: the action controls, named actions first (in ChartDef::named_actions order),
  /// then inline bodies in document order; and every action block. Empty in other charts.
  const std::vector<IecAction>& iec_actions() const { return iec_actions_; }
  const std::vector<IecAssociation>& associations() const { return associations_; }
  /// Index in iec_actions() of a named action, or -1.
  std::int32_t FindAction(std::string_view name) const;
  /// A name for an action control, for messages: "Fill", or "S1 action 2" for an inline body.
  std::string ActionName(std::int32_t action) const;
  /// Name of a slot ("u1", "count", "S1.x"), for messages.
  std::string SlotName(expr::Slot s) const;

 private:
  friend class ChartBuilder;
  Chart() = default;
  ChartDef def_;
  std::vector<Step> steps_;
  std::vector<Transition> transitions_;
  std::vector<TagRef> tags_;
  std::vector<Index> initial_;
  bool has_final_{false};
  std::vector<IecAction> iec_actions_;
  std::vector<IecAssociation> associations_;
  SlotLayout layout_;
  std::vector<std::pair<std::string, Index>> step_index_;        // sorted by id
  std::vector<std::pair<std::string, Index>> transition_index_;  // sorted by id
};

/// Checks a ChartDef whole and builds the Chart. One shot: Build() may be called once.
class ChartBuilder {
 public:
  struct Options {
    /// File name used in problems.
    std::string file;
    /// When set, only these tags exist, and unknown names are errors.
    const TagCatalog* catalog{nullptr};
    /// Budget for the state-space exploration behind the unsafe/unreachable structure checks;
    /// beyond it those checks are skipped for the level concerned (a warning says so).
    std::size_t max_markings{20000};
  };

  explicit ChartBuilder(ChartDef def) : def_(std::move(def)) {}

  /// @returns the chart, or nullptr with every problem appended to *problems (warnings too).
  std::shared_ptr<const Chart> Build(const Options& options, std::vector<Problem>* problems);

 private:
  // Build's phases (charts/chart.cc), in order; each reports what it finds.
  struct Building;
  static void CheckOptions(Building& b);
  static void ClaimIds(Building& b);
  static void IndexVariables(Building& b);
  static void IndexNamedActions(Building& b);
  static void StepHierarchy(Building& b);
  static void MacroContents(Building& b);
  static void TransitionStructure(Building& b);
  static void FinalSteps(Building& b);
  static void Reachability(Building& b);
  static void CompileNames(Building& b);
  class Names;  ///< CompileNames' parts (charts/chart.cc)
  static void NonExclusiveAlternatives(Building& b);
  static void UnsafeStructures(Building& b);

  ChartDef def_;
  bool used_{false};
};

}  // namespace gradeflow::charts

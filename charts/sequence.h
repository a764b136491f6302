#pragma once
/// @file
/// A grade-change sequence: the plain value an optimizer (or a person) produces and the chart
/// generator turns into a Grafcet chart (thesis section 3.6; docs/library.md, "Generated
/// charts"). Per driven tag (a loop's feedforward, a pump voltage) its segments of polynomial
/// order 0 (step) or 1 (ramp); per loop setpoint the predicted trajectory as points of a function
/// table; the start check, the hand-over to the new grade, the abort behaviour and provenance.
///
/// The value is plain data: structs and vectors, no behaviour. CheckSequence() lists what is
/// wrong with one; SequenceToChartDef() and BuildSequenceChart() make the chart.

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "charts/chart.h"
#include "charts/provenance.h"

namespace gradeflow::charts {

/// One segment of a control: on [start, start + duration) the tag moves linearly from
/// start_value to end_value (order 1, a ramp) or holds start_value (order 0, a step).
struct SequenceSegment {
  double start{0};        ///< seconds since the change began
  double duration{0};     ///< seconds, > 0
  double start_value{0};  ///< value at `start` (a jump from the previous end when it differs)
  double end_value{0};    ///< value at `start + duration`; ignored (== start_value) for order 0
  int order{0};           ///< 0: step (constant), 1: ramp (linear)
  bool operator==(const SequenceSegment&) const = default;
};

/// A driven tag and its segments, contiguous from t = 0. A segment whose start value differs
/// from the previous segment's end (and the first segment, whatever the tag's value) starts
/// with a jump: in the chart, the ramp's S action writes the start value, which the ramp then
/// takes as its start (docs/library.md, "Generated charts").
struct ControlTrack {
  std::string name;   ///< identifier used in step ids and labels, e.g. "u1"
  std::string tag;    ///< the tag written, e.g. "LC2.ff"
  std::string label;  ///< e.g. "u1 feedforward"
  std::string unit;   ///< e.g. "V"
  std::vector<SequenceSegment> segments;
  bool operator==(const ControlTrack&) const = default;
};

/// A predicted output trajectory fed to a setpoint as a function table.
struct ReferenceTrack {
  std::string name;   ///< identifier, e.g. "x1"
  std::string tag;    ///< the tag written, e.g. "LC1.sp"
  std::string label;  ///< e.g. "x1 setpoint (predicted level)"
  std::string unit;   ///< e.g. "cm"
  std::vector<TablePoint> points;  ///< (t since the change began, value), t increasing
  bool operator==(const ReferenceTrack&) const = default;
};

/// A tag expected within `tolerance` of `value` before the change may start.
struct ExpectedValue {
  std::string tag;    ///< e.g. "x1"
  double value{0};
  double tolerance{0};  ///< > 0, in the tag's unit
  std::string unit;
  bool operator==(const ExpectedValue&) const = default;
};

/// A loop expected in a mode before the change may start.
struct ExpectedMode {
  std::string loop;  ///< e.g. "LC1"; the mode tag is `<loop>.mode`
  bool automatic{true};  ///< true: auto (mode >= 0.5); false: manual
  bool operator==(const ExpectedMode&) const = default;
};

struct StartCheck {
  std::vector<ExpectedValue> values;
  std::vector<ExpectedMode> modes;
  /// Seconds the from-grade step must have been active before the check is made (0: at once).
  double delay{0};
  bool operator==(const StartCheck&) const = default;
};

/// A tag set to a fixed value.
struct TagValue {
  std::string tag;
  double value{0};
  std::string unit;
  bool operator==(const TagValue&) const = default;
};

/// What the chart writes when the change is over: the new grade's stationary feedforwards,
/// setpoints and loop modes, so that the plant stays at the new grade after the horizon.
struct HandOver {
  std::vector<TagValue> values;
  /// Extra condition for the hand-over transition (e.g. levels settled); empty: none.
  std::string condition;
  bool operator==(const HandOver&) const = default;
};

/// What happens when the change is aborted (abort command, or `condition` becoming true):
/// `hold` tags keep their present value (written with it), `set` tags get fixed values (e.g.
/// `LC1.mode` = 1: the loops back in automatic, stationary control at the held setpoints).
struct AbortBehaviour {
  std::vector<std::string> hold;
  std::vector<TagValue> set;
  /// When not empty, an exception transition aborts the change on this condition
  /// (e.g. "LC1.alarm or LC2.alarm") into a terminal step `Aborted`.
  std::string condition;
  bool operator==(const AbortBehaviour&) const = default;
};

/// A whole grade change, from one grade to another.
struct Sequence {
  std::string name;        ///< chart name; empty: "<plant>: grade <from> to grade <to>"
  std::string plant;       ///< e.g. "quadtank"
  std::string plant_config;  ///< e.g. "thesis-ch3"
  std::string from_grade;  ///< identifier, e.g. "A"
  std::string to_grade;    ///< identifier, e.g. "B"
  double horizon{0};       ///< tf in seconds, > 0
  std::vector<ControlTrack> controls;
  std::vector<ReferenceTrack> references;
  StartCheck start_check;
  HandOver hand_over;
  AbortBehaviour abort;
  /// How the change was made, written into <metadata> (charts/provenance.h). Its grades are
  /// always the sequence's; its generator ("gradeflow sequence"), plant, plant configuration
  /// and horizon default to the sequence's when empty.
  Provenance provenance;
  /// Free, well-formed XML appended to <metadata> after the provenance.
  std::string metadata_xml;
  bool operator==(const Sequence&) const = default;
};

/// The value of a control at time t (seconds since the change began): right-continuous (at a
/// switching time the new segment's start value); before 0 the first start value, after the
/// last segment its end value. NaN without segments.
double ControlValueAt(const ControlTrack& control, double t);

/// Everything wrong with a sequence (names, tags, segment order and contiguity, horizon,
/// tolerances, points), as problems naming the element ("controls[1] (u2): segment 3: ...").
std::vector<Problem> CheckSequence(const Sequence& sequence);

/// Layout of the generated chart (docs/library.md, "Generated charts").
struct SequenceChartOptions {
  double column{160};  ///< horizontal distance between parallel branches and alternatives
  double row{80};      ///< vertical distance between successive steps
};

/// The chart definition of a sequence (not yet checked by ChartBuilder).
/// @returns std::nullopt with the problems of CheckSequence() (and of metadata_xml) appended
/// to *problems.
std::optional<ChartDef> SequenceToChartDef(const Sequence& sequence,
                                           const SequenceChartOptions& layout,
                                           std::vector<Problem>* problems);

/// SequenceToChartDef() then ChartBuilder::Build(): the checked, compiled chart.
/// @returns nullptr with every problem appended to *problems.
std::shared_ptr<const Chart> BuildSequenceChart(const Sequence& sequence,
                                                const ChartBuilder::Options& options,
                                                std::vector<Problem>* problems,
                                                const SequenceChartOptions& layout = {});

}  // namespace gradeflow::charts

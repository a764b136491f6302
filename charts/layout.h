#pragma once
/// @file
/// Drawing data of a chart: where each step, transition, parallel or alternative bar and link
/// goes, and what each element does in words. One drawing per macro level: the top level and
/// the inside of every macro step (a macro step is a box at its own level that opens into its
/// sub-chart). Positions come from the chart's `x`/`y` when every element of a level has them
/// (scaled so that boxes do not overlap), else from a layered layout: ranks from the longest
/// path over the forward edges (loops drawn as back links on the left), branches side by side,
/// each branch as wide as the branches nested in it. The browser only draws what this says.
/// JSON form: docs/operator-ui.md ("Drawing data").

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "charts/chart.h"

namespace gradeflow::charts {

/// Sizes of the drawing, in drawing units (CSS pixels at zoom 1).
struct LayoutMetrics {
  double step_width{190};
  double step_height{66};
  double transition_width{28};  ///< the short bar across the link
  double column{250};           ///< distance between neighbouring branches
  double pitch{116};            ///< vertical distance from one step to the next
  double margin{40};
  double text_room{200};        ///< room right of the rightmost transition for its condition
};

/// A step as drawn. x, y: centre of the box.
struct StepBox {
  std::string id;
  StepKind kind{StepKind::kStep};
  double x{0}, y{0}, w{0}, h{0};
  bool initial{false};
  bool enter{false};
  bool exit{false};
  bool final{false};  ///< the sequence ends here (StepDef::final)
  bool has_max_time{false};
  double max_time{0};
  std::string label;
  /// What the step does in words: "ramp LC2.ff to 2.62 V in 45 s", "step u2 to 3", ...
  std::string text;
  /// Tag a grade-change element drives (empty otherwise).
  std::string tag;
};

/// One part of a condition joined to the others by a top-level `and`.
struct ConditionPart {
  std::string source;  ///< the expression text of this part
  std::string text;    ///< the same in plain words
};

/// A transition as drawn. x, y: centre of its bar.
struct TransitionBar {
  std::string id;
  double x{0}, y{0}, w{0};
  std::string condition;  ///< as written
  std::string text;       ///< in plain words ("hold 30 s", "|x1 − 9| < 0.05 and ...")
  std::vector<ConditionPart> parts;
  bool is_hold{false};     ///< the condition is `From.t >= N` on its only preceding step
  double hold_seconds{0};  ///< N of a hold
  bool exception{false};
  bool confirm{true};
  std::string label;
  std::vector<std::string> from, to;
};

/// A horizontal bar: parallel (double line) or alternative (single line) split or join.
struct BranchBar {
  enum class Kind : std::uint8_t { kParallelSplit, kParallelJoin, kAlternativeSplit,
                                   kAlternativeJoin };
  Kind kind{Kind::kParallelSplit};
  std::string element;  ///< the transition (parallel) or step (alternative) it belongs to
  double x1{0}, x2{0}, y{0};
};
const char* BranchBarKindName(BranchBar::Kind k);

/// An orthogonal polyline between two elements (or a stub to a bar).
struct Link {
  std::string from, to;
  std::vector<std::pair<double, double>> points;
  bool back{false};       ///< a loop or jump to an earlier element, drawn with an arrow
  bool exception{false};  ///< leads to or from an exception transition
};

/// The drawing of one macro level.
struct LevelLayout {
  std::string macro;   ///< the macro step whose inside this is; empty for the top level
  std::string parent;  ///< the macro step that contains `macro` (empty at top or first level)
  std::string label;   ///< the macro step's label, or the chart's name at the top
  bool from_chart{false};  ///< positions taken from the chart's x/y
  double width{0}, height{0};
  std::vector<StepBox> steps;
  std::vector<TransitionBar> transitions;
  std::vector<BranchBar> bars;
  std::vector<Link> links;
};

struct ChartLayout {
  std::string chart;
  /// Top level first, then every macro level in document order.
  std::vector<LevelLayout> levels;
  const LevelLayout* Find(std::string_view macro) const;
};

/// Computes the drawing of a chart. `catalog`, when given, supplies units for the words
/// ("ramp u1 to 2.62 V in 45 s"). Never fails on a built chart.
ChartLayout LayoutChart(const Chart& chart, const LayoutMetrics& metrics = {},
                        const TagCatalog* catalog = nullptr);

/// The drawing as JSON ({"format": "gradeflow-drawing-1", "chart", "levels": [...]}).
nlohmann::ordered_json LayoutToJson(const ChartLayout& layout);

/// A condition in plain words: `Grade_A.t >= 10` → "Grade_A active ≥ 10 s", `and`/`&&` →
/// "and", `abs(e)` → "|e|", `>=` → "≥". Unknown forms are kept as written.
std::string ConditionText(std::string_view condition);

/// Splits a condition at its top-level `and`s (outside parentheses and `? :`).
std::vector<std::string> ConditionParts(std::string_view condition);

}  // namespace gradeflow::charts

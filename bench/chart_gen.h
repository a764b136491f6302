#pragma once
/// @file
/// Generated charts for benchmarks and scale tests: an initial step, a parallel split into
/// `branches` endless loops of steps (so `branches` steps are always active), with a realistic
/// mix of conditions (timers, comparisons of process values, logic), enter/periodic/N actions,
/// ramps and step changes.

#include <string>

#include "charts/chart.h"

namespace gradeflow::bench {

struct GeneratedChartOptions {
  int steps{1000};      ///< total number of steps (approximately)
  int branches{100};    ///< parallel branches, each an endless loop
  int tags{200};        ///< process tags referred to
  unsigned seed{1};
};

charts::ChartDef GenerateChart(const GeneratedChartOptions& options);

}  // namespace gradeflow::bench

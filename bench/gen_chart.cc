// Writes a generated benchmark chart (bench/chart_gen.h) as XML to standard output:
//   gen_chart STEPS [BRANCHES]
// so that loading can be measured in a process of its own, e.g.
//   gen_chart 100000 > c.xml && /usr/bin/time -v gradeflow validate c.xml

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/chart_gen.h"
#include "charts/xml.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: gen_chart STEPS [BRANCHES]\n");
    return 2;
  }
  gradeflow::bench::GeneratedChartOptions o;
  o.steps = std::atoi(argv[1]);
  if (argc > 2) o.branches = std::atoi(argv[2]);
  if (o.steps < 2 || o.branches < 1) {
    std::fprintf(stderr, "gen_chart: STEPS >= 2 and BRANCHES >= 1\n");
    return 2;
  }
  const std::string xml = gradeflow::charts::WriteChartXml(gradeflow::bench::GenerateChart(o));
  std::fwrite(xml.data(), 1, xml.size(), stdout);
  return 0;
}

# Tests of the chart model, the expression language and the XML reader/writer.

gradeflow_test(expression_test
  SOURCES expression_test.cc
  LIBS gradeflow_charts)

find_package(PkgConfig REQUIRED)
pkg_check_modules(MUPARSER REQUIRED IMPORTED_TARGET muparser)
gradeflow_test(expression_muparser_test
  SOURCES expression_muparser_test.cc
  LIBS gradeflow_charts PkgConfig::MUPARSER)

gradeflow_test(loader_test
  SOURCES loader_test.cc
  LIBS gradeflow_charts)

gradeflow_test(roundtrip_test
  SOURCES roundtrip_test.cc
  LIBS gradeflow_charts)

# The grade-change sequence and its chart generator, also run against the simulated plant.
gradeflow_test(sequence_test
  SOURCES sequence_test.cc
  LIBS gradeflow_charts gradeflow_headless gradeflow_host gradeflow_plants)

gradeflow_test(layout_test
  SOURCES layout_test.cc
  LIBS gradeflow_charts)

gradeflow_test(iec_test
  SOURCES iec_test.cc
  LIBS gradeflow_charts)

gradeflow_test(provenance_test
  SOURCES provenance_test.cc
  LIBS gradeflow_charts)

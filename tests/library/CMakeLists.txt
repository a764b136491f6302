# The grade-change library: index, jobs, merge, a real build (tests/library/library_test.cc),
# and the command line with a stand-in for a Slurm job array (library_cli_test.sh).
gradeflow_test(library_test
  SOURCES library_test.cc
  LIBS gradeflow_library_build gradeflow_charts)

add_test(NAME library_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/library_cli_test.sh $<TARGET_FILE:gradeflow> ${PROJECT_SOURCE_DIR})
set_tests_properties(library_cli_test PROPERTIES TIMEOUT 300 LABELS cli)

gradeflow_test(optimizer_gradient_test SOURCES gradient_test.cc LIBS gradeflow_optimizer)
gradeflow_test(optimizer_acceptance_test SOURCES acceptance_test.cc LIBS gradeflow_optimizer)
gradeflow_test(optimizer_problem_test SOURCES problem_test.cc LIBS gradeflow_optimizer)
add_test(NAME optimize_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/optimize_cli_test.sh $<TARGET_FILE:gradeflow>)

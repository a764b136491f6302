gradeflow_test(live_test SOURCES stepper_test.cc equivalence_test.cc
  LIBS gradeflow_live gradeflow_host gradeflow_headless gradeflow_plants)

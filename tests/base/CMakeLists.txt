gradeflow_test(base_test SOURCES base_test.cc LIBS gradeflow_base)

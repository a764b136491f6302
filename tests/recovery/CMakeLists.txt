# Recovery after a restart (docs/recovery.md): the host restores the plant, the DCS and the
# unfinished runs from the store's journal (in process), and a real `gradeflow serve` process
# killed with SIGKILL continues where it was (recovery_test.sh).
gradeflow_test(host_recovery_test
  SOURCES host_recovery_test.cc
  LIBS gradeflow_host gradeflow_store gradeflow_sqlite3)
if(NOT GRADEFLOW_THREAD_TESTS_ONLY)
  add_test(NAME recovery_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/recovery_test.sh $<TARGET_FILE:gradeflow> ${PROJECT_SOURCE_DIR})
  set_tests_properties(recovery_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 LABELS recovery)
endif()

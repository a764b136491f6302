# End-to-end tests of the gradeflow command line: tests/cli/cli_test.sh runs the built binary.
add_test(NAME cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:gradeflow>)
set_tests_properties(cli_test PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 300
  LABELS cli)

# ---- plant subcommands and --plant (tests/cli/plant_cli_test.sh): added by the DCS/simulator work ----
add_test(NAME plant_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plant_cli_test.sh $<TARGET_FILE:gradeflow> ${PROJECT_SOURCE_DIR})
set_tests_properties(plant_cli_test PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 300
  LABELS cli)

# ---- users, audit, approve (tests/cli/records_cli_test.sh; docs/records.md) ----
add_test(NAME records_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/records_cli_test.sh $<TARGET_FILE:gradeflow> ${PROJECT_SOURCE_DIR})
set_tests_properties(records_cli_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS cli)

# ---- gradeflow mpc (tests/cli/mpc_cli_test.sh; docs/mpc.md): thesis Figs. 4.5 and 4.6 ----
add_test(NAME mpc_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpc_cli_test.sh $<TARGET_FILE:gradeflow> ${PROJECT_SOURCE_DIR})
set_tests_properties(mpc_cli_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS cli)

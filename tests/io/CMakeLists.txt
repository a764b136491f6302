find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS_TEST REQUIRED IMPORTED_TARGET libmodbus)
if(GRADEFLOW_THREAD_TESTS_ONLY)
  # (ThreadSanitizer: the client's thread against the scan, and the server with its client.)
  gradeflow_test(io_client_test SOURCES client_test.cc LIBS gradeflow_io)
  gradeflow_test(io_server_test SOURCES server_test.cc LIBS gradeflow_io PkgConfig::MODBUS_TEST)
  return()
endif()
# The map and its codec (io/modbus_map.h).
gradeflow_test(io_map_test SOURCES map_test.cc LIBS gradeflow_io)
# The Modbus server (io/modbus_server.h) against libmodbus's client, in process.
gradeflow_test(io_server_test SOURCES server_test.cc LIBS gradeflow_io PkgConfig::MODBUS_TEST)
# The Modbus client (io/modbus_client.h) against a pymodbus device the test starts.
gradeflow_test(io_client_test SOURCES client_test.cc LIBS gradeflow_io)
# The chain chart → Modbus → simulated PLC → plant from the command line.
add_test(NAME io_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/io_cli_test.sh $<TARGET_FILE:gradeflow> ${PROJECT_SOURCE_DIR})
set_tests_properties(io_cli_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS cli)
# The live server with the plant behind Modbus TCP (serve --io modbus), over REST.
add_test(NAME io_serve_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/io_serve_test.sh $<TARGET_FILE:gradeflow> ${PROJECT_SOURCE_DIR})
set_tests_properties(io_serve_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS cli)

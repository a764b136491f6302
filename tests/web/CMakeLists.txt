# Web API and server tests: in process against the real host (engine, DCS, CVODES plant), over
# loopback sockets, and a real `gradeflow serve` process.
find_package(Boost 1.74 REQUIRED)
gradeflow_test(web_api_test SOURCES api_test.cc LIBS gradeflow_web)
find_package(OpenSSL REQUIRED)
gradeflow_test(web_server_test SOURCES server_test.cc LIBS gradeflow_web Boost::boost OpenSSL::SSL OpenSSL::Crypto)
gradeflow_test(web_auth_test SOURCES auth_test.cc LIBS gradeflow_web)
# The SCADA-facing Modbus server (web/modbus_gateway.h), with libmodbus's client.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS_GATEWAY_TEST REQUIRED IMPORTED_TARGET libmodbus)
gradeflow_test(web_modbus_gateway_test SOURCES modbus_gateway_test.cc LIBS gradeflow_web gradeflow_sqlite3 PkgConfig::MODBUS_GATEWAY_TEST)
gradeflow_test(web_records_api_test SOURCES records_api_test.cc LIBS gradeflow_web gradeflow_sqlite3)
if(NOT GRADEFLOW_THREAD_TESTS_ONLY)
  add_test(NAME web_serve_process
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/serve_test.sh $<TARGET_FILE:gradeflow> ${PROJECT_SOURCE_DIR})
endif()
# GCC 12 with the sanitizers reports a false maybe-uninitialized inside Beast's response parser
# (boost::optional in basic_parser::content_length_unchecked).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(web_server_test PRIVATE -Wno-maybe-uninitialized)
endif()

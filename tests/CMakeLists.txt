find_package(GTest REQUIRED)
include(GoogleTest)

# gradeflow_test(NAME SOURCES... LIBS ...)
function(gradeflow_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE GRADEFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gradeflow_target(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(charts)
add_subdirectory(engine)
add_subdirectory(cli)
add_subdirectory(plants)
if(GRADEFLOW_FUZZ)
  add_subdirectory(fuzz)
endif()

add_test(NAME schema_examples
  COMMAND ${PROJECT_SOURCE_DIR}/tests/schema/check_examples.sh ${PROJECT_SOURCE_DIR})
add_subdirectory(conformance)

# Conformance suite (tests/conformance/README.md): the .case runner and the save/restore test.
add_library(gradeflow_conformance_runner STATIC case_runner.cc)
target_link_libraries(gradeflow_conformance_runner PUBLIC gradeflow_headless)
target_compile_definitions(gradeflow_conformance_runner
  PRIVATE GRADEFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gradeflow_target(gradeflow_conformance_runner)

gradeflow_test(conformance_test
  SOURCES conformance_test.cc
  LIBS gradeflow_conformance_runner gradeflow_headless)

gradeflow_test(save_restore_test
  SOURCES save_restore_test.cc
  LIBS gradeflow_conformance_runner gradeflow_headless)

# The cases are data read at run time; make adding or editing one rebuild the test, so that
# gtest_discover_tests lists it for ctest as well.
file(GLOB GRADEFLOW_CONFORMANCE_DATA CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.case
  ${CMAKE_CURRENT_SOURCE_DIR}/invalid/*.xml)
set_property(SOURCE conformance_test.cc APPEND PROPERTY OBJECT_DEPENDS ${GRADEFLOW_CONFORMANCE_DATA})

add_library(gradeflow_headless headless.cc)
target_include_directories(gradeflow_headless PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_headless PUBLIC gradeflow_engine)
gradeflow_target(gradeflow_headless)

add_executable(gradeflow main.cc)
target_link_libraries(gradeflow PRIVATE gradeflow_headless CLI11::CLI11)
gradeflow_target(gradeflow)

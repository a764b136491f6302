# The live core's scan (live/stepper.h): shared by the headless runner and the host's loop.
add_library(gradeflow_live stepper.cc)
target_include_directories(gradeflow_live PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_live PUBLIC gradeflow_engine PRIVATE gradeflow_plants)
gradeflow_target(gradeflow_live)

# The grade-change library of a plant (docs/library.md), in two parts:
#   gradeflow_library        the index (library.h): read by the live server, needs only charts;
#   gradeflow_library_build  building it through the optimizer (build.h): the command line's
#                            `gradeflow library build`. The server does not link the optimizer.
add_library(gradeflow_library library.cc)
target_include_directories(gradeflow_library PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_library PUBLIC gradeflow_charts nlohmann_json::nlohmann_json)
gradeflow_target(gradeflow_library)

add_library(gradeflow_library_build build.cc)
find_package(Threads REQUIRED)
target_link_libraries(gradeflow_library_build
  PUBLIC gradeflow_library gradeflow_optimizer
  PRIVATE gradeflow_plants gradeflow_tags Threads::Threads)
gradeflow_target(gradeflow_library_build)

# The grade-change library of a plant (docs/library.md): the index (library.h, read by the web
# server) and building it through the optimizer (build.h).
add_library(gradeflow_library library.cc build.cc)
target_include_directories(gradeflow_library PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gradeflow_library
  PUBLIC gradeflow_charts gradeflow_optimizer nlohmann_json::nlohmann_json
  PRIVATE gradeflow_plants gradeflow_tags Threads::Threads)
gradeflow_target(gradeflow_library)

add_library(gradeflow_engine
  command.cc
  instance.cc
  json.cc
  runtime.cc
  view.cc)
target_include_directories(gradeflow_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_engine
  PUBLIC gradeflow_charts gradeflow_tags nlohmann_json::nlohmann_json)
gradeflow_target(gradeflow_engine)

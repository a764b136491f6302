add_library(gradeflow_tags tag_table.cc)
target_include_directories(gradeflow_tags PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_tags PUBLIC gradeflow_base PRIVATE nlohmann_json::nlohmann_json)
gradeflow_target(gradeflow_tags)

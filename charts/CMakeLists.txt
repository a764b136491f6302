add_library(gradeflow_charts
  chart.cc
  provenance.cc
  expression.cc
  xml.cc
  layout.cc
  sequence.cc
  st.cc plcopen.cc)
target_include_directories(gradeflow_charts PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_charts PRIVATE tinyxml2::tinyxml2)
target_link_libraries(gradeflow_charts PUBLIC gradeflow_base nlohmann_json::nlohmann_json)
gradeflow_target(gradeflow_charts)

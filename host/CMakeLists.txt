# The live host: the control-loop thread (charts, DCS, plant), snapshots, command queue,
# events, trends and alarms (host/host.h). The command line's plant setup lives here too.
add_library(gradeflow_host alarms.cc block_view.cc event_log.cc forecast.cc host.cc journal.cc journal_writer.cc library_source.cc plant_setup.cc trend_buffer.cc)
target_include_directories(gradeflow_host PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gradeflow_host
  PUBLIC gradeflow_engine gradeflow_live gradeflow_plants gradeflow_mpc gradeflow_store gradeflow_io nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE gradeflow_library)
gradeflow_target(gradeflow_host)

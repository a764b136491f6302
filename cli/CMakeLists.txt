add_library(gradeflow_headless headless.cc)
target_include_directories(gradeflow_headless PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_headless PUBLIC gradeflow_engine gradeflow_live)
gradeflow_target(gradeflow_headless)

add_executable(gradeflow main.cc plant_cli.cc serve_cli.cc optimize_cli.cc library_cli.cc records.cc interop.cc mpc_cli.cc)
target_link_libraries(gradeflow PRIVATE gradeflow_headless gradeflow_plants gradeflow_host gradeflow_web gradeflow_optimizer gradeflow_library_build gradeflow_store gradeflow_mpc gradeflow_io CLI11::CLI11
  nlohmann_json::nlohmann_json)
gradeflow_target(gradeflow)
target_compile_definitions(gradeflow PRIVATE GRADEFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

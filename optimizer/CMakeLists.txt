# The grade-change optimizer (docs/optimizer.md): problem, CVODES sensitivities, NLopt NLP.
find_package(NLopt REQUIRED)

add_library(gradeflow_optimizer
  problem.cc
  sensitivity.cc
  fast_nvector.cc
  study.cc
  optimizer.cc
  sequence.cc)
target_include_directories(gradeflow_optimizer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_optimizer
  PUBLIC gradeflow_plants gradeflow_charts nlohmann_json::nlohmann_json
  PRIVATE NLopt::nlopt gradeflow_mpc)  # the DCS's MPC blocks, when a chart is checked against its tags
gradeflow_target(gradeflow_optimizer)

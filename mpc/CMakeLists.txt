# Linear MPC (thesis chapters 4 and 5): the plant model (linearized and discretized), the QP of
# one sample with everything sample-independent precomputed (MPCInit).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(gradeflow_mpc model.cc formulation.cc qp.cc estimator.cc controller.cc config.cc sim.cc analysis.cc dcs_block.cc)
target_include_directories(gradeflow_mpc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_mpc PUBLIC gradeflow_plants gradeflow_base Eigen3::Eigen nlohmann_json::nlohmann_json)
gradeflow_target(gradeflow_mpc)

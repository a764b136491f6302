# The MPC's model and QP formulation (mpc/formulation.h, model.h).
gradeflow_test(mpc_formulation_test
  SOURCES formulation_test.cc
  LIBS gradeflow_mpc)
# The QP solvers (mpc/qp.h): active set and interior point.
gradeflow_test(mpc_qp_test
  SOURCES qp_test.cc
  LIBS gradeflow_mpc)
# The controller (mpc/controller.h) and its Kalman filter (mpc/estimator.h): thesis Figs. 4.5,
# 4.6 and chapter 5's S_z(0) = 0.
gradeflow_test(mpc_controller_test
  SOURCES controller_test.cc
  LIBS gradeflow_mpc)
# The MPC as a block of the DCS (mpc/dcs_block.h) in the plant simulator: Fig. 4.6 as in mpc
# sim, auto/manual, a bad measurement, save/restore, refused configurations.
gradeflow_test(mpc_dcs_block_test
  SOURCES dcs_block_test.cc
  LIBS gradeflow_mpc)
# An MPC sample allocates nothing in its steady state (malloc counted; skipped under sanitizers).
gradeflow_test(mpc_sample_alloc_test
  SOURCES sample_alloc_test.cc
  LIBS gradeflow_mpc)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(gradeflow_plants
  plant.cc
  registry.cc
  quadtank.cc
  helicopter.cc
  double_integrator.cc)
target_include_directories(gradeflow_plants PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gradeflow_plants PUBLIC Eigen3::Eigen)
gradeflow_target(gradeflow_plants)

# ---- DCS simulation (integrator, DCS loops, simulator): added by the DCS/simulator work ----
# SUNDIALS 6 (Debian 12: libsundials-dev ships SUNDIALSConfig.cmake). CVODES, not CVODE: the
# optimizer needs its sensitivities, and the two libraries define the same symbols.
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvodes nvecserial sunlinsoldense sunmatrixdense)
# The DCS configurations plants/config/*.json are compiled in (dcs_builtin.cc, regenerated when
# a file changes; a new file needs a CMake re-run, which CONFIGURE_DEPENDS triggers).
file(GLOB GRADEFLOW_DCS_CONFIGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/*.json)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/dcs_builtin.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/dcs_builtin.cc
          -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/config -P ${CMAKE_CURRENT_SOURCE_DIR}/config/embed.cmake
  DEPENDS ${GRADEFLOW_DCS_CONFIGS} ${CMAKE_CURRENT_SOURCE_DIR}/config/embed.cmake
  COMMENT "Embedding the DCS configurations plants/config/*.json")
target_sources(gradeflow_plants PRIVATE
  integrator.cc dcs.cc simulator.cc ${CMAKE_CURRENT_BINARY_DIR}/dcs_builtin.cc)
if(GRADEFLOW_STATIC_DEPS)
  set(_sundials_kind _static)
else()
  set(_sundials_kind _shared)
endif()
target_link_libraries(gradeflow_plants
  PUBLIC gradeflow_tags
         SUNDIALS::cvodes${_sundials_kind} SUNDIALS::nvecserial${_sundials_kind}
         SUNDIALS::sunlinsoldense${_sundials_kind} SUNDIALS::sunmatrixdense${_sundials_kind}
  PRIVATE nlohmann_json::nlohmann_json)
# ---- end of DCS simulation block ----

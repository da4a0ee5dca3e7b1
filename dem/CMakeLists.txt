# One library for all of dem/, its sources by room: contact/ (particles, box, neighbour
# lists), parallel/ (blocks, per-thread load buffers, barrier), laws/ (contact laws and their
# pair loops), rve/ (RVE state, evaluation, homogenization, tangent), solvers/ (explicit and
# quasi-static solvers, their JSON settings).
add_library(polargrain_dem
  contact/particles.cpp
  contact/contact_detection.cpp
  parallel/parallel_blocks.cpp
  parallel/pair_load_buffers.cpp
  laws/contact_law.cpp
  laws/linear_frictional.cpp
  laws/cohesive_bond.cpp
  laws/contact_law_registry.cpp
  laws/frictional_lanes.cpp
  rve/rve_state.cpp
  rve/rve_evaluation.cpp
  rve/homogenization.cpp
  rve/elastic_tangent.cpp
  rve/rve_definition.cpp
  rve/rve_vtk.cpp
  solvers/explicit_solver.cpp
  solvers/explicit_stepper.cpp
  solvers/block_integrator.cpp
  solvers/team_scheduler.cpp
  solvers/time_step_bounds.cpp
  solvers/quasi_static_solver.cpp
  solvers/adaptive_quasi_static_solver.cpp
  solvers/consistent_solve.cpp
  solvers/solver_settings.cpp
)
add_library(polargrain::dem ALIAS polargrain_dem)
target_include_directories(polargrain_dem PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                 $<INSTALL_INTERFACE:${POLARGRAIN_INSTALL_INCLUDEDIR}>)
target_link_libraries(polargrain_dem
  PUBLIC polargrain::core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE polargrain_warnings SuiteSparse::CHOLMOD OpenMP::OpenMP_CXX)

add_library(polargrain_dem
  particles.cpp
  contact_detection.cpp
  contact_law.cpp
  linear_frictional.cpp
  cohesive_bond.cpp
  contact_law_registry.cpp
  rve_state.cpp
  explicit_solver.cpp
  rve_evaluation.cpp
  quasi_static_solver.cpp
  homogenization.cpp
  elastic_tangent.cpp
  solver_settings.cpp
  rve_definition.cpp
  parallel_blocks.cpp
  pair_load_buffers.cpp
  frictional_lanes.cpp
)
add_library(polargrain::dem ALIAS polargrain_dem)
target_include_directories(polargrain_dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(polargrain_dem
  PUBLIC polargrain::core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE polargrain_warnings SuiteSparse::CHOLMOD OpenMP::OpenMP_CXX)

# dsyrk/dpotrf of the two-domain factor's dense Schur complement (the BLAS/LAPACK CHOLMOD uses).
find_package(LAPACK REQUIRED)

add_library(polargrain_fem_driver
  assembly.cpp
  boundary_conditions.cpp
  checkpoint.cpp
  dem_rve_model.cpp
  compare.cpp
  compare_vs_load.cpp
  difference_map.cpp
  database_model.cpp
  dof_map.cpp
  fem_config.cpp
  gauss_point_partition.cpp
  fem_run.cpp
  field_output.cpp
  gmsh_reader.cpp
  hybrid_model.cpp
  json_file.cpp
  large_pages.cpp
  hole_closed_form.cpp
  hole_resolution.cpp
  linear_solver.cpp
  node_graph.cpp
  two_domain_cholesky.cpp
  memory_estimate.cpp
  mesh.cpp
  mesh_generators.cpp
  micropolar_elastic_model.cpp
  model_registry.cpp
  probes.cpp
  python_script.cpp
  output_staging.cpp
  path_surrogate.cpp
  quad4.cpp
  results_file.cpp
  rve_source.cpp
  static_solver.cpp
  stress_recovery.cpp
  study.cpp
  study_config.cpp
  study_report.cpp
  table1_readings.cpp

  surrogate_model.cpp
)
add_library(polargrain::fem_driver ALIAS polargrain_fem_driver)
target_include_directories(polargrain_fem_driver PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(polargrain_fem_driver
  PUBLIC polargrain::core polargrain::dem polargrain::rve_generator polargrain::database polargrain::rve_sampler Eigen3::Eigen nanoflann::nanoflann SuiteSparse::CHOLMOD SuiteSparse::UMFPACK
  PRIVATE polargrain_warnings OpenMP::OpenMP_CXX LAPACK::LAPACK)

# Distributed Gauss points of the live model under mpirun (docs/fem_driver.md §15).
if(MPI_CXX_FOUND)
  target_link_libraries(polargrain_fem_driver PRIVATE MPI::MPI_CXX)
endif()

add_executable(fem_driver main.cpp)
target_link_libraries(fem_driver PRIVATE polargrain::fem_driver polargrain_warnings)

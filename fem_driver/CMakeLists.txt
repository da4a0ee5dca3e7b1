# The micropolar FEM, one library per room (docs/design.md §1), in dependency order: a room
# links and includes only the rooms before it (tests/architecture checks the includes).
# The FEM core (element … io) links neither the DEM nor the database nor the sampler;
# coupling brings in dem and database, only study links rve_sampler.

# dsyrk/dpotrf of the two-domain factor's dense Schur complement (the BLAS/LAPACK CHOLMOD uses).
find_package(LAPACK REQUIRED)

function(polargrain_fem_room room)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(polargrain_fem_${room} ${ARG_SOURCES})
  add_library(polargrain::fem_${room} ALIAS polargrain_fem_${room})
  target_include_directories(polargrain_fem_${room} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                           $<INSTALL_INTERFACE:${POLARGRAIN_INSTALL_INCLUDEDIR}>)
  target_link_libraries(polargrain_fem_${room} PUBLIC polargrain::core ${ARG_PUBLIC}
                        PRIVATE polargrain_warnings OpenMP::OpenMP_CXX ${ARG_PRIVATE})
endfunction()

polargrain_fem_room(element SOURCES element/quad4.cpp)
polargrain_fem_room(mesh
  SOURCES mesh/mesh.cpp mesh/mesh_generators.cpp mesh/gmsh_reader.cpp mesh/gmsh_writer.cpp mesh/hole_resolution.cpp
  PUBLIC polargrain::fem_element)
polargrain_fem_room(linalg
  SOURCES linalg/large_pages.cpp linalg/node_graph.cpp linalg/linear_solver.cpp linalg/two_domain_cholesky.cpp
  PUBLIC Eigen3::Eigen SuiteSparse::CHOLMOD SuiteSparse::UMFPACK
  PRIVATE LAPACK::LAPACK)
polargrain_fem_room(assembly
  SOURCES assembly/boundary_conditions.cpp assembly/dof_map.cpp assembly/assembly.cpp
          assembly/stress_recovery.cpp assembly/memory_estimate.cpp
  PUBLIC polargrain::fem_mesh polargrain::fem_linalg)
polargrain_fem_room(models
  SOURCES models/constitutive_model.cpp models/micropolar_elastic_model.cpp models/micropolar_linear_model.cpp)
polargrain_fem_room(nonlinear
  SOURCES nonlinear/static_solver.cpp
  PUBLIC polargrain::fem_assembly polargrain::fem_models)
polargrain_fem_room(io
  SOURCES io/field_output.cpp io/results_file.cpp io/probes.cpp io/probe_stress_sampling.cpp
          io/section_stress_probe.cpp io/window_average_probe.cpp io/apparent_modulus_probe.cpp io/checkpoint.cpp
          io/output_staging.cpp io/json_file.cpp io/hdf5_fields.cpp io/results_xdmf.cpp
  PUBLIC polargrain::fem_nonlinear)
polargrain_fem_room(coupling
  SOURCES coupling/gauss_point_partition.cpp coupling/dem_rve_model.cpp coupling/rve_source.cpp
          coupling/path_surrogate.cpp coupling/surrogate_model.cpp coupling/hybrid_model.cpp
          coupling/database_model.cpp coupling/lookup_registry.cpp coupling/rve_snapshots.cpp
  PUBLIC polargrain::fem_io polargrain::dem polargrain::rve_generator polargrain::database
         nanoflann::nanoflann)
polargrain_fem_room(dns
  SOURCES dns/grain_specimen.cpp dns/lattice_specimen.cpp dns/random_specimen.cpp dns/linear_dns.cpp dns/nonlinear_dns.cpp
          dns/dns_run.cpp
  PUBLIC polargrain::fem_io polargrain::dem polargrain::rve_generator)
polargrain_fem_room(run
  SOURCES run/model_registry.cpp run/fem_config.cpp run/fem_run.cpp run/biaxial_problem.cpp
          run/confined_specimen_model.cpp
  PUBLIC polargrain::fem_coupling)
polargrain_fem_room(problems SOURCES problems/hole_closed_form.cpp)
polargrain_fem_room(compare
  SOURCES compare/compare.cpp compare/compare_vs_load.cpp compare/difference_map.cpp compare/dns_mode.cpp
  PUBLIC polargrain::fem_run polargrain::fem_problems polargrain::fem_dns)
polargrain_fem_room(study
  SOURCES study/python_script.cpp study/study_config.cpp study/table1_readings.cpp study/study.cpp
          study/study_report.cpp study/campaign_filler.cpp
  PUBLIC polargrain::fem_compare polargrain::rve_sampler)

# Distributed Gauss points of the live model under mpirun (docs/fem/outputs_restart_mpi.md §6).
if(MPI_CXX_FOUND)
  target_link_libraries(polargrain_fem_coupling PRIVATE MPI::MPI_CXX)
endif()

# Everything of the FEM, for the CLI and the tests.
add_library(polargrain_fem_driver INTERFACE)
add_library(polargrain::fem_driver ALIAS polargrain_fem_driver)
target_link_libraries(polargrain_fem_driver INTERFACE polargrain::fem_study polargrain::fem_dns)

add_executable(fem_driver main.cpp)
target_link_libraries(fem_driver PRIVATE polargrain::fem_driver polargrain_warnings)

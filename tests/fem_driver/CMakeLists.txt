polargrain_add_test(fem_driver_tests
  SOURCES quad4_test.cpp patch_test.cpp shear_layer_test.cpp hole_test.cpp hole_problem.cpp mesh_test.cpp solver_test.cpp config_test.cpp cli_test.cpp probes_test.cpp database_model_test.cpp compare_test.cpp paper_example_test.cpp
          output_staging_test.cpp hole_resolution_test.cpp memory_estimate_test.cpp assembly_threads_test.cpp linear_solver_test.cpp two_domain_cholesky_test.cpp large_pages_test.cpp dns_test.cpp dns_progress_test.cpp nonlinear_dns_test.cpp compare_dns_test.cpp
          section_window_probes_test.cpp stepped_hole_mesh_test.cpp
  LIBRARIES polargrain::fem_driver
  LABELS unit CLI_TESTS [[^(FemDriverCli|CompareCli|PaperExample)\.]] [[^CompareRun\.Cli]] [[^LookupRun\.AnotherUsers]]
  SLOW_TESTS [[^FemDriverCli\.MessagesSayWhatIsWrong]] [[^RatiosOfHoleRadiusToLength/]]
             [[^TwoDomainCholesky\.(AutomaticChoosesByProblemSize|SameOrderingInEveryAnalysis)]])
add_dependencies(fem_driver_tests fem_driver)  # cli_test.cpp runs the built executable

# Live DEM and the model contract (their own binary: an RVE solve per Gauss point).
polargrain_add_test(fem_live_tests
  SOURCES model_conformance_test.cpp live_dem_test.cpp live_periodic_test.cpp surrogate_test.cpp rve_snapshots_test.cpp biaxial_test.cpp
  LIBRARIES polargrain::fem_driver polargrain::rve_generator
  LABELS unit CLI_TESTS [[^HybridLookup\.TwoProcessesWritingBack]] [[^SurrogateLookup\.LinearSamplerData]])

# Checkpoints, --restart and the Gauss points over MPI ranks, end to end (the executables).
polargrain_add_test(fem_restart_tests
  SOURCES restart_test.cpp
  LIBRARIES polargrain::fem_driver polargrain::rve_generator
  LABELS cli SLOW_TESTS [[^DistributedGaussPoints\.(TwoRanks|Hybrid|RveSnapshots)]] [[^Restart\.ElasticRunOfTwoHalves]]
                       [[^Restart\.KillMinus9WhilePublishing]])
add_dependencies(fem_restart_tests fem_driver)
if(MPI_CXX_FOUND)
  target_compile_definitions(fem_restart_tests PRIVATE POLARGRAIN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# `fem_driver study` end to end (its own binary: it runs the executable and Python).
polargrain_add_test(fem_study_tests
  SOURCES study_test.cpp study_dns_test.cpp
  LIBRARIES polargrain::fem_driver
  LABELS cli SLOW_TESTS [[^Study\.ReducedStudyEndToEnd]])
add_dependencies(fem_study_tests fem_driver)

add_dependencies(fem_live_tests fem_driver)  # surrogate_test.cpp runs two fem_driver processes

# `fem_driver compare` against load (its own binary: live DEM on the weak-bond RVE, Python readers).
polargrain_add_test(fem_compare_load_tests
  SOURCES compare_load_test.cpp damage_displacement_test.cpp
  LIBRARIES polargrain::fem_driver polargrain::rve_generator
  LABELS unit
  SLOW_TESTS [[^LiveDemPastTheFirstBreak\.(FirstBreak|PlainAndAnderson)]] [[^CompareAgainstLoad\.LinearModesAgree]])

polargrain_add_test(rve_generator_tests
  SOURCES lattice_test.cpp rve_file_test.cpp scaling_test.cpp random_packing_test.cpp
          generator_test.cpp cli_test.cpp cubic_config_test.cpp rve_key_test.cpp
          output_file_test.cpp memory_estimate_test.cpp rve_state_test.cpp ensemble_test.cpp
          rve_vtk_test.cpp granular_rve_test.cpp granular_solver_test.cpp
  LIBRARIES polargrain::rve_generator polargrain::dem
  LABELS unit CLI_TESTS [[^Cli\.]]
  SLOW_TESTS [[^Cli\.(EveryShippedConfigRuns|ARunRemovesTheTemporary|SigtermDuringTheWrite)]]
             [[^RandomPacking\.(SameSeedIsBitIdentical|TargetsOutOfReach|PorosityWindow)]]
             [[^Granular(Rve|Solver)\.]])
# The end-to-end test runs the CLI.
add_dependencies(rve_generator_tests rve_generator)
# The generator on 1 and 2 OpenMP threads (sets the thread count itself).
polargrain_add_test(rve_generator_threads_tests SOURCES threads_test.cpp
  LIBRARIES polargrain::rve_generator polargrain::dem OpenMP::OpenMP_CXX
  LABELS slow)

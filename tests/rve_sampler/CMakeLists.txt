polargrain_add_test(rve_sampler_tests
  SOURCES identification_test.cpp moduli_fit_test.cpp size_study_cli_test.cpp
  LIBRARIES polargrain::rve_sampler)
add_dependencies(rve_sampler_tests rve_size_study)

polargrain_add_test(rve_sampler_tests
  SOURCES identification_test.cpp moduli_fit_test.cpp
  LIBRARIES polargrain::rve_sampler)

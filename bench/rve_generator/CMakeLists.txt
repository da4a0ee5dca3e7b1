polargrain_add_benchmark(rve_generator_bench
  SOURCES random_packing_bench.cpp
  LIBRARIES polargrain::rve_generator OpenMP::OpenMP_CXX)
target_compile_definitions(rve_generator_bench PRIVATE POLARGRAIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
polargrain_add_benchmark(granular_rve_bench
  SOURCES granular_rve_bench.cpp
  LIBRARIES polargrain::rve_generator)
target_compile_definitions(granular_rve_bench PRIVATE POLARGRAIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

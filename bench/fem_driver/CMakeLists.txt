polargrain_add_benchmark(fem_benchmark
  SOURCES fem_benchmark.cpp
  LIBRARIES polargrain::fem_driver)

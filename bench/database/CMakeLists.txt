polargrain_add_benchmark(database_bench
  SOURCES database_bench.cpp
  LIBRARIES polargrain::database)

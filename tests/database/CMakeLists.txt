polargrain_add_test(database_tests
  SOURCES database_test.cpp crash_test.cpp cli_test.cpp
  LIBRARIES polargrain::database)
# The CLI tests run build/bin/rvedb.
add_dependencies(database_tests rvedb)

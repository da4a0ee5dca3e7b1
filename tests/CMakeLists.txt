include(GoogleTest)
# One test folder per component; each defines its executables with polargrain_add_test.
function(polargrain_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} GTest::gtest_main polargrain_warnings)
  target_compile_definitions(${name} PRIVATE POLARGRAIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             POLARGRAIN_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

polargrain_add_component_folders(${CMAKE_CURRENT_SOURCE_DIR})
# The Python reading examples of tools/examples/ (tests/tools/CMakeLists.txt).
add_subdirectory(tools)
# Fuzzing feeders and the regression test of their findings (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

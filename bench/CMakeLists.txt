# Google Benchmark programs, one folder per component (bench/<component>/CMakeLists.txt).
function(polargrain_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} benchmark::benchmark polargrain_warnings)
endfunction()

polargrain_add_component_folders(${CMAKE_CURRENT_SOURCE_DIR})

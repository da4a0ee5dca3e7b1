# Google Benchmark programs, one folder per component (bench/<component>/CMakeLists.txt).
function(polargrain_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} benchmark::benchmark polargrain_warnings)
endfunction()

foreach(component core dem rve_generator rve_sampler database fem_driver)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()

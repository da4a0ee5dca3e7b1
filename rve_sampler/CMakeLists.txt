add_library(polargrain_rve_sampler
  identification.cpp
  moduli_fit.cpp
)
add_library(polargrain::rve_sampler ALIAS polargrain_rve_sampler)
target_link_libraries(polargrain_rve_sampler
  PUBLIC polargrain::dem polargrain::rve_generator polargrain::core
  PRIVATE polargrain_warnings)

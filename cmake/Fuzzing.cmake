# libFuzzer targets of tests/fuzz/ (docs/fuzzing.md): clang only; the whole tree is
# instrumented for coverage (fuzzer-no-link) and ASan + UBSan, the targets link libFuzzer.
if(POLARGRAIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "POLARGRAIN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

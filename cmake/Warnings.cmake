# Strict warnings on the project's own code only (third-party headers are SYSTEM includes).
add_library(polargrain_warnings INTERFACE)
target_compile_options(polargrain_warnings INTERFACE -Wall -Wextra -Werror)

if(POLARGRAIN_SANITIZE)
  # UBSan without its pointer-overflow, null and object-size checks: on Eigen code they cost
  # about 40 % of this tree's compile time (docs/design.md §5), and the errors they catch are
  # null or out-of-bounds accesses, which ASan reports too.
  add_compile_options(-fsanitize=address,undefined
                      -fno-sanitize=pointer-overflow,null,object-size
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12 reports maybe-uninitialized false positives under the sanitizers' instrumentation
  # (e.g. std::variant's move of a fully initialized struct at -O1); the Release build keeps
  # the warning an error.
  add_compile_options(-Wno-error=maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

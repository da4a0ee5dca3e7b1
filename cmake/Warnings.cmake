# Strict warnings on the project's own code only (third-party headers are SYSTEM includes).
add_library(polargrain_warnings INTERFACE)
target_compile_options(polargrain_warnings INTERFACE -Wall -Wextra -Werror)

if(POLARGRAIN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

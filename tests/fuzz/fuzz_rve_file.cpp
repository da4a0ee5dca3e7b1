// libFuzzer target: rve_file input (tests/fuzz/fuzz_inputs.hpp). A polargrain::Error is the
// expected answer to bad input; anything else aborts and is reported by libFuzzer.
#include <cstddef>
#include <cstdint>

#include "core/error.hpp"
#include "fuzz_inputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    polargrain::fuzz::feed_rve_file({data, size});
  } catch (const polargrain::Error&) {
  }
  return 0;
}

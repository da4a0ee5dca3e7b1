#pragma once
// Wall-clock seconds for the timings runs report (summary.json, benchmarks' phase splits).
#include <chrono>

namespace polargrain {

/// Wall seconds from `start` to now (steady clock: immune to system clock changes).
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace polargrain

// Wall-clock seconds for the figures a step reports (per rank, per stage).
#pragma once

#include <chrono>

namespace crust {

/// Seconds of the steady clock since `start`.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace crust

// Wall-clock timing for stage results and logs: seconds since a steady_clock time point.
#pragma once

#include <chrono>

namespace meshprep {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace meshprep

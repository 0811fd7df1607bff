// Wall-clock seconds for the terminal summaries (never written to a result file).
#pragma once

#include <chrono>

namespace pkmlab {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace pkmlab

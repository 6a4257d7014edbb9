#pragma once
// Wall-clock time of the solver's phases (the statistics and timings it reports), on the steady clock.

#include <chrono>

namespace dati::solver {

using WallClock = std::chrono::steady_clock;

/// Seconds from `start` to now.
inline double seconds_since(WallClock::time_point start) {
  return std::chrono::duration<double>(WallClock::now() - start).count();
}

}  // namespace dati::solver

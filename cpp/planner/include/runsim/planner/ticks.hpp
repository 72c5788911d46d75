/// \file ticks.hpp
/// Phase durations on the tick clock, shared by the running and the walking planner: a duration
/// must be a whole number of ticks of dt (within a relative tolerance) and is used as
/// round(T / dt) ticks.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>

namespace runsim::planner {

/// Relative tolerance of "T is a whole number of ticks".
inline constexpr double kTickTolerance = 1e-9;

/// round(T / dt) ticks.
inline int whole_ticks(double T, double dt) { return static_cast<int>(std::llround(T / dt)); }

/// Why T is not a whole number of ticks of dt (at most 1e9 of them), written into buf; nullptr
/// when it is one. For the parameters' validate() (allocates nothing, throws nothing).
inline const char* whole_ticks_error(double T, double dt, char* buf, std::size_t size) {
  const double ticks = T / dt;
  if (!(ticks < 1e9)) return "must be below 1e9 ticks of dt_s";
  const double r = std::round(ticks);
  if (std::abs(ticks - r) > kTickTolerance * std::max(1.0, r)) {
    std::snprintf(buf, size, "must be a whole number of ticks of dt_s = %g s, got %.17g s = %.12g ticks", dt, T,
                  ticks);
    return buf;
  }
  return nullptr;
}

}  // namespace runsim::planner

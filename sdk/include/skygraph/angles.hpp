// Angles in degrees, one definition for every plugin (image directions, headings, yaw).
//
//   skygraph::wrap360(-10)            // 350
//   skygraph::wrap180(270)            // -90
//   skygraph::angle_between(350, 10)  // 20
#pragma once

#include <algorithm>
#include <cmath>

namespace skygraph {

// To [0, 360); a NaN or infinite angle is 0 (an unknown direction must not poison a filter).
inline double wrap360(double a) {
  if (!std::isfinite(a)) return 0;
  a = std::fmod(a, 360.0);
  if (a < 0) a += 360.0;
  return a >= 360.0 ? a - 360.0 : a;  // -1e-17 + 360 rounds to 360
}

// To [-180, 180); NaN or infinite is 0, as for wrap360.
inline double wrap180(double a) { return std::isfinite(a) ? wrap360(a + 180.0) - 180.0 : 0.0; }

// The unsigned difference of two directions, in [0, 180].
inline double angle_between(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

}  // namespace skygraph

// The bottom camera's view of the ground, defined once: how much floor a picture shows per
// metre of altitude. The study measured its AR.Drone's bottom camera at 2.91 m across and
// 2.1 m down from 3 m (DESIGN.md); the AR.Drone 2.0's bottom stream shows the same view. The
// simulator renders with it, the vision chain turns metres into pixels with it, and
// control.follow's `view_width` defaults to it.
//
//   const double sx = sg::kBottomCamera.px_per_m_x(altitude_m, frame.image.cols);   // 219.9 at 3 m, 640 px
#pragma once

#include <algorithm>

namespace skygraph {

struct GroundView {
  double width_m = 2.91;       // floor seen across the picture ...
  double height_m = 2.1;       // ... and down it ...
  double at_altitude_m = 3.0;  // ... from this altitude (a pinhole: both scale with altitude)

  constexpr double width_per_m() const { return width_m / at_altitude_m; }  // of altitude
  // Pixels per metre of floor at `altitude_m` (below 0.3 m treated as 0.3: the drone on the ground).
  constexpr double px_per_m_x(double altitude_m, int image_width) const {
    return image_width / (width_m / at_altitude_m * std::max(altitude_m, 0.3));
  }
  constexpr double px_per_m_y(double altitude_m, int image_height) const {
    return image_height / (height_m / at_altitude_m * std::max(altitude_m, 0.3));
  }
  // The pinhole's focal lengths in pixels for a picture of this size.
  constexpr double fx(int image_width) const { return image_width * at_altitude_m / width_m; }
  constexpr double fy(int image_height) const { return image_height * at_altitude_m / height_m; }
};

inline constexpr GroundView kBottomCamera{};

}  // namespace skygraph

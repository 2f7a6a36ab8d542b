// Ground geometry on a picture whose pixels are not square. `aspect` is pixel height / width
// (packets.hpp): 1 square, about 0.75 for a 4:3 camera stretched into 16:9 (the AR.Drone 2
// bottom stream). "Square" sizes are in the picture's x pixels, as every size in a packet is.
// A ground rectangle keeps its square size while it turns; its image size does not.
//
//   cv::Size2f s = skygraph::image_size({76, 27}, 90, 0.75);   // {57, 27}: shoulders upright
//   cv::Size2f q = skygraph::square_size(cv::RotatedRect({}, s, 90), 0.75);  // {76, 27} again
//   double d = skygraph::image_direction_across(30, 0.75);     // 315.7, not 300: the stretch bends the normal
#pragma once

#include <opencv2/core.hpp>

#include <cmath>

#include "skygraph/angles.hpp"

namespace skygraph {

namespace detail {
// The ground direction (square pixels, radians) of an image direction at `angle_deg` (y down).
inline double square_angle(double angle_deg, double aspect) {
  const double a = angle_deg * CV_PI / 180;
  return std::atan2(std::sin(a) / aspect, std::cos(a));
}
// How much the picture shortens a unit ground length at square angle `psi`.
inline double stretch(double psi, double aspect) { return std::hypot(std::cos(psi), aspect * std::sin(psi)); }
}  // namespace detail

// A rectangle of `square` size whose width lies along image angle `angle_deg` (OpenCV's
// convention): its width and height as the picture shows them.
inline cv::Size2f image_size(cv::Size2f square, double angle_deg, double aspect) {
  if (aspect == 1 || !(aspect > 0)) return square;
  const double psi = detail::square_angle(angle_deg, aspect);
  return {float(square.width * detail::stretch(psi, aspect)), float(square.height * detail::stretch(psi + CV_PI / 2, aspect))};
}

// The inverse: the square size of a box the picture shows at its angle.
inline cv::Size2f square_size(const cv::RotatedRect& box, double aspect) {
  if (aspect == 1 || !(aspect > 0)) return box.size;
  const double psi = detail::square_angle(box.angle, aspect);
  return {float(box.size.width / detail::stretch(psi, aspect)), float(box.size.height / detail::stretch(psi + CV_PI / 2, aspect))};
}

// The image angle (OpenCV's, y down) of the ground perpendicular to the image direction at
// `angle_deg` (also y down), on the side a square picture's angle + 90 is: a shoulder line's
// forward (or backward), a walking direction's shoulder line.
inline double image_angle_across(double angle_deg, double aspect) {
  if (aspect == 1 || !(aspect > 0)) return angle_deg + 90;
  const double psi = detail::square_angle(angle_deg, aspect) + CV_PI / 2;
  return std::atan2(aspect * std::sin(psi), std::cos(psi)) * 180 / CV_PI;
}

// The same in targets.csv's direction convention (counter-clockwise, 90 = up), in [0, 360).
inline double image_direction_across(double direction_deg, double aspect) {
  return wrap360(-image_angle_across(-direction_deg, aspect));
}

}  // namespace skygraph

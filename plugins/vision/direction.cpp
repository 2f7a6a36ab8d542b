#include "direction.hpp"

#include <cmath>

namespace skygraph::vision {

double walking_direction(const cv::RotatedRect& b, cv::Point2f head, double min_offset, double min_elong, double prev) {
  const double w = b.size.width, h = b.size.height;
  if (w <= 0 || h <= 0) return -1;
  // Shoulder line: along the rectangle's long side (OpenCV: width at `angle`, image coords).
  double a = b.angle * CV_PI / 180;
  if (h > w) a += CV_PI / 2;
  const cv::Point2d along(std::cos(a), std::sin(a)), normal(-std::sin(a), std::cos(a));
  const cv::Point2d off(head.x - b.center.x, head.y - b.center.y);
  const double side = off.dot(normal);
  auto to_deg = [](cv::Point2d v) { return std::fmod(std::atan2(-v.y, v.x) * 180 / CV_PI + 360, 360); };
  const bool axis_ok = std::max(w, h) / std::min(w, h) >= min_elong;
  if (!axis_ok) return -1;
  if (std::abs(side) < min_offset) {
    // Head on the line: the axis is known, the side is not; take the side nearer the previous direction.
    if (prev < 0) return -1;
    const double d1 = to_deg(normal), d2 = to_deg(-normal);
    auto diff = [&](double x) { double d = std::fmod(std::abs(x - prev), 360); return std::min(d, 360 - d); };
    return diff(d1) <= diff(d2) ? d1 : d2;
  }
  return to_deg(side > 0 ? normal : -normal);
}

void Direction::process(Context& ctx) {
  Target t = ctx.get(kTarget);
  if (t.present) {
    const double d = walking_direction(t.body, t.head.center, param(kMinOffset), param(kMinElongation), last_);
    if (d >= 0) last_ = d;
  }
  t.direction_deg = last_ >= 0 ? last_ : 0;
  ctx.emit(kOut, t);
}

}  // namespace skygraph::vision

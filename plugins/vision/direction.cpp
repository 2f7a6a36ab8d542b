#include "direction.hpp"

#include <algorithm>
#include <cmath>

#include "colour.hpp"

namespace skygraph::vision {

namespace {
// An image vector's direction in the targets.csv convention: 0 = +x, 90 = up, [0, 360).
double image_deg(cv::Point2d v) { return wrap360(std::atan2(-v.y, v.x) * 180 / CV_PI); }
}  // namespace

double walking_direction(const cv::RotatedRect& b, cv::Point2f head, double min_offset, double min_elong, double prev,
                         double aspect) {
  const cv::Size2f ground = square_size(b, aspect);  // elongation is the body's, not the stretch's
  const double w = ground.width, h = ground.height;
  if (w <= 0 || h <= 0) return -1;
  // Shoulder line: along the rectangle's long side (OpenCV: width at `angle`, image coords).
  double a = b.angle * CV_PI / 180;
  if (h > w) a += CV_PI / 2;
  cv::Point2d normal(-std::sin(a), std::cos(a));
  if (aspect != 1) {  // the walking direction is across the shoulders on the ground
    const double n = image_angle_across(a * 180 / CV_PI, aspect) * CV_PI / 180;
    normal = cv::Point2d(std::cos(n), std::sin(n));
  }
  const cv::Point2d off(head.x - b.center.x, head.y - b.center.y);
  const double side = off.dot(normal);
  const bool axis_ok = std::max(w, h) / std::min(w, h) >= min_elong;
  if (!axis_ok) return -1;
  if (std::abs(side) < min_offset) {
    // Head on the line: the axis is known, the side is not; take the side nearer the previous direction.
    if (prev < 0) return -1;
    const double d1 = image_deg(normal), d2 = image_deg(-normal);
    return angle_between(d1, prev) <= angle_between(d2, prev) ? d1 : d2;
  }
  return image_deg(side > 0 ? normal : -normal);
}

double fuse_directions(double shape, double motion, double w) {
  if (motion < 0 || w <= 0) return shape;
  if (shape < 0) return motion;
  if (angle_between(shape, motion) > 90) shape = wrap360(shape + 180);  // the head test chose the wrong side
  const double a = shape * CV_PI / 180, b = motion * CV_PI / 180;
  const double x = (1 - w) * std::cos(a) + w * std::cos(b), y = (1 - w) * std::sin(a) + w * std::sin(b);
  return wrap360(std::atan2(y, x) * 180 / CV_PI);
}

double Direction::motion_direction(Context& ctx, const Target& t) {
  const Frame* f = ctx.try_get(kFrame);
  const DroneState* s = ctx.try_get(kState);
  if (!f || f->image.empty() || (!s && !param(kStaticCamera))) return -1;
  const double alt = s ? s->altitude_m : 3.0;
  const double sx = px_per_m(alt, f->image.cols), sy = px_per_m_y(alt, f->image.rows);
  if (s) ego_.step(*s, f->time_s, f->image.size());
  if (!t.present) {
    ground_.clear();
    return -1;
  }
  ground_.emplace_back(f->time_s, cv::Point2d(t.body.center) + ego_.total());
  while (int(ground_.size()) > param(kMotionFrames)) ground_.pop_front();
  if (int(ground_.size()) < param(kMotionFrames)) return -1;
  const cv::Point2d d = ground_.back().second - ground_.front().second;
  const double span = ground_.back().first - ground_.front().first;
  if (span <= 0 || std::hypot(d.x / sx, d.y / sy) < param(kMinSpeed) * span) return -1;
  return image_deg(d);
}

double Direction::motion_weight(double shape, double motion) {
  const double w = param(kMotionWeight);
  if (!param(kAdaptive) || w <= 0) return w;  // 0: the study's shape alone, motion not even for the side
  // About a stride (a second): the shoulder line swings with the gait, slower than a frame.
  constexpr double kMemory = 0.03;
  const size_t n = size_t(param(kJitterFrames));
  auto learn = [&](std::deque<double>& seen, double& jitter, double now) {
    seen.push_back(now);
    if (seen.size() > n + 1) seen.pop_front();
    if (seen.size() == n + 1 && now >= 0 && seen.front() >= 0) {
      const double d = angle_between(now, seen.front());
      jitter = jitter < 0 ? d * d : (1 - kMemory) * jitter + kMemory * d * d;
    }
  };
  learn(shapes_, shape_jitter_, shape);
  learn(motions_, motion_jitter_, motion);
  if (shape_jitter_ < 0 || motion_jitter_ < 0) return w;
  constexpr double kFloor = 1.0;  // deg^2: two steady cues share evenly, not by their rounding
  // Only ever more motion: a steady shoulder line can still be steadily off (tune
  // outdoors_3m_one_r1: shape 10 deg off, jitter 11; motion 6 off, jitter 13).
  return std::max(w, (shape_jitter_ + kFloor) / (shape_jitter_ + motion_jitter_ + 2 * kFloor));
}

void Direction::process(Context& ctx) {
  Target t = ctx.get(kTarget);
  const double motion = motion_direction(ctx, t);
  if (t.present) {
    double shape = walking_direction(t.body, t.head.center, param(kMinOffset), param(kMinElongation), last_, t.pixel_aspect);
    const cv::Point2d ahead(t.head.center.x - t.body.center.x, t.head.center.y - t.body.center.y);
    if (cv::norm(ahead) >= param(kMinOffset))
      shape = fuse_directions(shape, image_deg(ahead), param(kHeadWeight));
    const double d = fuse_directions(shape, motion, motion_weight(shape, motion));
    if (d >= 0) last_ = d;
  } else {
    shapes_.clear(), motions_.clear();  // the jitters stay: they describe this person
  }
  t.direction_deg = last_ >= 0 ? last_ : 0;
  ctx.emit(kOut, t);
}

}  // namespace skygraph::vision

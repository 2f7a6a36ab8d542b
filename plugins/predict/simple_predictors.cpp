#include "simple_predictors.hpp"

#include <cmath>

#include "kalman.hpp"

namespace skygraph::predict {

namespace {
bool usable(const Target& t) {
  return t.present && std::isfinite(t.body.center.x) && std::isfinite(t.body.center.y) && std::isfinite(t.direction_deg);
}
Prediction predicted(cv::Point2f at, double dir, cv::Point2f v, bool only) {
  Prediction p;
  p.position = at + v;
  p.direction_deg = dir;
  p.velocity = v;
  p.predicted_only = only;
  return p;
}
// `to` moved by `d`, head and body together.
Target shifted(const Target& from, cv::Point2f d) {
  Target t = from;
  t.body.center += d;
  t.head.center += d;
  return t;
}
}  // namespace

void NoPredictor::process(Context& ctx) {
  const Target& in = ctx.get(kTarget);
  Target out = in;
  if (usable(in)) {
    last_ = in, seen_ = true;
  } else if (seen_) {
    out = last_;
    out.present = false, out.missing = in.missing;
  }
  ctx.emit(kOut, out);
  if (seen_) ctx.emit(kPrediction, predicted(last_.body.center, last_.direction_deg, {0, 0}, !usable(in)));
}

void ConstantVelocityPredictor::process(Context& ctx) {
  const Target& in = ctx.get(kTarget);
  const bool seen = usable(in);
  if (seen) {
    seen_.push_back(in);
    while (int(seen_.size()) > param(kFrames)) seen_.pop_front();
    if (seen_.size() >= 2) {
      const double n = double(seen_.size() - 1);
      velocity_ = (seen_.back().body.center - seen_.front().body.center) / float(n);
      turn_ = wrap180(seen_.back().direction_deg - seen_.front().direction_deg) / n;
    }
    last_ = in;
  } else {
    seen_.clear();  // after a loss the old motion says little about the new one
    if (in.missing > param(kMaxPredict)) velocity_ = {0, 0}, turn_ = 0;
    if (last_.body.size.area() > 0) {
      last_ = shifted(last_, velocity_);
      last_.direction_deg = wrap360(last_.direction_deg + turn_);
    }
  }
  Target out = seen ? in : last_;
  out.present = in.present && seen;
  out.missing = in.missing;
  ctx.emit(kOut, out);
  if (last_.body.size.area() > 0)
    ctx.emit(kPrediction, predicted(last_.body.center, wrap360(last_.direction_deg + turn_), velocity_, !seen));
}

}  // namespace skygraph::predict

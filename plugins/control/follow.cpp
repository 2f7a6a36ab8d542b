#include "follow.hpp"

#include <algorithm>
#include <cmath>

namespace skygraph::control {

namespace {
double wrap180(double a) {
  a = std::fmod(a + 180, 360);
  return (a < 0 ? a + 360 : a) - 180;
}
bool finite(cv::Point2f p) { return std::isfinite(p.x) && std::isfinite(p.y); }
}  // namespace

double FollowController::stick(double v, double vmin, double vmax, double dz) {
  if (!std::isfinite(v)) return 0;
  const double a = std::abs(v);
  if (a < vmin / 2) return 0;  // slower than the drone can fly: hold instead
  const double c = dz + (1 - dz) * std::clamp((a - vmin) / std::max(vmax - vmin, 1e-9), 0.0, 1.0);
  return std::copysign(std::min(c, 1.0), v);
}

Command FollowController::decide(const Target* tp, const Prediction* p, const DroneState* s, cv::Size img) {
  Command c;
  const bool flying = s ? s->flying : true;
  const double alt = s && std::isfinite(s->altitude_m) && s->altitude_m > 0.1 ? s->altitude_m : param(kAltitude);
  if (!flying) {
    // Level-triggered like the drone's REF: ask until it flies; after a landing, stay down.
    if (landing_ || took_off_ || !param(kTakeoff)) {
      c.state = "landed";
      return c;
    }
    c.action = Command::Action::takeoff;
    c.state = "takeoff";
    return c;
  }
  if (s) took_off_ = true;  // seen flying (without a state input the drone is taken to be flying)
  if (landing_ || (s && s->battery_pct < param(kMinBattery))) {
    landing_ = true;
    c.action = Command::Action::land;
    c.state = "land";
    return c;
  }
  const double m_per_px = param(kViewWidth) * alt / img.width, fps = param(kFps);
  const double vmax = param(kTopSpeed), dz = param(kDeadZone);
  const cv::Point2f centre(img.width / 2.f, img.height / 2.f);
  auto translate = [&](cv::Point2f at, cv::Point2f vel_px) {
    // Image right = drone right (roll +); image down = behind the drone (pitch + = back).
    const cv::Point2d e = cv::Point2d(at - centre) * m_per_px;
    // The target's image velocity is relative to the moving drone: its ground velocity adds the
    // drone's own (navdata vy = image right, vx = image up). Without it a follower that keeps
    // pace sees no motion and slows down, lagging a fast walker out of view.
    cv::Point2d own(0, 0);
    if (param(kAddOwnVelocity) && s && std::isfinite(s->vx_mps) && std::isfinite(s->vy_mps)) own = {s->vy_mps, -s->vx_mps};
    const cv::Point2d ff = (cv::Point2d(vel_px) * m_per_px * fps + own) * param(kFeedForward);
    const cv::Point2d v = e / param(kResponse) + ff;
    c.roll = float(stick(v.x, param(kLateral) / 100, vmax, dz));
    c.pitch = float(stick(v.y, param(kForward) / 100, vmax, dz));
  };
  auto hold_altitude = [&](double want) {
    c.gaz = float(stick((want - alt) / param(kResponse), param(kVertical) / 100, param(kTopVz), dz));
  };
  if (!tp) {
    c.state = "acquire";
    hold_altitude(param(kAltitude));
    if (c.gaz == 0) c.action = Command::Action::hover;
    return c;
  }
  const Target& t = *tp;
  const bool seen = t.present && t.missing == 0 && finite(t.body.center);
  const cv::Point2f vel = p && finite(p->velocity) ? p->velocity : cv::Point2f(0, 0);
  if (seen) {
    rises_ = 0, waited_ = 0, search_alt_ = 0;
    const float dist = float(cv::norm(t.body.center - centre));
    const double turn = std::isfinite(t.direction_deg) ? wrap180(t.direction_deg - 90) : 0;  // 90 = image up = forward
    translate(dist >= param(kThPos) ? t.body.center : centre, vel);
    hold_altitude(param(kAltitude));
    if (std::abs(turn) >= param(kThAngle)) {
      // Counter-clockwise error: yaw left (negative is counter-clockwise on the AR.Drone).
      c.yaw = float(-stick(turn / param(kYawResponse), param(kYaw), param(kTopYaw), dz));
      c.state = "rotate";
    } else {
      c.state = dist >= param(kThPos) ? "center" : "hover";
    }
    if (c.state == "hover" && c.roll == 0 && c.pitch == 0 && c.gaz == 0) c.action = Command::Action::hover;
    return c;
  }
  if (t.missing < param(kThN)) {
    c.state = "chase";
    if (p && finite(p->position)) translate(p->position, vel);
    else c.action = Command::Action::hover;
    return c;
  }
  // Searching: rise a step, look for search_frames, rise again; land when out of rises.
  if (search_alt_ == 0) search_alt_ = alt;
  if (alt < search_alt_ - 0.1) {
    c.state = "rise";
    hold_altitude(search_alt_);
    return c;
  }
  if (++waited_ < param(kSearchFrames)) {
    c.state = "search";
    c.action = Command::Action::hover;
    return c;
  }
  waited_ = 0;
  if (rises_ >= param(kMaxRises) || search_alt_ + param(kRiseStep) > param(kMaxAltitude)) {
    landing_ = true;
    c.action = Command::Action::land;
    c.state = "land";
    return c;
  }
  ++rises_;
  search_alt_ += param(kRiseStep);
  c.state = "rise";
  hold_altitude(search_alt_);
  return c;
}

void FollowController::process(Context& ctx) {
  const Frame* f = ctx.try_get(kFrame);
  const cv::Size img = f && !f->image.empty() ? f->image.size() : cv::Size(param(kWidth), param(kHeight));
  if (const Target* t = ctx.try_get(kTarget)) target_ = *t;
  Command c = decide(target_ ? &*target_ : nullptr, ctx.try_get(kPrediction), ctx.try_get(kState), img);
  // Sticks move by at most max_step per tick, always inside [-1, 1], never NaN.
  const float step = float(param(kMaxStep));
  auto limit = [&](float want, float was) {
    if (!std::isfinite(want)) want = 0;
    return std::clamp(std::clamp(want, was - step, was + step), -1.f, 1.f);
  };
  c.roll = limit(c.roll, last_.roll), c.pitch = limit(c.pitch, last_.pitch);
  c.gaz = limit(c.gaz, last_.gaz), c.yaw = limit(c.yaw, last_.yaw);
  if (c.action != Command::Action::none) c.roll = c.pitch = c.gaz = c.yaw = 0;  // takeoff/land/hover carry no sticks
  last_ = c;
  ctx.emit(kCommand, c);
}

}  // namespace skygraph::control

SKYGRAPH_PLUGIN(skygraph::control::FollowController)

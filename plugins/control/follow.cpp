#include "follow.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

namespace skygraph::control {

namespace {
bool finite(cv::Point2f p) { return std::isfinite(p.x) && std::isfinite(p.y); }
constexpr const char* kAxes[4] = {"lateral", "forward", "vertical", "yaw"};

// A `skygraph calibrate` profile: per axis gain, dead_zone, lag (and the measured points).
std::array<SpeedLoop::Prior, 4> read_profile(const std::string& file, std::array<SpeedLoop::Prior, 4> p) {
  YAML::Node root;
  auto fail = [&](const YAML::Node& n, const std::string& key, const std::string& msg) {
    const auto m = n.Mark();
    throw Error(file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": " + key + ": " + msg);
  };
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw Error("control.follow: cannot read profile '" + file + "'");
  } catch (const YAML::ParserException& e) {
    throw Error(file + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) throw Error(file + ":1:1: a speed profile is a map of lateral/forward/vertical/yaw");
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    const auto* axis = std::find(std::begin(kAxes), std::end(kAxes), k);
    if (axis == std::end(kAxes)) {
      if (k == "drone" || k == "host" || k == "date" || k == "altitude") continue;  // provenance
      fail(kv.first, k, "unknown key (lateral, forward, vertical, yaw)");
    }
    SpeedLoop::Prior& a = p[size_t(axis - std::begin(kAxes))];
    if (!kv.second.IsMap()) fail(kv.second, k, "must be a map { gain, dead_zone, lag, min_speed, points }");
    a.min_speed = 0;  // a profile's curve replaces the prior's shape
    for (const auto& f : kv.second) {
      const std::string fk = f.first.Scalar(), where = k + "." + fk;
      if (fk == "points") continue;
      double v = 0;
      try {
        v = f.second.as<double>();
      } catch (const YAML::Exception&) {
        fail(f.second, where, "expects a number");
      }
      if (fk == "gain") {
        if (!(v > 0 && v < 1000)) fail(f.second, where, "must be in (0, 1000)");
        a.gain = v;
      } else if (fk == "dead_zone") {
        if (!(v >= 0 && v <= 0.5)) fail(f.second, where, "must be in [0, 0.5]");
        a.dead_zone = v;
      } else if (fk == "lag") {
        if (!(v >= 0 && v <= 10)) fail(f.second, where, "must be in [0, 10] s");
        a.lag_s = v;
      } else if (fk == "min_speed") {
        if (!(v >= 0 && v < 1000)) fail(f.second, where, "must be in [0, 1000)");
        a.min_speed = v;
      } else {
        fail(f.first, where, "unknown key (gain, dead_zone, lag, min_speed, points)");
      }
    }
  }
  return p;
}
}  // namespace

SpeedLoop::SpeedLoop(Prior p) : prior_(p) {
  theta_[0] = std::max(0.0, p.min_speed), theta_[1] = p.gain;
  P0_[0] = std::pow(std::max(0.5 * p.min_speed, 0.05 * p.gain), 2), P0_[1] = std::pow(0.5 * p.gain, 2);
  P_[0][0] = P0_[0], P_[1][1] = P0_[1];
}

double SpeedLoop::stick(double want, double measured, double dt, const Tuning& t) {
  if (!std::isfinite(want)) want = 0;
  if (!(dt > 0)) return last_;  // no time passed (a repeated timestamp): nothing new to do
  dt = std::min(dt, 0.5);
  const bool known = std::isfinite(measured);
  // Learn from the stick past the dead zone, lagged as the drone lags it, against the speed it
  // brought; only while both are clearly non-zero and agree in sign (not while braking).
  const double past = std::copysign(std::max(0.0, std::abs(last_) - prior_.dead_zone), last_);
  // The lag bank sees the stick as the model shapes it, in units of full stick: a curve drone's
  // smallest stick already moves it at min_speed, and a raised tilt limit (scale) moves it faster.
  // (Not the model's speed itself: the gain, learnt at the prior's lag, would bias the lag.)
  if (known) fit_lag(past == 0 ? 0 : std::copysign(scaled_ * (theta_[0] / theta_[1] + std::abs(past)), past), measured, dt);
  lagged_ += (past - lagged_) * (1 - std::exp(-dt / std::max(prior_.lag_s, 0.05)));
  if (known && t.adapt > 0 && std::abs(lagged_) > 0.02 && measured * lagged_ > 0) {
    // Recursive least squares on |v| = min_speed + gain |x|, forgetting at `adapt` per second;
    // the covariance never grows past its prior (no wind-up while one stick is held).
    const double phi[2] = {1, std::abs(lagged_)}, y = std::abs(measured), lambda = std::exp(-t.adapt * dt);
    const double Pphi[2] = {P_[0][0] * phi[0] + P_[0][1] * phi[1], P_[1][0] * phi[0] + P_[1][1] * phi[1]};
    const double denom = lambda + phi[0] * Pphi[0] + phi[1] * Pphi[1];
    const double k[2] = {Pphi[0] / denom, Pphi[1] / denom};
    const double err = y - (theta_[0] + theta_[1] * phi[1]);
    theta_[0] += k[0] * err, theta_[1] += k[1] * err;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) P_[i][j] = (P_[i][j] - k[i] * Pphi[j]) / lambda;
    for (int i = 0; i < 2; ++i)
      if (P_[i][i] > P0_[i]) {
        const double c = std::sqrt(P0_[i] / P_[i][i]);
        for (int j = 0; j < 2; ++j) P_[i][j] *= c, P_[j][i] *= c;
      }
    // Sticks held in a narrow band for minutes make the two regressors nearly collinear, and the
    // rounding of the update then leaves P indefinite: the estimate ran away after 14 minutes of
    // a steady walk. Keep P symmetric and positive definite (2x2: positive diagonal, |correlation| < 1).
    if (!(P_[0][0] > 0) || !(P_[1][1] > 0)) P_[0][0] = P0_[0], P_[1][1] = P0_[1], P_[0][1] = P_[1][0] = 0;
    const double bound = 0.99 * std::sqrt(P_[0][0] * P_[1][1]);
    P_[0][1] = P_[1][0] = std::clamp(0.5 * (P_[0][1] + P_[1][0]), -bound, bound);
    theta_[0] = std::clamp(theta_[0], 0.0, 0.8 * theta_[1] + 1e-9);
    theta_[1] = std::clamp(theta_[1], prior_.gain / t.range, prior_.gain * t.range);
  }
  // The inverse: no stick for a speed the drone cannot fly this slowly (under half its minimum).
  const double err = known ? want - measured : 0;
  const double w = std::abs(want + t.kp * err);
  double u = w < 0.5 * theta_[0] || w < 1e-3 ? 0 : std::max(0.0, w - theta_[0]) / theta_[1] + 1e-3;
  u = std::copysign(u, want + t.kp * err) + integral_;
  if (std::abs(u) < 1) integral_ = std::clamp(integral_ + t.ki * err / theta_[1] * dt, -0.5, 0.5);  // no wind-up at full stick
  u = std::abs(u) < 1e-3 ? 0 : std::copysign(std::min(1.0, prior_.dead_zone + std::abs(u)), u);
  last_ = u;
  return u;
}

void SpeedLoop::fit_lag(double stick, double measured, double dt) {
  const double forget = std::exp(-dt / 8.0);
  svv_ = forget * svv_ + measured * measured;
  for (size_t k = 0; k < kLags.size(); ++k) {
    LagFit& f = lags_[k];
    f.x += (stick - f.x) * (1 - std::exp(-dt / kLags[k]));
    f.sxx = forget * f.sxx + f.x * f.x, f.sxv = forget * f.sxv + f.x * measured;
  }
}

double SpeedLoop::lag() const {
  // Residual of each lag's fit v = g x: svv - sxv^2 / sxx (g > 0 only). Too little stick
  // (under ~1 s of a tenth of full stick) or a fit that explains under half the speeds' energy
  // (wind, a hover's own pull, a turn) tells nothing: the prior.
  double best = INFINITY, lag = prior_.lag_s;
  for (size_t k = 0; k < kLags.size(); ++k) {
    const LagFit& f = lags_[k];
    if (f.sxx < 0.3 || f.sxv <= 0) continue;
    const double residual = svv_ - f.sxv * f.sxv / f.sxx;
    if (residual < best) best = residual, lag = kLags[k];
  }
  return best < 0.5 * svv_ ? lag : prior_.lag_s;
}

void SpeedLoop::scale(double f) {
  if (!(f > 0) || !std::isfinite(f)) return;
  theta_[0] *= f, theta_[1] *= f, prior_.gain *= f, prior_.min_speed *= f, scaled_ *= f;
  for (int i = 0; i < 2; ++i) {
    P0_[i] *= f * f;
    for (int j = 0; j < 2; ++j) P_[i][j] *= f * f;
  }
  integral_ /= f;
}

// ---- the target on the ground -------------------------------------------------------------

cv::Point2d GroundTrack::to_ground(cv::Point2d b, double yaw) {
  // A fixed ground point seen from a drone turning clockwise at w moves by (w y, -w x) in the
  // body frame (x right, y back): the ground frame is the body frame turned by the heading.
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * b.x - s * b.y, s * b.x + c * b.y};
}

cv::Point2d GroundTrack::to_body(cv::Point2d g, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * g.x + s * g.y, -s * g.x + c * g.y};
}

void GroundTrack::move(cv::Point2d own_body, double yaw, double dt) {
  if (std::isfinite(own_body.x) && std::isfinite(own_body.y) && std::isfinite(yaw) && dt > 0) odo_ += to_ground(own_body, yaw) * dt;
}

void GroundTrack::observe(double t, cv::Point2d offset_body, double yaw) {
  if (!std::isfinite(offset_body.x) || !std::isfinite(offset_body.y) || !std::isfinite(yaw) || !std::isfinite(t)) return;
  const cv::Point2d p = odo_ + to_ground(offset_body, yaw);
  // Far from where the track expected him (another person taken, a redetection): a new track.
  // A walker who outran the drone may be seen again further along his line than the horizon
  // expected him (it stops max_gap_s on): then the sightings across the gap give his speed at
  // once (a new track knows none for window_s: the chase slowed and lost him again). Only then:
  // within the horizon a same-clothes walker crossing is as near, and his blend turned chases.
  bool across = false;
  if (!seen_.empty()) {
    const auto& [t0, p0] = seen_.back();
    const cv::Point2d v = velocity();
    const cv::Point2d stop = p0 + v * std::min(t - t0, max_gap_s), line = v * std::max(t - t0 - max_gap_s, 0.0);
    const double along = line.dot(line) > 0 ? std::clamp((p - stop).dot(line) / line.dot(line), 0.0, 1.0) : 0.0;
    across = cv::norm(p - stop) > 1.0 && cv::norm(p - (stop + line * along)) <= 1.0;
    if (t < t0 || (cv::norm(p - stop) > 1.0 && !across)) seen_.clear();
  }
  if (across) seen_.erase(seen_.begin(), seen_.end() - 1);  // the last sighting before the gap anchors the new ones
  anchored_ = across || (anchored_ && !seen_.empty());
  seen_.emplace_back(t, p);
  // Anchored, the window keeps the anchor until the new sightings span it on their own.
  if (anchored_ && seen_.size() > 2 && t - seen_[1].first >= window_s) anchored_ = false;
  while (!anchored_ && seen_.size() > 2 && t - seen_.front().first > window_s) seen_.pop_front();
}

cv::Point2d GroundTrack::velocity() const {
  const double span = seen_.empty() ? 0 : seen_.back().first - seen_.front().first;
  if (span < 0.2 || (seen_.size() < 3 && !anchored_)) return {0, 0};  // two sightings: across a gap only
  // Least-squares slope of x(t) and y(t).
  double mt = 0;
  cv::Point2d mp(0, 0);
  for (const auto& [t, p] : seen_) mt += t, mp += p;
  mt /= double(seen_.size()), mp *= 1.0 / double(seen_.size());
  double stt = 0;
  cv::Point2d stp(0, 0);
  for (const auto& [t, p] : seen_) stt += (t - mt) * (t - mt), stp += (p - mp) * (t - mt);
  cv::Point2d v = stp * (1 / stt);
  const double speed = cv::norm(v), fastest = 3.0;  // a person walks or jogs
  return speed > fastest ? v * (fastest / speed) : v;
}

cv::Point2d GroundTrack::offset_at(double t, double yaw) const {
  if (seen_.empty()) return {NAN, NAN};
  const double ahead = std::clamp(t - seen_.back().first, 0.0, max_gap_s);
  return to_body(seen_.back().second + velocity() * ahead - odo_, yaw);
}

const char* FollowController::name(Mode m) {
  switch (m) {
    case Mode::landed: return "landed";
    case Mode::takeoff: return "takeoff";
    case Mode::acquire: return "acquire";
    case Mode::rotate: return "rotate";
    case Mode::center: return "center";
    case Mode::hover: return "hover";
    case Mode::chase: return "chase";
    case Mode::rise: return "rise";
    case Mode::search: return "search";
    case Mode::land: return "land";
  }
  return "?";
}

double FollowController::stick(double v, double vmin, double vmax, double dz) {
  if (!std::isfinite(v)) return 0;
  const double a = std::abs(v);
  if (a < vmin / 2) return 0;  // slower than the drone can fly: hold instead
  const double c = dz + (1 - dz) * std::clamp((a - vmin) / std::max(vmax - vmin, 1e-9), 0.0, 1.0);
  return std::copysign(std::min(c, 1.0), v);
}

void FollowController::open(const RunInfo& run) {
  // Without a profile the loops start from the study's curve (eq. 37): its minimum speeds at the
  // smallest stick, top_speed (top_vz, top_yaw) at full; speed_gain > 0 starts from a line instead.
  const double dz = param(kDeadZone);
  auto curve = [&](double min_speed, double top, double lag) {
    if (param(kSpeedGain) > 0 && lag > 0.4) return SpeedLoop::Prior{param(kSpeedGain), dz, lag, 0};
    return SpeedLoop::Prior{std::max(top - min_speed, 0.05 * top) / (1 - dz), dz, lag, min_speed};
  };
  std::array<SpeedLoop::Prior, 4> p{curve(param(kLateral) / 100, param(kTopSpeed), 0.5), curve(param(kForward) / 100, param(kTopSpeed), 0.5),
                                    curve(param(kVertical) / 100, param(kTopVz), 0.3), curve(param(kYaw), param(kTopYaw), 0.3)};
  if (!param(kProfile).empty()) p = read_profile(run.input_file(param(kProfile)).string(), p);
  for (size_t i = 0; i < 4; ++i) loops_[i] = SpeedLoop(p[i]);
  tilt_ = param(kTiltLimit), short_s_ = 0, tilt_raised_ = false;
  ground_.max_gap_s = param(kTrackHorizon);
}

// ---- transitions: all of them ------------------------------------------------------------

FollowController::Mode FollowController::next_mode(const Now& n) {
  if (!n.flying) {
    // Level-triggered like the drone's REF: ask until it flies; after a landing, stay down.
    return landing_ || took_off_ || !param(kTakeoff) ? Mode::landed : Mode::takeoff;
  }
  if (n.state) took_off_ = true;  // seen flying (without a state input the drone is taken to be flying)
  if (landing_ || (n.state && n.state->battery_pct < param(kMinBattery))) return landing_ = true, Mode::land;
  if (!n.target) return Mode::acquire;
  if (n.seen) {
    rises_ = 0, waited_ = 0, search_alt_ = 0;
    const Target& t = *n.target;
    const double turn = std::isfinite(t.direction_deg) ? wrap180(t.direction_deg - 90) : 0;  // 90 = image up = forward
    if (std::abs(turn) >= param(kThAngle)) return Mode::rotate;
    const cv::Point2f centre(n.image.width / 2.f, n.image.height / 2.f);
    return cv::norm(t.body.center - centre) >= param(kThPos) ? Mode::center : Mode::hover;
  }
  if (n.target->missing < param(kThN)) return Mode::chase;
  // Searching: rise a step, look for search_frames, rise again; land when out of rises.
  if (search_alt_ == 0) search_alt_ = n.altitude;
  if (n.altitude < search_alt_ - 0.1) return Mode::rise;
  if (++waited_ < param(kSearchFrames)) return Mode::search;
  waited_ = 0;
  if (rises_ >= param(kMaxRises) || search_alt_ + param(kRiseStep) > param(kMaxAltitude)) return landing_ = true, Mode::land;
  ++rises_;
  search_alt_ += param(kRiseStep);
  return Mode::rise;
}

// ---- one function per mode ---------------------------------------------------------------

Command FollowController::act(Mode m, const Now& n) {
  Command c;
  switch (m) {
    case Mode::landed: break;
    case Mode::takeoff: c = takeoff(n); break;
    case Mode::acquire: c = acquire(n); break;
    case Mode::rotate:
    case Mode::center:
    case Mode::hover: c = follow(n); break;
    case Mode::chase: c = chase(n); break;
    case Mode::rise: c = rise(n); break;
    case Mode::search: c = search(n); break;
    case Mode::land: c = land(n); break;
  }
  c.state = name(m);
  return c;
}

Command FollowController::takeoff(const Now&) {
  Command c;
  c.action = Command::Action::takeoff;
  return c;
}

Command FollowController::land(const Now&) {
  Command c;
  c.action = Command::Action::land;
  return c;
}

Command FollowController::acquire(const Now& n) {
  Command c;
  fly(c, n, 0, 0, climb_to(work_alt_, n), 0);
  if (c.gaz == 0) c.action = Command::Action::hover;
  return c;
}

Command FollowController::follow(const Now& n) {
  Command c;
  const Target& t = *n.target;
  const cv::Point2f centre(n.image.width / 2.f, n.image.height / 2.f);
  const cv::Point2f vel = n.prediction && finite(n.prediction->velocity) ? n.prediction->velocity : cv::Point2f(0, 0);
  double cw = 0;
  if (mode_ == Mode::rotate) {
    // Counter-clockwise error: yaw left (negative is counter-clockwise on the AR.Drone).
    const double turn = std::isfinite(t.direction_deg) ? wrap180(t.direction_deg - 90) : 0;
    cw = -turn / param(kYawResponse);
    // Turning swings an off-centre target round the centre, faster the further out it is: with
    // the speed loop, turn fully only once the target is near the centre (the open loop: always).
    const double off = cv::norm(t.body.center - centre) / (0.5 * std::min(n.image.width, n.image.height));
    if (param(kSpeedLoop)) cw *= std::clamp(1.5 - off * 1.5, 0.0, 1.0);
    // Almost over the person: turn only as much as they walk (standing: hold the heading).
    if (param(kCalmRadius) > 0 && cv::norm(offset_m(n, t.body.center)) < param(kCalmRadius)) {
      const cv::Point2d walk = param(kGroundTrack) ? ground_.velocity_body(yaw_rad(n)) : image_velocity(n, t.body.center, vel);
      cw *= std::clamp(cv::norm(walk) / param(kCalmSpeed), 0.0, 1.0);
    }
    if (!param(kSpeedLoop)) cw = cw == 0 ? 0 : stick(cw, param(kYaw), param(kTopYaw), param(kDeadZone)) * param(kTopYaw);
  }
  const cv::Point2f at = mode_ == Mode::hover ? centre : t.body.center;
  const cv::Point2d ground = param(kGroundTrack) ? ground_.velocity_body(yaw_rad(n)) : image_velocity(n, at, vel);
  const cv::Point2d want = translate(c, n, offset_m(n, at), ground, cw);
  // Centred over a target that stands still: the firmware's own position hold does it best.
  const bool still = param(kSpeedLoop) ? cv::norm(want) < 0.1 && std::abs(n.altitude - work_alt_) < 0.05
                                       : c.roll == 0 && c.pitch == 0 && c.gaz == 0 && c.yaw == 0;
  if (mode_ == Mode::hover && still) c.action = Command::Action::hover;
  return c;
}

Command FollowController::chase(const Now& n) {
  Command c;
  const Prediction* p = n.prediction;
  if (param(kGroundTrack) && ground_.tracking(n.t)) {
    // Where he walks on the ground, whatever the drone did meanwhile.
    const double yaw = yaw_rad(n);
    translate(c, n, ground_.offset_at(n.t, yaw), ground_.velocity_body(yaw), 0, false, param(kChaseFeedForward));
  } else if (p && finite(p->position)) {
    const cv::Point2f vel = finite(p->velocity) ? p->velocity : cv::Point2f(0, 0);
    translate(c, n, offset_m(n, p->position), image_velocity(n, p->position, vel), 0, false);
  } else {
    c.action = Command::Action::hover;
  }
  return c;
}

Command FollowController::rise(const Now& n) {
  Command c;
  const cv::Point2d v = toward_last_place(n);
  fly(c, n, v.x, v.y, climb_to(search_alt_, n), 0);
  return c;
}

Command FollowController::search(const Now& n) {
  Command c;
  const cv::Point2d v = toward_last_place(n);
  if (cv::norm(v) < 0.1) c.action = Command::Action::hover;  // over it (or nowhere known): the firmware holds
  else fly(c, n, v.x, v.y, 0, 0);
  return c;
}

cv::Point2d FollowController::toward_last_place(const Now& n) {
  // A search looks where he was going: the ground track's expected place (it stops moving
  // track_horizon after the last sighting), reached without overshoot. A walker that outran the chase
  // is then near the middle of a view that widens as the search rises; without a track, hold.
  if (!param(kGroundTrack) || !param(kSpeedLoop) || !ground_.known()) return {0, 0};
  const double yaw = yaw_rad(n);
  const cv::Point2d e = ground_.offset_at(n.t, yaw);
  // While the expected place still walks on (track_horizon), keep his pace on top of the approach.
  const cv::Point2d walk = ground_.tracking(n.t) ? ground_.velocity_body(yaw) * param(kChaseFeedForward) : cv::Point2d(0, 0);
  if (!std::isfinite(e.x) || !std::isfinite(e.y) || (cv::norm(e) < 0.15 && cv::norm(walk) < 0.1)) return {0, 0};
  return approach(e) + walk;
}

cv::Point2d FollowController::approach(cv::Point2d e) const {
  // Close the gap no faster than the drone can stop at the end of it (v = sqrt(2 a d)): a drone
  // whose speed lags its stick would otherwise arrive fast and overshoot.
  cv::Point2d v = e / response_s_;
  const double limit = std::sqrt(2 * param(kBrake) * cv::norm(e));
  if (cv::norm(v) > limit) v *= limit / cv::norm(v);
  return v;
}

// ---- speeds to sticks --------------------------------------------------------------------

double FollowController::climb_to(double want, const Now& n) const {
  const double v = (want - n.altitude) / param(kResponse);
  if (!param(kSpeedLoop)) return v;
  // Dead band of 5 cm: the altimeter's noise is not worth chasing.
  return std::abs(want - n.altitude) < 0.05 ? 0 : std::clamp(v, -param(kClimbRate), param(kClimbRate));
}

double FollowController::yaw_rad(const Now& n) const {
  return n.state && std::isfinite(n.state->yaw_deg) ? n.state->yaw_deg * CV_PI / 180 : 0;
}

cv::Point2d FollowController::offset_m(const Now& n, cv::Point2f px) const {
  // Image right = drone right (roll +); image down = behind the drone (pitch + = back).
  const double m_per_px = param(kViewWidth) * n.altitude / n.image.width;
  const cv::Point2f centre(n.image.width / 2.f, n.image.height / 2.f);
  cv::Point2d e = cv::Point2d(px - centre) * m_per_px;
  const DroneState* st = n.state;
  if (param(kTilt) && st && std::isfinite(st->pitch_deg) && std::isfinite(st->roll_deg) && std::abs(st->pitch_deg) < 45 &&
      std::abs(st->roll_deg) < 45) {
    // Nose down (pitch < 0) looks behind the drone: a target under it shows ahead of the centre
    // by h tan|pitch|; right roll looks left. The offset from the drone is the image's minus that.
    constexpr double kDeg = CV_PI / 180;
    e.y -= n.altitude * std::tan(st->pitch_deg * kDeg);
    e.x -= n.altitude * std::tan(st->roll_deg * kDeg);
  }
  return e;
}

cv::Point2d FollowController::image_velocity(const Now& n, cv::Point2f px, cv::Point2f vel_px) const {
  // The target's image velocity is relative to the moving drone: its ground velocity adds the
  // drone's own (navdata vy = image right, vx = image up). Without it a follower that keeps
  // pace sees no motion and slows down, lagging a fast walker out of view.
  const double m_per_px = param(kViewWidth) * n.altitude / n.image.width;
  const DroneState* st = n.state;
  cv::Point2d own(0, 0);
  if (param(kAddOwnVelocity) && st && std::isfinite(st->vx_mps) && std::isfinite(st->vy_mps)) own = {st->vy_mps, -st->vx_mps};
  cv::Point2d ground = cv::Point2d(vel_px) * (m_per_px / n.frame_s) + own;
  // Yawing swings the whole view round the image centre: clockwise at w rad/s, a ground point at
  // (x right, y down) m seems to move by (w y, -w x). That is the drone's turn, not the target's
  // walk: taken out (else a turn feeds a sideways "walk" forward and the drone flies off with it).
  if (std::isfinite(yaw_rate_.value)) {
    const double w = yaw_rate_.value * CV_PI / 180;
    const cv::Point2f centre(n.image.width / 2.f, n.image.height / 2.f);
    const cv::Point2d img = cv::Point2d(px - centre) * m_per_px;
    ground -= cv::Point2d(w * img.y, -w * img.x);
  }
  const double speed = cv::norm(ground), fastest = 3.0;  // a person walks or jogs; faster is the drone's own motion
  return speed > fastest ? ground * (fastest / speed) : ground;
}

cv::Point2d FollowController::translate(Command& c, const Now& n, cv::Point2d e, cv::Point2d ground, double cw, bool brake,
                                        double feed_forward) {
  const cv::Point2d ff = ground * (std::isfinite(feed_forward) ? feed_forward : param(kFeedForward));
  const cv::Point2d close = param(kSpeedLoop) && brake ? approach(e) : e / response_s_;
  const cv::Point2d v = close + ff;
  fly(c, n, v.x, v.y, climb_to(work_alt_, n), cw);
  return v;
}

void FollowController::fly(Command& c, const Now& n, double right, double back, double up, double cw) {
  // What a velocity-controlled autopilot flies (MAVLink); the sticks below are the AR.Drone's form.
  c.has_velocity = true;
  const double fastest_v = param(kMaxSpeed), v_now = std::hypot(right, back), cut = v_now > fastest_v ? fastest_v / v_now : 1.0;
  c.vx_mps = float(-back * cut), c.vy_mps = float(right * cut), c.vz_mps = float(std::clamp(up, -param(kClimbRate), param(kClimbRate))), c.yaw_rate_dps = float(cw);
  if (!param(kSpeedLoop)) {  // the study's open loop through eq. 37's curve
    const double vmax = param(kTopSpeed), dz = param(kDeadZone);
    c.roll = float(stick(right, param(kLateral) / 100, vmax, dz));
    c.pitch = float(stick(back, param(kForward) / 100, vmax, dz));
    c.gaz = float(stick(up, param(kVertical) / 100, param(kTopVz), dz));
    c.yaw = float(cw == 0 ? 0 : std::copysign(std::min(1.0, std::abs(cw) / param(kTopYaw)), cw));
    return;
  }
  const SpeedLoop::Tuning tune{param(kKpSpeed), param(kKiSpeed), param(kAdapt)};
  const double fastest = param(kMaxSpeed), speed = std::hypot(right, back);
  if (speed > fastest) right *= fastest / speed, back *= fastest / speed;
  const DroneState* s = n.state;
  const double nan = NAN;
  const double vr = s && std::isfinite(s->vy_mps) ? s->vy_mps : nan, vb = s && std::isfinite(s->vx_mps) ? -s->vx_mps : nan;
  want_ = {right, back}, got_ = {vr, vb};
  c.roll = float(loops_[0].stick(right, vr, n.dt, tune));
  c.pitch = float(loops_[1].stick(back, vb, n.dt, tune));
  c.gaz = float(loops_[2].stick(up, vz_.value, n.dt, tune));
  if (cw == 0) loops_[3].relax();
  c.yaw = cw == 0 ? 0.f : float(loops_[3].stick(cw, yaw_rate_.value, n.dt, tune));
}

void FollowController::raise_tilt(const Command& c, const Now& n) {
  const double full = std::max(std::abs(c.roll), std::abs(c.pitch)), want = cv::norm(want_);
  const bool flying_on = c.action == Command::Action::none && (mode_ == Mode::center || mode_ == Mode::rotate ||
                                                               mode_ == Mode::hover || mode_ == Mode::chase);
  // Short: with the stick at its end, the reported speed along the wanted direction, where it is
  // heading (speed + lag x acceleration: a lagging drone still speeding up is not short), stays
  // well under the wanted one.
  const double along = std::isfinite(got_.x) && std::isfinite(got_.y) && want > 0 ? got_.dot(want_) / want : NAN;
  if (std::isfinite(along) && std::isfinite(along_) && n.dt > 0) {
    const double k = 1 - std::exp(-n.dt / 0.2);  // navdata's speeds step at its rate: smooth the slope
    accel_ += ((along - along_) / n.dt - accel_) * k;
  }
  along_ = along;
  const double heading_to = along + loops_[0].prior().lag_s * std::max(0.0, accel_);
  const bool short_now = flying_on && full >= 0.95 && std::isfinite(along) && want - heading_to > std::max(0.25, 0.2 * want);
  // Only for a walker faster than (nearly) full stick, as the loops measured it: a drone that
  // closes a gap at full stick behind a slower one tilts its camera further from him with more
  // (sluggish behind a 1.1 m/s walker lost him in a turn, FollowHigher).
  // His speed now, seen: not walk_speed_, which holds a peak for 10 s (a turn or a re-found
  // track can spike it) while the raise wants a second of him outrunning full stick.
  const bool faster = ground_.tracking(n.t) && cv::norm(ground_.velocity()) > 0.85 * full_stick_speed();
  short_s_ = short_now && faster ? short_s_ + n.dt : std::max(0.0, short_s_ - n.dt);
  if (short_s_ < 1.0 || tilt_ >= param(kMaxTilt)) return;
  short_s_ = 0;
  // The limit the drone really has: its reported tilt over the stick that held it (full stick
  // for a second: the attitude has settled). A drone set higher than assumed is not lowered.
  const DroneState* s = n.state;
  double shown = tilt_;
  if (s && std::isfinite(s->roll_deg) && std::isfinite(s->pitch_deg)) {
    if (std::abs(c.roll) >= 0.95) shown = std::max(shown, std::abs(s->roll_deg) / std::abs(c.roll));
    if (std::abs(c.pitch) >= 0.95) shown = std::max(shown, std::abs(s->pitch_deg) / std::abs(c.pitch));
  }
  const double next = std::min(param(kMaxTilt), 1.5 * std::min(shown, 30.0));
  if (next <= shown * 1.05) return void(tilt_ = std::max(tilt_, shown));
  for (int axis : {0, 1}) loops_[size_t(axis)].scale(next / shown);  // more speed per stick: the same speed is a smaller stick
  tilt_ = next, tilt_raised_ = true;
}

double FollowController::full_stick_speed() const {
  // What full stick flies on the slower horizontal axis, as the loops have measured it.
  double top = INFINITY;
  for (int axis : {0, 1}) {
    const SpeedLoop& l = loops_[size_t(axis)];
    top = std::min(top, l.min_speed() + l.gain() * (1 - l.prior().dead_zone));
  }
  return top;
}

void FollowController::update_working_altitude(const Now& n) {
  const double base = param(kAltitude);
  if (!std::isfinite(work_alt_)) work_alt_ = base;
  if (ground_.tracking(n.t)) {
    // His speed: up at once, down over ~10 s (a walker who paused will walk on).
    const double v = cv::norm(ground_.velocity());
    if (std::isfinite(v)) walk_speed_ = v > walk_speed_ ? v : walk_speed_ + (v - walk_speed_) * (1 - std::exp(-n.dt / 10));
  }
  if (!param(kSpeedLoop) || param(kHeadroom) <= 0 || !n.state || !n.state->flying) return void(work_alt_ = base);
  const double top = full_stick_speed();
  const double want = std::clamp(base * walk_speed_ / (param(kHeadroom) * top), base, std::max(base, param(kTopAltitude)));
  // Up as soon as it is needed; down slowly (5 cm/s), so a pause does not bring it down and up again.
  work_alt_ = want >= work_alt_ ? want : std::max(want, work_alt_ - 0.05 * n.dt);
}

void FollowController::Rate::update(double now, double t, bool angle) {
  // Navdata comes slower than frames (15 Hz demo): a rate is taken between two different
  // readings; one that has not changed for 0.3 s is a rate of zero.
  if (!std::isfinite(now)) return;
  if (!std::isfinite(prev)) {
    prev = now, since = t;
    return;
  }
  const double d = angle ? wrap180(now - prev) : now - prev, dt = t - since;
  if ((d == 0 && dt < 0.3) || dt <= 1e-3) return;
  const double r = d / dt;
  value = std::isfinite(value) ? 0.5 * value + 0.5 * r : r;
  prev = now, since = t;
}

void FollowController::measure(const DroneState* s, double t) {
  if (!s) return;
  vz_.update(s->altitude_m, t, false);
  yaw_rate_.update(s->yaw_deg, t, true);
}

void FollowController::process(Context& ctx) {
  const Frame* f = ctx.try_get(kFrame);
  Now n;
  n.image = f && !f->image.empty() ? f->image.size() : cv::Size(param(kWidth), param(kHeight));
  // Time: the frames' timestamps; without them (or when they jump back: a new stream), ticks at fps.
  const double tick_s = param(kFps) > 0 ? 1 / param(kFps) : 1.0 / 30;
  const bool have_last = std::isfinite(last_time_);
  double t = have_last ? last_time_ + tick_s : 0;
  if (f && param(kFps) == 0 && std::isfinite(f->time_s) && (!have_last || f->time_s >= last_time_)) t = f->time_s;
  n.dt = have_last ? std::clamp(t - last_time_, 0.0, 0.5) : tick_s;
  if (have_last && n.dt > 0) frame_interval_ = std::isfinite(frame_interval_) ? 0.9 * frame_interval_ + 0.1 * n.dt : n.dt;
  n.frame_s = std::isfinite(frame_interval_) ? std::clamp(frame_interval_, 1e-3, 0.5) : tick_s;
  last_time_ = t;

  if (const Target* tg = ctx.try_get(kTarget)) target_ = *tg;
  n.target = target_ ? &*target_ : nullptr;
  n.prediction = ctx.try_get(kPrediction);
  n.state = ctx.try_get(kState);
  measure(n.state, t);
  n.flying = n.state ? n.state->flying : true;
  const DroneState* s = n.state;
  n.altitude = s && std::isfinite(s->altitude_m) && s->altitude_m > 0.1 ? s->altitude_m : param(kAltitude);
  n.seen = n.target && n.target->present && n.target->missing == 0 && finite(n.target->body.center);
  n.t = t;
  if (s && std::isfinite(s->vx_mps) && std::isfinite(s->vy_mps)) ground_.move({s->vy_mps, -s->vx_mps}, yaw_rad(n), n.dt);
  if (n.seen && n.state && n.state->flying) ground_.observe(t, offset_m(n, n.target->body.center), yaw_rad(n));

  update_working_altitude(n);
  // A position loop faster than the drone's own lag rings (sluggish: a 3 s pitch limit cycle at
  // response 0.5 s against a measured lag near 1 s): never faster than the lag it measures.
  response_s_ = param(kResponse);
  if (param(kSpeedLoop)) response_s_ = std::max(response_s_, param(kLagResponse) * std::max(loops_[0].lag(), loops_[1].lag()));
  mode_ = next_mode(n);
  Command c = act(mode_, n);
  // Sticks move by at most max_step per 1/30 s of frame time (a 15 Hz stream slews as fast per
  // second as a 30 Hz one; per tick it took twice as long to reach full stick), always inside
  // [-1, 1], never NaN.
  const float step = float(param(kMaxStep) * std::max(n.dt, 1e-3) * 30);
  auto limit = [&](float want, float was) {
    if (!std::isfinite(want)) want = 0;
    return std::clamp(std::clamp(want, was - step, was + step), -1.f, 1.f);
  };
  c.roll = limit(c.roll, last_.roll), c.pitch = limit(c.pitch, last_.pitch);
  c.gaz = limit(c.gaz, last_.gaz), c.yaw = limit(c.yaw, last_.yaw);
  for (float* v : {&c.vx_mps, &c.vy_mps, &c.vz_mps, &c.yaw_rate_dps})
    if (!std::isfinite(*v)) *v = 0;
  if (c.action != Command::Action::none) {
    c.roll = c.pitch = c.gaz = c.yaw = 0;  // takeoff/land/hover carry no sticks
    c.has_velocity = false, c.vx_mps = c.vy_mps = c.vz_mps = c.yaw_rate_dps = 0;
    for (auto& l : loops_) l.relax();
  }
  if (param(kSpeedLoop) && param(kMaxTilt) > 0) raise_tilt(c, n);
  if (tilt_raised_) c.max_tilt_deg = float(tilt_);  // level-triggered: every command carries it
  const float sent[4] = {c.roll, c.pitch, c.gaz, c.yaw};
  for (size_t i = 0; i < 4; ++i) loops_[i].sent(sent[i]);  // the loops learn from what the drone got
  last_ = c;
  ctx.emit(kCommand, c);
}

}  // namespace skygraph::control


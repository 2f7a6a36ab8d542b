#include "drone.hpp"

#include <skygraph/angles.hpp>
#include <skygraph/node.hpp>

#include <algorithm>
#include <cmath>

namespace skygraph::sim {

namespace {
constexpr double kDeg = CV_PI / 180;
float clamp1(float v) { return std::isfinite(v) ? std::clamp(v, -1.0f, 1.0f) : 0.0f; }
// Past the dead zone, the stick's share of full deflection.
double beyond_dead_zone(double c, double dz) {
  const double a = std::min(std::abs(c), 1.0);
  return a > dz ? std::copysign((a - dz) / (1 - dz), c) : 0.0;
}
}  // namespace

// Where the values come from:
//  study            the study's AR.Drone 1 (eq. 37 and Fig. 28: minimum speeds 73.5 / 82.06 cm/s,
//                   10.17 cm/s, 9.10 deg/s at the smallest stick; 18 km/h top speed) - what this
//                   simulator always flew.
//  ardrone2_indoor  AR.Drone 2.0 with the indoor hull: euler_angle_max 0.2094 rad (12 deg) and
//                   control_vz_max 700 mm/s are the firmware defaults (PROTOCOL.md section 6); the
//                   speed grows with tilt at about 0.17 m/s per degree with no dead zone (measured
//                   on another simulated AR.Drone 2.0, issue 14); 640x360 bottom stream at an
//                   irregular ~25 pictures/s with repeated pictures (the same measurement, and
//                   ardrone_autonomy #197 reporting ~20 Hz from the bottom camera); navdata demo 15 Hz.
//  ardrone2_outdoor the outdoor hull is lighter and smaller: less drag, so more speed per degree
//                   (0.25 m/s per deg) and a slower velocity response; outdoor firmware setting
//                   euler_angle_max 20 deg (control:outdoor raises it), more wind coupling.
//  sluggish         the low end of every range issue 14 names: 0.12 m/s per deg, dead zone 0.05,
//                   long lags, 0.3 m/s climb, 15 pictures/s with jitter and drops, 100 ms latency.
//  twitchy          the high end: 0.45 m/s per deg, no dead zone, short lags, 1 m/s climb,
//                   navdata at 200 Hz (full mode).
//  multicopter      a PX4/ArduPilot quad of the 1.5 kg class (sim.mavlink's default; its autopilot's
//                   velocity loop flies these sticks): tilt up to 30 deg (ArduCopter ANGLE_MAX 30 deg;
//                   PX4's MPC_TILTMAX_AIR 45 deg is more than a follower needs), 0.35 m/s per degree
//                   (about 10 m/s at 30 deg: MPC_XY_VEL_MAX 12 m/s), climb 1.5 m/s (PILOT_SPEED_UP
//                   2.5, MPC_Z_VEL_MAX_UP 3: the gentle end), yaw 60 deg/s (MPC_YAWRAUTO_MAX 45,
//                   ATC_RATE_Y_MAX 60... as commanded), GPS position hold (little wind coupling),
//                   camera at 30 Hz, telemetry 30 Hz, 20 ms link latency (Wi-Fi to the companion).
DroneProfile named_profile(const std::string& name) {
  DroneProfile p;
  p.name = name;
  if (name == "study") return p;
  p.speed = DroneProfile::Speed::tilt;
  p.min_vertical = p.min_yaw = 0;
  if (name == "ardrone2_indoor") {
    p.speed_per_deg = 0.17, p.dead_zone = 0, p.euler_angle_max_deg = 12, p.tau = 0.5, p.tau_tilt = 0.15;
    p.max_vz = 0.7, p.picture_hz = 25, p.picture_jitter = 0.25, p.repeat = 0.1, p.drop = 0.02, p.latency_s = 0.03;
    return p;
  }
  if (name == "ardrone2_outdoor") {
    p.speed_per_deg = 0.25, p.dead_zone = 0, p.euler_angle_max_deg = 20, p.tau = 0.8, p.tau_tilt = 0.15;
    p.max_vz = 0.7, p.wind_coupling = 0.45, p.picture_hz = 25, p.picture_jitter = 0.25, p.repeat = 0.1, p.drop = 0.02;
    p.latency_s = 0.03;
    return p;
  }
  if (name == "sluggish") {
    p.speed_per_deg = 0.12, p.dead_zone = 0.05, p.euler_angle_max_deg = 12, p.tau = 0.6, p.tau_tilt = 0.2;
    p.tau_z = 0.6, p.tau_yaw = 0.5, p.max_vz = 0.3, p.max_yaw_rate = 60, p.hover_gain = 0.5;
    p.picture_hz = 15, p.picture_jitter = 0.3, p.repeat = 0.05, p.drop = 0.05, p.latency_s = 0.1;
    return p;
  }
  if (name == "twitchy") {
    p.speed_per_deg = 0.45, p.dead_zone = 0, p.euler_angle_max_deg = 12, p.tau = 0.2, p.tau_tilt = 0.05;
    p.tau_z = 0.1, p.tau_yaw = 0.08, p.max_vz = 1.0, p.max_yaw_rate = 200, p.hover_gain = 2;
    p.picture_hz = 30, p.picture_jitter = 0.1, p.navdata_hz = 200;
    return p;
  }
  if (name == "multicopter") {
    p.speed_per_deg = 0.35, p.dead_zone = 0, p.euler_angle_max_deg = 30, p.tau = 0.8, p.tau_tilt = 0.08;
    p.tau_z = 0.3, p.tau_yaw = 0.15, p.max_vz = 1.5, p.max_yaw_rate = 60, p.hover_gain = 1.0, p.wind_coupling = 0.15;
    p.picture_hz = 30, p.picture_jitter = 0.05, p.navdata_hz = 30, p.latency_s = 0.02, p.velocity_noise = 0.05;
    p.flight_minutes = 20;
    return p;
  }
  std::string known;
  for (const auto& n : profile_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown drone profile '" + name + "' (known: " + known + "; or a profile YAML file)");
}

const std::vector<std::string>& profile_names() {
  static const std::vector<std::string> n{"study", "ardrone2_indoor", "ardrone2_outdoor", "sluggish", "twitchy", "multicopter"};
  return n;
}

double PictureClock::uniform() {
  state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;  // PCG's LCG step: cheap, seeded, portable
  return double(state_ >> 11) * 0x1.0p-53;
}

PictureClock::Kind PictureClock::at(double t) {
  if (t + 1e-9 < next_) return none;
  const double period = 1 / p_.picture_hz;
  // Box-Muller from two uniforms: the interval's jitter, never under a third of the period.
  const double g = std::sqrt(-2 * std::log(std::max(uniform(), 1e-12))) * std::cos(2 * CV_PI * uniform());
  next_ = std::max(next_ + period * std::max(1 + p_.picture_jitter * g, 0.33), t + 0.33 * period);
  if (uniform() < p_.drop) return none;
  return uniform() < p_.repeat ? repeat : fresh;
}

DroneModel::DroneModel(DronePose start, const Wind& wind, std::uint64_t seed, DroneProfile profile)
    : p_(std::move(profile)), pose_(start), wind_(wind), rng_(seed ^ 0xD0E), base_euler_deg_(p_.euler_angle_max_deg) {}

double DroneModel::axis_speed(double c, double min_speed, double max_speed, double dead) {
  const double a = std::abs(c);
  if (!(a > dead)) return 0;
  const double v = min_speed + (max_speed - min_speed) * (std::min(a, 1.0) - dead) / (1 - dead);
  return c > 0 ? v : -v;
}

double DroneModel::steady_speed(int axis, double c) const {
  if (!std::isfinite(c)) return 0;
  if (p_.speed == DroneProfile::Speed::curve) {
    const double top = p_.max_speed * p_.euler_angle_max_deg / base_euler_deg_;  // a client's euler_angle_max scales it
    if (axis == 0) return axis_speed(c, std::min(p_.min_lateral, top), top, p_.dead_zone);
    if (axis == 1) return axis_speed(c, p_.min_vertical, p_.max_vz, p_.dead_zone);
    return axis_speed(c, p_.min_yaw, p_.max_yaw_rate, p_.dead_zone);
  }
  const double k = beyond_dead_zone(c, p_.dead_zone);
  if (axis == 0) return k * p_.euler_angle_max_deg * p_.speed_per_deg;
  return k * (axis == 1 ? p_.max_vz : p_.max_yaw_rate);
}

double DroneModel::stick_for(int axis, double v, double max_stick) const {
  const double a = std::abs(v), top = std::abs(steady_speed(axis, 1));
  if (!(a > 0) || top <= 0) return 0;
  double lo = p_.dead_zone, hi = 1;  // speed grows with the stick: bisect the curve
  if (a < 0.5 * std::abs(steady_speed(axis, lo + 1e-6))) return 0;  // slower than the drone can fly
  for (int i = 0; i < 40; ++i) {
    const double m = (lo + hi) / 2;
    (std::abs(steady_speed(axis, m)) < a ? lo : hi) = m;
  }
  return std::copysign(std::min(hi, max_stick), v);
}

void DroneModel::configure(const std::string& key, double v) {
  if (!std::isfinite(v)) return;
  if (key == "control:euler_angle_max") p_.euler_angle_max_deg = std::clamp(v / kDeg, 5.0, 30.0);
  else if (key == "control:control_vz_max") p_.max_vz = std::clamp(v / 1000, 0.2, 2.0);
  else if (key == "control:control_yaw") p_.max_yaw_rate = std::clamp(v / kDeg, 40.0, 350.0);
}

void DroneModel::command(const Command& c) {
  using A = Command::Action;
  if (c.max_tilt_deg > 0) configure("control:euler_angle_max", c.max_tilt_deg * kDeg);  // as a CONFIG would
  Command k = c;
  k.roll = clamp1(c.roll), k.pitch = clamp1(c.pitch), k.gaz = clamp1(c.gaz), k.yaw = clamp1(c.yaw);
  switch (c.action) {
    case A::takeoff:
      if (!pose_.flying) {
        pose_.flying = true;
        landing_ = false;
        pose_.z = std::max(pose_.z, 0.05);
      }
      k = Command{};
      break;
    case A::land: landing_ = true; k = Command{}; break;
    case A::hover: k = Command{}; k.action = A::hover; break;
    case A::emergency:
      pose_.flying = false;
      landing_ = false;
      pose_.z = 0;
      pose_.v = {};
      k = Command{};
      break;
    case A::none: break;
  }
  // All sticks zero is a hover too (PROTOCOL.md 2.4): the firmware holds where it is now.
  const bool hover = k.action == A::hover || (k.roll == 0 && k.pitch == 0 && k.gaz == 0 && k.yaw == 0);
  if (hover && !holding_) hold_at_ = pose_.xy;
  holding_ = hover;
  cmd_ = k;
}

void DroneModel::step(double dt) {
  battery_ = std::max(0.0, battery_ - dt * 100.0 / (p_.flight_minutes * 60));  // a full battery lasts flight_minutes
  // Gusts: Ornstein-Uhlenbeck per axis (time constant 2 s).
  const double T = 2.0;
  for (double* g : {&gust_.x, &gust_.y}) *g += -*g / T * dt + wind_.gust * std::sqrt(2 * dt / T) * rng_.gaussian(1.0);
  // Shake: faster jitter of the camera's tilt.
  const cv::Point2d prev = shake_;
  const double Ts = 0.15;
  for (double* s : {&shake_.x, &shake_.y}) *s += -*s / Ts * dt + wind_.shake * std::sqrt(2 * dt / Ts) * rng_.gaussian(1.0);
  shake_rate_ = (shake_ - prev) / dt;
  noise_ = {rng_.gaussian(p_.velocity_noise), rng_.gaussian(p_.velocity_noise)};

  if (!pose_.flying) {
    pose_.v = {};
    pose_.vz = pose_.yaw_rate = 0;
    pose_.pitch_deg = pose_.roll_deg = 0;
    shake_ = shake_rate_ = drift_ = noise_ = {};
    return;
  }
  const double yaw = pose_.yaw_deg * kDeg;
  const cv::Point2d fwd(std::cos(yaw), std::sin(yaw)), right(std::sin(yaw), -std::cos(yaw));
  drift_ = (wind_.mean + gust_) * p_.wind_coupling;
  // AR.Drone convention: negative pitch flies forward, positive roll flies right,
  // positive gaz climbs, positive yaw turns clockwise (seen from above).
  double vf = steady_speed(0, -cmd_.pitch), vr = steady_speed(0, cmd_.roll);
  double vz = steady_speed(1, cmd_.gaz);
  const double wr = -steady_speed(2, cmd_.yaw);
  if (holding_ && p_.firmware_hover && !landing_) {
    // Bottom-camera hover: fly back to where the hover began, cancelling the drift it measures.
    const cv::Point2d want = (hold_at_ - pose_.xy) * p_.hover_gain - drift_;
    vf = want.dot(fwd), vr = want.dot(right);
    const double cap = 0.5 * std::abs(steady_speed(0, 1));
    vf = std::clamp(vf, -cap, cap), vr = std::clamp(vr, -cap, cap);
  }
  if (landing_) vz = -0.6;
  const double kt = 1 - std::exp(-dt / p_.tau_tilt);
  const double k = 1 - std::exp(-dt / p_.tau), kz = 1 - std::exp(-dt / p_.tau_z), ky = 1 - std::exp(-dt / p_.tau_yaw);
  cv::Point2d target;
  if (p_.speed == DroneProfile::Speed::tilt) {
    // The stick sets the tilt; the tilt settles the speed (drag), each with its own lag.
    const double top = p_.euler_angle_max_deg;
    tilt_.y += (std::clamp(-vf / p_.speed_per_deg, -top, top) - tilt_.y) * kt;
    tilt_.x += (std::clamp(vr / p_.speed_per_deg, -top, top) - tilt_.x) * kt;
    target = fwd * (-tilt_.y * p_.speed_per_deg) + right * (tilt_.x * p_.speed_per_deg);
  } else {
    target = fwd * vf + right * vr;
    const double top = std::abs(steady_speed(0, 1));
    if (std::hypot(target.x, target.y) > top) target *= top / std::hypot(target.x, target.y);
    // The tilt holds the commanded speed against drag: full speed at euler_angle_max.
    const double drag = 9.81 * std::tan(p_.euler_angle_max_deg * kDeg) / std::max(top, 1e-6);
    tilt_.y += (-std::atan2(drag * vf, 9.81) / kDeg - tilt_.y) * kt;
    tilt_.x += (std::atan2(drag * vr, 9.81) / kDeg - tilt_.x) * kt;
  }
  pose_.v += (target - pose_.v) * k;  // first-order lag
  pose_.vz += (vz - pose_.vz) * kz;
  pose_.yaw_rate += (wr - pose_.yaw_rate) * ky;
  pose_.xy += (pose_.v + drift_) * dt;
  pose_.z = std::clamp(pose_.z + pose_.vz * dt, 0.0, p_.max_altitude);
  pose_.yaw_deg = wrap360(pose_.yaw_deg + pose_.yaw_rate * dt);
  pose_.pitch_deg = tilt_.y + shake_.y;
  pose_.roll_deg = tilt_.x + shake_.x;
  if (landing_ && pose_.z <= 0.0) {
    pose_.flying = false;
    landing_ = false;
    pose_.v = {};
    pose_.vz = 0;
  }
}

Command VelocityLoop::sticks(const DroneModel& d, cv::Point2d want_v, double want_up, double want_yaw, double dt) {
  Command c;
  for (double* v : {&want_v.x, &want_v.y, &want_up, &want_yaw})
    if (!std::isfinite(*v)) *v = 0;
  if (cv::norm(want_v) < 1e-3 && std::abs(want_up) < 1e-3 && std::abs(want_yaw) < 1e-3) {
    integral_ = {};
    return c;
  }
  const DronePose& pose = d.pose();
  const double yaw = pose.yaw_deg * kDeg;
  const cv::Point2d fwd(std::cos(yaw), std::sin(yaw)), right(std::sin(yaw), -std::cos(yaw));
  const cv::Point2d err = want_v - d.measured_velocity();
  integral_ += err * dt;
  for (double* i : {&integral_.x, &integral_.y}) *i = std::clamp(*i, -1.0, 1.0);
  const cv::Point2d v = want_v + err * 1.0 + integral_ * 0.5;
  const double top = std::abs(d.steady_speed(0, 1)), top_z = std::abs(d.steady_speed(1, 1)), top_yaw = std::abs(d.steady_speed(2, 1));
  c.roll = float(std::clamp(v.dot(right) / top, -1.0, 1.0));
  c.pitch = float(std::clamp(-v.dot(fwd) / top, -1.0, 1.0));
  c.gaz = float(std::clamp((want_up + 1.5 * (want_up - pose.vz)) / top_z, -1.0, 1.0));
  c.yaw = float(std::clamp(want_yaw / top_yaw, -1.0, 1.0));
  return c;
}

cv::Point2d VelocityLoop::to_world(const DroneModel& d, double forward, double right) {
  const double yaw = d.pose().yaw_deg * kDeg;
  return cv::Point2d(std::cos(yaw), std::sin(yaw)) * forward + cv::Point2d(std::sin(yaw), -std::cos(yaw)) * right;
}

}  // namespace skygraph::sim

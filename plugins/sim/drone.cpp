#include "drone.hpp"

#include <algorithm>
#include <cmath>

namespace skygraph::sim {

namespace {
constexpr double kDeg = CV_PI / 180;
float clamp1(float v) { return std::isfinite(v) ? std::clamp(v, -1.0f, 1.0f) : 0.0f; }
}  // namespace

DroneModel::DroneModel(DronePose start, const Wind& wind, std::uint64_t seed, DroneLimits lim)
    : lim_(lim), pose_(start), wind_(wind), rng_(seed ^ 0xD0E) {}

double DroneModel::axis_speed(double c, double min_speed, double max_speed, double dead) {
  const double a = std::abs(c);
  if (!(a > dead)) return 0;
  const double v = min_speed + (max_speed - min_speed) * (std::min(a, 1.0) - dead) / (1 - dead);
  return c > 0 ? v : -v;
}

void DroneModel::command(const Command& c) {
  using A = Command::Action;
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
    case A::hover: k = Command{}; break;
    case A::emergency:
      pose_.flying = false;
      landing_ = false;
      pose_.z = 0;
      pose_.v = {};
      k = Command{};
      break;
    case A::none: break;
  }
  cmd_ = k;
}

void DroneModel::step(double dt) {
  battery_ = std::max(0.0, battery_ - dt * 100.0 / (12 * 60));  // ~12 minutes of flight
  // Gusts: Ornstein-Uhlenbeck per axis (time constant 2 s).
  const double T = 2.0;
  for (double* g : {&gust_.x, &gust_.y}) *g += -*g / T * dt + wind_.gust * std::sqrt(2 * dt / T) * rng_.gaussian(1.0);
  // Shake: faster jitter of the camera's tilt.
  const cv::Point2d prev = shake_;
  const double Ts = 0.15;
  for (double* s : {&shake_.x, &shake_.y}) *s += -*s / Ts * dt + wind_.shake * std::sqrt(2 * dt / Ts) * rng_.gaussian(1.0);
  shake_rate_ = (shake_ - prev) / dt;

  if (!pose_.flying) {
    pose_.v = {};
    pose_.vz = pose_.yaw_rate = 0;
    pose_.pitch_deg = pose_.roll_deg = 0;
    shake_ = shake_rate_ = {};
    return;
  }
  const double yaw = pose_.yaw_deg * kDeg;
  const cv::Point2d fwd(std::cos(yaw), std::sin(yaw)), right(std::sin(yaw), -std::cos(yaw));
  // AR.Drone convention: negative pitch flies forward, positive roll flies right,
  // positive gaz climbs, positive yaw turns clockwise (seen from above).
  const double vf = axis_speed(-cmd_.pitch, lim_.min_forward, lim_.max_speed, lim_.dead_zone);
  const double vr = axis_speed(cmd_.roll, lim_.min_lateral, lim_.max_speed, lim_.dead_zone);
  double vz = axis_speed(cmd_.gaz, lim_.min_vertical, lim_.max_vz, lim_.dead_zone);
  const double wr = -axis_speed(cmd_.yaw, lim_.min_yaw, lim_.max_yaw_rate, lim_.dead_zone);
  if (landing_) vz = -0.6;
  cv::Point2d target = fwd * vf + right * vr;
  if (std::hypot(target.x, target.y) > lim_.max_speed) target *= lim_.max_speed / std::hypot(target.x, target.y);
  const double k = 1 - std::exp(-dt / lim_.tau), kz = 1 - std::exp(-dt / lim_.tau_z), ky = 1 - std::exp(-dt / lim_.tau_yaw);
  pose_.v += (target - pose_.v) * k;  // first-order lag
  pose_.vz += (vz - pose_.vz) * kz;
  pose_.yaw_rate += (wr - pose_.yaw_rate) * ky;
  const cv::Point2d drift = (wind_.mean + gust_) * lim_.wind_coupling;
  pose_.xy += (pose_.v + drift) * dt;
  pose_.z = std::clamp(pose_.z + pose_.vz * dt, 0.0, lim_.max_altitude);
  pose_.yaw_deg = std::fmod(std::fmod(pose_.yaw_deg + pose_.yaw_rate * dt, 360) + 360, 360);
  // The stick sets the tilt, and the tilt holds the commanded speed against drag:
  // full speed (5 m/s) at the AR.Drone's 12 deg. The camera leans with it, plus shake.
  const double drag = 9.81 * std::tan(lim_.max_tilt_deg * kDeg) / lim_.max_speed;
  const double kt = 1 - std::exp(-dt / lim_.tau_tilt);
  tilt_.y += (-std::atan2(drag * vf, 9.81) / kDeg - tilt_.y) * kt;
  tilt_.x += (std::atan2(drag * vr, 9.81) / kDeg - tilt_.x) * kt;
  pose_.pitch_deg = tilt_.y + shake_.y;
  pose_.roll_deg = tilt_.x + shake_.x;
  if (landing_ && pose_.z <= 0.0) {
    pose_.flying = false;
    landing_ = false;
    pose_.v = {};
    pose_.vz = 0;
  }
}

}  // namespace skygraph::sim

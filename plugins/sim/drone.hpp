// The simulated AR.Drone's flight: commands in [-1, 1] become velocities with the
// measured limits, a first-order lag and a dead zone; wind pushes it and shakes it.
#pragma once

#include <opencv2/core.hpp>

#include <skygraph/packets.hpp>

#include "scenario.hpp"

namespace skygraph::sim {

struct DroneLimits {
  double max_speed = 5.0;        // m/s horizontal (18 km/h)
  double max_vz = 1.0;           // m/s
  double max_yaw_rate = 100.0;   // deg/s
  // The study's measured minimum speeds: the smallest command that moves the drone moves it this fast.
  double min_lateral = 0.735, min_forward = 0.8206, min_vertical = 0.1017, min_yaw = 9.10;
  double dead_zone = 0.02;  // |command| below this does nothing
  double tau = 0.35;        // s, horizontal velocity lag
  double tau_z = 0.25, tau_yaw = 0.2;
  double wind_coupling = 0.3;  // fraction of the wind the drone's own hold does not cancel
  double max_altitude = 20;
  double max_tilt_deg = 12;  // AR.Drone euler_angle_max default (0.21 rad)
  double tau_tilt = 0.12;    // s, attitude response
};

struct DronePose {
  cv::Point2d xy;            // metres, world
  double z = 0;              // metres above the floor
  double yaw_deg = 90;       // heading, world CCW from +x
  cv::Point2d v;             // m/s, world
  double vz = 0, yaw_rate = 0;
  double pitch_deg = 0, roll_deg = 0;  // from acceleration (+ shake); nose down = negative pitch
  bool flying = true;
};

class DroneModel {
 public:
  DroneModel(DronePose start, const Wind& wind, std::uint64_t seed, DroneLimits lim = {});

  // Clamped to [-1, 1]; takeoff / land / hover / emergency as the AR.Drone does them.
  void command(const Command& c);
  void step(double dt);

  const DronePose& pose() const { return pose_; }
  const DroneLimits& limits() const { return lim_; }
  cv::Point2d shake_deg() const { return shake_; }      // camera tilt jitter (roll, pitch)
  cv::Point2d shake_rate() const { return shake_rate_; }  // deg/s, for motion blur
  double battery() const { return battery_; }
  // Speed reached by one axis command (before the lag), exposed for tests.
  static double axis_speed(double cmd, double min_speed, double max_speed, double dead_zone);

 private:
  DroneLimits lim_;
  DronePose pose_;
  Wind wind_;
  cv::RNG rng_;
  Command cmd_;
  bool landing_ = false;
  cv::Point2d gust_, shake_, shake_rate_, tilt_;
  double battery_ = 100;
};

}  // namespace skygraph::sim

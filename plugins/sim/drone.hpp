// The simulated AR.Drone's flight: sticks in [-1, 1] become velocities through a drone
// profile (its speed map, lags, limits, firmware hover, picture and navdata timing); wind
// pushes it and shakes it.
//
//   DroneModel d(pose, wind, seed, profile("ardrone2_outdoor"));
//   d.command(c); d.step(1.0 / 30);
#pragma once

#include <opencv2/core.hpp>

#include <skygraph/packets.hpp>

#include "profile.hpp"
#include "scenario.hpp"

namespace skygraph::sim {

struct DronePose {
  cv::Point2d xy;            // metres, world
  double z = 0;              // metres above the floor
  double yaw_deg = 90;       // heading, world CCW from +x
  cv::Point2d v;             // m/s, world, through the air (wind drift is added on top)
  double vz = 0, yaw_rate = 0;
  double pitch_deg = 0, roll_deg = 0;  // from acceleration (+ shake); nose down = negative pitch
  bool flying = true;
};

class DroneModel {
 public:
  DroneModel(DronePose start, const Wind& wind, std::uint64_t seed, DroneProfile profile = {});

  // Clamped to [-1, 1]; takeoff / land / hover / emergency as the AR.Drone does them.
  void command(const Command& c);
  void step(double dt);
  // A client's CONFIG: control:euler_angle_max (rad), control:control_vz_max (mm/s),
  // control:control_yaw (rad/s). Out-of-range values are clamped to the firmware's limits.
  void configure(const std::string& key, double value);

  const DronePose& pose() const { return pose_; }
  const DroneProfile& profile() const { return p_; }
  // The velocity over the ground the drone reports (navdata vx/vy: optical flow), with its noise.
  cv::Point2d measured_velocity() const { return pose_.v + drift_ + noise_; }
  cv::Point2d shake_deg() const { return shake_; }      // camera tilt jitter (roll, pitch)
  cv::Point2d shake_rate() const { return shake_rate_; }  // deg/s, for motion blur
  double battery() const { return battery_; }
  // Steady speed of one axis for a stick (0 lateral/forward, 1 vertical, 2 yaw; m/s or deg/s).
  double steady_speed(int axis, double stick) const;
  // The stick that gives a steady speed (the inverse), at most max_stick.
  double stick_for(int axis, double speed, double max_stick = 1) const;
  // The study's curve on one axis (exposed for tests).
  static double axis_speed(double cmd, double min_speed, double max_speed, double dead_zone);

 private:
  DroneProfile p_;
  DronePose pose_;
  Wind wind_;
  cv::RNG rng_;
  Command cmd_;
  bool landing_ = false, holding_ = false;
  cv::Point2d hold_at_;
  cv::Point2d gust_, shake_, shake_rate_, tilt_, drift_, noise_;
  double base_euler_deg_ = 12;
  double battery_ = 100;
};

// A multicopter autopilot's velocity loop (PX4's, ArduPilot's) over the simulated drone's
// sticks: P + I on the drone's own velocity estimate, the wanted velocity as feed-forward;
// nothing wanted is the autopilot's position hold (zero sticks: the model's hover).
//
//   VelocityLoop loop;  world.command(loop.sticks(drone, want_world_mps, up_mps, cw_dps, 1.0 / 30));
class VelocityLoop {
 public:
  Command sticks(const DroneModel& d, cv::Point2d want_world, double want_up, double want_cw_dps, double dt);
  // A body-frame wish (+ forwards, + right) in world metres per second, by the drone's heading.
  static cv::Point2d to_world(const DroneModel& d, double forward, double right);
  void reset() { integral_ = {}; }

 private:
  cv::Point2d integral_;
};

}  // namespace skygraph::sim

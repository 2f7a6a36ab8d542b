// The simulated world: ground, people, the drone and its bottom camera, stepped
// one frame at a time. Frames and ground truth come from the same view transform,
// so the truth lands exactly on what is rendered.
//
//   World w(load_scenario("graphs/scenarios/simple_3m_one.yaml"));
//   for (int i = 0; i < 100; ++i) { if (i) w.step(); cv::Mat img = w.render(); GroundTruth t = w.truth(); }
#pragma once

#include <opencv2/core.hpp>

#include <skygraph/packets.hpp>

#include <deque>
#include <memory>
#include <mutex>
#include <optional>

#include "drone.hpp"
#include "ground.hpp"
#include "people.hpp"
#include "scenario.hpp"

namespace skygraph::sim {

// Pinhole looking straight down, calibrated to the study (kBottomCamera): 2.91 m x 2.1 m visible at 3 m.
struct CameraModel {
  int width = 640, height = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // square: a sensor with square pixels (a 16:9 camera), else the study's view stretched to the size.
  static CameraModel study(int width, int height, bool square = false);
  // Image pixels ← world metres for a camera `h` metres above the floor whose
  // optical axis meets the floor at `centre`, image "up" along `yaw_deg`.
  cv::Matx23d img_from_world(cv::Point2d centre, double yaw_deg, double h) const;
};

// A human pilot as in the study's manual flights: follows the target late,
// drifts, tolerates some offset before correcting.
class ScriptedOperator {
 public:
  ScriptedOperator(std::uint64_t seed, double altitude) : rng_(seed ^ 0x0FE), altitude_(altitude) {}
  Command decide(double t, const DroneModel& drone, std::optional<cv::Point2d> target, double dt);

 private:
  cv::RNG rng_;
  double altitude_;
  double lag_s_ = 0.5, deadband_m_ = 0.3, max_cmd_ = 0.45, thumb_rate_ = 0.8;  // thumb: command units per second
  cv::Point2d drift_, last_;
  std::deque<std::pair<double, cv::Point2d>> seen_;
};

enum class Pilot { operator_, external, hover };

class World {
 public:
  explicit World(Scenario s, std::uint64_t seed = 0);  // seed 0: the scenario's

  void step();                        // advance by one frame (1/fps)
  cv::Mat render();                   // the bottom camera's current view (a new image)
  GroundTruth truth() const;          // per person, in the current view
  DroneState drone_state() const;     // what the drone last reported (navdata, at its profile's rate)

  void command(const Command& c);     // from a controller (thread safe), applied after the link's latency
  void configure(const std::string& key, double value);  // a client's CONFIG (DroneModel::configure)
  void put_down();                    // motors off on the floor now, navdata saying so (no latency)
  void set_pilot(Pilot p) { pilot_ = p; }
  Pilot pilot() const { return pilot_; }

  std::int64_t frame() const { return frame_; }
  double time_s() const { return double(frame_) / scenario_.fps; }
  const Scenario& scenario() const { return scenario_; }
  const CameraModel& camera() const { return camera_; }
  const DroneModel& drone() const { return drone_; }
  const std::vector<Walker>& people() const { return people_; }
  cv::Matx23d view() const;  // image ← world for the current pose
  double head_radius_px(double radius_m) const;

 private:
  Scenario scenario_;
  std::uint64_t seed_;
  CameraModel camera_;
  GroundTexture ground_;
  DroneModel drone_;
  std::vector<Walker> people_;
  ScriptedOperator operator_;
  Pilot pilot_ = Pilot::operator_;
  std::int64_t frame_ = 0;
  cv::RNG rng_;
  cv::Mat noise_pos_, noise_neg_;
  cv::Mat light_;        // uneven light: per-pixel gain (CV_32FC3), empty: even
  cv::Mat blur_kernel_;  // motion blur, empty: none
  DroneState measure() const;  // the drone's own estimate now
  mutable std::mutex cmd_mu_;
  std::deque<std::pair<double, Command>> pending_;  // (when it reaches the motors, command)
  std::vector<std::pair<std::string, double>> configs_;
  DroneState navdata_;
  double next_navdata_s_ = 0;
};

// Where a closed-loop course ends: the scenario's goal, else where the target's walk ends.
cv::Point2d course_goal(const Scenario& s);

// Worlds shared by name between the camera source and the drone sink of one graph.
struct WorldSlot {
  std::mutex mu;
  std::shared_ptr<World> world;
  bool external = false;            // a sim.drone is attached
  std::optional<Command> early;     // a command that came before the world existed
};
std::shared_ptr<WorldSlot> world_slot(const std::string& name);

}  // namespace skygraph::sim

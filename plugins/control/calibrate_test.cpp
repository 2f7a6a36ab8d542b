// control.calibrate against the simulator's drone model: the profile it writes is the drone's.
#include <gtest/gtest.h>

#include <skygraph/harness.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <map>
#include <sstream>

#include "../sim/drone.hpp"
#include "calibrate.hpp"
#include "follow.hpp"

namespace skygraph::control {
namespace {

namespace fs = std::filesystem;
using C = SpeedCalibration;
constexpr double kDeg = CV_PI / 180;

struct Outcome {
  std::string log_state;  // the last command's state
  Command::Action last = Command::Action::none;
  bool ended = false;
  double seconds = 0;
};

// Navdata from the model at 15 Hz, ticks at 25 Hz, as the link delivers them.
Outcome calibrate(const sim::DroneProfile& prof, const std::string& params, bool flying, const fs::path& out) {
  RunInfo info;
  info.out_dir = out;
  Harness<C> h(params, info);
  sim::DronePose start{{0, 0}, 2.0, 90, {}, 0, 0, 0, 0, flying};
  if (!flying) start.z = 0;
  sim::DroneModel d(start, sim::Wind{}, 3, prof);
  DroneState nav;
  double t = 0, next_nav = 0;
  Outcome r;
  for (int i = 0; i < 25 * 120 && !h.ended(); ++i) {
    for (int k = 0; k < 4; ++k) d.step(0.01), t += 0.01;
    if (t >= next_nav) {
      const auto& p = d.pose();
      const cv::Point2d v = d.measured_velocity();
      const double yaw = p.yaw_deg * kDeg;
      nav.flying = p.flying, nav.altitude_m = p.z, nav.battery_pct = 80, nav.yaw_deg = -(p.yaw_deg - 90);
      nav.vx_mps = v.dot({std::cos(yaw), std::sin(yaw)}), nav.vy_mps = v.dot({std::sin(yaw), -std::cos(yaw)});
      next_nav = t + 1 / 15.0;
    }
    h.push(C::kState, nav).push(C::kFrame, Frame{cv::Mat(), i, t}).tick();
    if (const Command* c = h.last(C::kCommand)) d.command(*c), r.last = c->action, r.log_state = c->state;
  }
  r.ended = h.ended();
  r.seconds = t;
  return r;
}

std::map<std::string, std::map<std::string, double>> read_profile(const fs::path& f) {
  // The written lines: "axis: { gain: g, dead_zone: z, lag: l, points: [...] }"
  std::map<std::string, std::map<std::string, double>> m;
  std::ifstream in(f);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const std::string axis = line.substr(0, line.find(':'));
    for (const char* k : {"gain", "dead_zone", "lag"}) {
      const auto p = line.find(std::string(k) + ": ");
      if (p != std::string::npos) m[axis][k] = std::stod(line.substr(p + std::strlen(k) + 2));
    }
  }
  return m;
}

fs::path scratch(const std::string& name) {
  auto d = fs::temp_directory_path() / ("skygraph_calibrate_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(Calibrate, MeasuresEachProfilesGainsAndControlFollowReadsThem) {
  for (const std::string name : {"ardrone2_indoor", "sluggish", "twitchy"}) {
    const auto prof = sim::named_profile(name);
    const fs::path d = scratch(name);
    const Outcome r = calibrate(prof, "{ sticks: '0.1,0.2,0.3', pulse: 2.5 }", true, d);
    ASSERT_TRUE(r.ended) << name;
    const auto m = read_profile(d / "drone_profile.yaml");
    ASSERT_EQ(m.size(), 4u) << name;
    const double truth = prof.speed_per_deg * prof.euler_angle_max_deg;
    EXPECT_NEAR(m.at("lateral").at("gain") / truth, 1, 0.15) << name << ": " << m.at("lateral").at("gain");
    EXPECT_NEAR(m.at("forward").at("gain") / truth, 1, 0.15) << name;
    EXPECT_NEAR(m.at("vertical").at("gain") / prof.max_vz, 1, 0.2) << name;
    EXPECT_NEAR(m.at("yaw").at("gain") / prof.max_yaw_rate, 1, 0.2) << name;
    EXPECT_NEAR(m.at("lateral").at("dead_zone"), prof.dead_zone, 0.03) << name;
    // control.follow starts from these gains.
    RunInfo info;
    info.graph_dirs = {d};
    Harness<FollowController> f("profile: drone_profile.yaml", info);
    f.push(FollowController::kState, DroneState{}).tick();
    EXPECT_NEAR(f.node().loop(0).gain(), m.at("lateral").at("gain"), 1e-3) << name;
    EXPECT_NEAR(f.node().loop(0).prior().dead_zone, m.at("lateral").at("dead_zone"), 1e-3) << name;
    fs::remove_all(d);
  }
}

TEST(Calibrate, RefusesALandedDroneAndLandsWhenItRunsOutOfRoom) {
  const fs::path d = scratch("refuse");
  Outcome r = calibrate(sim::named_profile("ardrone2_indoor"), "wait_flying: 1", false, d);
  EXPECT_TRUE(r.ended);
  EXPECT_EQ(r.last, Command::Action::land);
  EXPECT_FALSE(fs::exists(d / "drone_profile.yaml"));
  // 0.3 of full stick on a 5 m/s drone for 2.5 s is several metres: more than half of a 2 m room.
  r = calibrate(sim::named_profile("ardrone2_outdoor"), "{ sticks: '0.3', pulse: 2.5, room: 2 }", true, d);
  EXPECT_TRUE(r.ended);
  EXPECT_EQ(r.last, Command::Action::land);
  EXPECT_FALSE(fs::exists(d / "drone_profile.yaml"));
  // With --takeoff it takes off, climbs to min_altitude and measures.
  r = calibrate(sim::named_profile("ardrone2_indoor"), "{ takeoff: true, axes: lateral, sticks: '0.2' }", false, d);
  EXPECT_TRUE(r.ended);
  EXPECT_TRUE(fs::exists(d / "drone_profile.yaml"));
  fs::remove_all(d);
}

TEST(Calibrate, FitsALineWithADeadZone) {
  const auto f = C::fit({{0.1, 0.5, 0.3}, {0.2, 1.5, 0.3}, {-0.3, -2.5, 0.5}});  // v = 10 (s - 0.05)
  EXPECT_NEAR(f.gain, 10, 1e-9);
  EXPECT_NEAR(f.dead_zone, 0.05, 1e-9);
  EXPECT_NEAR(f.lag, 1.1 / 3, 1e-9);
}

}  // namespace
}  // namespace skygraph::control

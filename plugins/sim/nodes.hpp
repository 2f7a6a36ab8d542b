#pragma once

#include <skygraph/skygraph.hpp>

#include <chrono>
#include <optional>

#include "ardrone_server.hpp"
#include "mavlink_vehicle.hpp"
#include "world.hpp"

namespace skygraph::sim {

// The simulated drone's bottom camera: renders the scenario frame by frame and
// reports the drone's navdata and the ground truth. Shares its world (by name)
// with sim.drone, which feeds it a controller's commands.
class AerialCamera : public Node {
 public:
  static constexpr Output<Frame> kFrame{"frame", "bottom-camera image, BGR"};
  static constexpr Output<DroneState> kState{"state", "what the drone reports: altitude, attitude, speeds, battery"};
  static constexpr Output<GroundTruth> kTruth{"truth", "every person in this frame, and the drone's true pose"};
  static constexpr Param<std::string> kScenario{"scenario", "", "scenario YAML (graphs/scenarios/...)"};
  static constexpr Param<std::string> kWorld{"world", "main", "name shared with sim.drone", provides_link("simulated world")};
  static constexpr Param<int> kSeed{"seed", 0, "world seed (0: the scenario's)", at_least(0)};
  static constexpr Param<int> kFrames{"frames", 0, "frames to render (0: the scenario's length)", at_least(0)};
  static constexpr Param<std::string> kPilot{"pilot", "auto",
                                             "who flies: auto (sim.drone if attached, else operator), operator "
                                             "(scripted imperfect human), hover",
                                             one_of("auto|operator|hover")};
  static constexpr Param<std::string> kProfile{"profile", "",
                                               "drone profile: study, ardrone2_indoor, ardrone2_outdoor, sluggish, twitchy, "
                                               "or a profile YAML (empty: the scenario's drone.profile, else study)"};
  static constexpr Param<std::string> kRepeats{"repeats", "drop",
                                               "the profile's repeated pictures: drop (as ardrone.link does) or keep "
                                               "(the raw stream: the same pixels again under a new frame number)",
                                               one_of("drop|keep")};
  static NodeSpec spec() {
    return skygraph::spec("sim.aerial_camera", Kind::source, "Simulated AR.Drone bottom camera over a scenario",
                          kFrame, kState, kTruth, kScenario, kWorld, kSeed, kFrames, kPilot, kProfile, kRepeats);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  std::shared_ptr<WorldSlot> slot_;
  std::shared_ptr<World> world_;
  std::optional<PictureClock> pictures_;
  cv::Mat last_;
  int frames_ = 0;
};

// The simulated drone's motors: applies a controller's commands to the world.
class SimDrone : public Node {
 public:
  static constexpr Input<Command> kCommand{"command", "roll/pitch/gaz/yaw in [-1, 1], or an action"};
  static constexpr Param<std::string> kWorld{"world", "main", "name of the sim.aerial_camera world", uses_link("simulated world")};
  // velocity: the drone is a MAVLink multicopter's (sim.mavlink's) — its autopilot's velocity loop
  // flies the command's velocities, as a mavlink.link would send them (with profile multicopter).
  static constexpr Param<std::string> kAutopilot{"autopilot", "none",
                                                 "none: the command's sticks fly the drone (AR.Drone); velocity: an autopilot's velocity "
                                                 "loop flies its velocities (MAVLink)",
                                                 one_of("none|velocity")};
  static NodeSpec spec() {
    return skygraph::spec("sim.drone", Kind::sink, "Flies the simulated drone with a controller's commands", kCommand,
                          kWorld, kAutopilot);
  }
  void open(const RunInfo&) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  std::shared_ptr<WorldSlot> slot_;
  VelocityLoop loop_;
};

// The simulated AR.Drone on the real protocol: the scenario's world behind AT / navdata /
// video sockets (ArdroneServer), stepped in real time. A client (ardrone.link, or
// node-ar-drone) flies it; this node reports the ground truth for scoring.
class SimArdrone : public Node {
 public:
  static constexpr Output<GroundTruth> kTruth{"truth", "every person and the drone's true pose, per simulated frame"};
  static constexpr Param<std::string> kScenario{"scenario", "", "scenario YAML (graphs/scenarios/...)"};
  static constexpr Param<int> kSeed{"seed", 0, "world seed (0: the scenario's)", at_least(0)};
  static constexpr Param<int> kFrames{"frames", 0, "frames to simulate (0: the scenario's length)", at_least(0)};
  static constexpr Param<std::string> kHost{"host", "127.0.0.1", "address to listen on"};
  static constexpr Param<int> kAtPort{"at_port", 5556, "AT commands (UDP)", range(1, 65535)};
  static constexpr Param<int> kNavdataPort{"navdata_port", 5554, "navdata (UDP)", range(1, 65535)};
  static constexpr Param<int> kVideoPort{"video_port", 5555, "video (TCP, PaVE + H.264)", range(1, 65535)};
  static constexpr Param<int> kIdrInterval{"idr_interval", 1, "a full picture every n frames, repeats between", range(1, 300)};
  static constexpr Param<bool> kRealtime{"realtime", true, "pace the world to the wall clock (false: as fast as it goes)"};
  static constexpr Param<bool> kStartLanded{"start_landed", true, "on the floor at start (false: hovering at the scenario's altitude)"};
  static constexpr Param<std::string> kProfile = AerialCamera::kProfile;
  static constexpr Param<bool> kWaitForClient{
      "wait_for_client", false, "the scenario's clock starts when a client first connects (video or AT), not at open"};
  static NodeSpec spec() {
    return skygraph::spec("sim.ardrone", Kind::source, "Simulated AR.Drone 2.0 on the real protocol (loopback)", kTruth,
                          kScenario, kSeed, kFrames, kHost, kAtPort, kNavdataPort, kVideoPort, kIdrInterval, kRealtime,
                          kStartLanded, kProfile, kWaitForClient);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override { server_.reset(); }

 private:
  std::shared_ptr<World> world_;
  std::unique_ptr<ArdroneServer> server_;
  std::optional<PictureClock> pictures_;
  int frames_ = 0;
  int step_ = 0;          // simulated frames so far (ticks spent waiting for a client do not count)
  bool started_ = false;  // the scenario's clock runs
  std::chrono::steady_clock::time_point t0_;
};

// The simulated MAVLink multicopter (MavlinkVehicle): the scenario's world behind a PX4- or
// ArduPilot-like autopilot on UDP, its downward camera as RTP/H.264. A client (mavlink.link, or
// node-mavlink) flies it; this node reports the ground truth for scoring.
//
//   vehicle: { type: sim.mavlink, params: { scenario: scenarios/course_turn.yaml, autopilot: ardupilot }, thread: sim }
class SimMavlink : public Node {
 public:
  static constexpr Output<GroundTruth> kTruth = SimArdrone::kTruth;
  static constexpr Param<std::string> kScenario = SimArdrone::kScenario;
  static constexpr Param<int> kSeed = SimArdrone::kSeed;
  static constexpr Param<int> kFrames = SimArdrone::kFrames;
  static constexpr Param<std::string> kHost{"host", "127.0.0.1", "address to listen on"};
  static constexpr Param<int> kPort{"port", 14580, "MAVLink (UDP; PX4 SITL's offboard link listens on 14580)", range(1, 65535)};
  static constexpr Param<int> kVideoPort{"video_port", 5600, "RTP/H.264 to the MAVLink peer's address at this port", range(1, 65535)};
  static constexpr Param<std::string> kAutopilot{"autopilot", "px4", "whose rules: px4 (OFFBOARD) or ardupilot (GUIDED)", one_of("px4|ardupilot")};
  static constexpr Param<bool> kRealtime = SimArdrone::kRealtime;
  static constexpr Param<bool> kStartLanded{"start_landed", true, "on the ground, disarmed, at start (false: armed and hovering at the scenario's altitude)"};
  static constexpr Param<std::string> kProfile{"profile", "multicopter",
                                               "drone profile (multicopter: a PX4/ArduPilot quad; any sim profile or profile YAML)"};
  static constexpr Param<bool> kWaitForClient{"wait_for_client", true, "the scenario's clock starts when a client first has the vehicle (OFFBOARD or GUIDED)"};
  static NodeSpec spec() {
    return skygraph::spec("sim.mavlink", Kind::source, "Simulated MAVLink v2 multicopter (PX4 or ArduPilot rules) on loopback", kTruth,
                          kScenario, kSeed, kFrames, kHost, kPort, kVideoPort, kAutopilot, kRealtime, kStartLanded, kProfile,
                          kWaitForClient);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override { vehicle_.reset(); }

 private:
  std::shared_ptr<World> world_;
  std::unique_ptr<MavlinkVehicle> vehicle_;
  std::optional<PictureClock> pictures_;
  cv::Mat waiting_;  // the picture shown while the walkers wait
  int frames_ = 0, step_ = 0;
  bool started_ = false;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace skygraph::sim

#pragma once

#include <skygraph/skygraph.hpp>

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
  static constexpr Param<std::string> kWorld{"world", "main", "name shared with sim.drone"};
  static constexpr Param<int> kSeed{"seed", 0, "world seed (0: the scenario's)", at_least(0)};
  static constexpr Param<int> kFrames{"frames", 0, "frames to render (0: the scenario's length)", at_least(0)};
  static constexpr Param<std::string> kPilot{"pilot", "auto",
                                             "who flies: auto (sim.drone if attached, else operator), operator "
                                             "(scripted imperfect human), hover",
                                             one_of("auto|operator|hover")};
  static NodeSpec spec() {
    return skygraph::spec("sim.aerial_camera", Kind::source, "Simulated AR.Drone bottom camera over a scenario",
                          kFrame, kState, kTruth, kScenario, kWorld, kSeed, kFrames, kPilot);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  std::shared_ptr<WorldSlot> slot_;
  std::shared_ptr<World> world_;
  int frames_ = 0;
};

// The simulated drone's motors: applies a controller's commands to the world.
class SimDrone : public Node {
 public:
  static constexpr Input<Command> kCommand{"command", "roll/pitch/gaz/yaw in [-1, 1], or an action"};
  static constexpr Param<std::string> kWorld{"world", "main", "name of the sim.aerial_camera world"};
  static NodeSpec spec() {
    return skygraph::spec("sim.drone", Kind::sink, "Flies the simulated drone with a controller's commands", kCommand,
                          kWorld);
  }
  void open(const RunInfo&) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  std::shared_ptr<WorldSlot> slot_;
};

}  // namespace skygraph::sim

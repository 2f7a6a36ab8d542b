#pragma once

#include <skygraph/skygraph.hpp>

#include <optional>

namespace skygraph::control {

// The study's flying-robot control (design step 9). Each tick, in this order:
//   not flying yet    -> take off (once)                                  "takeoff"
//   no target yet     -> climb to `altitude` and look                     "acquire"
//   battery low       -> land                                             "land"
//   target seen       -> rotate while |direction - forward| >= th_angle  "rotate"
//                        translate while |P - centre| >= th_pos          "center"
//                        else hold                                       "hover"
//   lost, N <  th_n   -> fly towards the prediction                      "chase"
//   lost, N >= th_n   -> rise by rise_step (at most max_rises, below max_altitude),
//                        wait search_frames at each height                "rise" / "search"
//   search exhausted  -> land                                             "land"
// Speeds become stick values through the drone's measured speed curve: the study's
// minimum speeds (eq. 37: 73.5, 82.06, 10.17 cm/s, 9.10 deg/s) at the smallest command
// that moves it, `top_speed` at full stick. Outputs are clamped to [-1, 1] and change
// by at most max_step per tick; NaN or infinite inputs give hover.
class FollowController : public Node {
 public:
  // Optional: before the chain has found anyone there is no target yet (climb to `altitude`
  // and look: "acquire"); a tick without a new one reuses the last (a realtime queue can
  // be empty for a tick).
  static constexpr OptionalInput<Target> kTarget{"target", "the smoothed target (predict.kalman), N = missing"};
  static constexpr OptionalInput<Prediction> kPrediction{"prediction", "where the target is expected (chase, feed-forward)"};
  static constexpr OptionalInput<DroneState> kState{"state", "altitude, flying, battery"};
  static constexpr OptionalInput<Frame> kFrame{"frame", "its size gives the image centre"};
  static constexpr Output<Command> kCommand{"command", "stick values in [-1, 1], an action, the state name"};
  static constexpr Param<double> kThPos{"th_pos", 40, "Th_p: centre distance (px) that starts a translation", range(0, 1000)};
  static constexpr Param<double> kThAngle{"th_angle", 25, "Th_theta: direction error (deg) that starts a rotation", range(0, 180)};
  static constexpr Param<int> kThN{"th_n", 30, "Th_N: lost frames before the search rises", range(1, 100000)};
  static constexpr Param<double> kLateral{"lateral_cmps", 73.5, "eq. 37: minimum lateral speed (cm/s)", range(1, 500)};
  static constexpr Param<double> kForward{"forward_cmps", 82.06, "eq. 37: minimum forward speed (cm/s)", range(1, 500)};
  static constexpr Param<double> kVertical{"vertical_cmps", 10.17, "eq. 37: minimum vertical speed (cm/s)", range(1, 500)};
  static constexpr Param<double> kYaw{"yaw_dps", 9.10, "eq. 37: minimum yaw rate (deg/s)", range(0.1, 360)};
  static constexpr Param<double> kTopSpeed{"top_speed", 5.0, "speed at full stick (m/s; 18 km/h)", range(0.1, 20)};
  static constexpr Param<double> kTopVz{"top_vz", 1.0, "climb rate at full stick (m/s)", range(0.05, 5)};
  static constexpr Param<double> kTopYaw{"top_yaw", 100, "yaw rate at full stick (deg/s)", range(1, 720)};
  static constexpr Param<double> kDeadZone{"dead_zone", 0.02, "sticks below this do nothing", range(0, 0.5)};
  static constexpr Param<double> kResponse{"response", 0.5, "close a position error in about this long (s)", range(0.05, 20)};
  static constexpr Param<double> kYawResponse{"yaw_response", 1.5, "close a direction error in about this long (s)", range(0.05, 20)};
  static constexpr Param<double> kFeedForward{"feed_forward", 0.5, "fraction of the target's velocity fed forward (1 overshoots with add_own_velocity)", range(0, 2)};
  static constexpr Param<bool> kAddOwnVelocity{"add_own_velocity", true, "feed-forward the target's ground velocity (image velocity + the drone's own)"};
  static constexpr Param<double> kAltitude{"altitude", 3.0, "working altitude (m), held while following", range(0.3, 20)};
  static constexpr Param<double> kRiseStep{"rise_step", 0.5, "each search rise (m)", range(0.05, 10)};
  static constexpr Param<int> kMaxRises{"max_rises", 10, "the study allowed 10", range(0, 100)};
  static constexpr Param<double> kMaxAltitude{"max_altitude", 8.0, "never search above this (m)", range(0.5, 50)};
  static constexpr Param<int> kSearchFrames{"search_frames", 30, "frames to look at each search height", range(1, 100000)};
  static constexpr Param<double> kMaxStep{"max_step", 0.15, "largest stick change per tick", range(0.001, 2)};
  static constexpr Param<double> kMinBattery{"min_battery", 15, "land below this battery (%)", range(0, 100)};
  static constexpr Param<double> kFps{"fps", 30, "ticks per second (velocities per frame -> per second)", range(1, 1000)};
  static constexpr Param<double> kViewWidth{"view_width", 0.97, "ground width seen per metre of altitude (study: 2.91 m at 3 m)", range(0.05, 10)};
  static constexpr Param<int> kWidth{"width", 640, "image width when no frame is connected", range(16, 10000)};
  static constexpr Param<int> kHeight{"height", 480, "image height when no frame is connected", range(16, 10000)};
  static constexpr Param<bool> kTakeoff{"takeoff", true, "take off when the drone is on the ground at the start"};
  static NodeSpec spec() {
    return skygraph::spec("control.follow", Kind::controller, "The study's follow controller: centre, rotate, chase, rise, land",
                          kTarget, kPrediction, kState, kFrame, kCommand, kThPos, kThAngle, kThN, kLateral, kForward,
                          kVertical, kYaw, kTopSpeed, kTopVz, kTopYaw, kDeadZone, kResponse, kYawResponse, kFeedForward, kAddOwnVelocity,
                          kAltitude, kRiseStep, kMaxRises, kMaxAltitude, kSearchFrames, kMaxStep, kMinBattery, kFps,
                          kViewWidth, kWidth, kHeight, kTakeoff);
  }
  void process(Context& ctx) override;

  // Stick value for a wanted speed on an axis with the given speed curve (exposed for tests).
  static double stick(double speed, double min_speed, double max_speed, double dead_zone);

 private:
  Command decide(const Target* t, const Prediction* p, const DroneState* s, cv::Size image);
  Command last_;
  std::optional<Target> target_;
  bool took_off_ = false, landing_ = false;
  int rises_ = 0, waited_ = 0;
  double search_alt_ = 0;
};

}  // namespace skygraph::control

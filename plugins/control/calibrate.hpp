#pragma once

#include <skygraph/skygraph.hpp>

#include <string>
#include <vector>

namespace skygraph::control {

// The study's Fig. 28 experiment, automated (`skygraph calibrate` runs it on a drone): on each
// axis, timed stick pulses at a few values, each followed by the opposite pulse so the drone
// comes back; the speed each reached is read from navdata (vx, vy; the altitude's and the
// heading's rates), and the gain, dead zone and lag per axis go to a profile YAML that
// control.follow reads (`--set follow.profile=FILE`). It starts only on a drone that is
// flying at least min_altitude up (or takes off first with `takeoff`), keeps the summed
// travel inside `room`, and lands on any failsafe: navdata lost, battery low, too low, too far.
//
//   skygraph calibrate --host 192.168.1.1 --out drone.yaml
class SpeedCalibration : public Node {
 public:
  static constexpr Input<DroneState> kState{"state", "navdata: speeds, altitude, heading, flying, battery"};
  static constexpr OptionalInput<Frame> kFrame{"frame", "its timestamp is the time (else the wall clock)"};
  static constexpr Output<Command> kCommand{"command", "the pulses (state: calibrate), then hover; land on a failsafe"};
  static constexpr Param<std::string> kOut{"out", "drone_profile.yaml", "profile YAML to write (relative to --out)"};
  static constexpr Param<std::string> kAxes{"axes", "lateral,forward,vertical,yaw", "axes to measure, in order"};
  static constexpr Param<std::string> kSticks{"sticks", "0.05,0.1,0.2", "stick values of the pulses (each also negated)"};
  static constexpr Param<double> kPulse{"pulse", 2.5, "length of one pulse (s; shortened when the next stick would leave the room)", range(0.3, 10)};
  static constexpr Param<double> kSettle{"settle", 1.5, "hover between pulses (s)", range(0.2, 30)};
  static constexpr Param<double> kRoom{"room", 4.0, "free space around the drone (m): the travel measured from navdata stays within half of it", range(0.5, 100)};
  static constexpr Param<double> kMinAltitude{"min_altitude", 1.0, "refuse (land) below this altitude (m)", range(0.2, 20)};
  static constexpr Param<double> kMinBattery{"min_battery", 20, "land below this battery (%)", range(0, 100)};
  static constexpr Param<double> kWaitFlying{"wait_flying", 15, "give up when the drone is not flying after this long (s)", range(0.5, 600)};
  static constexpr Param<bool> kTakeoff{"takeoff", false, "take off first when landed (else: refuse)"};
  static NodeSpec spec() {
    return skygraph::spec("control.calibrate", Kind::controller,
                          "Measures a drone's stick-to-speed curve per axis (the study's Fig. 28) and writes a profile",
                          kState, kFrame, kCommand, kOut, kAxes, kSticks, kPulse, kSettle, kRoom, kMinAltitude,
                          kMinBattery, kWaitFlying, kTakeoff);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

  // One pulse's result: the stick and the speed it settled at (m/s, deg/s for yaw), and how long it took to 63 %.
  struct Point {
    double stick = 0, speed = 0, lag = 0;
  };
  struct Fit {
    double gain = 0, dead_zone = 0, lag = 0, min_speed = 0;
  };
  // speed = min_speed + gain * (|stick| - dead_zone), through the measured points (least
  // squares): a line meeting zero past the origin is a dead zone, one above it a minimum speed.
  static Fit fit(const std::vector<Point>& points);

 private:
  enum class Phase { wait, pulse, back, settle, done, failed };
  void fail(const std::string& why);
  void write();
  double measured(int axis, const DroneState& s, double t);

  std::filesystem::path out_;
  std::vector<int> axes_;
  std::vector<double> sticks_;
  std::vector<std::vector<Point>> points_ = std::vector<std::vector<Point>>(4);
  Phase phase_ = Phase::wait;
  size_t axis_i_ = 0, stick_i_ = 0;
  int sign_ = 1;
  double t0_ = NAN, phase_t_ = 0, last_t_ = NAN;
  double pulse_ = 0;  // this pulse's length: shortened when the next stick would carry the drone too far
  std::vector<std::pair<double, double>> samples_;  // (time into the pulse, speed)
  cv::Point2d travel_;                              // from navdata, metres (body frame, summed)
  double prev_alt_ = NAN, prev_yaw_ = NAN, prev_t_ = NAN;
  std::string why_;
  bool written_ = false;
};

}  // namespace skygraph::control

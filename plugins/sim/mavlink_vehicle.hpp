// A simulated MAVLink v2 multicopter on loopback, in the same world as sim.ardrone: it listens
// where PX4 SITL's offboard link does (UDP 14580), replies to the sender's address, streams its
// downward camera as RTP/H.264 to that address's port 5600, and imitates its autopilot's rules
// (../shared/mavlink/MAVLINK.md §2, §5):
//   px4        OFFBOARD (custom mode 6 << 16) only after ≥ 1 s of setpoints; > COM_OF_LOSS_T (1 s)
//              without one in OFFBOARD: leaves it for Position mode (COM_OBL_RC_ACT 0) and holds.
//              Setpoints only in LOCAL_NED or BODY_NED; in BODY_NED all three velocities or none.
//   ardupilot  GUIDED (4); NAV_TAKEOFF to p7 m above home; > GUID_TIMEOUT (3 s) without a setpoint:
//              zero velocity, stays in GUIDED. Any one ignore bit of a group ignores the group.
// Both: every COMMAND_LONG gets a COMMAND_ACK; SET_MESSAGE_INTERVAL sets the telemetry rates;
// NAV_LAND lands and disarms on the ground; arming only on the ground.
//
// The autopilot's velocity loop turns a setpoint into the sim drone's sticks: the same drone
// model (profile `multicopter` by default: tilt, drag, lags, wind) as every simulated flight.
//
//   MavlinkVehicle v(world, {});          // binds 127.0.0.1:14580, starts its threads
//   each frame: world->command(v.command()); world->step(); v.frame(world->render(), t);
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>

#include <netinet/in.h>

#include "world.hpp"

namespace skygraph::mavlink {
class H264Encoder;
class RtpPacketizer;
struct Message;
}  // namespace skygraph::mavlink

namespace skygraph::sim {

struct MavlinkVehicleOptions {
  std::string host = "127.0.0.1";
  int port = 14580;        // MAVLink (UDP): PX4 SITL's offboard link listens here
  int video_port = 5600;   // RTP/H.264 goes to the MAVLink peer's address at this port
  std::string autopilot = "px4";  // px4 | ardupilot
  bool start_landed = true;
  double of_loss_s = 1.0;       // PX4 COM_OF_LOSS_T
  double guided_timeout_s = 3.0;  // ArduCopter GUID_TIMEOUT
};

class MavlinkVehicle {
 public:
  MavlinkVehicle(std::shared_ptr<World> world, MavlinkVehicleOptions opt);  // throws Error naming the port
  ~MavlinkVehicle();
  MavlinkVehicle(const MavlinkVehicle&) = delete;
  MavlinkVehicle& operator=(const MavlinkVehicle&) = delete;

  // The sticks the autopilot gives the drone now (call once per frame, before the world steps).
  Command command(double dt);
  // Stream the current camera picture to the peer (when there is one).
  void frame(const cv::Mat& bgr, double time_s);
  // One datagram as if it came from `from` (the receive thread's path; fuzzing feeds it too).
  void datagram(std::span<const std::uint8_t> bytes, const sockaddr_in& from);
  bool has_peer() const { return have_peer_.load(); }
  // A client flies it: OFFBOARD (PX4) or GUIDED (ArduPilot) — when a served world's walkers start.
  bool controlled() const;
  std::string mode_name() const;

 private:
  void rx_loop();
  void tx_loop();
  void handle(const mavlink::Message& m, const sockaddr_in& from);
  void send_locked(std::vector<std::uint8_t> bytes);
  void ack(std::uint16_t command, std::uint8_t result);
  std::uint8_t on_command(std::uint16_t command, const float* p);
  void telemetry(std::uint32_t msgid);
  bool px4() const { return opt_.autopilot == "px4"; }

  std::shared_ptr<World> world_;
  MavlinkVehicleOptions opt_;
  int fd_ = -1, video_fd_ = -1;
  std::atomic<bool> stop_{false}, have_peer_{false};
  std::thread rx_, tx_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();

  mutable std::mutex mu_;  // everything below
  sockaddr_in peer_{};
  std::uint8_t seq_ = 0;
  bool armed_ = false;
  std::uint32_t custom_mode_ = 0;
  enum class Task { none, takeoff, land } task_ = Task::none;
  double takeoff_alt_ = 2.5;
  std::uint8_t landed_ = 1;  // MAV_LANDED_STATE
  // The setpoint: world-frame velocity (m/s, x, y; up) and yaw rate (deg/s, clockwise), when it came.
  cv::Point2d sp_v_;
  double sp_up_ = 0, sp_yaw_rate_ = 0;
  bool have_sp_ = false;
  std::chrono::steady_clock::time_point last_sp_{}, stream_since_{};
  std::chrono::steady_clock::time_point on_ground_since_ = std::chrono::steady_clock::now();
  std::map<std::uint32_t, double> interval_s_;  // telemetry message -> period (s)
  VelocityLoop loop_;
  cv::Point2d home_;
  double home_yaw_deg_ = 0;
  DronePose pose_;  // the drone as of the last command() (the sim thread steps the world)
  cv::Point2d vmeas_;
  double battery_ = 100;

  std::mutex video_mu_;
  std::unique_ptr<mavlink::H264Encoder> enc_;
  std::unique_ptr<mavlink::RtpPacketizer> rtp_;
};

}  // namespace skygraph::sim

// mavlink.link: a PX4 or ArduPilot multicopter over MAVLink v2 (UDP), and its camera as RTP/H.264
// (UDP 5600, the companion-computer convention). Frames and the vehicle's state come out of
// `mavlink.link`; commands go in through `mavlink.command` (the same `link:` name), so the image
// thread and the control thread of a realtime graph each hold one end.
//
//   drone: { type: mavlink.link, params: { host: 127.0.0.1, port: 14580 }, thread: image }
//   fly:   { type: mavlink.command, inputs: { command: follow.command }, thread: control }
//
// Ports: PX4 SITL's offboard link listens on 14580 and talks to 14540 (our local_port); a GCS
// link is 14550 by convention (ArduPilot SITL through MAVProxy: --set drone.port=14550,
// drone.local_port=14551 or as the router is set). The vehicle's HEARTBEAT names the autopilot
// (`autopilot: auto`), which decides the offboard rules (MAVLINK.md §2):
//   px4        zero setpoints streamed ≥ 1 s, then OFFBOARD (DO_SET_MODE 1, 6), then arm; climb
//              with setpoints (vz up); land: NAV_LAND.
//   ardupilot  GUIDED (DO_SET_MODE 1, 4), arm, NAV_TAKEOFF (p7: takeoff_altitude above home),
//              setpoints once it is there; land: NAV_LAND.
// Setpoints: SET_POSITION_TARGET_LOCAL_NED in BODY_NED, velocity + yaw rate (mask 0x05C7), all
// three velocities always set, at setpoint_hz and at once on every new command.
//
// Safety: no new picture, or no message at all, for hover_after s -> zero velocity; heartbeat lost for
// land_after s -> setpoints stop (said once): the autopilot's own offboard-loss failsafe takes over
// (PX4: after COM_OF_LOSS_T, 1 s, COM_OBL_RC_ACT, default Position mode; ArduPilot: after
// GUID_TIMEOUT, 3 s, brake and hold in GUIDED); battery under min_battery -> land; the run ending
// (done, error, Ctrl-C) -> land and wait for the landed state, at most land_wait s. It arms only a
// vehicle that says it is on the ground and disarmed; a vehicle already flying is taken over in
// the air (mode switch only).
#pragma once

#include <skygraph/link_ends.hpp>
#include <skygraph/skygraph.hpp>

#include <chrono>
#include <memory>

namespace skygraph::mavlink {

class LinkCore;  // sockets and threads, shared by name

class MavlinkLink : public Node {
 public:
  static constexpr Output<Frame> kFrame{"frame", "the downward camera, BGR, decoded from RTP/H.264"};
  static constexpr Output<DroneState> kState{"state", "the vehicle: flying (landed state), altitude above home, attitude, body speeds, battery"};
  static constexpr Param<std::string> kHost{"host", "127.0.0.1", "the vehicle's address (default: the simulated one)"};
  static constexpr Param<int> kPort{"port", 14580, "the vehicle's MAVLink port (UDP; PX4 SITL offboard: 14580)", range(1, 65535)};
  static constexpr Param<int> kLocalPort{"local_port", 14540, "our MAVLink port (UDP; PX4 SITL sends to 14540)", range(0, 65535)};
  static constexpr Param<int> kVideoPort{"video_port", 5600, "RTP/H.264 arrives here (UDP)", range(1, 65535)};
  static constexpr Param<std::string> kAutopilot{"autopilot", "auto", "offboard rules: auto (from the HEARTBEAT), px4, ardupilot", one_of("auto|px4|ardupilot")};
  static constexpr Param<int> kSysid{"sysid", 255, "our system id (255: the GCS id both autopilots expect)", range(1, 255)};
  static constexpr Param<int> kCompid{"compid", 190, "our component id (190: mission planner; 191: onboard computer)", range(1, 255)};
  static constexpr Param<std::string> kLink{"link", "main", "name shared with mavlink.command", provides_link("MAVLink link")};
  static constexpr Param<double> kSetpointHz{"setpoint_hz", 20, "setpoint stream rate (PX4 wants > 2 Hz; 10-50 usual)", range(5, 100)};
  static constexpr Param<double> kTakeoffAltitude{"takeoff_altitude", 1.5, "where takeoff ends, m above home (the controller then climbs)", range(0.5, 20)};
  static constexpr Param<std::string> kCamera{"camera", "down", "the camera's mounting: down (fixed to the body: the view tilts with it, the state says how) or gimbal (held level: the state's roll and pitch are the camera's, 0)", one_of("down|gimbal")};
  static constexpr Param<double> kFrameTimeout{"frame_timeout", 5.0, "no picture for this long ends the run with an error (s)", range(0.1, 600)};
  static constexpr Param<double> kHoverAfter{"hover_after", 0.5, "no new picture, or no message from the vehicle, this long: zero velocity (s)", range(0.05, 60)};
  static constexpr Param<double> kLandAfter{"land_after", 2.0, "heartbeat lost this long: stop the setpoints, the autopilot's failsafe takes over (s)", range(0.1, 600)};
  static constexpr Param<double> kMinBattery{"min_battery", 15.0, "land below this battery (%)", range(0, 100)};
  static constexpr Param<double> kLandWait{"land_wait", 20.0, "at the end, wait this long at most for the vehicle to say it landed (s)", range(0, 600)};
  static constexpr Param<double> kStickSpeed{"stick_speed", 2.0, "a controller that sends only sticks: m/s at full roll/pitch (gaz: 1 m/s, yaw: 60 deg/s)", range(0.1, 20)};
  static constexpr Param<int> kFrames{"frames", 0, "stop after this many frames (0: until the graph stops)", at_least(0)};
  static NodeSpec spec() {
    return skygraph::spec("mavlink.link", Kind::source, "MAVLink v2 link to a PX4/ArduPilot multicopter: camera and state in (commands via mavlink.command)",
                          kFrame, kState, kHost, kPort, kLocalPort, kVideoPort, kAutopilot, kSysid, kCompid, kLink, kSetpointHz,
                          kTakeoffAltitude, kCamera, kFrameTimeout, kHoverAfter, kLandAfter, kMinBattery, kLandWait, kStickSpeed, kFrames);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  std::shared_ptr<LinkCore> core_;
  std::int64_t n_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

class MavlinkCommand : public Node {
 public:
  static constexpr Input<Command> kCommand{"command", "velocities (has_velocity) or sticks, or an action (takeoff, land, hover, emergency)"};
  static constexpr Param<std::string> kLink{"link", "main", "name of the mavlink.link to fly", uses_link("MAVLink link")};
  static NodeSpec spec() {
    return skygraph::spec("mavlink.command", Kind::sink, "Sends a controller's commands over a mavlink.link as setpoints", kCommand, kLink);
  }
  void process(Context& ctx) override;
  void close() override;

 private:
  UnsentCommands unsent_;
};

}  // namespace skygraph::mavlink

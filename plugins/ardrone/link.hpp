// ardrone.link: a real AR.Drone 2.0 client (PROTOCOL.md §8). Frames and navdata come out
// of `ardrone.link`; commands go in through `ardrone.command` (same `link:` name, paired when the
// graph loads: a name no ardrone.link provides is an error at its line), so the
// image thread and the control thread of a realtime graph each hold one end.
//
//   drone: { type: ardrone.link, params: { host: 192.168.1.1 }, thread: image }
//   fly:   { type: ardrone.command, inputs: { command: follow.command }, thread: control }
//
// Safety: navdata silent > hover_after s -> hover; > land_after s -> land; no new picture for
// hover_after s -> hover (the controller would steer on a stale view); the run ending
// (any reason: done, error, Ctrl-C) -> land before the sockets close; a drone that is
// already flying when we connect keeps flying (navdata is read before any REF is sent);
// emergency is sent as an edge; battery below min_battery -> land.
#pragma once

#include <skygraph/link_ends.hpp>
#include <skygraph/skygraph.hpp>

#include <chrono>
#include <memory>

namespace skygraph::ardrone {

class LinkCore;  // sockets and threads, shared by name

class ArdroneLink : public Node {
 public:
  static constexpr Output<Frame> kFrame{"frame", "bottom camera, BGR, decoded from the drone's H.264: 640x480 with resize 4:3 (the default), 640x360 as streamed"};
  static constexpr Output<DroneState> kState{"state", "navdata: flying, altitude, attitude, speeds, battery, state bits"};
  static constexpr Param<std::string> kHost{"host", "127.0.0.1", "the drone (192.168.1.1 on its Wi-Fi; default: the simulated one)"};
  static constexpr Param<int> kAtPort{"at_port", 5556, "AT commands (UDP)", range(1, 65535)};
  static constexpr Param<int> kNavdataPort{"navdata_port", 5554, "navdata (UDP)", range(1, 65535)};
  static constexpr Param<int> kVideoPort{"video_port", 5555, "video (TCP)", range(1, 65535)};
  static constexpr Param<std::string> kLink{"link", "main", "name shared with ardrone.command", provides_link("AR.Drone link")};
  static constexpr Param<int> kChannel{"video_channel", 1, "camera: 0 front, 1 bottom", range(0, 4)};
  static constexpr Param<double> kFrameTimeout{"frame_timeout", 5.0, "no picture for this long ends the run with an error (s)", range(0.1, 600)};
  static constexpr Param<double> kHoverAfter{"hover_after", 0.5, "navdata silent, or no new picture, this long: hover (s)", range(0.05, 60)};
  static constexpr Param<double> kLandAfter{"land_after", 2.0, "navdata silent this long: land (s)", range(0.1, 600)};
  static constexpr Param<double> kMinBattery{"min_battery", 10.0, "land below this battery (%)", range(0, 100)};
  // The bottom sensor is 4:3 (320x240) but arrives stretched into the 640x360 stream.
  static constexpr Param<std::string> kResize{"resize", "4:3", "4:3: undo the stream's 16:9 stretch; none: as decoded", one_of("4:3|none")};
  static constexpr Param<std::string> kRepeats{"repeats", "drop", "repeated pictures (the stream's skip frames: the same pixels again): drop or keep", one_of("drop|keep")};
  static constexpr Param<int> kFrames{"frames", 0, "stop after this many frames (0: until the graph stops)", at_least(0)};
  static NodeSpec spec() {
    return skygraph::spec("ardrone.link", Kind::source, "AR.Drone 2.0 link: video and navdata in (commands via ardrone.command)",
                          kFrame, kState, kHost, kAtPort, kNavdataPort, kVideoPort, kLink, kChannel, kFrameTimeout,
                          kHoverAfter, kLandAfter, kMinBattery, kResize, kRepeats, kFrames);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;
  void close() override;

 private:
  std::shared_ptr<LinkCore> core_;
  std::int64_t n_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

class ArdroneCommand : public Node {
 public:
  static constexpr Input<Command> kCommand{"command", "sticks in [-1, 1] or an action (takeoff, land, hover, emergency)"};
  static constexpr Param<std::string> kLink{"link", "main", "name of the ardrone.link to fly", uses_link("AR.Drone link")};
  static NodeSpec spec() {
    return skygraph::spec("ardrone.command", Kind::sink, "Sends a controller's commands over an ardrone.link", kCommand, kLink);
  }
  void process(Context& ctx) override;
  void close() override;

 private:
  UnsentCommands unsent_;
};

}  // namespace skygraph::ardrone

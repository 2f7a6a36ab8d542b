// The simulated AR.Drone 2.0 behind the real protocol (PROTOCOL.md §7): AT commands on
// UDP, navdata to whoever woke the navdata port, PaVE-framed H.264 of the bottom camera on
// TCP. Real clients (ours, node-ar-drone) cannot tell it from a drone on loopback.
//
//   ArdroneServer srv(world, {});          // binds 127.0.0.1:5554/5555/5556, starts its threads
//   world->command(srv.command());         // each frame: what the AT state asks of the drone
//   world->step(); srv.frame(world->render(), world->frame());
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "world.hpp"

namespace skygraph::sim {

struct ArdroneServerOptions {
  std::string host = "127.0.0.1";
  int at_port = 5556, navdata_port = 5554, video_port = 5555;
  double navdata_hz = 15;       // demo mode rate
  int idr_interval = 1;         // 1: every frame a fresh picture; n: n-1 skip frames between
  double takeoff_altitude = 1.0;  // m, where TRANS_TAKEOFF becomes HOVERING
  bool start_landed = true;
};

class ArdroneServer {
 public:
  ArdroneServer(std::shared_ptr<World> world, ArdroneServerOptions opt);  // throws Error naming the port
  ~ArdroneServer();
  ArdroneServer(const ArdroneServer&) = delete;
  ArdroneServer& operator=(const ArdroneServer&) = delete;

  // The drone command the protocol state asks for now (call once per frame, before step).
  Command command();
  // Stream the current bottom-camera picture to every video client (empty: repeat the last one).
  void frame(const cv::Mat& bgr, std::int64_t index, double time_s);
  // One AT datagram as if it had arrived on the AT port (the AT thread's path; fuzzing feeds it too).
  void datagram(std::string_view bytes);
  // The navdata packet the drone would send now (demo or bootstrap).
  std::vector<std::uint8_t> navdata_packet();
  bool has_video_clients() const { return clients_.load() > 0; }
  int at_commands() const { return commands_.load(); }

 private:
  void at_loop();
  void navdata_loop();
  void video_loop();
  void handle(const std::string& name, std::int64_t seq, const std::vector<std::string>& args);

  std::shared_ptr<World> world_;
  ArdroneServerOptions opt_;
  int at_fd_ = -1, nav_fd_ = -1, video_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<int> clients_{0}, commands_{0};
  std::thread at_thread_, nav_thread_, video_thread_;

  std::mutex mu_;  // the protocol state below
  std::int64_t last_seq_ = 0;
  std::uint32_t ref_ = 0, prev_ref_ = 0;
  bool emergency_ = false, emergency_edge_ = false, ack_ = false, bootstrap_ = true, demo_ = true;
  bool watchdog_ = true;
  int channel_ = 1;  // AR.Drone 2: 0 front, 1 bottom; only the bottom is simulated
  int ctrl_ = 2;     // LANDED
  int pcmd_flag_ = 0;
  float pcmd_[4] = {0, 0, 0, 0};
  std::chrono::steady_clock::time_point last_at_ = std::chrono::steady_clock::now();
  std::uint32_t nav_seq_ = 0;
  DroneState state_;  // the drone as of the last command(): navdata reports it

  std::mutex video_mu_;
  std::vector<int> video_clients_;
  std::uint32_t video_bytes_ = 0, video_frames_ = 0;
  struct Encoder;
  std::unique_ptr<Encoder> enc_;
};

}  // namespace skygraph::sim

#include "ardrone_server.hpp"

#include <skygraph/node.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "at.hpp"
#include "h264.hpp"
#include "navdata.hpp"
#include "net.hpp"
#include "pave.hpp"

namespace skygraph::sim {

using skygraph::Error;

namespace ad = skygraph::ardrone;
using Clock = std::chrono::steady_clock;

struct ArdroneServer::Encoder {
  ad::PcmEncoder pcm{640, 360};
};

namespace {
sockaddr_in address(const std::string& host, int port) {
  const auto a = ad::ipv4(host, port);
  if (!a) throw Error("sim.ardrone: host '" + host + "' is not an IPv4 address");
  return *a;
}
int bound(int type, const std::string& host, int port, const char* what) {
  const int fd = ::socket(AF_INET, type | SOCK_CLOEXEC, 0);
  if (fd < 0) throw Error(std::string("sim.ardrone: socket: ") + std::strerror(errno));
  const int one = 1;
  // TCP: rebind past TIME_WAIT. Not UDP, where Linux would let a second drone share the port.
  if (type == SOCK_STREAM) ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const sockaddr_in a = address(host, port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd);
    throw Error("sim.ardrone: cannot bind " + std::string(what) + " " + host + ":" + std::to_string(port) + ": " +
                std::strerror(e) + (e == EADDRINUSE ? " (another drone or simulator is running?)" : ""));
  }
  if (type == SOCK_STREAM && ::listen(fd, 4) != 0) throw Error("sim.ardrone: listen on " + std::to_string(port) + " failed");
  return fd;
}
}  // namespace

ArdroneServer::ArdroneServer(std::shared_ptr<World> world, ArdroneServerOptions opt)
    : world_(std::move(world)), opt_(std::move(opt)), enc_(std::make_unique<Encoder>()) {
  at_fd_ = bound(SOCK_DGRAM, opt_.host, opt_.at_port, "AT port");
  try {
    nav_fd_ = bound(SOCK_DGRAM, opt_.host, opt_.navdata_port, "navdata port");
    video_fd_ = bound(SOCK_STREAM, opt_.host, opt_.video_port, "video port");
  } catch (...) {
    for (int fd : {at_fd_, nav_fd_})
      if (fd >= 0) ::close(fd);
    throw;
  }
  if (opt_.start_landed) {  // motors off, on the floor, before anyone can see navdata
    world_->step();
    // (After the step: a profile's link latency would hold a queued command back, and a world
    // that waits for its client shows this state until it comes.)
    world_->put_down();
  }
  state_ = world_->drone_state();
  at_thread_ = std::thread([this] { at_loop(); });
  nav_thread_ = std::thread([this] { navdata_loop(); });
  video_thread_ = std::thread([this] { video_loop(); });
}

ArdroneServer::~ArdroneServer() {
  stop_ = true;
  for (auto* t : {&at_thread_, &nav_thread_, &video_thread_})
    if (t->joinable()) t->join();
  for (int fd : {at_fd_, nav_fd_, video_fd_})
    if (fd >= 0) ::close(fd);
  for (int fd : video_clients_) ::close(fd);
}

void ArdroneServer::at_loop() {
  char buf[2048];
  while (!stop_) {
    if (!ad::readable(at_fd_, 50)) continue;
    const ssize_t n = ::recv(at_fd_, buf, sizeof buf, 0);
    if (n <= 0) continue;
    datagram(std::string_view(buf, size_t(n)));
  }
}

void ArdroneServer::datagram(std::string_view bytes) {
  if (bytes.size() > 1024) return;  // the drone rejects whole datagrams over 1024 bytes
  std::lock_guard lk(mu_);
  last_at_ = Clock::now();
  for (const auto& c : ad::parse_at(bytes)) handle(c.name, c.seq, c.args);
}

void ArdroneServer::handle(const std::string& name, std::int64_t seq, const std::vector<std::string>& args) {
  if (seq == 1) last_seq_ = 0;  // seq 1 resets the counter (a client restarting)
  if (seq <= last_seq_) return;  // stale
  last_seq_ = seq;
  ++commands_;
  ad::AtCommand c{name, seq, args};
  if (name == "REF") {
    ref_ = std::uint32_t(c.int_arg(0)) & (ad::kRefTakeoff | ad::kRefEmergency);  // latched level
    if ((ref_ & ad::kRefEmergency) && !(prev_ref_ & ad::kRefEmergency)) emergency_edge_ = true;
    prev_ref_ = ref_;
  } else if (name == "PCMD" && args.size() >= 5) {
    pcmd_flag_ = int(c.int_arg(0));
    for (int i = 0; i < 4; ++i) pcmd_[i] = std::clamp(c.float_arg(size_t(i + 1)), -1.f, 1.f);
    for (float& v : pcmd_)
      if (!std::isfinite(v)) v = 0;
  } else if (name == "CONFIG" && args.size() >= 2) {
    ack_ = true;
    if (args[0] == "general:navdata_demo") bootstrap_ = false, demo_ = args[1] == "TRUE";
    if (args[0] == "video:video_channel") channel_ = int(c.int_arg(1, 1));
    // The firmware's limits the sticks are fractions of (PROTOCOL.md 2.4): the drone honours them.
    if (args[0] == "control:euler_angle_max" || args[0] == "control:control_vz_max" || args[0] == "control:control_yaw") {
      char* end = nullptr;
      const double v = std::strtod(args[1].c_str(), &end);
      if (end != args[1].c_str()) world_->configure(args[0], v);
    }
  } else if (name == "CTRL" && c.int_arg(0) == 5) {
    ack_ = false;
  } else if (name == "COMWDG") {
    watchdog_ = false;
  }
}

Command ArdroneServer::command() {
  std::lock_guard lk(mu_);
  const DronePose& pose = world_->drone().pose();
  Command c;
  const bool flying = pose.flying;
  if (emergency_edge_) {
    emergency_edge_ = false;
    if (emergency_) {
      emergency_ = false, ctrl_ = 2;  // reset: LANDED
    } else if (flying) {
      emergency_ = true, ctrl_ = 0;  // motors cut
      c.action = Command::Action::emergency;
    }
  }
  const double silent = std::chrono::duration<double>(Clock::now() - last_at_).count();
  if (silent > 0.05) watchdog_ = true;
  if (c.action == Command::Action::none && !emergency_) {
    const bool want_up = ref_ & ad::kRefTakeoff;
    if (!flying) {
      if (ctrl_ == 8 || ctrl_ == 3 || ctrl_ == 4) ctrl_ = 2;  // touched down: LANDED
      if (want_up && world_->drone().battery() > 5) {
        c.action = Command::Action::takeoff;
        ctrl_ = 6;  // TRANS_TAKEOFF, FLY set at once
      }
    } else if (!want_up) {
      if (ctrl_ != 8) c.action = Command::Action::land;
      ctrl_ = 8;  // TRANS_LANDING
    } else if (ctrl_ == 6) {
      c.gaz = float(world_->scenario().profile.takeoff_climb);  // climb to the takeoff height, then hover
      if (pose.z >= opt_.takeoff_altitude) ctrl_ = 4;
    } else if (silent > 2.0) {
      c.action = Command::Action::hover;  // link lost: hold position
      ctrl_ = 4;
    } else if (pcmd_flag_ & 1) {
      c.roll = pcmd_[0], c.pitch = pcmd_[1], c.gaz = pcmd_[2], c.yaw = pcmd_[3];
      ctrl_ = 3;  // FLYING
    } else {
      c.action = Command::Action::hover;
      ctrl_ = 4;  // HOVERING
    }
  }
  if (!flying && ctrl_ == 6 && c.action != Command::Action::takeoff) ctrl_ = 2;
  state_ = world_->drone_state();
  return c;
}

std::vector<std::uint8_t> ArdroneServer::navdata_packet() {
  std::lock_guard lk(mu_);
  namespace st = ad::state;
  std::uint32_t s = st::kAltitude | st::kCamera | st::kPicVersion | st::kThreads | st::kVideo;
  if (state_.flying) s |= st::kFly;
  if (ack_) s |= st::kCommandAck;
  if (demo_) s |= st::kNavdataDemo;
  if (bootstrap_) s |= st::kNavdataBootstrap;
  if (watchdog_) s |= st::kComWatchdog;
  if (emergency_) s |= st::kEmergency;
  if (state_.battery_pct < 20) s |= st::kVbatLow;
  ++nav_seq_;
  if (bootstrap_) return ad::build_navdata(s, nav_seq_, nullptr);
  ad::NavdataDemo d;
  d.ctrl = ad::CtrlState(ctrl_);
  d.battery_pct = std::uint32_t(std::lround(state_.battery_pct));
  d.theta_mdeg = float(state_.pitch_deg * 1000), d.phi_mdeg = float(state_.roll_deg * 1000);
  d.psi_mdeg = float(state_.yaw_deg * 1000);
  d.altitude_mm = std::int32_t(std::lround(state_.altitude_m * 1000));
  d.vx_mmps = float(state_.vx_mps * 1000), d.vy_mmps = float(state_.vy_mps * 1000), d.vz_mmps = float(state_.vz_mps * 1000);
  d.num_frames = nav_seq_;
  return ad::build_navdata(s, nav_seq_, &d);
}

void ArdroneServer::navdata_loop() {
  sockaddr_in peer{};
  socklen_t plen = 0;
  bool have_peer = false;
  auto next = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / opt_.navdata_hz));
  while (!stop_) {
    const int wait = int(std::max<long>(0, std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count()));
    if (ad::readable(nav_fd_, std::min(wait, 50))) {
      // Any datagram wakes the stream, to its source address and port (not 5554).
      char b[64];
      sockaddr_in from{};
      socklen_t flen = sizeof from;
      if (::recvfrom(nav_fd_, b, sizeof b, 0, reinterpret_cast<sockaddr*>(&from), &flen) >= 0) {
        peer = from, plen = flen, have_peer = true;
      }
      continue;
    }
    if (Clock::now() < next) continue;
    next += period;
    if (!have_peer) continue;
    const auto p = navdata_packet();
    ::sendto(nav_fd_, p.data(), p.size(), 0, reinterpret_cast<const sockaddr*>(&peer), plen);
  }
}

void ArdroneServer::video_loop() {
  while (!stop_) {
    if (!ad::readable(video_fd_, 100)) continue;
    const int c = ::accept4(video_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) continue;
    const int one = 1;
    ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    timeval tv{0, 200000};  // a client that stops reading is dropped, not waited for
    ::setsockopt(c, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    std::lock_guard lk(video_mu_);
    video_clients_.push_back(c);
    clients_ = int(video_clients_.size());
  }
}

void ArdroneServer::frame(const cv::Mat& bgr, std::int64_t index, double time_s) {
  if (!has_video_clients() || (bgr.empty() && video_frames_ == 0)) return;
  std::lock_guard lk(video_mu_);
  // A new client must start on a picture: an IDR at every interval and for every newcomer.
  // No picture (bgr empty): the previous one again, as a skip frame.
  const bool idr = !bgr.empty() && video_frames_ % std::uint32_t(std::max(1, opt_.idr_interval)) == 0;
  const auto au = idr ? enc_->pcm.idr(bgr) : enc_->pcm.repeat();
  ad::PaveHeader h;
  h.frame_number = std::uint32_t(index);
  h.timestamp_ms = std::uint32_t(std::lround(time_s * 1000));
  h.frame_type = idr ? 1 : 3;
  h.header1_size = idr ? std::uint8_t(enc_->pcm.sps_bytes()) : 0;
  h.header2_size = idr ? std::uint8_t(enc_->pcm.pps_bytes()) : 0;
  h.encoded_height = std::uint16_t(enc_->pcm.coded_height());
  h.stream_byte_position = video_bytes_;
  const auto pkt = ad::write_pave(h, au);
  video_bytes_ += std::uint32_t(au.size());
  ++video_frames_;
  for (auto it = video_clients_.begin(); it != video_clients_.end();) {
    size_t sent = 0;
    while (sent < pkt.size()) {
      const ssize_t n = ::send(*it, pkt.data() + sent, pkt.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += size_t(n);
    }
    if (sent < pkt.size()) {
      ::close(*it);
      it = video_clients_.erase(it);
    } else {
      ++it;
    }
  }
  clients_ = int(video_clients_.size());
}

}  // namespace skygraph::sim

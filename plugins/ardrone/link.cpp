#include "link.hpp"

#include <skygraph/link_ends.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <iostream>
#include <sstream>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "at.hpp"
#include "h264.hpp"
#include "navdata.hpp"
#include "net.hpp"
#include "pave.hpp"

namespace skygraph::ardrone {

using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
std::string num(double v) {  // 0.5, not 0.500000
  std::ostringstream os;
  os << v;
  return os.str();
}
sockaddr_in address(const std::string& host, int port) {
  const auto a = ipv4(host, port);
  if (!a) throw Error("ardrone.link: host '" + host + "' is not an IPv4 address");
  return *a;
}
}  // namespace

struct LinkOptions {
  std::string host;
  int at_port, navdata_port, video_port, channel;
  double hover_after, land_after, min_battery;
  bool drop_repeats = true;
};

// A repeated picture (the stream's skip frames: the encoder had nothing new) decodes to
// exactly the same pixels again. It carries no information and, passed on, stalls every
// tracker's motion for a frame. Exactly: a still scene with one small mover is news.
bool same_picture(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty() || a.size() != b.size() || a.type() != b.type()) return false;
  return cv::norm(a, b, cv::NORM_INF) == 0;
}

class LinkCore {
 public:
  explicit LinkCore(LinkOptions o) : o_(std::move(o)), at_addr_(address(o_.host, o_.at_port)), nav_addr_(address(o_.host, o_.navdata_port)),
                                     video_addr_(address(o_.host, o_.video_port)) {
    at_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);  // ephemeral local ports, as real drones accept
    nav_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (at_fd_ < 0 || nav_fd_ < 0) throw Error(std::string("ardrone.link: socket: ") + std::strerror(errno));
    configs_ = {{"general:navdata_demo", "TRUE"}, {"video:video_channel", std::to_string(o_.channel)}};
    threads_.emplace_back([this] { navdata_loop(); });
    threads_.emplace_back([this] { command_loop(); });
    threads_.emplace_back([this] { video_loop(); });
  }
  ~LinkCore() { shutdown(); }

  void set_command(const Command& c) {
    std::lock_guard lk(mu_);
    // Only takeoff/land decide whether it flies; sticks arriving before the first navdata must
    // not make the link send REF 0 to a drone it then learns was flying.
    if (c.action == Command::Action::takeoff) want_fly_ = true, commanded_ = true;
    if (c.action == Command::Action::land) want_fly_ = false, commanded_ = true;
    if (c.action == Command::Action::emergency) emergency_ticks_ = 5;  // bit 8 for a few cycles, then released: an edge
    sticks_ = c.action == Command::Action::none ? c : Command{};
    // A new tilt limit: one more CONFIG through the ACK handshake (after any still queued).
    if (c.max_tilt_deg > 0 && c.max_tilt_deg != tilt_deg_) {
      tilt_deg_ = c.max_tilt_deg;
      char rad[32];
      std::snprintf(rad, sizeof rad, "%.4f", std::clamp(double(c.max_tilt_deg), 5.0, 30.0) * CV_PI / 180);
      configs_.emplace_back("control:euler_angle_max", rad);
      log(std::string("control:euler_angle_max ") + rad + " rad");
    }
    fresh_ = true;
    cmd_cv_.notify_one();  // out now, not at the next 30 ms slot
  }
  // The next decoded picture, waiting up to `timeout` s; empty on timeout or shutdown.
  cv::Mat next_frame(double timeout) {
    std::unique_lock lk(frame_mu_);
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    while (frame_.empty() && !stop_ && Clock::now() < until) {
      frame_cv_.wait_for(lk, std::chrono::milliseconds(100));
      lk.unlock();
      const bool g = gone();
      lk.lock();
      if (g) break;
    }
    cv::Mat f;
    std::swap(f, frame_);
    return f;
  }
  // The drone (or simulator) closed the video stream and stopped sending navdata: it is gone.
  bool gone() {
    std::lock_guard lk(mu_);
    return !video_up_ && had_video_ && have_nav_ && since(last_nav_) > 1.0;
  }
  DroneState state() {
    std::lock_guard lk(mu_);
    return state_;
  }
  // Seconds since the last navdata; -1 when none ever came.
  double nav_silence() {
    std::lock_guard lk(mu_);
    return have_nav_ ? since(last_nav_) : -1;
  }
  // Land (when flying), wait for the drone to say so (or go silent), then close everything.
  void shutdown() {
    if (stop_) return;
    {
      std::lock_guard lk(mu_);
      want_fly_ = false;
      sticks_ = Command{};
    }
    const auto t0 = Clock::now();
    while (since(t0) < 5.0) {
      {
        std::lock_guard lk(mu_);
        if (!have_nav_ || !(nav_state_ & state::kFly) || since(last_nav_) > 1.0) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
    stop_ = true;
    frame_cv_.notify_all();
    {
      std::lock_guard lk(mu_);
      cmd_cv_.notify_all();
    }
    for (auto& t : threads_) t.join();
    for (int fd : {at_fd_, nav_fd_, video_fd_})
      if (fd >= 0) ::close(fd);
  }

 private:
  void log(const std::string& what) { std::cerr << "ardrone.link: " << o_.host << ": " << what << "\n"; }
  void send_at(const std::string& d) {
    ::sendto(at_fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&at_addr_), sizeof at_addr_);
  }

  void navdata_loop() {
    const std::uint8_t wake[4] = {1, 0, 0, 0};
    auto last_wake = Clock::now() - std::chrono::seconds(10);
    std::uint8_t buf[8192];
    while (!stop_) {
      bool silent;
      {
        std::lock_guard lk(mu_);
        silent = !have_nav_ || since(last_nav_) > 0.5;
      }
      if (silent && since(last_wake) > 0.2) {  // (re)wake: the drone streams to our source port
        ::sendto(nav_fd_, wake, sizeof wake, 0, reinterpret_cast<const sockaddr*>(&nav_addr_), sizeof nav_addr_);
        last_wake = Clock::now();
      }
      if (!readable(nav_fd_, 50)) continue;
      const ssize_t n = ::recv(nav_fd_, buf, sizeof buf, 0);
      if (n <= 0) continue;
      const auto nd = parse_navdata(std::span(buf, size_t(n)));
      if (!nd) continue;  // garbage or a bad checksum: dropped, never trusted
      std::lock_guard lk(mu_);
      if (have_nav_ && nd->seq <= nav_seq_ && nav_seq_ - nd->seq < 1000) continue;  // stale (a big jump back: reboot)
      nav_seq_ = nd->seq;
      if (!have_nav_ && !commanded_) want_fly_ = nd->state & state::kFly;  // already flying: keep it flying
      have_nav_ = true;
      last_nav_ = Clock::now();
      nav_state_ = nd->state;
      state_.flying = nd->state & state::kFly;
      state_.state_bits = nd->state;
      if (nd->demo) {
        const auto& d = *nd->demo;
        state_.altitude_m = d.altitude_mm / 1000.0;
        state_.pitch_deg = d.theta_mdeg / 1000.0, state_.roll_deg = d.phi_mdeg / 1000.0, state_.yaw_deg = d.psi_mdeg / 1000.0;
        state_.vx_mps = d.vx_mmps / 1000.0, state_.vy_mps = d.vy_mmps / 1000.0, state_.vz_mps = d.vz_mmps / 1000.0;
        state_.battery_pct = d.battery_pct;
      }
    }
  }

  void command_loop() {
    AtEncoder at;  // seq from 1: resets the drone's counter
    auto next = Clock::now();
    bool ctrl_sent = false;
    enum { kIdle, kWaitAck, kWaitReset } cfg = kIdle;
    Clock::time_point cfg_sent;
    while (!stop_) {
      // Every 30 ms (the drone's watchdog wants a command well within 50 ms), and at once
      // when the controller hands over a new command.
      std::unique_lock lk(mu_);
      cmd_cv_.wait_until(lk, next, [&] { return fresh_ || stop_.load(); });
      fresh_ = false;
      next = Clock::now() + std::chrono::milliseconds(30);
      if (stop_) break;
      std::string d;
      if (!have_nav_) continue;  // never send REF before knowing whether it flies
      if (!ctrl_sent) d += at.ctrl(5), ctrl_sent = true;
      // Configuration, one key at a time with the ACK handshake; retried after 0.5 s.
      if (!configs_.empty()) {
        const bool ack = nav_state_ & state::kCommandAck;
        if (cfg == kIdle || (cfg == kWaitAck && since(cfg_sent) > 0.5)) {
          d += at.config(configs_.front().first, configs_.front().second);
          cfg = kWaitAck, cfg_sent = Clock::now();
        } else if (cfg == kWaitAck && ack) {
          d += at.ctrl(5);
          cfg = kWaitReset;
        } else if (cfg == kWaitReset && !ack) {
          configs_.pop_front();
          cfg = kIdle;
        } else if (cfg == kWaitReset && since(cfg_sent) > 1.0) {
          d += at.ctrl(5), cfg_sent = Clock::now();
        }
      }
      const double silent = since(last_nav_);
      const bool low_battery = state_.battery_pct < o_.min_battery && state_.flying;
      if (silent > o_.land_after || low_battery) {
        if (want_fly_) log(low_battery ? "battery " + std::to_string(int(state_.battery_pct)) + " %: landing"
                                       : "navdata silent " + num(o_.land_after) + " s: landing");
        want_fly_ = false;
      }
      std::uint32_t ref = want_fly_ ? kRefTakeoff : 0;
      if (emergency_ticks_ > 0) ref |= kRefEmergency, --emergency_ticks_;
      d += at.ref(ref);
      const Command& s = sticks_;
      const bool moving = s.roll != 0 || s.pitch != 0 || s.gaz != 0 || s.yaw != 0;
      // Deaf (no navdata) or blind (no new picture: the controller steers on a stale view): hover.
      const bool deaf = silent > o_.hover_after, blind = since(last_frame_) > o_.hover_after;
      if (deaf != deaf_) log(deaf ? "navdata silent " + num(o_.hover_after) + " s: hovering" : "navdata back");
      if (blind != blind_ && had_frame_) log(blind ? "no picture for " + num(o_.hover_after) + " s: hovering" : "pictures back");
      deaf_ = deaf, blind_ = blind;
      if (!moving || deaf || blind) d += at.hover();
      else d += at.pcmd(1, s.roll, s.pitch, s.gaz, s.yaw);
      if (nav_state_ & state::kComWatchdog) d += at.comwdg();
      send_at(d);
    }
  }

  void video_loop() {
    Decoder dec;
    PaveParser parser;
    cv::Mat prev;  // the last decoded picture (repeats are compared with it)
    std::vector<std::uint8_t> buf(1 << 16);
    while (!stop_) {
      if (video_fd_ < 0) {
        video_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (::connect(video_fd_, reinterpret_cast<const sockaddr*>(&video_addr_), sizeof video_addr_) != 0) {
          ::close(video_fd_);
          video_fd_ = -1;
          for (int i = 0; i < 10 && !stop_; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
          continue;
        }
        parser = PaveParser();
        last_video_ = Clock::now();
        std::lock_guard lk(mu_);
        video_up_ = had_video_ = true;
      }
      if (!readable(video_fd_, 100)) {
        if (since(last_video_) > 2.0) {  // stalled: reconnect
          ::close(video_fd_), video_fd_ = -1;
          std::lock_guard lk(mu_);
          video_up_ = false;
        }
        continue;
      }
      const ssize_t n = ::recv(video_fd_, buf.data(), buf.size(), 0);
      if (n <= 0) {
        ::close(video_fd_), video_fd_ = -1;
        {
          std::lock_guard lk(mu_);
          video_up_ = false;
        }
        frame_cv_.notify_all();
        continue;
      }
      last_video_ = Clock::now();
      parser.feed(std::span(buf.data(), size_t(n)));
      while (auto f = parser.next()) {
        cv::Mat img = dec.decode(f->payload);
        if (img.empty()) continue;
        // A repeat is not a new picture: not passed on, and a camera that only repeats is a
        // camera with no new picture (hover_after).
        const bool repeat = same_picture(img, prev);
        prev = img;
        if (repeat && o_.drop_repeats) continue;
        {
          std::lock_guard lk(mu_);
          last_frame_ = Clock::now(), had_frame_ = true;
        }
        std::lock_guard lk(frame_mu_);
        frame_ = std::move(img);  // latest wins: a slow consumer never sees stale pictures
        frame_cv_.notify_one();
      }
    }
  }

  LinkOptions o_;
  sockaddr_in at_addr_, nav_addr_, video_addr_;
  int at_fd_ = -1, nav_fd_ = -1, video_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;

  std::mutex mu_;
  bool have_nav_ = false, want_fly_ = false, commanded_ = false;
  bool video_up_ = false, had_video_ = false;  // connected now / ever
  bool deaf_ = false, blind_ = false, had_frame_ = false;
  bool fresh_ = false;  // a command arrived since the last datagram
  std::condition_variable cmd_cv_;           // hovering for want of navdata / pictures
  int emergency_ticks_ = 0;
  std::uint32_t nav_state_ = 0, nav_seq_ = 0;
  Clock::time_point last_nav_ = Clock::now(), last_video_ = Clock::now(), last_frame_ = Clock::now();
  DroneState state_;
  Command sticks_;
  std::deque<std::pair<std::string, std::string>> configs_;
  float tilt_deg_ = 0;  // the last control:euler_angle_max asked for (0: the drone's own)

  std::mutex frame_mu_;
  std::condition_variable frame_cv_;
  cv::Mat frame_;
};


void ArdroneLink::open(const RunInfo&) {
  LinkOptions o{param(kHost), param(kAtPort), param(kNavdataPort), param(kVideoPort), param(kChannel),
                param(kHoverAfter), param(kLandAfter), param(kMinBattery), param(kRepeats) == "drop"};
  core_ = std::make_shared<LinkCore>(o);
  t0_ = Clock::now();
  LinkCores<LinkCore>::put(param(kLink), core_);
}

void ArdroneLink::process(Context& ctx) {
  if (param(kFrames) > 0 && n_ >= param(kFrames)) return ctx.end_of_stream();
  const cv::Mat img = core_->next_frame(param(kFrameTimeout));
  if (img.empty() && core_->gone()) {
    std::cerr << "ardrone.link: " << param(kHost) << " closed the video stream and stopped sending navdata: ending\n";
    return ctx.end_of_stream();
  }
  if (img.empty()) {
    std::ostringstream why;
    why << "no video from " << param(kHost) << ":" << param(kVideoPort) << " for " << param(kFrameTimeout) << " s";
    const double silent = core_->nav_silence();
    if (silent < 0) why << " and no navdata from " << param(kHost) << ":" << param(kNavdataPort);
    else if (silent > param(kHoverAfter)) why << " and no navdata for " << num(std::round(silent * 10) / 10) << " s";
    why << " (is the drone on? its Wi-Fi joined? `skygraph sim serve` running?)";
    throw Error(why.str());
  }
  cv::Mat out = img;
  if (param(kResize) == "4:3" && img.cols * 3 != img.rows * 4)
    cv::resize(img, out, cv::Size(img.cols, img.cols * 3 / 4), 0, 0, cv::INTER_LINEAR);
  ctx.emit(kFrame, Frame{out, n_++, since(t0_)});
  ctx.emit(kState, core_->state());
}

void ArdroneLink::close() {
  if (core_) core_->shutdown();  // lands first
  core_.reset();
}

void ArdroneCommand::process(Context& ctx) {
  if (auto core = LinkCores<LinkCore>::find(param(kLink))) return core->set_command(ctx.get(kCommand));
  unsent_.count("ardrone.command", param(kLink));  // the loader saw the link: not open yet, or closed already
}

void ArdroneCommand::close() { unsent_.report("ardrone.command", param(kLink)); }

}  // namespace skygraph::ardrone

SKYGRAPH_PLUGIN(skygraph::ardrone::ArdroneLink, skygraph::ardrone::ArdroneCommand)

#include "link.hpp"

#include <skygraph/link_ends.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "h264.hpp"
#include "mavlink.hpp"
#include "net.hpp"
#include "rtp.hpp"

namespace skygraph::mavlink {

using Clock = std::chrono::steady_clock;

namespace {
constexpr double kDeg = CV_PI / 180;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
const char* result_name(std::uint8_t r) {
  static const char* n[] = {"ACCEPTED", "TEMPORARILY_REJECTED", "DENIED", "UNSUPPORTED", "FAILED", "IN_PROGRESS", "CANCELLED"};
  return r < 7 ? n[r] : "unknown result";
}
const char* command_name(std::uint16_t c) {
  switch (c) {
    case cmd::kArmDisarm: return "COMPONENT_ARM_DISARM";
    case cmd::kDoSetMode: return "DO_SET_MODE";
    case cmd::kNavTakeoff: return "NAV_TAKEOFF";
    case cmd::kNavLand: return "NAV_LAND";
    case cmd::kSetMessageInterval: return "SET_MESSAGE_INTERVAL";
    default: return "COMMAND_LONG";
  }
}
}  // namespace

struct LinkOptions {
  std::string host;
  int port, local_port, video_port;
  std::string autopilot;
  int sysid, compid;
  double setpoint_hz, takeoff_altitude, hover_after, land_after, min_battery, land_wait, stick_speed;
  bool gimbal;
};

class LinkCore {
 public:
  explicit LinkCore(LinkOptions o) : o_(std::move(o)) {
    const auto to = ardrone::ipv4(o_.host, o_.port);
    if (!to) throw Error("mavlink.link: host '" + o_.host + "' is not an IPv4 address");
    vehicle_ = *to;
    fd_ = bound(o_.local_port, "MAVLink");
    try {
      video_fd_ = bound(o_.video_port, "video");
    } catch (...) {
      ::close(fd_);
      throw;
    }
    const int big = 4 << 20;  // a picture arrives as a burst of datagrams
    ::setsockopt(video_fd_, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
    threads_.emplace_back([this] { rx_loop(); });
    threads_.emplace_back([this] { tx_loop(); });
    threads_.emplace_back([this] { video_loop(); });
  }
  ~LinkCore() { shutdown(); }

  void set_command(const Command& c) {
    std::lock_guard lk(mu_);
    using A = Command::Action;
    if (c.action == A::takeoff) want_fly_ = true, commanded_ = true;
    if (c.action == A::land) want_fly_ = false, commanded_ = true;
    if (c.action == A::emergency && !terminate_) terminate_ = true, log("emergency: forced disarm (motors stop)");
    cmd_ = c;
    fresh_ = true;
    cv_.notify_one();  // out now, not at the next slot
  }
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
  // The vehicle stopped talking and its camera stopped: it is gone (the simulator ended).
  bool gone() {
    std::lock_guard lk(mu_);
    return have_hb_ && since(last_hb_) > 1.5 && had_frame_ && since(last_frame_) > 1.5;
  }
  DroneState state() {
    std::lock_guard lk(mu_);
    return state_;
  }
  std::string silence() {
    std::lock_guard lk(mu_);
    if (!have_hb_) return "no HEARTBEAT from " + o_.host + ":" + std::to_string(o_.port);
    if (since(last_rx_) > o_.hover_after) return "nothing from the vehicle for " + num(std::round(since(last_rx_) * 10) / 10) + " s";
    return "";
  }
  void shutdown() {
    if (stop_) return;
    {
      std::lock_guard lk(mu_);
      want_fly_ = false, commanded_ = true;
      cmd_ = Command{};
      cv_.notify_one();
    }
    const auto t0 = Clock::now();
    bool said = false;
    while (since(t0) < o_.land_wait) {
      {
        std::lock_guard lk(mu_);
        if (!have_hb_ || since(last_hb_) > 1.0 || !in_air()) break;
        if (!said) log("landing before the link closes (at most " + num(o_.land_wait) + " s)"), said = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
    stop_ = true;
    frame_cv_.notify_all();
    {
      std::lock_guard lk(mu_);
      cv_.notify_all();
      const auto& k = parser_.counts();
      if (k.bad_crc || k.unknown || k.v1 || k.bad_flags)
        log(std::to_string(k.frames) + " frames read; dropped " + std::to_string(k.bad_crc) + " with a bad CRC, " +
            std::to_string(k.bad_flags) + " with unknown flags; skipped " + std::to_string(k.unknown) + " unknown, " +
            std::to_string(k.v1) + " MAVLink 1");
    }
    for (auto& t : threads_) t.join();
    for (int fd : {fd_, video_fd_})
      if (fd >= 0) ::close(fd);
  }

 private:
  int bound(int port, const char* what) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw Error(std::string("mavlink.link: socket: ") + std::strerror(errno));
    sockaddr_in a{};
    a.sin_family = AF_INET, a.sin_port = htons(std::uint16_t(port)), a.sin_addr.s_addr = htonl(INADDR_ANY);
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const int e = errno;
      ::close(fd);
      throw Error("mavlink.link: cannot bind " + std::string(what) + " port " + std::to_string(port) + ": " + std::strerror(e) +
                  (e == EADDRINUSE ? " (another link running?)" : ""));
    }
    return fd;
  }
  void log(const std::string& what) { std::cerr << "mavlink.link: " << o_.host << ": " << what << "\n"; }
  template <class M>
  void send(const M& m) {
    const auto b = encode(m, seq_++, std::uint8_t(o_.sysid), std::uint8_t(o_.compid));
    ::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&vehicle_), sizeof vehicle_);
  }
  bool px4() const { return autopilot_ == autopilot::kPx4; }
  // In the air by the vehicle's own word (EXTENDED_SYS_STATE), else armed and off the ground.
  bool in_air() const {
    if (have_landed_) return landed_ == landed::kInAir || landed_ == landed::kTakeoff || landed_ == landed::kLanding;
    return armed_ && state_.altitude_m > 0.3;
  }
  bool on_ground() const { return have_landed_ ? landed_ == landed::kOnGround : state_.altitude_m < 0.3; }
  bool in_offboard() const { return px4() ? custom_mode_ == mode::kPx4Offboard : custom_mode_ == mode::kArduGuided; }

  // One COMMAND_LONG at a time, resent every 0.5 s until its COMMAND_ACK (5 tries).
  void command(std::uint16_t id, std::array<float, 7> p) {
    for (const auto& q : queue_)
      if (q.c.command == id) return;  // already on its way
    CommandLong c;
    c.command = id, c.param = p, c.target_system = target_sys_, c.target_component = target_comp_;
    queue_.push_back({c, 0, {}});
  }
  void pump_commands() {
    if (queue_.empty()) return;
    auto& q = queue_.front();
    if (q.tries > 0 && since(q.sent) < 0.5) return;
    if (q.tries == 5) {
      log(std::string("no COMMAND_ACK for ") + command_name(q.c.command) + " after 5 tries");
      queue_.pop_front();
      return;
    }
    q.c.confirmation = std::uint8_t(q.tries);
    send(q.c);
    ++q.tries, q.sent = Clock::now();
  }
  void on_ack(const CommandAck& a) {
    if (queue_.empty() || queue_.front().c.command != a.command) return;
    if (a.result == result::kInProgress) return;  // the final answer follows
    if (a.result != result::kAccepted) {
      log(std::string(command_name(a.command)) + " refused: " + result_name(a.result));
    } else {
      // Accepted is done (both autopilots switch before they answer): act on it now, not at the
      // next 1 Hz heartbeat.
      const CommandLong& c = queue_.front().c;
      if (c.command == cmd::kDoSetMode)
        custom_mode_ = px4() ? std::uint32_t(c.param[1]) << 16 | std::uint32_t(c.param[2]) << 24 : std::uint32_t(c.param[1]);
      if (c.command == cmd::kArmDisarm) armed_ = c.param[0] > 0.5f;
    }
    queue_.pop_front();
  }

  void rx_loop() {
    std::uint8_t buf[4096];
    while (!stop_) {
      if (!ardrone::readable(fd_, 50)) continue;
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) continue;
      std::lock_guard lk(mu_);
      parser_.feed(std::span(buf, size_t(n)));
      while (auto m = parser_.next()) handle(*m);
    }
  }

  void handle(const Message& m) {
    if (auto hb = m.as<Heartbeat>()) {
      if (hb->autopilot == autopilot::kInvalid) return;  // a GCS or camera, not the vehicle
      if (!have_hb_) {
        target_sys_ = m.sysid, target_comp_ = m.compid;
        autopilot_ = o_.autopilot == "px4" ? autopilot::kPx4 : o_.autopilot == "ardupilot" ? autopilot::kArdupilot : hb->autopilot;
        if (autopilot_ != autopilot::kPx4 && autopilot_ != autopilot::kArdupilot) {
          log("autopilot " + std::to_string(hb->autopilot) + " is neither PX4 nor ArduPilot: flying it by PX4's rules");
          autopilot_ = autopilot::kPx4;
        }
        log(std::string("vehicle ") + std::to_string(m.sysid) + "/" + std::to_string(m.compid) + ", " + (px4() ? "PX4" : "ArduPilot") +
            (hb->armed() ? ", armed" : ", disarmed"));
        // Telemetry at the rates a follower needs (µs).
        for (auto [id, us] : {std::pair{Attitude::kId, 20000.f}, {LocalPositionNed::kId, 20000.f}, {ExtendedSysState::kId, 200000.f},
                              {SysStatus::kId, 500000.f}})
          command(cmd::kSetMessageInterval, {float(id), us, 0, 0, 0, 0, 0});
      } else if (since(last_hb_) > o_.land_after) {
        log("heartbeat back");
      }
      if (m.sysid != target_sys_) return;
      have_hb_ = true, last_hb_ = last_rx_ = Clock::now();
      armed_ = hb->armed();
      if (want_fly_ && had_offboard_ && in_offboard() && hb->custom_mode != custom_mode_ && !left_said_) {
        log(std::string("the vehicle left ") + (px4() ? "OFFBOARD" : "GUIDED") + " (pilot or failsafe): not taking it back");
        left_said_ = true;
      }
      custom_mode_ = hb->custom_mode;
      if (in_offboard() && armed_ && !had_offboard_) had_offboard_ = true, log(std::string(px4() ? "OFFBOARD" : "GUIDED") + ": the setpoints fly it");
      return;
    }
    if (m.sysid != target_sys_ || !have_hb_) return;
    last_rx_ = Clock::now();  // telemetry flows: the vehicle hears and speaks (its heartbeat is only 1 Hz)
    if (auto a = m.as<CommandAck>()) return on_ack(*a);
    if (auto a = m.as<Attitude>()) {
      if (!std::isfinite(a->roll) || !std::isfinite(a->pitch) || !std::isfinite(a->yaw)) return;
      if (!have_yaw_) yaw0_ = a->yaw;
      have_yaw_ = have_attitude_ = true;
      yaw_ = a->yaw;
      state_.roll_deg = o_.gimbal ? 0 : a->roll / kDeg, state_.pitch_deg = o_.gimbal ? 0 : a->pitch / kDeg;
      state_.yaw_deg = std::remainder((a->yaw - yaw0_) / kDeg, 360.0);
      return;
    }
    if (auto l = m.as<LocalPositionNed>()) {
      have_local_ = true;
      velocity(l->vx, l->vy, l->vz);
      if (std::isfinite(l->z)) state_.altitude_m = -l->z;
      return;
    }
    if (auto g = m.as<GlobalPositionInt>()) {
      if (!have_attitude_ && g->hdg != 65535) {  // a vehicle that sends no ATTITUDE: its heading from here
        yaw_ = g->hdg / 100.0 * kDeg;
        if (!have_yaw_) yaw0_ = yaw_, have_yaw_ = true;
        state_.yaw_deg = std::remainder((yaw_ - yaw0_) / kDeg, 360.0);
      }
      if (have_local_) return;
      velocity(g->vx / 100.0, g->vy / 100.0, g->vz / 100.0);
      state_.altitude_m = g->relative_alt / 1000.0;
      return;
    }
    if (auto e = m.as<ExtendedSysState>()) {
      have_landed_ = true, landed_ = e->landed_state;
      state_.flying = in_air();
      return;
    }
    if (auto s = m.as<SysStatus>()) {
      if (s->battery_remaining >= 0) state_.battery_pct = s->battery_remaining;
    }
  }
  // North/east/down speeds into the body frame by heading: + forwards, + right, + up.
  void velocity(double vn, double ve, double vd) {
    if (!std::isfinite(vn) || !std::isfinite(ve) || !std::isfinite(vd)) return;
    const double c = std::cos(yaw_), s = std::sin(yaw_);
    state_.vx_mps = vn * c + ve * s, state_.vy_mps = -vn * s + ve * c, state_.vz_mps = -vd;
    state_.flying = in_air();
  }

  // The setpoint the controller's command asks for (body: + forwards, + right, + up, + clockwise).
  SetPositionTargetLocalNed setpoint(bool zero) const {
    SetPositionTargetLocalNed s;
    s.target_system = target_sys_, s.target_component = target_comp_;
    s.coordinate_frame = frame::kBodyNed, s.type_mask = kVelocityYawRate;
    s.time_boot_ms = std::uint32_t(since(t0_) * 1000);
    if (zero || cmd_.action != Command::Action::none) return s;
    double f, r, u, cw;
    if (cmd_.has_velocity) {
      f = cmd_.vx_mps, r = cmd_.vy_mps, u = cmd_.vz_mps, cw = cmd_.yaw_rate_dps;
    } else {  // a stick controller: full stick is stick_speed
      f = -cmd_.pitch * o_.stick_speed, r = cmd_.roll * o_.stick_speed, u = cmd_.gaz * 1.0, cw = cmd_.yaw * 60.0;
    }
    for (double* v : {&f, &r, &u, &cw})
      if (!std::isfinite(*v)) *v = 0;
    s.vx = float(f), s.vy = float(r), s.vz = float(-u), s.yaw_rate = float(cw * kDeg);
    return s;
  }

  void tx_loop() {
    auto next = Clock::now();
    auto last_own_hb = Clock::now() - std::chrono::seconds(2);
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o_.setpoint_hz));
    while (!stop_) {
      std::unique_lock lk(mu_);
      cv_.wait_until(lk, next, [&] { return fresh_ || stop_.load(); });
      const bool fresh = fresh_;
      fresh_ = false;
      if (!fresh) next = Clock::now() + period;
      if (stop_) break;
      if (since(last_own_hb) >= 1.0) {  // ours at 1 Hz: the vehicle knows its GCS is alive
        Heartbeat h;
        h.type = 6, h.autopilot = autopilot::kInvalid, h.system_status = 4;
        send(h);
        last_own_hb = Clock::now();
      }
      if (!have_hb_) continue;
      const double silent = since(last_hb_);
      if (silent > o_.land_after) {
        if (!lost_) {
          log("heartbeat lost " + num(o_.land_after) + " s: setpoints stopped; the autopilot's own failsafe takes over (" +
              (px4() ? "PX4: COM_OF_LOSS_T, then COM_OBL_RC_ACT" : "ArduPilot: GUID_TIMEOUT, brake and hold") + ")");
          lost_ = true;
        }
        continue;
      }
      lost_ = false;
      fly(since(last_rx_));
      pump_commands();
    }
  }

  void fly(double silent) {
    if (terminate_) {
      if (!terminated_) command(cmd::kArmDisarm, {0, 21196, 0, 0, 0, 0, 0}), terminated_ = true;
      return;
    }
    const bool air = in_air();
    if (!seen_state_) {  // a vehicle already flying when we connect keeps flying
      seen_state_ = true;
      if (!commanded_ && air) want_fly_ = true, log("vehicle already flying: taking it over in the air");
    }
    if (air && state_.battery_pct < o_.min_battery && want_fly_) {
      log("battery " + std::to_string(int(state_.battery_pct)) + " %: landing");
      want_fly_ = false, commanded_ = true;
    }
    if (!want_fly_) {
      takeoff_done_ = false, streaming_since_.reset();
      if (air && commanded_ && !landing_sent_) {
        command(cmd::kNavLand, {0, 0, 0, NAN, NAN, NAN, NAN});
        landing_sent_ = true;
        log("landing (NAV_LAND)");
      }
      if (!air) landing_sent_ = false;
      return;
    }
    landing_sent_ = false;
    if (left_said_) return;  // someone else has it now
    const bool deaf = silent > o_.hover_after, blind = had_frame_ && since(last_frame_) > o_.hover_after;
    if (deaf != deaf_) log(deaf ? "vehicle silent " + num(o_.hover_after) + " s: zero velocity" : "vehicle heard again");
    if (blind != blind_) log(blind ? "no picture for " + num(o_.hover_after) + " s: zero velocity" : "pictures back");
    deaf_ = deaf, blind_ = blind;
    if (!armed_ && !on_ground()) return;  // never arm one that is not on the ground
    if (air && !takeoff_done_ && state_.altitude_m >= o_.takeoff_altitude - 0.15) {
      takeoff_done_ = true;
      log("flying at " + num(std::round(state_.altitude_m * 10) / 10) + " m: setpoints from the controller");
    }
    if (px4()) {
      // Stream first (proof of life ≥ 1 s), then OFFBOARD, then arm; the link climbs in OFFBOARD.
      if (!streaming_since_) streaming_since_ = Clock::now();
      if (!in_offboard() && since(*streaming_since_) >= 1.1) command(cmd::kDoSetMode, {1, 6, 0, 0, 0, 0, 0});
      if (in_offboard() && !armed_) command(cmd::kArmDisarm, {1, 0, 0, 0, 0, 0, 0});
      SetPositionTargetLocalNed s = setpoint(true);
      if (takeoff_done_) s = setpoint(deaf || blind);
      else if (armed_ && in_offboard()) s.vz = -0.8f;  // up to takeoff_altitude
      send(s);
      return;
    }
    // ArduPilot: GUIDED, arm, NAV_TAKEOFF to takeoff_altitude above home, then setpoints.
    if (!in_offboard()) return command(cmd::kDoSetMode, {1, float(mode::kArduGuided), 0, 0, 0, 0, 0});
    if (!armed_) return command(cmd::kArmDisarm, {1, 0, 0, 0, 0, 0, 0});
    if (!takeoff_done_) {
      if (on_ground() && !takeoff_sent_) {
        command(cmd::kNavTakeoff, {0, 0, 0, NAN, NAN, NAN, float(o_.takeoff_altitude)});
        takeoff_sent_ = true;
      }
      return;  // setpoints now would cut the takeoff short
    }
    takeoff_sent_ = false;
    send(setpoint(deaf || blind));
  }

  void video_loop() {
    ardrone::Decoder dec;
    RtpDepacketizer rtp;
    std::vector<std::uint8_t> buf(65536);
    while (!stop_) {
      if (!ardrone::readable(video_fd_, 100)) continue;
      const ssize_t n = ::recv(video_fd_, buf.data(), buf.size(), 0);
      if (n <= 0) continue;
      rtp.feed(std::span(buf.data(), size_t(n)));
      while (auto au = rtp.next()) {
        cv::Mat img = dec.decode(*au);
        if (img.empty()) continue;
        {
          std::lock_guard lk(mu_);
          last_frame_ = Clock::now(), had_frame_ = true;
        }
        std::lock_guard lk(frame_mu_);
        frame_ = std::move(img);  // latest wins
        frame_cv_.notify_one();
      }
    }
  }

  LinkOptions o_;
  sockaddr_in vehicle_{};
  int fd_ = -1, video_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
  Clock::time_point t0_ = Clock::now();

  std::mutex mu_;  // everything below
  std::condition_variable cv_;
  Parser parser_;
  std::uint8_t seq_ = 0;
  struct Pending {
    CommandLong c;
    int tries;
    Clock::time_point sent;
  };
  std::deque<Pending> queue_;
  bool have_hb_ = false, have_local_ = false, have_landed_ = false, have_yaw_ = false, have_attitude_ = false;
  std::uint8_t autopilot_ = 0, target_sys_ = 1, target_comp_ = 1, landed_ = 0;
  std::uint32_t custom_mode_ = 0;
  bool armed_ = false, want_fly_ = false, commanded_ = false, fresh_ = false, seen_state_ = false;
  bool terminate_ = false, terminated_ = false, lost_ = false, deaf_ = false, blind_ = false;
  bool had_offboard_ = false, left_said_ = false, takeoff_done_ = false, takeoff_sent_ = false, landing_sent_ = false;
  std::optional<Clock::time_point> streaming_since_;
  double yaw_ = 0, yaw0_ = 0;
  Clock::time_point last_hb_ = Clock::now(), last_rx_ = Clock::now(), last_frame_ = Clock::now();
  bool had_frame_ = false;
  DroneState state_;
  Command cmd_;

  std::mutex frame_mu_;
  std::condition_variable frame_cv_;
  cv::Mat frame_;
};


void MavlinkLink::open(const RunInfo&) {
  LinkOptions o{param(kHost),        param(kPort),       param(kLocalPort),  param(kVideoPort),      param(kAutopilot),
                param(kSysid),       param(kCompid),     param(kSetpointHz), param(kTakeoffAltitude), param(kHoverAfter),
                param(kLandAfter),   param(kMinBattery), param(kLandWait),   param(kStickSpeed),     param(kCamera) == "gimbal"};
  core_ = std::make_shared<LinkCore>(o);
  t0_ = Clock::now();
  LinkCores<LinkCore>::put(param(kLink), core_);
}

void MavlinkLink::process(Context& ctx) {
  if (param(kFrames) > 0 && n_ >= param(kFrames)) return ctx.end_of_stream();
  const cv::Mat img = core_->next_frame(param(kFrameTimeout));
  if (img.empty() && core_->gone()) {
    std::cerr << "mavlink.link: " << param(kHost) << " stopped its heartbeat and its camera: ending\n";
    return ctx.end_of_stream();
  }
  if (img.empty()) {
    std::ostringstream why;
    why << "no video on UDP port " << param(kVideoPort) << " for " << param(kFrameTimeout) << " s";
    if (const auto s = core_->silence(); !s.empty()) why << " and " << s;
    why << " (is the vehicle on? its camera streaming RTP/H.264 here? `skygraph sim serve --mavlink` running?)";
    throw Error(why.str());
  }
  ctx.emit(kFrame, Frame{img, n_++, std::chrono::duration<double>(Clock::now() - t0_).count()});
  ctx.emit(kState, core_->state());
}

void MavlinkLink::close() {
  if (core_) core_->shutdown();  // lands first
  core_.reset();
}

void MavlinkCommand::process(Context& ctx) {
  if (auto core = LinkCores<LinkCore>::find(param(kLink))) return core->set_command(ctx.get(kCommand));
  unsent_.count("mavlink.command", param(kLink));  // the loader saw the link: not open yet, or closed already
}

void MavlinkCommand::close() { unsent_.report("mavlink.command", param(kLink)); }

}  // namespace skygraph::mavlink

SKYGRAPH_PLUGIN(skygraph::mavlink::MavlinkLink, skygraph::mavlink::MavlinkCommand)

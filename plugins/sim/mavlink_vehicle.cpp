#include "mavlink_vehicle.hpp"

#include <skygraph/angles.hpp>
#include <skygraph/node.hpp>

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <iostream>

#include "mavlink.hpp"
#include "net.hpp"
#include "rtp.hpp"

namespace skygraph::sim {

namespace mv = skygraph::mavlink;
using Clock = std::chrono::steady_clock;

namespace {
constexpr double kDeg = CV_PI / 180;
constexpr std::uint8_t kSysid = 1, kCompid = 1;
// PX4 SITL's default home (Zurich): what GLOBAL_POSITION_INT is relative to.
constexpr double kHomeLat = 47.397742, kHomeLon = 8.545594, kHomeAmsl = 488.0;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
// Telemetry a vehicle streams by default (Hz); SET_MESSAGE_INTERVAL changes any of them.
const std::map<std::uint32_t, double> kDefaultRates = {
    {mv::Heartbeat::kId, 1},        {mv::SysStatus::kId, 2},         {mv::Attitude::kId, 30},
    {mv::LocalPositionNed::kId, 30}, {mv::GlobalPositionInt::kId, 10}, {mv::ExtendedSysState::kId, 5}};
}  // namespace

MavlinkVehicle::MavlinkVehicle(std::shared_ptr<World> world, MavlinkVehicleOptions opt)
    : world_(std::move(world)), opt_(std::move(opt)) {
  if (opt_.autopilot != "px4" && opt_.autopilot != "ardupilot")
    throw Error("sim.mavlink: autopilot '" + opt_.autopilot + "' is not px4 or ardupilot");
  const auto a = ardrone::ipv4(opt_.host, opt_.port);
  if (!a) throw Error("sim.mavlink: host '" + opt_.host + "' is not an IPv4 address");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  video_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0 || video_fd_ < 0) throw Error(std::string("sim.mavlink: socket: ") + std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&*a), sizeof *a) != 0) {
    const int e = errno;
    ::close(fd_), ::close(video_fd_);
    throw Error("sim.mavlink: cannot bind MAVLink port " + opt_.host + ":" + std::to_string(opt_.port) + ": " + std::strerror(e) +
                (e == EADDRINUSE ? " (another vehicle or simulator is running?)" : ""));
  }
  const int big = 4 << 20;  // a picture leaves as a burst of datagrams
  ::setsockopt(video_fd_, SOL_SOCKET, SO_SNDBUF, &big, sizeof big);
  custom_mode_ = px4() ? mv::mode::kPx4Position : mv::mode::kArduLoiter;
  for (const auto& [id, hz] : kDefaultRates) interval_s_[id] = 1 / hz;
  if (opt_.start_landed) {
    world_->step();
    world_->put_down();
  } else {
    armed_ = true, landed_ = mv::landed::kInAir;  // holding where it is, until a client takes it
    custom_mode_ = px4() ? mv::mode::kPx4AutoLoiter : mv::mode::kArduLoiter;
  }
  const DronePose& p = world_->drone().pose();
  home_ = p.xy, home_yaw_deg_ = p.yaw_deg;
  pose_ = p, vmeas_ = world_->drone().measured_velocity(), battery_ = world_->drone().battery();
  rx_ = std::thread([this] { rx_loop(); });
  tx_ = std::thread([this] { tx_loop(); });
}

MavlinkVehicle::~MavlinkVehicle() {
  stop_ = true;
  for (auto* t : {&rx_, &tx_})
    if (t->joinable()) t->join();
  for (int fd : {fd_, video_fd_})
    if (fd >= 0) ::close(fd);
}

bool MavlinkVehicle::controlled() const {
  std::lock_guard lk(mu_);
  return custom_mode_ == (px4() ? mv::mode::kPx4Offboard : mv::mode::kArduGuided);
}

std::string MavlinkVehicle::mode_name() const {
  std::lock_guard lk(mu_);
  if (px4()) {
    switch (custom_mode_) {
      case mv::mode::kPx4Offboard: return "OFFBOARD";
      case mv::mode::kPx4Position: return "POSCTL";
      case mv::mode::kPx4AutoLand: return "AUTO.LAND";
      case mv::mode::kPx4AutoTakeoff: return "AUTO.TAKEOFF";
      case mv::mode::kPx4AutoLoiter: return "AUTO.LOITER";
      default: return "custom " + std::to_string(custom_mode_);
    }
  }
  switch (custom_mode_) {
    case mv::mode::kArduGuided: return "GUIDED";
    case mv::mode::kArduLand: return "LAND";
    case mv::mode::kArduLoiter: return "LOITER";
    default: return "mode " + std::to_string(custom_mode_);
  }
}

void MavlinkVehicle::rx_loop() {
  std::uint8_t buf[2048];
  while (!stop_) {
    if (!ardrone::readable(fd_, 50)) continue;
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n > 0) datagram(std::span(buf, size_t(n)), from);
  }
}

void MavlinkVehicle::datagram(std::span<const std::uint8_t> bytes, const sockaddr_in& from) {
  mv::Parser parser;  // a frame never spans datagrams
  parser.feed(bytes);
  while (auto m = parser.next()) {
    std::lock_guard lk(mu_);
    peer_ = from, have_peer_ = true;  // PX4 and ArduPilot reply to whoever spoke last
    handle(*m, from);
  }
}

void MavlinkVehicle::send_locked(std::vector<std::uint8_t> bytes) {
  if (!have_peer_) return;
  ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
}

void MavlinkVehicle::ack(std::uint16_t command, std::uint8_t result) {
  mv::CommandAck a;
  a.command = command, a.result = result;
  send_locked(mv::encode(a, seq_++, kSysid, kCompid));
}

void MavlinkVehicle::handle(const mv::Message& m, const sockaddr_in&) {
  if (auto c = m.as<mv::CommandLong>()) {
    if (c->target_system != 0 && c->target_system != kSysid) return;
    ack(c->command, on_command(c->command, c->param.data()));
    return;
  }
  auto s = m.as<mv::SetPositionTargetLocalNed>();
  if (!s || (s->target_system != 0 && s->target_system != kSysid)) return;
  const std::uint16_t vel_bits = 8 | 16 | 32;
  const bool body = s->coordinate_frame == mv::frame::kBodyNed || (!px4() && s->coordinate_frame == 9);
  const bool local = s->coordinate_frame == mv::frame::kLocalNed || (!px4() && s->coordinate_frame == 7);
  if (!body && !local) {
    std::cerr << "sim.mavlink: setpoint frame " << int(s->coordinate_frame) << " unsupported: dropped\n";
    return;
  }
  // PX4 in BODY_NED and ArduPilot always: one velocity bit set ignores every velocity. Without a
  // velocity this vehicle has nothing to fly (position targets are not simulated): ArduPilot
  // stops and holds (mode_guided.init), PX4 drops the message.
  if (s->type_mask & vel_bits) {
    if (!px4()) have_sp_ = true, last_sp_ = Clock::now(), sp_v_ = {}, sp_up_ = 0, sp_yaw_rate_ = 0;
    return;
  }
  const double yaw = pose_.yaw_deg * kDeg;  // heading only, as both autopilots rotate body frames
  const cv::Point2d fwd(std::cos(yaw), std::sin(yaw)), right(std::sin(yaw), -std::cos(yaw));
  if (since(last_sp_) > 0.5) stream_since_ = Clock::now();  // a new stream begins
  last_sp_ = Clock::now(), have_sp_ = true;
  sp_v_ = body ? fwd * double(s->vx) + right * double(s->vy) : cv::Point2d(s->vx, -s->vy);  // north = +x, east = -y
  sp_up_ = -double(s->vz);
  sp_yaw_rate_ = (s->type_mask & 2048) ? 0.0 : double(s->yaw_rate) / kDeg;
  for (double* v : {&sp_v_.x, &sp_v_.y, &sp_up_, &sp_yaw_rate_})
    if (!std::isfinite(*v)) *v = 0;
  mv::PositionTargetLocalNed echo;  // what the vehicle will fly, as PX4 reports it
  echo.time_boot_ms = std::uint32_t(since(t0_) * 1000);
  echo.vx = s->vx, echo.vy = s->vy, echo.vz = s->vz, echo.yaw_rate = s->yaw_rate;
  echo.type_mask = s->type_mask, echo.coordinate_frame = s->coordinate_frame;
  send_locked(mv::encode(echo, seq_++, kSysid, kCompid));
}

std::uint8_t MavlinkVehicle::on_command(std::uint16_t command, const float* p) {
  namespace r = mv::result;
  const bool on_ground = !pose_.flying;
  switch (command) {
    case mv::cmd::kSetMessageInterval: {
      const auto id = std::uint32_t(p[0]);
      if (!kDefaultRates.count(id) || id == mv::Heartbeat::kId) return r::kDenied;
      if (p[1] < 0) interval_s_[id] = 0;  // -1: off
      else interval_s_[id] = p[1] == 0 ? 1 / kDefaultRates.at(id) : std::max(double(p[1]) * 1e-6, 0.005);
      return r::kAccepted;
    }
    case mv::cmd::kArmDisarm:
      if (p[0] >= 0.5) {
        if (armed_) return r::kAccepted;
        if (!on_ground || battery_ < 5) return r::kDenied;
        // PX4 arms in OFFBOARD only with the setpoint stream alive.
        if (px4() && custom_mode_ == mv::mode::kPx4Offboard && since(last_sp_) > opt_.of_loss_s) return r::kDenied;
        armed_ = true, on_ground_since_ = Clock::now();
        return r::kAccepted;
      }
      if (!on_ground && std::abs(p[1] - 21196.f) > 0.5f) return r::kDenied;  // in the air only forced
      armed_ = false;
      return r::kAccepted;
    case mv::cmd::kDoSetMode: {
      const auto main = std::uint32_t(p[1]), sub = std::uint32_t(p[2]);
      if (px4()) {
        if (main == 6) {
          // Proof of life: a setpoint stream of at least 1 s, still alive.
          if (!have_sp_ || since(last_sp_) > opt_.of_loss_s || since(stream_since_) < 1.0) return r::kDenied;
          custom_mode_ = mv::mode::kPx4Offboard;
        } else if (main == 3) {
          custom_mode_ = mv::mode::kPx4Position;
        } else if (main == 4 && sub == 3) {
          custom_mode_ = mv::mode::kPx4AutoLoiter;
        } else if (main == 4 && sub == 6) {
          custom_mode_ = mv::mode::kPx4AutoLand, task_ = on_ground ? Task::none : Task::land;
        } else {
          return r::kUnsupported;
        }
        task_ = custom_mode_ == mv::mode::kPx4AutoLand && !on_ground ? Task::land : Task::none;
        return r::kAccepted;
      }
      if (main != mv::mode::kArduGuided && main != mv::mode::kArduLand && main != mv::mode::kArduLoiter) return r::kUnsupported;
      custom_mode_ = main;
      task_ = main == mv::mode::kArduLand && !on_ground ? Task::land : Task::none;
      if (main == mv::mode::kArduGuided) have_sp_ = false;
      return r::kAccepted;
    }
    case mv::cmd::kNavTakeoff: {
      if (!armed_ || !on_ground) return r::kDenied;
      if (!px4() && custom_mode_ != mv::mode::kArduGuided) return r::kDenied;  // GUIDED takeoff only
      // PX4's p7 is AMSL (NaN: MIS_TAKEOFF_ALT 2.5 m); ArduPilot's is metres above home.
      const double alt = std::isfinite(p[6]) ? double(p[6]) - (px4() ? kHomeAmsl : 0.0) : 2.5;
      if (!(alt > 0.3 && alt < 50)) return r::kDenied;
      takeoff_alt_ = alt, task_ = Task::takeoff;
      if (px4()) custom_mode_ = mv::mode::kPx4AutoTakeoff;
      return r::kAccepted;
    }
    case mv::cmd::kNavLand:
      if (!on_ground) task_ = Task::land;
      custom_mode_ = px4() ? mv::mode::kPx4AutoLand : mv::mode::kArduLand;
      return r::kAccepted;
    default: return r::kUnsupported;
  }
}

Command MavlinkVehicle::command(double dt) {
  std::lock_guard lk(mu_);
  const DroneModel& d = world_->drone();
  const DronePose& pose = d.pose();
  pose_ = pose, vmeas_ = d.measured_velocity(), battery_ = d.battery();  // what the other threads report
  Command c;
  if (!pose.flying) {
    if (landed_ != mv::landed::kOnGround && landed_ != mv::landed::kTakeoff) on_ground_since_ = Clock::now();
    const bool was_flying = landed_ == mv::landed::kLanding || landed_ == mv::landed::kInAir;
    if (landed_ != mv::landed::kTakeoff || !armed_) landed_ = mv::landed::kOnGround;
    if (task_ == Task::land) task_ = Task::none;
    // Disarm on the ground: 2 s after landing (COM_DISARM_LAND), 10 s armed without taking off.
    if (armed_ && since(on_ground_since_) > (was_flying ? 2.0 : 10.0) && landed_ == mv::landed::kOnGround) armed_ = false;
  } else {
    landed_ = task_ == Task::land ? mv::landed::kLanding : mv::landed::kInAir;
  }
  if (!armed_) {
    if (pose.flying) c.action = Command::Action::emergency;  // motors stopped in the air (a forced disarm)
    return c;
  }
  const bool fresh = have_sp_ && since(last_sp_) <= (px4() ? opt_.of_loss_s : opt_.guided_timeout_s);
  const bool offboard = px4() ? custom_mode_ == mv::mode::kPx4Offboard : custom_mode_ == mv::mode::kArduGuided;
  if (px4() && offboard && have_sp_ && !fresh) {
    std::cerr << "sim.mavlink: no setpoint for " << opt_.of_loss_s << " s (COM_OF_LOSS_T): OFFBOARD -> POSCTL, holding\n";
    custom_mode_ = mv::mode::kPx4Position;
  }
  cv::Point2d want_v;
  double want_up = 0, want_yaw = 0;
  bool fly = false;
  if (task_ == Task::land) {
    c.action = Command::Action::land;
  } else if (task_ == Task::takeoff) {
    if (!pose.flying) c.action = Command::Action::takeoff, landed_ = mv::landed::kTakeoff;
    want_up = std::clamp((takeoff_alt_ - pose.z) * 1.5, 0.3, 1.5), fly = true;
    if (pose.z >= takeoff_alt_ - 0.1) {
      task_ = Task::none, fly = false, want_up = 0;
      if (px4()) custom_mode_ = mv::mode::kPx4AutoLoiter;
      have_sp_ = false;  // GUIDED holds here until a setpoint comes
    }
  } else if (offboard && fresh) {
    want_v = sp_v_, want_up = sp_up_, want_yaw = sp_yaw_rate_, fly = true;
    // Offboard on the ground: a climb setpoint lifts it off.
    if (!pose.flying && want_up > 0.2) c.action = Command::Action::takeoff, landed_ = mv::landed::kTakeoff;
  }
  if (fly && c.action == Command::Action::none) {
    c = loop_.sticks(d, want_v, want_up, want_yaw, dt);  // the autopilot's velocity loop
  } else if (c.action == Command::Action::none && pose.flying) {
    c.action = Command::Action::hover, loop_.reset();  // any other mode in the air: hold
  }
  return c;
}

void MavlinkVehicle::telemetry(std::uint32_t id) {
  const DronePose& p = pose_;
  const std::uint32_t t = std::uint32_t(since(t0_) * 1000);
  const cv::Point2d v = vmeas_;
  const double north = p.xy.x - home_.x, east = -(p.xy.y - home_.y);
  const double yaw_ned = wrap180(-p.yaw_deg) * kDeg;  // clockwise from north (+x)
  switch (id) {
    case mv::Heartbeat::kId: {
      mv::Heartbeat h;
      h.custom_mode = custom_mode_, h.type = 2, h.autopilot = px4() ? mv::autopilot::kPx4 : mv::autopilot::kArdupilot;
      h.base_mode = std::uint8_t(mv::mode::kCustomModeEnabled | mv::mode::kStabilizeEnabled |
                                 (custom_mode_ == mv::mode::kPx4Offboard || (!px4() && custom_mode_ == mv::mode::kArduGuided) ? mv::mode::kGuidedEnabled : 0) |
                                 (armed_ ? mv::mode::kSafetyArmed : 0));
      h.system_status = armed_ ? 4 : 3;
      return send_locked(mv::encode(h, seq_++, kSysid, kCompid));
    }
    case mv::SysStatus::kId: {
      mv::SysStatus s;
      s.battery_remaining = std::int8_t(std::lround(battery_));
      s.voltage_battery = std::uint16_t(14800 + 2000 * battery_ / 100);
      return send_locked(mv::encode(s, seq_++, kSysid, kCompid));
    }
    case mv::Attitude::kId: {
      mv::Attitude a;
      a.time_boot_ms = t, a.roll = float(p.roll_deg * kDeg), a.pitch = float(p.pitch_deg * kDeg), a.yaw = float(yaw_ned);
      a.yawspeed = float(-p.yaw_rate * kDeg);
      return send_locked(mv::encode(a, seq_++, kSysid, kCompid));
    }
    case mv::LocalPositionNed::kId: {
      mv::LocalPositionNed l;
      l.time_boot_ms = t, l.x = float(north), l.y = float(east), l.z = float(-p.z);
      l.vx = float(v.x), l.vy = float(-v.y), l.vz = float(-p.vz);
      return send_locked(mv::encode(l, seq_++, kSysid, kCompid));
    }
    case mv::GlobalPositionInt::kId: {
      mv::GlobalPositionInt g;
      g.time_boot_ms = t;
      g.lat = std::int32_t(std::lround((kHomeLat + north / 111320.0) * 1e7));
      g.lon = std::int32_t(std::lround((kHomeLon + east / (111320.0 * std::cos(kHomeLat * kDeg))) * 1e7));
      g.alt = std::int32_t(std::lround((kHomeAmsl + p.z) * 1000)), g.relative_alt = std::int32_t(std::lround(p.z * 1000));
      g.vx = std::int16_t(std::lround(v.x * 100)), g.vy = std::int16_t(std::lround(-v.y * 100)), g.vz = std::int16_t(std::lround(-p.vz * 100));
      g.hdg = std::uint16_t(std::lround(wrap360(-p.yaw_deg) * 100)) % 36000;
      return send_locked(mv::encode(g, seq_++, kSysid, kCompid));
    }
    case mv::ExtendedSysState::kId: {
      mv::ExtendedSysState e;
      e.landed_state = landed_;
      return send_locked(mv::encode(e, seq_++, kSysid, kCompid));
    }
    default: return;
  }
}

void MavlinkVehicle::tx_loop() {
  std::map<std::uint32_t, Clock::time_point> due;
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::lock_guard lk(mu_);
    if (!have_peer_) continue;
    const auto now = Clock::now();
    for (const auto& [id, period] : interval_s_) {
      if (period <= 0) continue;
      auto& next = due[id];
      if (now < next) continue;
      next = std::max(next + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period)), now);
      telemetry(id);
    }
  }
}

void MavlinkVehicle::frame(const cv::Mat& bgr, double time_s) {
  sockaddr_in to;
  {
    std::lock_guard lk(mu_);
    if (!have_peer_ || bgr.empty()) return;
    to = peer_;
  }
  to.sin_port = htons(std::uint16_t(opt_.video_port));
  std::lock_guard lk(video_mu_);
  if (!enc_) {
    enc_ = std::make_unique<mv::H264Encoder>(bgr.cols, bgr.rows, int(std::lround(world_->scenario().fps)));
    rtp_ = std::make_unique<mv::RtpPacketizer>();
  }
  for (const auto& pkt : rtp_->packets(enc_->encode(bgr), time_s))
    ::sendto(video_fd_, pkt.data(), pkt.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
}

}  // namespace skygraph::sim

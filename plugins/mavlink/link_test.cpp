// mavlink.link against a scripted vehicle on loopback: a fake that speaks MAVLink v2 (heartbeat,
// landed state, position, battery, COMMAND_ACK) and streams RTP/H.264, records what the link sends
// with arrival times, and can be cut: heartbeat silent, camera stopped. The PX4 order of things
// and every failsafe are measured.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>

#include <skygraph/harness.hpp>

#include "link.hpp"
#include "mavlink.hpp"
#include "net.hpp"
#include "rtp.hpp"

namespace skygraph::mavlink {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

class FakeVehicle {
 public:
  struct Got {
    double t;
    Message m;
  };
  FakeVehicle(int base, std::uint8_t autopilot, bool flying) : base_(base), autopilot_(autopilot) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    video_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    const auto a = ardrone::ipv4("127.0.0.1", base);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&*a), sizeof *a) != 0) throw std::runtime_error("bind");
    if (flying) armed_ = true, alt_ = 3, landed_ = landed::kInAir, mode_ = autopilot == autopilot::kPx4 ? mode::kPx4Offboard : mode::kArduGuided;
    threads_.emplace_back([this] { rx(); });
    threads_.emplace_back([this] { tx(); });
  }
  ~FakeVehicle() {
    stop_ = true;
    for (auto& t : threads_) t.join();
    ::close(fd_), ::close(video_);
  }
  void silent(bool s) { silent_ = s; }
  void camera(bool on) { camera_ = on; }
  void battery(int pct) { battery_ = pct; }
  // Telemetry as GLOBAL_POSITION_INT only (no LOCAL_POSITION_NED, no ATTITUDE): flying north at
  // 1 m/s with the nose east.
  void global_only() { global_only_ = true; }
  void disarmed_in_air() { std::lock_guard lk(mu_); armed_ = false, landed_ = landed::kInAir, alt_ = 3; }
  double now() const { return since(t0_); }
  bool armed() { std::lock_guard lk(mu_); return armed_; }
  double altitude() { std::lock_guard lk(mu_); return alt_; }
  // Time of the first message of this id after `from` that satisfies `ok` (-1: none).
  double first(std::uint32_t id, double from, const std::function<bool(const Message&)>& ok = {}) {
    std::lock_guard lk(mu_);
    for (const auto& g : got_)
      if (g.t >= from && g.m.msgid == id && (!ok || ok(g.m))) return g.t;
    return -1;
  }
  double last(std::uint32_t id) {
    std::lock_guard lk(mu_);
    for (auto it = got_.rbegin(); it != got_.rend(); ++it)
      if (it->m.msgid == id) return it->t;
    return -1;
  }
  int count(std::uint32_t id, double from, double to) {
    std::lock_guard lk(mu_);
    int n = 0;
    for (const auto& g : got_) n += g.m.msgid == id && g.t >= from && g.t < to;
    return n;
  }
  std::optional<SetPositionTargetLocalNed> last_setpoint() {
    std::lock_guard lk(mu_);
    for (auto it = got_.rbegin(); it != got_.rend(); ++it)
      if (auto s = it->m.as<SetPositionTargetLocalNed>()) return s;
    return std::nullopt;
  }

 private:
  template <class M>
  void send(const M& m) {
    if (!have_peer_) return;
    const auto b = encode(m, seq_++, 1, 1);
    ::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
  }
  void rx() {
    std::uint8_t buf[2048];
    while (!stop_) {
      if (!ardrone::readable(fd_, 20)) continue;
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n <= 0) continue;
      Parser p;
      p.feed(std::span(buf, size_t(n)));
      std::lock_guard lk(mu_);
      peer_ = from, have_peer_ = true;
      while (auto m = p.next()) {
        got_.push_back({now(), *m});
        if (auto c = m->as<CommandLong>()) {
          std::uint8_t r = result::kAccepted;
          if (c->command == cmd::kArmDisarm) armed_ = c->param[0] > 0.5f;
          if (c->command == cmd::kDoSetMode) mode_ = autopilot_ == autopilot::kPx4 ? std::uint32_t(c->param[1]) << 16 : std::uint32_t(c->param[1]);
          if (c->command == cmd::kNavTakeoff) takeoff_to_ = c->param[6];
          if (c->command == cmd::kNavLand) landing_ = true;
          if (silent_) continue;
          CommandAck a;
          a.command = c->command, a.result = r;
          send(a);
        }
        if (auto s = m->as<SetPositionTargetLocalNed>()) climb_ = -s->vz;
      }
    }
  }
  void tx() {
    H264Encoder enc(160, 120, 20);
    RtpPacketizer rtp;
    cv::Mat img(120, 160, CV_8UC3, cv::Scalar(40, 90, 140));
    int tick = 0;
    while (!stop_) {
      sleep_s(0.05);
      ++tick;
      std::lock_guard lk(mu_);
      // Flight: 20 Hz steps of what a vehicle would do with its commands.
      const bool offboard = mode_ == (autopilot_ == autopilot::kPx4 ? mode::kPx4Offboard : mode::kArduGuided);
      if (landing_) alt_ = std::max(0.0, alt_ - 0.1);
      else if (armed_ && takeoff_to_ > 0 && alt_ < takeoff_to_) alt_ += 0.1;
      else if (armed_ && offboard) alt_ = std::max(0.0, alt_ + climb_ * 0.05);
      if (alt_ > 0.05) landed_ = landing_ ? landed::kLanding : landed::kInAir;
      else if (landed_ != landed::kOnGround && armed_ && landing_) landed_ = landed::kOnGround, armed_ = false, landing_ = false;
      if (silent_ || !have_peer_) continue;
      Heartbeat h;
      h.type = 2, h.autopilot = autopilot_, h.custom_mode = mode_, h.base_mode = std::uint8_t(1 | (armed_ ? 128 : 0));
      if (tick % 4 == 0) send(h);
      ExtendedSysState e;
      e.landed_state = landed_;
      send(e);
      if (global_only_) {
        GlobalPositionInt g;
        g.relative_alt = std::int32_t(alt_ * 1000), g.vx = 100, g.hdg = 9000;
        send(g);
      } else {
        LocalPositionNed l;
        l.z = float(-alt_);
        send(l);
      }
      SysStatus s;
      s.battery_remaining = std::int8_t(battery_.load());
      send(s);
      if (camera_) {
        sockaddr_in v = peer_;
        v.sin_port = htons(std::uint16_t(base_ + 1));
        for (const auto& p : rtp.packets(enc.encode(img), tick * 0.05))
          ::sendto(video_, p.data(), p.size(), 0, reinterpret_cast<const sockaddr*>(&v), sizeof v);
      }
    }
  }

  int base_;
  std::uint8_t autopilot_;
  int fd_ = -1, video_ = -1;
  std::atomic<bool> stop_{false}, silent_{false}, camera_{true}, global_only_{false};
  std::atomic<int> battery_{80};
  Clock::time_point t0_ = Clock::now();
  std::vector<std::thread> threads_;
  std::mutex mu_;
  sockaddr_in peer_{};
  bool have_peer_ = false, armed_ = false, landing_ = false;
  std::uint8_t seq_ = 0, landed_ = landed::kOnGround;
  std::uint32_t mode_ = 0;
  double alt_ = 0, climb_ = 0, takeoff_to_ = 0;
  std::vector<Got> got_;
};

int base_port() { return free_ports(2); }
std::string params(int base, const std::string& extra = "") {
  return "port: " + std::to_string(base) + "\nlocal_port: 0\nvideo_port: " + std::to_string(base + 1) + "\nlink: t" +
         std::to_string(base) + "\n" + extra;
}
Command action(Command::Action a) {
  Command c;
  c.action = a;
  return c;
}
Command velocity(float fwd, float right, float up, float cw) {
  Command c;
  c.has_velocity = true, c.vx_mps = fwd, c.vy_mps = right, c.vz_mps = up, c.yaw_rate_dps = cw;
  return c;
}
bool moving(const Message& m) {
  auto s = m.as<SetPositionTargetLocalNed>();
  return s && (s->vx != 0 || s->vy != 0);
}
bool still(const Message& m) {
  auto s = m.as<SetPositionTargetLocalNed>();
  return s && s->vx == 0 && s->vy == 0 && s->vz == 0 && s->yaw_rate == 0;
}

// The link on a vehicle with the controller steering.
struct Steering {
  int base = base_port();
  FakeVehicle vehicle;
  Harness<MavlinkLink> link;
  Harness<MavlinkCommand> fly;
  Steering(std::uint8_t autopilot, bool flying, const std::string& extra = "")
      : vehicle(base, autopilot, flying), link(params(base, extra)), fly("link: t" + std::to_string(base)) {
    link.tick();  // opens; the first picture
    fly.push(MavlinkCommand::kCommand, velocity(1.0f, -0.5f, 0.0f, 30.0f)).tick();
    sleep_s(0.5);
  }
};

TEST(MavlinkLink, Px4StreamsSetpointsASecondBeforeOffboardThenArmsAndClimbs) {
  const int base = base_port();
  FakeVehicle v(base, autopilot::kPx4, false);
  Harness<MavlinkLink> link(params(base, "takeoff_altitude: 1.0\n"));
  Harness<MavlinkCommand> fly("link: t" + std::to_string(base));
  link.tick();
  fly.push(MavlinkCommand::kCommand, action(Command::Action::takeoff)).tick();
  for (int i = 0; i < 60 && v.altitude() < 0.85; ++i) sleep_s(0.1), link.tick();
  const double sp = v.first(SetPositionTargetLocalNed::kId, 0);
  const double offboard = v.first(CommandLong::kId, 0, [](const Message& m) {
    auto c = m.as<CommandLong>();
    return c->command == cmd::kDoSetMode && c->param[1] == 6.f && c->param[0] == 1.f;
  });
  const double arm = v.first(CommandLong::kId, 0, [](const Message& m) {
    auto c = m.as<CommandLong>();
    return c->command == cmd::kArmDisarm && c->param[0] == 1.f;
  });
  std::printf("PX4: first setpoint %.2f s, OFFBOARD asked %.2f s, arm %.2f s, altitude %.2f m\n", sp, offboard, arm, v.altitude());
  ASSERT_GE(sp, 0);
  EXPECT_GE(offboard - sp, 1.0) << "a second of setpoints before OFFBOARD (MAVLINK.md §2.1)";
  EXPECT_GT(arm, offboard);
  EXPECT_TRUE(v.armed());
  EXPECT_GE(v.altitude(), 0.85) << "climbed with setpoints to takeoff_altitude (within 0.15 m)";
  const double t = v.now();
  sleep_s(1.0);
  EXPECT_GE(v.count(SetPositionTargetLocalNed::kId, t, t + 1.0), 18) << "20 Hz stream";
  fly.push(MavlinkCommand::kCommand, velocity(1.0f, -0.5f, 0.25f, 30.0f)).tick();
  sleep_s(0.2);
  const auto s = v.last_setpoint();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->coordinate_frame, frame::kBodyNed);
  EXPECT_EQ(s->type_mask, 0x05C7) << "velocity + yaw rate, all three velocities set";
  EXPECT_FLOAT_EQ(s->vx, 1.0f);
  EXPECT_FLOAT_EQ(s->vy, -0.5f);
  EXPECT_FLOAT_EQ(s->vz, -0.25f) << "up is negative z (NED)";
  EXPECT_NEAR(s->yaw_rate, 30 * CV_PI / 180, 1e-6);
  EXPECT_EQ(s->target_system, 1);
}

TEST(MavlinkLink, ArdupilotGuidedArmTakeoffThenSetpoints) {
  const int base = base_port();
  FakeVehicle v(base, autopilot::kArdupilot, false);
  Harness<MavlinkLink> link(params(base, "takeoff_altitude: 1.0\n"));
  Harness<MavlinkCommand> fly("link: t" + std::to_string(base));
  link.tick();
  fly.push(MavlinkCommand::kCommand, action(Command::Action::takeoff)).tick();
  for (int i = 0; i < 60 && v.altitude() < 0.85; ++i) sleep_s(0.1), link.tick();
  sleep_s(0.3);
  fly.push(MavlinkCommand::kCommand, velocity(0.5f, 0, 0, 0)).tick();
  sleep_s(0.3);
  auto is = [](std::uint16_t id) { return [id](const Message& m) { return m.as<CommandLong>()->command == id; }; };
  const double guided = v.first(CommandLong::kId, 0, is(cmd::kDoSetMode)), arm = v.first(CommandLong::kId, 0, is(cmd::kArmDisarm));
  const double takeoff = v.first(CommandLong::kId, 0, is(cmd::kNavTakeoff)), sp = v.first(SetPositionTargetLocalNed::kId, 0);
  std::printf("ArduPilot: GUIDED %.2f s, arm %.2f s, takeoff %.2f s, first setpoint %.2f s\n", guided, arm, takeoff, sp);
  ASSERT_GE(guided, 0);
  EXPECT_GT(arm, guided);
  EXPECT_GT(takeoff, arm);
  EXPECT_GT(sp, takeoff) << "no setpoint during the takeoff (it would cut it short)";
  const auto s = v.last_setpoint();
  ASSERT_TRUE(s);
  EXPECT_FLOAT_EQ(s->vx, 0.5f);
}

TEST(MavlinkLink, AVehicleWithOnlyGlobalPositionGivesAltitudeAndBodySpeedsByItsHeading) {
  const int base = base_port();
  FakeVehicle v(base, autopilot::kArdupilot, true);
  v.global_only();
  Harness<MavlinkLink> link(params(base));
  for (int i = 0; i < 15; ++i) link.tick();
  const auto states = link.outputs(MavlinkLink::kState);
  ASSERT_FALSE(states.empty());
  const DroneState& s = states.back();
  EXPECT_NEAR(s.altitude_m, 3.0, 0.01) << "relative_alt";
  EXPECT_NEAR(s.vx_mps, 0.0, 0.01) << "north, with the nose east, is to the left";
  EXPECT_NEAR(s.vy_mps, -1.0, 0.01);
  EXPECT_TRUE(s.flying);
}

TEST(MavlinkLinkFailsafe, HeartbeatLostZeroesThenStopsTheSetpointsOnTime) {
  Steering f(autopilot::kPx4, true);
  ASSERT_GT(f.vehicle.first(SetPositionTargetLocalNed::kId, 0, moving), 0) << "steering reached the vehicle";
  const double cut = f.vehicle.now();
  f.vehicle.silent(true);
  sleep_s(2.8);
  const double zero = f.vehicle.first(SetPositionTargetLocalNed::kId, cut, still) - cut;
  const double stop = f.vehicle.last(SetPositionTargetLocalNed::kId) - cut;
  std::printf("heartbeat lost: zero velocity after %.3f s, setpoints stopped after %.3f s\n", zero, stop);
  EXPECT_GE(zero, 0.30);  // the last heartbeat came up to 0.2 s before the cut
  EXPECT_LE(zero, 0.75);
  EXPECT_GE(stop, 1.75);
  EXPECT_LE(stop, 2.3);
  EXPECT_LT(f.vehicle.first(SetPositionTargetLocalNed::kId, cut + 0.8, moving), 0) << "no steering while deaf";
}

TEST(MavlinkLinkFailsafe, NoPictureZeroesTheVelocityAndEndsTheRunWithAnError) {
  Steering f(autopilot::kPx4, true, "frame_timeout: 1.5\n");
  const double cut = f.vehicle.now();
  f.vehicle.camera(false);
  try {
    for (int i = 0; i < 50; ++i) f.link.tick();
    FAIL() << "a stopped camera must end the run";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no video on UDP port " + std::to_string(f.base + 1) + " for 1.5 s"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("HEARTBEAT"), std::string::npos) << "the heartbeat was fine: " << e.what();
  }
  const double zero = f.vehicle.first(SetPositionTargetLocalNed::kId, cut, still) - cut;
  std::printf("camera stopped: zero velocity after %.3f s\n", zero);
  EXPECT_GE(zero, 0.40);
  EXPECT_LE(zero, 0.75);
  EXPECT_LT(f.vehicle.first(SetPositionTargetLocalNed::kId, cut + 0.8, moving), 0) << "no steering while blind";
}

TEST(MavlinkLinkFailsafe, ClosingLandsAndWaitsForTheGround) {
  Steering f(autopilot::kPx4, true);
  const auto t = Clock::now();
  f.link.close();
  const double took = since(t);
  std::printf("close: landed and disarmed in %.2f s\n", took);
  EXPECT_GT(f.vehicle.first(CommandLong::kId, 0, [](const Message& m) { return m.as<CommandLong>()->command == cmd::kNavLand; }), 0);
  EXPECT_LT(f.vehicle.altitude(), 0.05);
  EXPECT_FALSE(f.vehicle.armed());
  EXPECT_LT(took, 5.0);
}

TEST(MavlinkLinkFailsafe, LowBatteryLands) {
  Steering f(autopilot::kArdupilot, true);
  f.vehicle.battery(8);
  sleep_s(1.0);
  EXPECT_GT(f.vehicle.first(CommandLong::kId, 0, [](const Message& m) { return m.as<CommandLong>()->command == cmd::kNavLand; }), 0);
}

TEST(MavlinkLinkFailsafe, NeverArmsAVehicleThatIsNotOnTheGround) {
  const int base = base_port();
  FakeVehicle v(base, autopilot::kPx4, false);
  v.disarmed_in_air();
  Harness<MavlinkLink> link(params(base, "land_wait: 0.5\n"));
  Harness<MavlinkCommand> fly("link: t" + std::to_string(base));
  link.tick();
  fly.push(MavlinkCommand::kCommand, action(Command::Action::takeoff)).tick();
  sleep_s(2.0);
  EXPECT_LT(v.first(CommandLong::kId, 0, [](const Message& m) { return m.as<CommandLong>()->command == cmd::kArmDisarm; }), 0);
}

TEST(MavlinkLinkFailsafe, NothingListeningIsAClearError) {
  const int base = base_port();
  Harness<MavlinkLink> link(params(base, "frame_timeout: 0.5\n"));
  try {
    link.tick();
    FAIL() << "no vehicle must be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no HEARTBEAT from 127.0.0.1:" + std::to_string(base)), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skygraph::mavlink

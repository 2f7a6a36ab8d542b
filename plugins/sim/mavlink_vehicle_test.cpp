// The simulated MAVLink vehicle against our own codec as the client, on loopback: the autopilots'
// rules (MAVLINK.md §2, §5) and the velocity loop's flight, stepped here frame by frame.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include <skygraph/harness.hpp>

#include "mavlink.hpp"
#include "mavlink_vehicle.hpp"
#include "net.hpp"

namespace skygraph::sim {
namespace {

namespace mv = skygraph::mavlink;
const std::filesystem::path kSource = SKYGRAPH_SOURCE_DIR;

int next_port() { return free_ports(2); }  // the vehicle and its video

// A client socket plus the world stepped in (sim) real time.
struct Rig {
  int port = next_port();
  std::shared_ptr<World> world;
  std::unique_ptr<MavlinkVehicle> vehicle;
  int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in to{};
  std::uint8_t seq = 0;
  mv::Parser parser;
  std::vector<mv::Message> got;
  explicit Rig(const std::string& autopilot, bool landed = true) {
    Scenario s = load_scenario(kSource / "graphs/scenarios/simple_3m_one.yaml");
    s.profile = named_profile("multicopter");
    world = std::make_shared<World>(s);
    world->set_pilot(Pilot::external);
    MavlinkVehicleOptions o;
    o.port = port, o.video_port = port + 1, o.autopilot = autopilot, o.start_landed = landed;
    vehicle = std::make_unique<MavlinkVehicle>(world, o);
    to = *ardrone::ipv4("127.0.0.1", port);
    sockaddr_in me = *ardrone::ipv4("127.0.0.1", 0);
    ::bind(fd, reinterpret_cast<sockaddr*>(&me), sizeof me);
  }
  ~Rig() { ::close(fd); }
  template <class M>
  void send(const M& m) {
    const auto b = mv::encode(m, seq++, 255, 190);
    ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  void command(std::uint16_t id, std::array<float, 7> p) {
    mv::CommandLong c;
    c.command = id, c.param = p, c.target_system = 1, c.target_component = 1;
    send(c);
  }
  // Steps the world `seconds` of real time at 30 Hz, reading what the vehicle sends; a setpoint
  // (when given) is streamed at 10 Hz.
  void run(double seconds, const mv::SetPositionTargetLocalNed* sp = nullptr) {
    const int n = int(seconds * 30);
    for (int i = 0; i < n; ++i) {
      if (sp && i % 3 == 0) send(*sp);
      world->command(vehicle->command(1.0 / 30));
      world->step();
      std::this_thread::sleep_for(std::chrono::microseconds(33333));
      std::uint8_t buf[2048];
      while (ardrone::readable(fd, 0)) {
        const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
        if (k <= 0) break;
        parser.feed(std::span(buf, size_t(k)));
        while (auto m = parser.next()) got.push_back(*m);
      }
    }
  }
  std::optional<std::uint8_t> ack(std::uint16_t id) {  // the last answer to a command, taken
    for (auto it = got.rbegin(); it != got.rend(); ++it)
      if (auto a = it->as<mv::CommandAck>(); a && a->command == id) {
        const auto r = a->result;
        got.erase(std::next(it).base());
        return r;
      }
    return std::nullopt;
  }
  std::optional<mv::Heartbeat> heartbeat() {
    for (auto it = got.rbegin(); it != got.rend(); ++it)
      if (auto h = it->as<mv::Heartbeat>()) return h;
    return std::nullopt;
  }
};

mv::SetPositionTargetLocalNed body_velocity(float fwd, float right, float down) {
  mv::SetPositionTargetLocalNed s;
  s.target_system = 1, s.target_component = 1, s.coordinate_frame = mv::frame::kBodyNed, s.type_mask = mv::kVelocityYawRate;
  s.vx = fwd, s.vy = right, s.vz = down;
  return s;
}

TEST(SimMavlink, Px4RefusesOffboardWithoutASecondOfSetpointsAndLeavesItWhenTheyStop) {
  Rig r("px4");
  r.command(mv::cmd::kDoSetMode, {1, 6, 0, 0, 0, 0, 0});
  r.run(0.2);
  EXPECT_EQ(r.ack(mv::cmd::kDoSetMode), mv::result::kDenied) << "OFFBOARD without a setpoint stream";
  const auto up = body_velocity(0, 0, -1.0f);
  r.run(1.2, &up);
  r.command(mv::cmd::kDoSetMode, {1, 6, 0, 0, 0, 0, 0});
  r.command(mv::cmd::kArmDisarm, {1, 0, 0, 0, 0, 0, 0});
  r.run(3.0, &up);
  EXPECT_EQ(r.ack(mv::cmd::kDoSetMode), mv::result::kAccepted);
  EXPECT_EQ(r.ack(mv::cmd::kArmDisarm), mv::result::kAccepted);
  auto hb = r.heartbeat();
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->custom_mode, mv::mode::kPx4Offboard);
  EXPECT_TRUE(hb->armed());
  EXPECT_EQ(hb->autopilot, mv::autopilot::kPx4);
  EXPECT_GT(r.world->drone().pose().z, 1.5) << "climbed on vz = -1 (NED: up)";
  r.run(1.6);  // no setpoints: > COM_OF_LOSS_T
  EXPECT_EQ(r.vehicle->mode_name(), "POSCTL") << "left OFFBOARD for Position mode";
  EXPECT_TRUE(r.world->drone().pose().flying);
}

TEST(SimMavlink, ArdupilotTakesOffInGuidedAndBrakesAfterGuidTimeoutStayingGuided) {
  Rig r("ardupilot");
  r.command(mv::cmd::kNavTakeoff, {0, 0, 0, NAN, NAN, NAN, 2.0f});
  r.run(0.2);
  EXPECT_EQ(r.ack(mv::cmd::kNavTakeoff), mv::result::kDenied) << "not armed, not GUIDED";
  r.command(mv::cmd::kDoSetMode, {1, 4, 0, 0, 0, 0, 0});
  r.command(mv::cmd::kArmDisarm, {1, 0, 0, 0, 0, 0, 0});
  r.run(0.3);
  r.command(mv::cmd::kNavTakeoff, {0, 0, 0, NAN, NAN, NAN, 2.0f});
  r.run(3.5);
  EXPECT_EQ(r.ack(mv::cmd::kNavTakeoff), mv::result::kAccepted);
  EXPECT_NEAR(r.world->drone().pose().z, 2.0, 0.2) << "p7 is metres above home";
  const auto fwd = body_velocity(1.0f, 0, 0);
  r.run(3.0, &fwd);
  const double speed = cv::norm(r.world->drone().pose().v);
  EXPECT_NEAR(speed, 1.0, 0.25) << "the velocity loop flies the setpoint";
  r.run(2.0);  // under GUID_TIMEOUT: still flying the last setpoint
  EXPECT_GT(cv::norm(r.world->drone().pose().v), 0.6);
  r.run(5.0);  // past it (3 s): zero velocity, the vehicle brakes and holds
  EXPECT_LT(cv::norm(r.world->drone().pose().v), 0.25);
  EXPECT_EQ(r.vehicle->mode_name(), "GUIDED");
}

TEST(SimMavlink, EveryCommandIsAnsweredAndTheTelemetryRateFollowsSetMessageInterval) {
  Rig r("px4");
  r.command(512, {0, 0, 0, 0, 0, 0, 0});  // REQUEST_MESSAGE: not simulated
  r.command(mv::cmd::kSetMessageInterval, {float(mv::LocalPositionNed::kId), 100000, 0, 0, 0, 0, 0});  // 10 Hz
  r.run(2.0);
  EXPECT_EQ(r.ack(512), mv::result::kUnsupported);
  EXPECT_EQ(r.ack(mv::cmd::kSetMessageInterval), mv::result::kAccepted);
  int local = 0;
  for (const auto& m : r.got) local += m.msgid == mv::LocalPositionNed::kId;
  EXPECT_GE(local, 14);
  EXPECT_LE(local, 24) << "about 10 Hz over the last 2 s (30 Hz before the request)";
}

TEST(SimMavlink, ABodyFrameSetpointOnPx4NeedsAllThreeVelocities) {
  Rig r("px4", false);  // armed, holding in the air
  auto sp = body_velocity(1.0f, 0, 0);
  r.run(1.2, &sp);
  r.command(mv::cmd::kDoSetMode, {1, 6, 0, 0, 0, 0, 0});
  r.run(2.0, &sp);
  EXPECT_GT(cv::norm(r.world->drone().pose().v), 0.6);
  sp.type_mask = mv::kVelocityYawRate | 32;  // vz ignored: PX4 ignores every velocity in BODY_NED
  r.run(2.5, &sp);
  EXPECT_EQ(r.vehicle->mode_name(), "POSCTL") << "invalid setpoints are no proof of life";
}

}  // namespace
}  // namespace skygraph::sim

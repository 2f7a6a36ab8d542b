// The simulated AR.Drone against our own protocol code as the client, on loopback.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>

#include <skygraph/harness.hpp>

#include "ardrone_server.hpp"
#include "nodes.hpp"
#include "at.hpp"
#include "h264.hpp"
#include "navdata.hpp"
#include "pave.hpp"

namespace skygraph::sim {
namespace {

namespace ad = skygraph::ardrone;
const std::filesystem::path kSource = SKYGRAPH_SOURCE_DIR;

struct Client {
  int at = ::socket(AF_INET, SOCK_DGRAM, 0), nav = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in at_addr{}, nav_addr{};
  ad::AtEncoder enc;
  Client(int at_port, int nav_port) {
    for (auto [a, p] : {std::pair{&at_addr, at_port}, std::pair{&nav_addr, nav_port}}) {
      a->sin_family = AF_INET, a->sin_port = htons(std::uint16_t(p));
      inet_pton(AF_INET, "127.0.0.1", &a->sin_addr);
    }
  }
  ~Client() { ::close(at), ::close(nav); }
  void send(const std::string& d) { ::sendto(at, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&at_addr), sizeof at_addr); }
  void wake() {
    const std::uint8_t one = 1;
    ::sendto(nav, &one, 1, 0, reinterpret_cast<sockaddr*>(&nav_addr), sizeof nav_addr);
  }
  std::optional<ad::Navdata> navdata(int timeout_ms = 1000) {
    pollfd p{nav, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return std::nullopt;
    std::uint8_t b[4096];
    const ssize_t n = ::recv(nav, b, sizeof b, 0);
    return n > 0 ? ad::parse_navdata(std::span(b, size_t(n))) : std::nullopt;
  }
  std::optional<ad::Navdata> latest() {  // drain to the newest packet
    auto n = navdata();
    while (auto m = navdata(0)) n = m;
    return n;
  }
};

TEST(SimArdrone, BootstrapAckTakeoffVideoLandAndEmergency) {
  const int base = free_ports(3);
  auto world = std::make_shared<World>(load_scenario(kSource / "graphs/scenarios/simple_3m_one.yaml"));
  world->set_pilot(Pilot::external);
  ArdroneServerOptions o;
  o.at_port = base, o.navdata_port = base + 1, o.video_port = base + 2;
  ArdroneServer srv(world, o);
  Client c(base, base + 1);
  c.wake();
  auto n = c.navdata();
  ASSERT_TRUE(n) << "no navdata after the wake";
  EXPECT_TRUE(n->state & ad::state::kNavdataBootstrap);
  EXPECT_FALSE(n->demo);
  c.send(c.enc.config("general:navdata_demo", "TRUE"));
  n = c.latest();
  for (int i = 0; i < 10 && n && !(n->state & ad::state::kCommandAck); ++i) n = c.latest();
  ASSERT_TRUE(n);
  EXPECT_TRUE(n->state & ad::state::kCommandAck);
  EXPECT_FALSE(n->state & ad::state::kNavdataBootstrap);
  ASSERT_TRUE(n->demo);
  EXPECT_EQ(n->demo->ctrl, ad::CtrlState::kLanded);
  c.send(c.enc.ctrl(5));
  for (int i = 0; i < 10 && n && (n->state & ad::state::kCommandAck); ++i) n = c.latest();
  EXPECT_FALSE(n->state & ad::state::kCommandAck) << "CTRL 5 must clear the ACK";
  // Take off: REF bit 9 held, the world stepping; HOVERING about a metre up.
  // Navdata comes from the server's own thread, so a packet can predate the last command: fly until
  // the awaited state shows up (or the step budget runs out) instead of reading one packet at the end.
  auto fly = [&](std::uint32_t ref, int steps, auto&& reached) {
    std::optional<ad::Navdata> last;
    for (int i = 0; i < steps; ++i) {
      c.send(c.enc.ref(ref) + c.enc.hover());
      ::usleep(2000);
      world->command(srv.command());
      world->step();
      while (auto m = c.navdata(0)) {
        last = m;
        if (m->demo && reached(*m)) return last;
      }
    }
    for (int i = 0; i < 50; ++i)  // the world has stopped: give the server thread time to report it
      if (auto m = c.navdata(20); m && (last = m, m->demo && reached(*m))) break;
    return last;
  };
  const auto hovering = [](const ad::Navdata& m) { return m.demo->ctrl == ad::CtrlState::kHovering; };
  const auto landed = [](const ad::Navdata& m) { return m.demo->ctrl == ad::CtrlState::kLanded && !(m.state & ad::state::kFly); };
  const auto emergency = [](const ad::Navdata& m) { return bool(m.state & ad::state::kEmergency); };
  n = fly(ad::kRefTakeoff, 120, hovering);
  ASSERT_TRUE(n && n->demo);
  EXPECT_TRUE(n->state & ad::state::kFly);
  EXPECT_EQ(n->demo->ctrl, ad::CtrlState::kHovering);
  EXPECT_GE(n->demo->altitude_mm, 900);
  // Video: connect, stream three pictures, decode them.
  const int v = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in va = c.at_addr;
  va.sin_port = htons(std::uint16_t(base + 2));
  ASSERT_EQ(::connect(v, reinterpret_cast<sockaddr*>(&va), sizeof va), 0);
  for (int i = 0; i < 50 && !srv.has_video_clients(); ++i) ::usleep(10000);
  ASSERT_TRUE(srv.has_video_clients());
  for (int i = 0; i < 3; ++i) srv.frame(world->render(), world->frame(), world->time_s());
  ad::PaveParser parser;
  ad::Decoder dec;
  int pictures = 0;
  std::vector<std::uint8_t> buf(1 << 16);
  for (int tries = 0; tries < 200 && pictures < 3; ++tries) {
    pollfd p{v, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t got = ::recv(v, buf.data(), buf.size(), 0);
    if (got <= 0) break;
    parser.feed(std::span(buf.data(), size_t(got)));
    while (auto f = parser.next()) {
      EXPECT_EQ(f->header.frame_type, 1);
      const cv::Mat img = dec.decode(f->payload);
      ASSERT_FALSE(img.empty());
      EXPECT_EQ(img.size(), cv::Size(640, 360));
      ++pictures;
    }
  }
  ::close(v);
  EXPECT_EQ(pictures, 3);
  // Land: bit 9 cleared, down to LANDED and FLY off.
  n = fly(0, 200, landed);
  ASSERT_TRUE(n && n->demo);
  EXPECT_FALSE(n->state & ad::state::kFly);
  EXPECT_EQ(n->demo->ctrl, ad::CtrlState::kLanded);
  n = fly(ad::kRefTakeoff, 120, hovering);
  ASSERT_TRUE(n && n->demo);
  EXPECT_EQ(n->demo->ctrl, ad::CtrlState::kHovering) << "takes off again after landing";
  // Emergency is an edge: the first REF with bit 8 cuts the motors, holding it does not toggle back.
  n = fly(ad::kRefTakeoff | ad::kRefEmergency, 60, emergency);
  ASSERT_TRUE(n);
  EXPECT_TRUE(n->state & ad::state::kEmergency);
  EXPECT_FALSE(n->state & ad::state::kFly);
  n = fly(ad::kRefTakeoff | ad::kRefEmergency, 60, [](const ad::Navdata& m) { return !(m.state & ad::state::kEmergency); });
  ASSERT_TRUE(n);
  EXPECT_TRUE(n->state & ad::state::kEmergency) << "holding bit 8 must not reset the emergency";
  // Releasing and pressing again is the next edge: the reset, back to LANDED.
  fly(ad::kRefTakeoff, 5, [](const ad::Navdata&) { return false; });
  n = fly(ad::kRefTakeoff | ad::kRefEmergency, 60, [](const ad::Navdata& m) { return !(m.state & ad::state::kEmergency); });
  ASSERT_TRUE(n && n->demo);
  EXPECT_FALSE(n->state & ad::state::kEmergency) << "a second edge resets";
}

TEST(SimArdrone, APortInUseIsAClearError) {
  const int base = free_ports(3);
  auto world = std::make_shared<World>(load_scenario(kSource / "graphs/scenarios/simple_3m_one.yaml"));
  ArdroneServerOptions o;
  o.at_port = base, o.navdata_port = base + 1, o.video_port = base + 2;
  ArdroneServer first(world, o);
  try {
    ArdroneServer second(world, o);
    FAIL() << "bound twice";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("cannot bind AT port 127.0.0.1:" + std::to_string(base)), std::string::npos) << e.what();
  }
}

// `skygraph sim serve` (wait_for_client): the walkers wait for the client, so how long a client
// takes to start does not decide the episode; the first simulated frame is frame 0 at the start.
TEST(SimArdrone, AServedWorldWaitsForItsFirstClient) {
  const int base = free_ports(3);
  const std::string params = "{ scenario: " + (kSource / "graphs/scenarios/course_sheet_10m.yaml").string() +
                             ", realtime: false, wait_for_client: true, at_port: " + std::to_string(base) +
                             ", navdata_port: " + std::to_string(base + 1) + ", video_port: " + std::to_string(base + 2) + " }";
  Harness<SimArdrone> h(params);
  for (int i = 0; i < 20; ++i) h.tick();
  EXPECT_TRUE(h.outputs(SimArdrone::kTruth).empty()) << "the world ran with nobody connected";
  Client c(base, base + 1);
  c.send(c.enc.ctrl(5));
  for (int i = 0; i < 200 && h.outputs(SimArdrone::kTruth).empty(); ++i) h.tick();
  const auto truth = h.outputs(SimArdrone::kTruth);
  ASSERT_FALSE(truth.empty()) << "an AT command did not start the world";
  // (Frame 1: a drone on the floor takes one step to switch its motors off before anyone sees it.)
  EXPECT_EQ(truth.front().frame, 1) << "the walker set off before the client came";
  EXPECT_LT(truth.front().time_s, 0.05);
}

}  // namespace
}  // namespace skygraph::sim

// ardrone.link's failsafes against a scripted drone on loopback: a fake that speaks the
// protocol (navdata, PaVE video, AT recorded with arrival times) and can be cut the ways a
// Wi-Fi link dies — silent, garbage, video stalled, nothing listening.
#include <gtest/gtest.h>

#include <set>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <chrono>
#include <mutex>
#include <random>
#include <thread>

#include <skygraph/harness.hpp>

#include "at.hpp"
#include "h264.hpp"
#include "link.hpp"
#include "navdata.hpp"
#include "net.hpp"
#include "pave.hpp"

namespace skygraph::ardrone {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

class FakeDrone {
 public:
  enum class Nav { normal, silent, garbage };
  struct Received {
    double t;  // s since the fake started
    AtCommand cmd;
  };

  FakeDrone(int base, bool flying, bool video = true) : base_(base), flying_(flying) {
    at_ = bound(SOCK_DGRAM, base);
    nav_ = bound(SOCK_DGRAM, base + 1);
    if (video) video_ = bound(SOCK_STREAM, base + 2);
    threads_.emplace_back([this] { at_loop(); });
    threads_.emplace_back([this] { nav_loop(); });
    if (video) threads_.emplace_back([this] { video_loop(); });
  }
  ~FakeDrone() {
    stop_ = true;
    for (auto& t : threads_) t.join();
    for (int fd : {at_, nav_, video_, client_})
      if (fd >= 0) ::close(fd);
  }
  void nav(Nav m) { nav_mode_ = m; }
  void video(bool streaming) { streaming_ = streaming; }
  void repeats(bool on) { repeats_ = on; }  // every other picture a skip frame (the last picture again)
  void battery(int pct) { battery_ = pct; }
  bool flying() const { return flying_; }
  double now() const { return since(t0_); }
  std::vector<Received> received() {
    std::lock_guard lk(mu_);
    return got_;
  }
  // The first command named `name` at or after `t` that satisfies `pred`; its time, or -1.
  template <class P>
  double first(const std::string& name, double t, P pred) {
    for (const auto& r : received())
      if (r.t >= t && r.cmd.name == name && pred(r.cmd)) return r.t;
    return -1;
  }

 private:
  static int bound(int type, int port) {
    const int fd = ::socket(AF_INET, type, 0);
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    const auto a = *ipv4("127.0.0.1", port);
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) ADD_FAILURE() << "bind " << port;
    if (type == SOCK_STREAM) ::listen(fd, 1);
    return fd;
  }
  void at_loop() {
    char buf[2048];
    while (!stop_) {
      if (!readable(at_, 20)) continue;
      const ssize_t n = ::recv(at_, buf, sizeof buf, 0);
      if (n <= 0) continue;
      std::lock_guard lk(mu_);
      for (auto& c : parse_at(std::string_view(buf, size_t(n)))) {
        if (c.name == "REF") flying_ = c.int_arg(0) & kRefTakeoff;  // takes off / lands at once
        if (c.name == "CONFIG") ack_ = true;                            // the ACK bit, as the firmware's
        if (c.name == "CTRL" && c.int_arg(0) == 5) ack_ = false;
        got_.push_back({since(t0_), std::move(c)});
      }
    }
  }
  void nav_loop() {
    sockaddr_in peer{};
    socklen_t plen = 0;
    std::mt19937 rng(7);
    std::uint32_t seq = 0;
    while (!stop_) {
      if (plen == 0 || readable(nav_, 0)) {  // a wake-up datagram names where to stream
        if (!readable(nav_, 20)) continue;
        std::uint8_t b[64];
        plen = sizeof peer;
        ::recvfrom(nav_, b, sizeof b, 0, reinterpret_cast<sockaddr*>(&peer), &plen);
      }
      sleep_s(1.0 / 15);
      std::vector<std::uint8_t> p;
      if (nav_mode_ == Nav::normal) {
        NavdataDemo d;
        d.ctrl = flying_ ? CtrlState::kHovering : CtrlState::kLanded;
        d.battery_pct = std::uint32_t(battery_.load());
        d.altitude_mm = flying_ ? 1500 : 0;
        p = build_navdata(std::uint32_t(flying_ ? state::kFly : 0) | state::kNavdataDemo | (ack_ ? state::kCommandAck : 0), ++seq, &d);
      } else if (nav_mode_ == Nav::garbage) {  // the size of navdata, bytes from a broken radio
        p.resize(24 + rng() % 400);
        for (auto& c : p) c = std::uint8_t(rng());
        if (rng() % 2) p[0] = 0x88, p[1] = 0x77, p[2] = 0x66, p[3] = 0x55;  // even with the right header
      } else {
        continue;
      }
      ::sendto(nav_, p.data(), p.size(), 0, reinterpret_cast<sockaddr*>(&peer), plen);
    }
  }
  void video_loop() {
    PcmEncoder enc;
    cv::Mat img(360, 640, CV_8UC3, cv::Scalar(40, 120, 200));
    std::uint32_t n = 0;
    while (!stop_) {
      if (client_ < 0) {
        if (readable(video_, 20)) client_ = ::accept(video_, nullptr, nullptr);
        continue;
      }
      sleep_s(1.0 / 30);
      if (!streaming_) continue;  // connected, silent: a stalled stream
      // A live camera: every picture new (a moving bar; the link drops repeated pictures).
      img.setTo(cv::Scalar(40, 120, 200));
      img.col(int(n % 640)).setTo(cv::Scalar(255, 255, 255));
      const bool skip = repeats_ && n % 2 == 1;
      const auto au = skip ? enc.repeat() : enc.idr(img);
      PaveHeader h;
      h.payload_size = std::uint32_t(au.size());
      h.frame_number = n;
      h.frame_type = skip ? 3 : 1;
      ++n;
      const auto pkt = write_pave(h, au);
      if (::send(client_, pkt.data(), pkt.size(), MSG_NOSIGNAL) < 0) ::close(client_), client_ = -1;
    }
  }

  int base_;
  int at_ = -1, nav_ = -1, video_ = -1, client_ = -1;
  std::atomic<bool> stop_{false}, flying_{false}, streaming_{true}, repeats_{false}, ack_{false};
  std::atomic<Nav> nav_mode_{Nav::normal};
  std::atomic<int> battery_{80};
  Clock::time_point t0_ = Clock::now();
  std::mutex mu_;
  std::vector<Received> got_;
  std::vector<std::thread> threads_;
};

int base_port() { return free_ports(3); }
std::string ports(int base) {
  return "at_port: " + std::to_string(base) + "\nnavdata_port: " + std::to_string(base + 1) +
         "\nvideo_port: " + std::to_string(base + 2) + "\n";
}
Command sticks(float roll) {
  Command c;
  c.roll = roll;
  return c;
}
const auto moving = [](const AtCommand& c) { return c.int_arg(0) == 1 && c.float_arg(1) != 0; };
const auto hovering = [](const AtCommand& c) { return c.int_arg(0) == 0; };
const auto landing = [](const AtCommand& c) { return !(c.int_arg(0) & kRefTakeoff); };

// The link connected to a flying drone with the controller steering: the start every cut needs.
struct Flying {
  int base = base_port();
  FakeDrone drone{base, true};  // its navdata comes after the first picture: sticks arrive first
  Harness<ArdroneLink> link;
  Harness<ArdroneCommand> fly;
  explicit Flying(const std::string& extra = "") : link(ports(base) + "link: cut_" + std::to_string(base) + "\n" + extra),
                                                   fly("link: cut_" + std::to_string(base)) {
    link.tick();  // opens: navdata, then the first picture
    fly.push(ArdroneCommand::kCommand, sticks(0.3f)).tick();
    sleep_s(0.4);
  }
};

// Cuts navdata the given way 2.6 s long and checks the two failsafes came on time; the cut's time.
double cut_navdata(Flying& f, FakeDrone::Nav how, const char* what) {
  const double cut = f.drone.now();
  f.drone.nav(how);
  sleep_s(2.6);
  const double hover = f.drone.first("PCMD", cut, hovering) - cut, land = f.drone.first("REF", cut, landing) - cut;
  std::printf("navdata %s: hover after %.3f s, land after %.3f s\n", what, hover, land);
  // The last packet left up to 1/15 s before the cut; the command loop runs every 30 ms.
  EXPECT_GE(hover, 0.40);
  EXPECT_LE(hover, 0.80);
  EXPECT_GE(land, 1.90);
  EXPECT_LE(land, 2.40);
  EXPECT_FALSE(f.drone.flying());
  return cut;
}

TEST(LinkFailsafe, NavdataSilentHoversThenLandsOnTime) {
  Flying f;
  ASSERT_GT(f.drone.first("PCMD", 0, moving), 0) << "steering reached the drone before the cut";
  const double cut = cut_navdata(f, FakeDrone::Nav::silent, "silent");
  EXPECT_LT(f.drone.first("PCMD", cut + 0.9, moving), 0) << "no steering while deaf";
  EXPECT_GE(f.drone.first("REF", 0, landing), cut + 1.9) << "no landing before the 2 s failsafe";
}

TEST(LinkFailsafe, GarbageIsSilenceNotLife) {
  Flying f;
  cut_navdata(f, FakeDrone::Nav::garbage, "garbage");
}

TEST(LinkFailsafe, StalledVideoHoversAndEndsTheRunWithAnError) {
  Flying f("frame_timeout: 1.5\n");
  const double cut = f.drone.now();
  f.drone.video(false);
  try {
    for (int i = 0; i < 5; ++i) f.link.tick();  // the pictures already decoded, then one that never comes
    FAIL() << "a stalled stream must end the run";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no video from 127.0.0.1:" + std::to_string(f.base + 2) + " for 1.5 s"),
              std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("no navdata"), std::string::npos) << "navdata was fine: " << e.what();
  }
  const double hover = f.drone.first("PCMD", cut, hovering) - cut;
  std::printf("video stalled: hover after %.3f s\n", hover);
  EXPECT_GE(hover, 0.30);  // the last picture came up to 1/30 s before the cut
  EXPECT_LE(hover, 0.80);
  EXPECT_LT(f.drone.first("PCMD", cut + 0.9, moving), 0) << "no steering while blind";
  EXPECT_TRUE(f.drone.flying()) << "navdata is alive: hover, do not land, until the run ends";
  f.link.close();
  EXPECT_FALSE(f.drone.flying()) << "the run ending lands the drone";
}

// A stream whose every other picture is a skip frame (the same pixels again): the link passes
// on only the new ones (repeats: drop), or all of them (keep).
TEST(Link, RepeatedPicturesAreDroppedUnlessKept) {
  for (const std::string mode : {"drop", "keep"}) {
    const int base = base_port();
    FakeDrone drone(base, true);
    drone.repeats(true);
    Harness<ArdroneLink> link(ports(base) + "repeats: " + mode + "\n");
    int frames = 0, same = 0;
    cv::Mat prev;
    const auto t0 = Clock::now();
    // Count pictures, not seconds: a loaded machine decodes slower, and the test is about which pass.
    while (frames < 12 && since(t0) < 10.0) {
      link.tick();
      const Frame* f = link.last(ArdroneLink::kFrame);
      if (!f) continue;
      ++frames;
      if (!prev.empty() && cv::norm(prev, f->image, cv::NORM_INF) == 0) ++same;
      prev = f->image.clone();
    }
    link.close();
    EXPECT_GE(frames, 12) << mode << ": the stream stalled";
    if (mode == "drop") {
      EXPECT_EQ(same, 0) << "a repeated picture was passed on";
    } else {
      EXPECT_GT(same, frames / 4) << "keep passes the repeats on";
    }
  }
}

// A command asking for another tilt limit becomes one CONFIG control:euler_angle_max (radians),
// through the ACK handshake, once per change; the sticks keep flowing meanwhile.
TEST(Link, ATiltLimitInACommandIsConfiguredOncePerChange) {
  Flying f;
  Command c = sticks(0.3f);
  c.max_tilt_deg = 18;
  for (int i = 0; i < 10; ++i) f.fly.push(ArdroneCommand::kCommand, c).tick(), sleep_s(0.05);
  c.max_tilt_deg = 25;
  for (int i = 0; i < 20; ++i) f.fly.push(ArdroneCommand::kCommand, c).tick(), sleep_s(0.05);
  sleep_s(0.5);
  std::vector<std::string> tilts;
  for (const auto& r : f.drone.received())
    if (r.cmd.name == "CONFIG" && r.cmd.args.size() >= 2 && r.cmd.args[0] == "control:euler_angle_max") tilts.push_back(r.cmd.args[1]);
  tilts.erase(std::unique(tilts.begin(), tilts.end()), tilts.end());  // a CONFIG not yet acknowledged is sent again
  ASSERT_EQ(tilts.size(), 2u);
  EXPECT_NEAR(std::stod(tilts[0]), 18 * CV_PI / 180, 1e-3);
  EXPECT_NEAR(std::stod(tilts[1]), 25 * CV_PI / 180, 1e-3);
  EXPECT_GT(f.drone.first("PCMD", 0, moving), 0);
}

TEST(LinkFailsafe, NothingListeningIsAClearErrorAndNoCommand) {
  const int base = base_port();
  FakeDrone deaf(base, true, false);  // AT and navdata ports bound, never answers; no video port
  deaf.nav(FakeDrone::Nav::silent);
  Harness<ArdroneLink> link(ports(base) + "frame_timeout: 1.0\n");
  const auto t0 = Clock::now();
  try {
    link.tick();
    FAIL() << "no drone must be an error";
  } catch (const Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("no video from 127.0.0.1:" + std::to_string(base + 2)), std::string::npos) << w;
    EXPECT_NE(w.find("no navdata from 127.0.0.1:" + std::to_string(base + 1)), std::string::npos) << w;
  }
  EXPECT_LT(since(t0), 3.0);
  link.close();
  EXPECT_TRUE(deaf.received().empty()) << "never a REF or PCMD to a drone whose state is unknown";
}

TEST(LinkFailsafe, AFlyingDroneKeepsFlyingALandedOneWaitsForTakeoff) {
  {
    const int base = base_port();
    FakeDrone drone(base, true);
    Harness<ArdroneLink> link(ports(base));
    link.tick();
    sleep_s(0.3);
    const auto got = drone.received();
    ASSERT_FALSE(got.empty());
    EXPECT_LT(drone.first("REF", 0, landing), 0) << "REF 0 sent to a drone already flying";
    EXPECT_TRUE(drone.flying());
  }
  const int base = base_port();
  FakeDrone drone(base, false);
  Harness<ArdroneLink> link(ports(base) + "link: landed\n");
  Harness<ArdroneCommand> fly("link: landed");
  link.tick();
  sleep_s(0.3);
  EXPECT_FALSE(drone.flying());
  Command takeoff;
  takeoff.action = Command::Action::takeoff;
  fly.push(ArdroneCommand::kCommand, takeoff).tick();
  sleep_s(0.2);
  EXPECT_TRUE(drone.flying());
}

TEST(LinkFailsafe, LowBatteryLands) {
  Flying f;
  const double cut = f.drone.now();
  f.drone.battery(5);
  sleep_s(0.5);
  const double land = f.drone.first("REF", cut, landing) - cut;
  EXPECT_GE(land, 0);
  EXPECT_LE(land, 0.3);
  EXPECT_FALSE(f.drone.flying());
}

TEST(LinkFailsafe, ClosingLandsBeforeTheSocketsGo) {
  Flying f;
  ASSERT_TRUE(f.drone.flying());
  const double t = f.drone.now();
  f.link.close();  // what Ctrl-C, an error or the end of the run all come to
  EXPECT_FALSE(f.drone.flying());
  EXPECT_GE(f.drone.first("REF", t, landing), t);
}

}  // namespace
}  // namespace skygraph::ardrone

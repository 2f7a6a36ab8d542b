// The util nodes, each driven through the SDK harness.
#include <gtest/gtest.h>

#include <skygraph/harness.hpp>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>

#include "nodes.hpp"
#include "test_pattern.hpp"

namespace skygraph::util {
namespace {

TEST(TestPattern, TruthLandsOnTheRenderedDiscAndIsSeeded) {
  RunInfo run;
  run.seed = 42;
  Harness<TestPattern> a("{ frames: 5, noise: 0 }", run), b("{ frames: 5, noise: 0 }", run);
  for (int i = 0; i < 5; ++i) {
    a.tick();
    b.tick();
  }
  auto frames = a.outputs(TestPattern::kFrame);
  auto truths = a.outputs(TestPattern::kTruth);
  ASSERT_EQ(frames.size(), 5u);
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto& c = truths[i].people.at(0).head.center;
    cv::Vec3b px = frames[i].image.at<cv::Vec3b>(cvRound(c.y), cvRound(c.x));
    EXPECT_LT(px[0] + px[1] + px[2], 3 * 40) << "disc centre is not dark at frame " << i;
    EXPECT_EQ(cv::norm(frames[i].image, b.outputs(TestPattern::kFrame)[i].image, cv::NORM_INF), 0) << "not deterministic";
  }
  a.tick();
  EXPECT_TRUE(a.ended());
  EXPECT_EQ(a.last(TestPattern::kFrame), nullptr);
}

TEST(TestPattern, StillModeSharesOneImage) {
  Harness<TestPattern> h("{ still: true }");
  h.tick().tick();
  auto f = h.outputs(TestPattern::kFrame);
  EXPECT_EQ(f[0].image.data, f[1].image.data);  // the same pixels, by reference
}

TEST(DarkBlob, FindsTheDiscAndCountsMisses) {
  Harness<TestPattern> cam("{ frames: 3 }");
  Harness<DarkBlob> det("{ threshold: 60 }");
  for (int i = 0; i < 3; ++i) {
    cam.tick();
    det.push(DarkBlob::kFrame, *cam.last(TestPattern::kFrame)).tick();
    const Target* t = det.last(DarkBlob::kTarget);
    ASSERT_NE(t, nullptr);
    ASSERT_TRUE(t->present);
    const auto& truth = cam.last(TestPattern::kTruth)->people[0].head;
    EXPECT_LT(cv::norm(t->head.center - truth.center), 1.0);
    EXPECT_NEAR(t->head.radius, truth.radius, 1.5);
  }
  cv::Mat blank(100, 100, CV_8UC3, cv::Scalar(200, 200, 200));
  det.push(DarkBlob::kFrame, Frame{blank}).tick();
  det.push(DarkBlob::kFrame, Frame{blank}).tick();
  EXPECT_FALSE(det.last(DarkBlob::kTarget)->present);
  EXPECT_EQ(det.last(DarkBlob::kTarget)->missing, 2);
}

TEST(DarkBlob, SkippedWithoutItsRequiredInput) {
  Harness<DarkBlob> det;
  det.tick();
  EXPECT_FALSE(det.ran_last_tick());
  EXPECT_EQ(det.last(DarkBlob::kTarget), nullptr);
}

TEST(TrackError, WritesOneRowPerVisibleFrameAndScoresHits) {
  const auto dir = std::filesystem::temp_directory_path() / ("skygraph_util_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  RunInfo run;
  run.out_dir = dir;
  {
    Harness<TrackError> h("{ file: err.csv }", run);
    GroundTruth gt;
    gt.people.push_back(PersonTruth{1, true, true, true, Circle{{10, 10}, 5, 1}, {}, 0});
    Target near;
    near.present = true;
    near.head.center = {13, 14};  // 5 px away: on the radius, a hit
    Target far = near;
    far.head.center = {30, 10};
    h.push(TrackError::kTruth, gt).push(TrackError::kTarget, near).tick();
    gt.frame = 1;
    h.push(TrackError::kTruth, gt).push(TrackError::kTarget, far).tick();
    gt.frame = 2;
    h.push(TrackError::kTruth, gt).tick();  // target absent: optional input, still a row
  }  // close() flushes
  std::ifstream in(dir / "err.csv");
  std::string header, r0, r1, r2;
  std::getline(in, header);
  std::getline(in, r0);
  std::getline(in, r1);
  std::getline(in, r2);
  EXPECT_EQ(header, "frame,true_x,true_y,x,y,error_px,hit");
  EXPECT_EQ(r0, "0,10,10,13,14,5,1");
  EXPECT_EQ(r1, "1,10,10,30,10,20,0");
  EXPECT_EQ(r2, "2,10,10,,,,0");
  std::filesystem::remove_all(dir);
}

TEST(Harness, InvalidParamsNameTheKey) {
  try {
    Harness<DarkBlob> h("{ threshold: 300, min_aera: 4 }");
    FAIL();
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("parameter 'threshold' of util.dark_blob must be [0, 255], got 300"), std::string::npos) << m;
    EXPECT_NE(m.find("unknown parameter 'min_aera' of util.dark_blob; did you mean 'min_area'?"), std::string::npos) << m;
  }
}

TEST(Harness, RefusesAPacketOfTheWrongType) {
  Harness<DarkBlob> h;
  EXPECT_THROW(h.HarnessCore::push(DarkBlob::kFrame, Packet::make(Scalar{1})), Error);
}

// A node that serves on loopback is tested on ports nobody holds: a port held by someone else is
// skipped, and a test never gets the same ports twice.
TEST(Harness, FreePortsAreFreeAndNeverHandedOutTwice) {
  const int a = free_ports(3);
  EXPECT_LT(a + 2, 32768) << "in the ephemeral range, where an outgoing socket may take one";
  const int held = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET, addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  int b = 0;
  for (int i = 0; i < 64; ++i) {  // hold the first port of the next slot: it must be passed over
    const int next = free_ports(1);
    addr.sin_port = htons(std::uint16_t(next + 16));
    if (::bind(held, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
      b = free_ports(3);
      break;
    }
  }
  ::close(held);
  ASSERT_NE(b, 0) << "could not hold a port to test with";
  EXPECT_NE(b, ntohs(addr.sin_port)) << "handed out a port someone holds";
  EXPECT_NE(a, b);
  for (int p = b; p < b + 3; ++p) {
    const int u = ::socket(AF_INET, SOCK_DGRAM, 0), t = ::socket(AF_INET, SOCK_STREAM, 0);
    addr.sin_port = htons(std::uint16_t(p));
    EXPECT_EQ(::bind(u, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << p;
    EXPECT_EQ(::bind(t, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << p;
    ::close(u), ::close(t);
  }
  EXPECT_THROW(free_ports(0), Error);
}

}  // namespace
}  // namespace skygraph::util

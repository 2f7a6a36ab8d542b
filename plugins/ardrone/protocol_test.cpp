#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "at.hpp"
#include "h264.hpp"
#include "navdata.hpp"
#include "pave.hpp"

namespace skygraph::ardrone {
namespace {

const std::filesystem::path kVectors = SKYGRAPH_VECTORS_DIR;

std::vector<std::uint8_t> bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  EXPECT_TRUE(in) << p;
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(At, FloatsTravelAsTheirBits) {
  EXPECT_EQ(float_bits(0.3f), 1050253722);
  EXPECT_EQ(float_bits(-0.3f), -1097229926);
  EXPECT_EQ(float_bits(-0.8f), -1085485875);
  EXPECT_EQ(float_bits(-0.0f), -2147483648);
  EXPECT_EQ(bits_float(1056964608), 0.5f);
}

TEST(At, EncoderCountsFromOneAndSetsTheRefBase) {
  AtEncoder at;
  EXPECT_EQ(at.ref(0), "AT*REF=1,290717696\r");
  EXPECT_EQ(at.ref(kRefTakeoff), "AT*REF=2,290718208\r");
  EXPECT_EQ(at.ref(kRefEmergency), "AT*REF=3,290717952\r");
  EXPECT_EQ(at.config("general:navdata_demo", "TRUE"), "AT*CONFIG=4,\"general:navdata_demo\",\"TRUE\"\r");
  EXPECT_EQ(at.ctrl(5), "AT*CTRL=5,5,0\r");
  EXPECT_EQ(at.comwdg(), "AT*COMWDG=6\r");
  EXPECT_EQ(at.ftrim(), "AT*FTRIM=7\r");
  at.restart();
  EXPECT_EQ(at.hover(), "AT*PCMD=1,0,0,0,0,0\r");
}

// Every PCMD node-ar-drone sent in the capture, re-encoded from its parsed values,
// is byte-identical; every REF parses to the same takeoff/emergency bits.
TEST(At, MatchesTheCapturedNodeArDroneStream) {
  std::ifstream in(kVectors / "captured_at.txt");
  ASSERT_TRUE(in);
  std::string line;
  int pcmds = 0, refs = 0, configs = 0;
  while (std::getline(in, line)) {
    const auto at = line.find("->5556");
    if (at == std::string::npos) continue;
    std::string d = line.substr(line.find("AT*"));
    d = std::regex_replace(d, std::regex("<CR>"), "\r");
    const auto cmds = parse_at(d);
    ASSERT_FALSE(cmds.empty()) << line;
    for (const auto& c : cmds) {
      if (c.name == "PCMD") {
        AtEncoder enc;
        enc.set_next(std::uint32_t(c.seq));
        const std::string again = enc.pcmd(int(c.int_arg(0)), c.float_arg(1), c.float_arg(2), c.float_arg(3), c.float_arg(4));
        EXPECT_NE(d.find(again), std::string::npos) << "re-encoded " << again << " not in " << line;
        ++pcmds;
      } else if (c.name == "REF") {
        const auto bits = std::uint32_t(c.int_arg(0)) & (kRefTakeoff | kRefEmergency);
        EXPECT_EQ(bits, std::uint32_t(c.int_arg(0)) & 0x300);
        AtEncoder enc;
        const auto ours = parse_at(enc.ref(bits));
        EXPECT_EQ(std::uint32_t(ours[0].int_arg(0)) & 0x300, bits);
        ++refs;
      } else if (c.name == "CONFIG") {
        EXPECT_EQ(c.args.size(), 2u) << line;
        ++configs;
      }
    }
  }
  EXPECT_GT(pcmds, 100);
  EXPECT_GT(refs, 100);
  EXPECT_GT(configs, 0);
}

TEST(At, ParserToleratesEveryTerminatorAndSkipsJunk) {
  using namespace std::string_literals;
  const std::string d = "AT*REF=5,512\nAT*PCMD=6,1,0,-1097229926,0,0\r\nAT*FTRIM=7,\0"s +
                        "garbage\rAT*=1\rAT*REF=x,1\rAT*CONFIG=9,\"a,b\",\"c\"\rAT*CONFIG=10,\"open";
  const auto c = parse_at(d);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].name, "REF");
  EXPECT_EQ(c[0].int_arg(0), 512);
  EXPECT_FLOAT_EQ(c[1].float_arg(2), -0.3f);
  EXPECT_EQ(c[2].name, "FTRIM");
  EXPECT_EQ(c[3].args[0], "a,b");  // commas inside quotes stay
}

TEST(Navdata, ParsesTheHoveringVectorAsNodeDoes) {
  const auto b = bytes(kVectors / "navdata_demo_hovering.bin");
  ASSERT_EQ(b.size(), 172u);
  std::string why;
  const auto n = parse_navdata(b, &why);
  ASSERT_TRUE(n) << why;
  EXPECT_EQ(n->state, 0x0F800491u);
  EXPECT_TRUE(n->state & state::kFly);
  EXPECT_EQ(n->seq, 42u);
  ASSERT_TRUE(n->demo);
  EXPECT_EQ(n->demo->ctrl, CtrlState::kHovering);
  EXPECT_EQ(n->demo->battery_pct, 87u);
  EXPECT_FLOAT_EQ(n->demo->theta_mdeg / 1000, -1.25f);
  EXPECT_FLOAT_EQ(n->demo->phi_mdeg / 1000, 0.5f);
  EXPECT_FLOAT_EQ(n->demo->psi_mdeg / 1000, 90.f);
  EXPECT_EQ(n->demo->altitude_mm, 1234);
  EXPECT_FLOAT_EQ(n->demo->vx_mmps, 150.f);
  EXPECT_FLOAT_EQ(n->demo->vy_mmps, -25.5f);
}

TEST(Navdata, BuildsTheVectorByteForByte) {
  NavdataDemo d;
  d.ctrl = CtrlState::kHovering;
  d.battery_pct = 87;
  d.theta_mdeg = -1250, d.phi_mdeg = 500, d.psi_mdeg = 90000;
  d.altitude_mm = 1234;
  d.vx_mmps = 150, d.vy_mmps = -25.5f;
  EXPECT_EQ(build_navdata(0x0F800491u, 42, &d), bytes(kVectors / "navdata_demo_hovering.bin"));
}

TEST(Navdata, RealBootstrapPacketHasNoOptions) {
  const auto n = parse_navdata(bytes(kVectors / "navdata_bootstrap_real.bin"));
  ASSERT_TRUE(n);
  EXPECT_EQ(n->seq, 1u);
  EXPECT_TRUE(n->state & state::kNavdataBootstrap);
  EXPECT_FALSE(n->demo);
  EXPECT_TRUE(n->tags.empty());
}

TEST(Navdata, RejectsBadChecksumShortDemoAndTruncationWithoutCrashing) {
  auto b = bytes(kVectors / "navdata_demo_hovering.bin");
  std::string why;
  auto flipped = b;
  flipped[30] ^= 0x01;
  EXPECT_FALSE(parse_navdata(flipped, &why));
  EXPECT_EQ(why, "navdata: wrong checksum");
  auto short_demo = b;
  short_demo[18] = 24, short_demo[19] = 0;  // demo size 24
  EXPECT_FALSE(parse_navdata(short_demo, &why));
  EXPECT_NE(why.find("demo option of 24 bytes"), std::string::npos) << why;
  for (size_t n = 0; n < b.size(); ++n) EXPECT_FALSE(parse_navdata(std::span(b).first(n))) << n;
  auto no_cks = std::vector<std::uint8_t>(b.begin(), b.end() - 8);
  EXPECT_FALSE(parse_navdata(no_cks, &why));
  EXPECT_EQ(why, "navdata: no checksum option");
  auto bad_header = b;
  bad_header[0] = 0;
  EXPECT_FALSE(parse_navdata(bad_header, &why));
}

TEST(Pave, ParsesTheVectorInAnyChunking) {
  const auto b = bytes(kVectors / "pave_fake3.bin");
  ASSERT_EQ(b.size(), 257u);
  for (size_t chunk : {size_t(1), size_t(7), b.size()}) {
    PaveParser p;
    std::vector<PaveFrame> frames;
    for (size_t i = 0; i < b.size(); i += chunk) {
      p.feed(std::span(b).subspan(i, std::min(chunk, b.size() - i)));
      while (auto f = p.next()) frames.push_back(*f);
    }
    ASSERT_EQ(frames.size(), 3u) << chunk;
    EXPECT_EQ(frames[0].header.header_size, 64);
    EXPECT_EQ(frames[2].header.header_size, 68);
    EXPECT_EQ(frames[0].payload.size(), 37u);
    EXPECT_EQ(frames[1].payload.size(), 12u);
    EXPECT_EQ(frames[0].header.frame_type, 1);
    EXPECT_EQ(frames[1].header.frame_type, 3);
    EXPECT_EQ(frames[0].header.header1_size, 14);
    EXPECT_EQ(frames[0].header.header2_size, 10);
    EXPECT_EQ(frames[1].header.stream_byte_position, 37u);
    EXPECT_EQ(frames[2].header.frame_number, 3u);
    EXPECT_EQ(frames[2].header.timestamp_ms, 1066u);
    EXPECT_EQ(std::string(frames[2].payload.end() - 8, frames[2].payload.end()), "AFAKE-P2");
    EXPECT_EQ(p.resyncs(), 0u);
  }
}

TEST(Pave, ResyncsAfterGarbageAndRoundTrips) {
  PaveHeader h;
  h.frame_number = 9, h.frame_type = 3;
  const std::vector<std::uint8_t> payload = {0, 0, 0, 1, 0x41, 0x42};
  auto frame = write_pave(h, payload);
  std::vector<std::uint8_t> stream = {'x', 'P', 'a', 'V'};  // junk, including a partial signature
  stream.insert(stream.end(), frame.begin(), frame.end());
  PaveParser p;
  p.feed(stream);
  const auto f = p.next();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->payload, payload);
  EXPECT_EQ(f->header.frame_number, 9u);
  EXPECT_GE(p.resyncs(), 1u);
  // A header claiming a 4 GB payload is not believed.
  auto huge = frame;
  huge[8] = huge[9] = huge[10] = huge[11] = 0xFF;
  PaveParser q;
  q.feed(huge);
  q.feed(frame);
  const auto g = q.next();
  ASSERT_TRUE(g);
  EXPECT_EQ(g->payload, payload);
}

// The real drone captures node-ar-drone ships (test/fixtures/), read with the values its own
// tests expect. The set-up step (.ci/dev) installs the package into /var/cache/skygraph/npm;
// without it these tests fail and say so.
std::filesystem::path node_fixtures() {
  const char* env = std::getenv("SKYGRAPH_AR_DRONE_DIR");
  return std::filesystem::path(env ? env : "/var/cache/skygraph/npm/node_modules/ar-drone") / "test" / "fixtures";
}

TEST(RealDrone, NavdataCaptureParsesAsNodeArDroneExpects) {
  const auto d = node_fixtures();
  ASSERT_TRUE(std::filesystem::exists(d / "navdata.bin"))
      << d << ": ar-drone@0.3.3 is not installed (run .ci/dev build, or set SKYGRAPH_AR_DRONE_DIR)";
  const auto b = bytes(d / "navdata.bin");
  std::string why;
  const auto n = parse_navdata(b, &why);
  ASSERT_TRUE(n) << why;
  EXPECT_EQ(n->seq, 300711u);
  EXPECT_EQ(n->vision, 1u);
  EXPECT_FALSE(n->state & state::kFly);
  EXPECT_TRUE(n->state & state::kCommandAck);
  EXPECT_TRUE(n->state & state::kComWatchdog);
  EXPECT_FALSE(n->state & state::kNavdataDemo);
  EXPECT_FALSE(n->state & state::kEmergency);
  ASSERT_TRUE(n->demo);
  EXPECT_EQ(n->demo->ctrl, CtrlState::kLanded);
  EXPECT_EQ(n->demo->ctrl_minor, 0);  // FLYING_OK
  EXPECT_EQ(n->demo->battery_pct, 50u);
  EXPECT_NEAR(n->demo->theta_mdeg / 1000, 2.974, 1e-3);
  EXPECT_NEAR(n->demo->phi_mdeg / 1000, 0.55, 1e-3);
  EXPECT_NEAR(n->demo->psi_mdeg / 1000, 1.933, 1e-3);
  EXPECT_EQ(n->demo->altitude_mm, 0);
  EXPECT_FLOAT_EQ(n->demo->vx_mmps, 0.0585307739675045f);
  EXPECT_FLOAT_EQ(n->demo->vy_mmps, -0.8817979097366333f);
  // Full mode: every option up to the checksum, in the capture's order.
  ASSERT_EQ(n->tags.size(), 28u);
  EXPECT_EQ(n->tags.front(), 0);
  EXPECT_EQ(n->tags.back(), 27);
}

TEST(RealDrone, PaveCapturesParseAndDecode) {
  const auto d = node_fixtures();
  ASSERT_TRUE(std::filesystem::exists(d / "navdata.bin"))
      << d << ": ar-drone@0.3.3 is not installed (run .ci/dev build, or set SKYGRAPH_AR_DRONE_DIR)";
  struct Want {
    const char* file;
    size_t frames;
    std::uint16_t header;
    std::uint32_t payload, number, timestamp, position;
    std::uint8_t type;
    std::uint16_t stream;
    size_t decodable;
  };
  for (const Want w : {Want{"pave.bin", 20, 64, 2632, 17368, 1792570814u, 72366960u, 3, 5, 17},
                       Want{"pave-68.bin", 5, 68, 10180, 245401, 8015353u, 1009151980u, 1, 1, 5}}) {
    PaveParser p;
    p.feed(bytes(d / w.file));
    std::vector<PaveFrame> frames;
    while (auto f = p.next()) frames.push_back(*f);
    ASSERT_EQ(frames.size(), w.frames) << w.file;
    const auto& h = frames[0].header;
    EXPECT_EQ(h.header_size, w.header) << w.file;
    EXPECT_EQ(h.payload_size, w.payload);
    EXPECT_EQ(frames[0].payload.size(), w.payload);
    EXPECT_EQ(h.encoded_width, 640);
    EXPECT_EQ(h.encoded_height, 368);
    EXPECT_EQ(h.display_height, 360);
    EXPECT_EQ(h.frame_number, w.number);
    EXPECT_EQ(h.timestamp_ms, w.timestamp);
    EXPECT_EQ(h.frame_type, w.type);
    EXPECT_EQ(h.stream_byte_position, w.position);
    EXPECT_EQ(h.stream_id, w.stream);
    Decoder dec;
    size_t pictures = 0;
    for (const auto& f : frames) {
      const cv::Mat img = dec.decode(f.payload);
      if (!img.empty()) {
        EXPECT_EQ(img.size(), cv::Size(640, 360));
        ++pictures;
      }
    }
    // pave.bin starts mid-GOP: its first 3 P frames come before any SPS/PPS.
    EXPECT_EQ(pictures, w.decodable) << w.file;
  }
}

TEST(H264, OurPcmStreamDecodesWithLibavcodec) {
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, {0, 0}, 3);
  cv::circle(img, {320, 240}, 60, cv::Scalar(20, 30, 200), cv::FILLED);
  PcmEncoder enc;
  Decoder dec;
  const auto au = enc.idr(img);
  const cv::Mat a = dec.decode(au);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.size(), cv::Size(640, 360));  // cropped from 368 by the SPS
  cv::Mat want;
  cv::resize(img, want, {640, 360}, 0, 0, cv::INTER_AREA);
  EXPECT_LT(cv::norm(a, want, cv::NORM_L1) / a.total() / 3, 3.0);  // lossless but for YUV 4:2:0 rounding
  const cv::Mat b = dec.decode(enc.repeat());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);  // a skipped picture repeats the last one
  EXPECT_EQ(dec.errors(), 0u);
  // Garbage is an error, not a crash.
  std::vector<std::uint8_t> junk(100, 0x55);
  junk[0] = junk[1] = junk[2] = 0, junk[3] = 1;
  dec.decode(junk);
}

}  // namespace
}  // namespace skygraph::ardrone

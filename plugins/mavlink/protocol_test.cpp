// MAVLink v2 and RTP/H.264 against the vectors of ../shared/mavlink/MAVLINK.md §1.7, byte for
// byte in both directions, and the parser's refusals.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>

#include "h264.hpp"
#include "mavlink.hpp"
#include "rtp.hpp"

namespace mv = skygraph::mavlink;
using Bytes = std::vector<std::uint8_t>;

namespace {
Bytes hex(const std::string& s) {
  Bytes b;
  std::istringstream is(s);
  std::string t;
  while (is >> t) b.push_back(std::uint8_t(std::stoul(t, nullptr, 16)));
  return b;
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes b;
  for (const auto& p : parts) b.insert(b.end(), p.begin(), p.end());
  return b;
}
Bytes zeros(int n) { return Bytes(size_t(n), 0); }
std::vector<mv::Message> parse(const Bytes& b, mv::Parser& p) {
  p.feed(b);
  std::vector<mv::Message> out;
  while (auto m = p.next()) out.push_back(*m);
  return out;
}
// §1.7's frames.
const Bytes kPx4Heartbeat = hex("fd 09 00 00 01 01 01 00 00 00 00 00 00 00 02 0c 80 00 03 a9 7d");
const Bytes kPymavlinkHeartbeat = hex("fd 09 00 00 00 01 01 00 00 00 02 00 00 00 02 00 d1 04 03 0b 76");
const Bytes kZeroAttitude = hex("fd 01 00 00 02 01 01 1e 00 00 00 6e b5");
const Bytes kOffboardHeartbeat = hex("fd 09 00 00 00 01 01 00 00 00 00 00 06 00 02 0c 1d 03 03 2c 64");
const Bytes kGcsHeartbeat = hex("fd 09 00 00 00 ff be 00 00 00 00 00 00 00 06 08 00 04 03 3d 48");
const Bytes kGcsHeartbeatV1 = hex("fe 09 00 ff be 00 00 00 00 00 06 08 00 04 03 49 21");
const Bytes kSetpoint = cat({hex("fd 35 00 00 07 ff be 54 00 00"), zeros(16), hex("00 00 80 3f"), zeros(24),
                             hex("00 00 00 3f c7 05 01 01 01 8b a3")});
const Bytes kArm = cat({hex("fd 20 00 00 01 ff be 4c 00 00 00 00 80 3f"), zeros(24), hex("90 01 01 01 70 04")});
const Bytes kEmptyExtSysState = hex("fd 00 00 00 00 01 01 f5 00 00 8e 2d");
}  // namespace

TEST(Mavlink, CrcIsX25WithItsCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(mv::crc16(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size())), 0x6F91);
}

TEST(Mavlink, CrcExtraOfEachMessageComesFromItsDefinition) {
  // The XML's base fields in XML order (common.xml, minimal.xml): the seed must match the table.
  using F = mv::FieldDef;
  const F heartbeat[] = {{"uint8_t", "type"}, {"uint8_t", "autopilot"}, {"uint8_t", "base_mode"}, {"uint32_t", "custom_mode"},
                         {"uint8_t", "system_status"}, {"uint8_t_mavlink_version", "mavlink_version"}};
  const F attitude[] = {{"uint32_t", "time_boot_ms"}, {"float", "roll"}, {"float", "pitch"}, {"float", "yaw"},
                        {"float", "rollspeed"}, {"float", "pitchspeed"}, {"float", "yawspeed"}};
  const F local[] = {{"uint32_t", "time_boot_ms"}, {"float", "x"}, {"float", "y"}, {"float", "z"},
                     {"float", "vx"}, {"float", "vy"}, {"float", "vz"}};
  const F global[] = {{"uint32_t", "time_boot_ms"}, {"int32_t", "lat"}, {"int32_t", "lon"}, {"int32_t", "alt"},
                      {"int32_t", "relative_alt"}, {"int16_t", "vx"}, {"int16_t", "vy"}, {"int16_t", "vz"}, {"uint16_t", "hdg"}};
  const F command_long[] = {{"uint8_t", "target_system"}, {"uint8_t", "target_component"}, {"uint16_t", "command"},
                            {"uint8_t", "confirmation"}, {"float", "param1"}, {"float", "param2"}, {"float", "param3"},
                            {"float", "param4"}, {"float", "param5"}, {"float", "param6"}, {"float", "param7"}};
  const F command_ack[] = {{"uint16_t", "command"}, {"uint8_t", "result"}};
  const F set_target[] = {{"uint32_t", "time_boot_ms"}, {"uint8_t", "target_system"}, {"uint8_t", "target_component"},
                          {"uint8_t", "coordinate_frame"}, {"uint16_t", "type_mask"}, {"float", "x"}, {"float", "y"},
                          {"float", "z"}, {"float", "vx"}, {"float", "vy"}, {"float", "vz"}, {"float", "afx"},
                          {"float", "afy"}, {"float", "afz"}, {"float", "yaw"}, {"float", "yaw_rate"}};
  const F target[] = {{"uint32_t", "time_boot_ms"}, {"uint8_t", "coordinate_frame"}, {"uint16_t", "type_mask"},
                      {"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", "vx"}, {"float", "vy"}, {"float", "vz"},
                      {"float", "afx"}, {"float", "afy"}, {"float", "afz"}, {"float", "yaw"}, {"float", "yaw_rate"}};
  const F sys_status[] = {{"uint32_t", "onboard_control_sensors_present"}, {"uint32_t", "onboard_control_sensors_enabled"},
                          {"uint32_t", "onboard_control_sensors_health"}, {"uint16_t", "load"}, {"uint16_t", "voltage_battery"},
                          {"int16_t", "current_battery"}, {"int8_t", "battery_remaining"}, {"uint16_t", "drop_rate_comm"},
                          {"uint16_t", "errors_comm"}, {"uint16_t", "errors_count1"}, {"uint16_t", "errors_count2"},
                          {"uint16_t", "errors_count3"}, {"uint16_t", "errors_count4"}};
  const F ext_sys[] = {{"uint8_t", "vtol_state"}, {"uint8_t", "landed_state"}};
  const std::pair<std::uint32_t, std::span<const F>> defs[] = {
      {0, heartbeat}, {1, sys_status}, {30, attitude}, {32, local}, {33, global}, {76, command_long},
      {77, command_ack}, {84, set_target}, {85, target}, {245, ext_sys}};
  for (const auto& [id, fields] : defs) {
    const mv::MessageInfo* info = mv::message_info(id);
    ASSERT_NE(info, nullptr) << id;
    EXPECT_EQ(mv::crc_extra(info->name, fields), info->crc_extra) << info->name;
  }
  EXPECT_EQ(mv::message_info(66), nullptr);
}

TEST(Mavlink, EncodesTheVectorsByteForByte) {
  mv::Heartbeat px4;
  px4.type = 2, px4.autopilot = 12, px4.base_mode = 0x80;
  EXPECT_EQ(mv::encode(px4, 1, 1, 1), kPx4Heartbeat);
  mv::Heartbeat generic;
  generic.custom_mode = 2, generic.type = 2, generic.autopilot = 0, generic.base_mode = 0xD1, generic.system_status = 4;
  EXPECT_EQ(mv::encode(generic, 0, 1, 1), kPymavlinkHeartbeat);
  EXPECT_EQ(mv::encode(mv::Attitude{}, 2, 1, 1), kZeroAttitude) << "an all-zero payload keeps one byte";
  mv::Heartbeat offboard;
  offboard.custom_mode = mv::mode::kPx4Offboard, offboard.type = 2, offboard.autopilot = 12, offboard.base_mode = 0x1D,
  offboard.system_status = 3;
  EXPECT_EQ(mv::encode(offboard, 0, 1, 1), kOffboardHeartbeat);
  mv::Heartbeat gcs;
  gcs.type = 6, gcs.autopilot = 8, gcs.system_status = 4;
  EXPECT_EQ(mv::encode(gcs, 0, 255, 190), kGcsHeartbeat);
  mv::SetPositionTargetLocalNed sp;
  sp.vx = 1.0f, sp.yaw_rate = 0.5f, sp.type_mask = mv::kVelocityYawRate, sp.target_system = 1, sp.target_component = 1,
  sp.coordinate_frame = mv::frame::kLocalNed;
  EXPECT_EQ(mv::encode(sp, 7, 255, 190), kSetpoint);
  mv::CommandLong arm;
  arm.command = mv::cmd::kArmDisarm, arm.param[0] = 1, arm.target_system = 1, arm.target_component = 1;
  EXPECT_EQ(mv::encode(arm, 1, 255, 190), kArm) << "confirmation 0 truncated: len 32";
}

TEST(Mavlink, DecodesTheVectorsIncludingLengthZeroAndSkipsV1) {
  mv::Parser p;
  const auto all = parse(cat({kPx4Heartbeat, kPymavlinkHeartbeat, kZeroAttitude, kOffboardHeartbeat, kGcsHeartbeat,
                              kGcsHeartbeatV1, kSetpoint, kArm, kEmptyExtSysState}),
                         p);
  ASSERT_EQ(all.size(), 8u);
  EXPECT_EQ(p.counts().v1, 1u);
  EXPECT_EQ(p.counts().bad_crc, 0u);
  auto hb = all[0].as<mv::Heartbeat>();
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->autopilot, 12);
  EXPECT_TRUE(hb->armed());
  EXPECT_EQ(all[0].seq, 1);
  EXPECT_EQ(all[2].as<mv::Attitude>()->roll, 0.f);
  EXPECT_EQ(all[3].as<mv::Heartbeat>()->custom_mode, 0x00060000u);
  EXPECT_EQ(all[4].sysid, 255);
  EXPECT_EQ(all[4].compid, 190);
  const auto sp = all[5].as<mv::SetPositionTargetLocalNed>();
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->vx, 1.0f);
  EXPECT_EQ(sp->yaw_rate, 0.5f);
  EXPECT_EQ(sp->type_mask, 0x05C7);
  EXPECT_EQ(sp->coordinate_frame, 1);
  const auto arm = all[6].as<mv::CommandLong>();
  ASSERT_TRUE(arm);
  EXPECT_EQ(arm->command, 400);
  EXPECT_EQ(arm->param[0], 1.f);
  EXPECT_EQ(arm->confirmation, 0) << "zero-filled";
  const auto ext = all[7].as<mv::ExtendedSysState>();
  ASSERT_TRUE(ext) << "node-mavlink's len 0 frame is read";
  EXPECT_EQ(ext->landed_state, 0);
}

TEST(Mavlink, AnyChunkingGivesTheSameFrames) {
  const Bytes stream = cat({kPx4Heartbeat, kSetpoint, kGcsHeartbeatV1, kArm, kEmptyExtSysState});
  for (std::size_t chunk : {1, 2, 3, 7, 13, 64}) {
    mv::Parser p;
    std::vector<std::uint32_t> ids;
    for (std::size_t i = 0; i < stream.size(); i += chunk) {
      p.feed(std::span(stream.data() + i, std::min(chunk, stream.size() - i)));
      while (auto m = p.next()) ids.push_back(m->msgid);
    }
    EXPECT_EQ(ids, (std::vector<std::uint32_t>{0, 84, 76, 245})) << "chunk " << chunk;
  }
}

TEST(Mavlink, BadCrcUnknownMessagesFlagsAndJunkAreRefusedWithAReason) {
  mv::Parser p;
  Bytes bad = kPx4Heartbeat;
  bad[14] ^= 0x01;  // one bit of the payload
  Bytes unknown = kPx4Heartbeat;
  unknown[7] = 66;  // a msgid we do not know: skipped by its length
  Bytes flags = kPx4Heartbeat;
  flags[2] = 0x02;  // an incompat bit nobody defined
  const Bytes junk = hex("00 11 22 33");
  p.feed(cat({junk, bad, unknown, flags, kGcsHeartbeat}));
  std::string why;
  auto m = p.next(&why);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sysid, 255) << "only the good frame comes out";
  EXPECT_FALSE(p.next());
  EXPECT_EQ(p.counts().bad_crc, 1u);
  EXPECT_EQ(p.counts().unknown, 1u);
  EXPECT_EQ(p.counts().bad_flags, 1u);
  EXPECT_EQ(p.counts().junk_bytes, 4u);
  mv::Parser q;
  q.feed(bad);
  EXPECT_FALSE(q.next(&why));
  EXPECT_NE(why.find("bad CRC on HEARTBEAT"), std::string::npos) << why;
}

TEST(Mavlink, ALongerPayloadFromNewerExtensionsIsCutAndAShortOneZeroFilled) {
  mv::CommandAck a;
  a.command = 400, a.result = 0, a.progress = 7, a.target_system = 255, a.target_component = 190;
  auto f = mv::encode(a, 3, 1, 1);
  mv::Parser p;
  auto got = parse(f, p);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].as<mv::CommandAck>()->target_component, 190);
  // The same ACK with two unknown trailing bytes: still read, the known fields intact.
  std::array<std::uint8_t, 12> longer{};
  a.pack(longer.data());
  longer[10] = 9, longer[11] = 9;
  auto g = mv::frame_bytes(77, longer, 4, 1, 1);
  // frame_bytes seeds the CRC with COMMAND_ACK's: a receiver with older definitions reads it.
  auto got2 = parse(g, p);
  ASSERT_EQ(got2.size(), 1u);
  EXPECT_EQ(got2[0].payload.size(), 10u);
  EXPECT_EQ(got2[0].as<mv::CommandAck>()->progress, 7);
}

TEST(Rtp, AnAccessUnitSurvivesPacketizationAndDecodes) {
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 3);
  cv::circle(img, {320, 240}, 60, {0, 0, 255}, -1);
  mv::H264Encoder enc(640, 480, 30);
  mv::RtpPacketizer out(0x1234, 1200);
  mv::RtpDepacketizer in;
  skygraph::ardrone::Decoder dec, direct;
  cv::Mat last;
  int packets = 0;
  for (int i = 0; i < 5; ++i) {
    const auto au = enc.encode(img);
    ASSERT_FALSE(au.empty());
    const auto pk = out.packets(au, i / 30.0);
    packets += int(pk.size());
    for (const auto& p : pk) {
      EXPECT_LE(p.size(), 1200u + 12u);
      in.feed(p);
    }
    const cv::Mat want = direct.decode(au);
    while (auto a = in.next()) {
      cv::Mat d = dec.decode(*a);
      ASSERT_EQ(d.empty(), want.empty());
      if (!d.empty()) EXPECT_EQ(cv::norm(d, want, cv::NORM_INF), 0) << "the same picture as the unsent access unit";
      if (!d.empty()) last = d;
    }
  }
  EXPECT_GT(packets, 5) << "pictures larger than one packet were fragmented (FU-A)";
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(last.size(), img.size());
  EXPECT_LT(cv::norm(last, img, cv::NORM_L1) / double(img.total() * 3), 6.0) << "mean abs error per channel";
}

TEST(Rtp, APictureWithALostPacketIsNeverHandedOut) {
  cv::Mat img(240, 320, CV_8UC3);
  cv::randu(img, 0, 255);
  mv::H264Encoder enc(320, 240, 30);
  mv::RtpPacketizer out(1, 500);
  mv::RtpDepacketizer in;
  auto fresh = [&] {  // a new noise picture: every one many packets long
    cv::randu(img, 0, 255);
    return enc.encode(img);
  };
  const auto a1 = out.packets(fresh(), 0.0);
  const auto a2 = out.packets(fresh(), 1 / 30.0);
  ASSERT_GT(a1.size(), 2u);
  for (std::size_t i = 0; i < a1.size(); ++i)
    if (i != 1) in.feed(a1[i]);  // the second packet is lost
  for (const auto& p : a2) in.feed(p);
  int got = 0;
  while (in.next()) ++got;
  EXPECT_EQ(in.lost_units(), 1u) << "the picture that lost a packet";
  EXPECT_EQ(got, 1) << "the next one is whole";
  // Its last packet (the marker) lost: it ends when the next picture starts, and that one may
  // have lost its start: both are dropped.
  const auto a3 = out.packets(fresh(), 2 / 30.0);
  const auto a4 = out.packets(fresh(), 3 / 30.0);
  ASSERT_GT(a3.size(), 1u);
  for (std::size_t i = 0; i + 1 < a3.size(); ++i) in.feed(a3[i]);
  for (const auto& p : a4) in.feed(p);
  while (in.next()) ++got;
  EXPECT_EQ(in.lost_units(), 3u);
  EXPECT_EQ(got, 1);
  in.feed(std::vector<std::uint8_t>{0x00, 0x01});
  EXPECT_EQ(in.bad_packets(), 1u);
}

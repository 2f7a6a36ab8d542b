// The video of MAVLink companion set-ups: H.264 over RTP on UDP (port 5600 by convention;
// RFC 6184 packetization: single NAL units, FU-A fragments, STAP-A aggregates read too).
//
//   H264Encoder enc(640, 480, 30);            // libavcodec (libx264), low latency
//   RtpPacketizer out;  for (auto& p : out.packets(enc.encode(bgr), t)) sendto(...);
//   RtpDepacketizer in; in.feed(datagram); while (auto au = in.next()) decoder.decode(*au);
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace skygraph::mavlink {

class H264Encoder {
 public:
  // gop: a full picture every this many frames (a receiver that joins late waits at most that).
  H264Encoder(int width, int height, int fps, int gop = 15);
  ~H264Encoder();
  H264Encoder(const H264Encoder&) = delete;
  H264Encoder& operator=(const H264Encoder&) = delete;
  // One access unit, Annex B (start codes), SPS/PPS before every IDR.
  std::vector<std::uint8_t> encode(const cv::Mat& bgr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class RtpPacketizer {
 public:
  explicit RtpPacketizer(std::uint32_t ssrc = 0x5C76A9E1, std::size_t mtu = 1400) : ssrc_(ssrc), mtu_(mtu) {}
  // The RTP packets of one access unit at time t (s): 90 kHz clock, marker on the last one.
  std::vector<std::vector<std::uint8_t>> packets(std::span<const std::uint8_t> annex_b, double t);

 private:
  std::uint32_t ssrc_;
  std::size_t mtu_;
  std::uint16_t seq_ = 0;
};

class RtpDepacketizer {
 public:
  // One datagram. Not RTP version 2, or too short: counted, ignored.
  void feed(std::span<const std::uint8_t> datagram);
  // A whole access unit (Annex B), oldest first; one with a lost packet is never handed out.
  std::optional<std::vector<std::uint8_t>> next();
  std::uint64_t lost_units() const { return lost_; }
  std::uint64_t bad_packets() const { return bad_; }

 private:
  void finish();
  std::vector<std::uint8_t> au_;
  bool have_ = false, broken_ = false, in_fu_ = false, seen_ = false;
  std::uint32_t ts_ = 0;
  std::uint16_t seq_ = 0;
  std::deque<std::vector<std::uint8_t>> ready_;
  std::uint64_t lost_ = 0, bad_ = 0;
};

}  // namespace skygraph::mavlink

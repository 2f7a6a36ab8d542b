// PaVE, the AR.Drone 2.0's video framing on TCP 5555 (PROTOCOL.md §5.2): a 64- or
// 68-byte little-endian header, then one H.264 access unit.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

namespace skygraph::ardrone {

struct PaveHeader {
  std::uint8_t version = 2, codec = 4;  // 4 = MPEG4-AVC (H.264)
  std::uint16_t header_size = 64;
  std::uint32_t payload_size = 0;
  std::uint16_t encoded_width = 640, encoded_height = 368, display_width = 640, display_height = 360;
  std::uint32_t frame_number = 0, timestamp_ms = 0;
  std::uint8_t frame_type = 0;  // 1 IDR, 2 I, 3 P, 4 headers only
  std::uint8_t control = 0;
  std::uint32_t stream_byte_position = 0;
  std::uint16_t stream_id = 1;
  std::uint8_t header1_size = 0, header2_size = 0;  // SPS / PPS bytes on an IDR
};

struct PaveFrame {
  PaveHeader header;
  std::vector<std::uint8_t> payload;
};

// Feed bytes as they arrive (any chunking); frames come out whole. A bad signature or an
// impossible size is skipped by scanning for the next "PaVE" (node's parser stops for good).
class PaveParser {
 public:
  static constexpr std::uint32_t kMaxPayload = 4u << 20;
  void feed(std::span<const std::uint8_t> bytes);
  std::optional<PaveFrame> next();
  std::uint64_t resyncs() const { return resyncs_; }

 private:
  std::deque<std::uint8_t> buf_;
  std::uint64_t resyncs_ = 0;
};

std::vector<std::uint8_t> write_pave(PaveHeader h, std::span<const std::uint8_t> payload);

}  // namespace skygraph::ardrone

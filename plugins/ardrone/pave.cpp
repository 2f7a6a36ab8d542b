#include "pave.hpp"

#include <algorithm>
#include <cstring>

namespace skygraph::ardrone {

namespace {
constexpr std::uint8_t kSig[4] = {'P', 'a', 'V', 'E'};
template <class T>
T get(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T>
void put(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof v);
}
}  // namespace

void PaveParser::feed(std::span<const std::uint8_t> b) { buf_.insert(buf_.end(), b.begin(), b.end()); }

std::optional<PaveFrame> PaveParser::next() {
  while (true) {
    if (buf_.size() < 64) return std::nullopt;
    if (!std::equal(kSig, kSig + 4, buf_.begin())) {
      // Lost sync: drop bytes up to the next signature (or keep the last 3 in case one straddles).
      ++resyncs_;
      auto it = std::search(buf_.begin() + 1, buf_.end(), kSig, kSig + 4);
      if (it == buf_.end()) it = buf_.end() - std::min<size_t>(3, buf_.size());
      buf_.erase(buf_.begin(), it);
      continue;
    }
    std::uint8_t h[64];
    std::copy_n(buf_.begin(), 64, h);
    PaveHeader x;
    x.version = h[4], x.codec = h[5];
    x.header_size = get<std::uint16_t>(h + 6);
    x.payload_size = get<std::uint32_t>(h + 8);
    if (x.header_size < 64 || x.header_size > 1024 || x.payload_size > kMaxPayload) {
      ++resyncs_;
      buf_.erase(buf_.begin(), buf_.begin() + 4);  // not a real header: look further
      continue;
    }
    if (buf_.size() < size_t(x.header_size) + x.payload_size) return std::nullopt;
    x.encoded_width = get<std::uint16_t>(h + 12), x.encoded_height = get<std::uint16_t>(h + 14);
    x.display_width = get<std::uint16_t>(h + 16), x.display_height = get<std::uint16_t>(h + 18);
    x.frame_number = get<std::uint32_t>(h + 20), x.timestamp_ms = get<std::uint32_t>(h + 24);
    x.frame_type = h[30], x.control = h[31];
    x.stream_byte_position = get<std::uint32_t>(h + 32);
    x.stream_id = get<std::uint16_t>(h + 40);
    x.header1_size = h[44], x.header2_size = h[45];
    PaveFrame f;
    f.header = x;
    f.payload.assign(buf_.begin() + x.header_size, buf_.begin() + x.header_size + x.payload_size);
    buf_.erase(buf_.begin(), buf_.begin() + x.header_size + x.payload_size);
    return f;
  }
}

std::vector<std::uint8_t> write_pave(PaveHeader x, std::span<const std::uint8_t> payload) {
  x.header_size = std::max<std::uint16_t>(x.header_size, 64);
  std::vector<std::uint8_t> b(x.header_size + payload.size(), 0);
  std::copy_n(kSig, 4, b.data());
  b[4] = x.version, b[5] = x.codec;
  put(&b[6], x.header_size);
  put(&b[8], std::uint32_t(payload.size()));
  put(&b[12], x.encoded_width), put(&b[14], x.encoded_height);
  put(&b[16], x.display_width), put(&b[18], x.display_height);
  put(&b[20], x.frame_number), put(&b[24], x.timestamp_ms);
  b[28] = 1, b[29] = 0;  // one chunk
  b[30] = x.frame_type, b[31] = x.control;
  put(&b[32], x.stream_byte_position);
  put(&b[40], x.stream_id);
  b[42] = 1, b[43] = 0;  // one slice
  b[44] = x.header1_size, b[45] = x.header2_size;
  put(&b[48], std::uint32_t(payload.size()));  // advertised size
  std::copy(payload.begin(), payload.end(), b.begin() + x.header_size);
  return b;
}

}  // namespace skygraph::ardrone

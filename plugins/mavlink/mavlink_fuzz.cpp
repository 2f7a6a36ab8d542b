// Fuzz target: any bytes, in any chunking, into the MAVLink parser: no crash; the frames that
// come out are the same whatever the chunking; each re-encodes to a frame that parses back to
// the same payload; and every frame given up on says why.
#include <cstdint>
#include <string>
#include <vector>

#include "mavlink.hpp"

namespace mv = skygraph::mavlink;

namespace {
std::vector<mv::Message> parse(const std::uint8_t* d, std::size_t n, std::size_t chunk) {
  mv::Parser p;
  std::vector<mv::Message> out;
  for (std::size_t i = 0; i < n; i += chunk) {
    p.feed(std::span(d + i, std::min(chunk, n - i)));
    std::string why;
    const auto before = p.counts();
    while (auto m = p.next(&why)) out.push_back(*m);
    const auto& after = p.counts();
    const bool gave_up = after.bad_crc + after.unknown + after.v1 + after.bad_flags > before.bad_crc + before.unknown + before.v1 + before.bad_flags;
    if (gave_up && why.empty()) __builtin_trap();
  }
  return out;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0] % 61;
  const auto whole = parse(data + 1, size - 1, size);
  const auto pieces = parse(data + 1, size - 1, chunk);
  if (whole.size() != pieces.size()) __builtin_trap();
  for (std::size_t i = 0; i < whole.size(); ++i) {
    const auto& m = whole[i];
    if (m.msgid != pieces[i].msgid || m.payload != pieces[i].payload) __builtin_trap();
    const mv::MessageInfo* info = mv::message_info(m.msgid);
    if (!info || m.payload.size() != info->length) __builtin_trap();
    const auto again = parse(mv::frame_bytes(m.msgid, m.payload, m.seq, m.sysid, m.compid).data(),
                             mv::frame_bytes(m.msgid, m.payload, m.seq, m.sysid, m.compid).size(), 1000);
    if (again.size() != 1 || again[0].payload != m.payload || again[0].seq != m.seq) __builtin_trap();
  }
  return 0;
}

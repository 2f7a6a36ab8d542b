// Fuzz target: a TCP video stream cut into arbitrary chunks → whole PaVE frames whose payload is
// exactly the size their header says, never more than the parser's limit, never a crash.
// The first byte picks the chunk size, so the fuzzer also explores where reads split a header.
#include <algorithm>
#include <cstdint>

#include "pave.hpp"

namespace ad = skygraph::ardrone;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] * 7u;
  ad::PaveParser p;
  for (std::size_t at = 1; at < size; at += chunk) {
    p.feed(std::span(data + at, std::min(chunk, size - at)));
    while (auto f = p.next()) {
      if (f->payload.size() != f->header.payload_size || f->payload.size() > ad::PaveParser::kMaxPayload ||
          f->header.header_size < 64)
        __builtin_trap();
    }
  }
  return 0;
}

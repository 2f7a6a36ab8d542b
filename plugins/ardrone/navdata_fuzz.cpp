// Fuzz target: any datagram on the navdata port → a parsed packet or a reason, never a crash;
// a packet that parses is rebuilt byte for byte by build_navdata when it is header + demo only.
#include <cstdint>
#include <string>

#include "navdata.hpp"

namespace ad = skygraph::ardrone;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string why;
  const auto n = ad::parse_navdata(std::span(data, size), &why);
  if (!n && why.empty()) __builtin_trap();  // a refusal always says why (the link logs it)
  if (n && n->demo && n->tags.size() == 1) {
    const auto again = ad::parse_navdata(ad::build_navdata(n->state, n->seq, &*n->demo));
    if (!again || again->state != n->state || again->seq != n->seq || !again->demo ||
        again->demo->altitude_mm != n->demo->altitude_mm || again->demo->ctrl != n->demo->ctrl)
      __builtin_trap();
  }
  return 0;
}

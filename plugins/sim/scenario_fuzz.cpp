// Fuzz target: scenario text → a Scenario within the documented ranges, or a skygraph::Error
// naming file:line:col and key. (Worlds are built from loaded scenarios in sim_test.)
#include <cmath>
#include <cstdint>
#include <string>

#include <skygraph/node.hpp>

#include "scenario.hpp"

using namespace skygraph::sim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Scenario s;
  try {
    s = parse_scenario(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const skygraph::Error& e) {
    if (std::string(e.what()).rfind("fuzz.yaml:", 0) != 0) __builtin_trap();  // always says where
    return 0;
  }
  if (s.width < 32 || s.width > 4096 || s.height < 32 || s.height > 4096 || !(s.fps >= 1 && s.fps <= 240) ||
      s.frames < 1 || !std::isfinite(s.altitude_m) || s.people.size() > 500)
    __builtin_trap();
  int targets = 0;
  for (const auto& p : s.people) targets += p.target;
  if (!s.people.empty() && targets != 1) __builtin_trap();
  return 0;
}

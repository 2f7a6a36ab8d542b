// Fuzz target: whatever AT datagrams arrive, the simulated drone's protocol state stays sane —
// the command it hands the world is finite and within [-1, 1], and the navdata it would send
// next still parses. Each input line is one datagram (the real AT port reads datagrams).
#include <cmath>
#include <cstdint>
#include <memory>
#include <string_view>

#include "ardrone_server.hpp"
#include "navdata.hpp"
#include "scenario.hpp"

using namespace skygraph::sim;

namespace {
struct Drone {
  std::shared_ptr<World> world;
  std::unique_ptr<ArdroneServer> server;
  Drone() {
    world = std::make_shared<World>(load_scenario(std::string(SKYGRAPH_SOURCE_DIR) + "/graphs/scenarios/simple_3m_one.yaml"));
    world->set_pilot(Pilot::external);
    ArdroneServerOptions o;
    o.at_port = o.navdata_port = o.video_port = 0;  // any free ports: only datagram() is used
    server = std::make_unique<ArdroneServer>(world, o);
  }
};
bool in_range(float v) { return std::isfinite(v) && v >= -1.f && v <= 1.f; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Drone d;  // one drone for the run: later inputs start in whatever state earlier ones left
  std::string_view all(reinterpret_cast<const char*>(data), size);
  while (!all.empty()) {
    const std::size_t nl = all.find('\n');
    d.server->datagram(all.substr(0, nl));
    all.remove_prefix(nl == all.npos ? all.size() : nl + 1);
    const skygraph::Command c = d.server->command();
    if (!in_range(c.roll) || !in_range(c.pitch) || !in_range(c.gaz) || !in_range(c.yaw)) __builtin_trap();
    d.world->command(c);
    d.world->step();
    if (!skygraph::ardrone::parse_navdata(d.server->navdata_packet())) __builtin_trap();
  }
  return 0;
}

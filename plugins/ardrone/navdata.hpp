// AR.Drone navdata (PROTOCOL.md §4): little-endian packets on UDP 5554, parsed by the
// link and built by the simulated drone.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace skygraph::ardrone {

constexpr std::uint32_t kNavdataHeader = 0x55667788;
// ardrone_state bits (ARDroneLib config.h).
namespace state {
constexpr std::uint32_t kFly = 1u << 0, kVideo = 1u << 1, kVision = 1u << 2, kAltitude = 1u << 4,
                        kCommandAck = 1u << 6, kCamera = 1u << 7, kNavdataDemo = 1u << 10,
                        kNavdataBootstrap = 1u << 11, kComLost = 1u << 13, kVbatLow = 1u << 15,
                        kPicVersion = 1u << 23, kThreads = 0xFu << 24, kComWatchdog = 1u << 30,
                        kEmergency = 1u << 31;
}
// Major control states (control_states.h).
enum class CtrlState : std::uint16_t { kDefault = 0, kInit = 1, kLanded = 2, kFlying = 3, kHovering = 4, kTest = 5,
                                       kTakeoff = 6, kGotoFix = 7, kLanding = 8, kLooping = 9 };

// The demo option (tag 0, exactly 148 bytes).
struct NavdataDemo {
  CtrlState ctrl = CtrlState::kDefault;
  std::uint16_t ctrl_minor = 0;
  std::uint32_t battery_pct = 0;
  float theta_mdeg = 0, phi_mdeg = 0, psi_mdeg = 0;  // pitch, roll, yaw in millidegrees
  std::int32_t altitude_mm = 0;
  float vx_mmps = 0, vy_mmps = 0, vz_mmps = 0;
  std::uint32_t num_frames = 0;
};

struct Navdata {
  std::uint32_t header = 0, state = 0, seq = 0, vision = 0;
  std::optional<NavdataDemo> demo;
  std::vector<std::uint16_t> tags;  // every option seen, in order (checksum excluded)
};

// The packet, or nullopt with the reason in `why`: wrong header, no or wrong checksum,
// an option running past the end, a demo option shorter than 148 bytes.
std::optional<Navdata> parse_navdata(std::span<const std::uint8_t> bytes, std::string* why = nullptr);

// header + [demo] + checksum: what the simulated drone sends (bootstrap: no demo).
std::vector<std::uint8_t> build_navdata(std::uint32_t state, std::uint32_t seq, const NavdataDemo* demo);

}  // namespace skygraph::ardrone

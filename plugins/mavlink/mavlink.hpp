// MAVLink v2 on the wire (../shared/mavlink/MAVLINK.md §1): the frame, its CRC, and the messages
// a follow-me link needs — our own encoder and parser, shared by mavlink.link and sim.mavlink.
//
//   auto bytes = mavlink::encode(mavlink::Heartbeat{.type = 2, .autopilot = 12}, seq, 1, 1);
//   mavlink::Parser p;  p.feed(datagram);
//   while (auto f = p.next()) if (auto hb = f->as<mavlink::Heartbeat>()) ...
//
// Sending strips the payload's trailing zeros (keeping one byte, as the C library does); reading
// zero-fills a short payload, accepts a longer one (newer extensions), skips v1 frames and unknown
// messages by their length, and counts and drops a frame whose CRC is wrong.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace skygraph::mavlink {

// CRC-16/MCRF4XX (X.25) as MAVLink accumulates it; crc16("123456789") == 0x6F91.
std::uint16_t crc16(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF);

// A message field as the XML declares it (base fields only, XML order), for CRC_EXTRA.
struct FieldDef {
  std::string_view type, name;
  int array_length = 0;
};
// The seed byte of a message's CRC, from its name and fields (pymavlink's message_checksum):
// what lets two sides with different definitions of one message reject each other's frames.
std::uint8_t crc_extra(std::string_view message_name, std::span<const FieldDef> xml_fields);

struct MessageInfo {
  std::uint32_t id;
  std::string_view name;
  std::uint8_t crc_extra;
  std::uint8_t length;  // payload with extensions
};
// The messages this project reads or writes; nullptr for any other id.
const MessageInfo* message_info(std::uint32_t id);

// Little-endian fields at wire offsets.
template <class T>
void put(std::uint8_t* p, int offset, T v) {
  std::memcpy(p + offset, &v, sizeof v);  // x86/ARM little-endian hosts: the wire's order
}
template <class T>
T get(const std::uint8_t* p, int offset) {
  T v;
  std::memcpy(&v, p + offset, sizeof v);
  return v;
}

// ---- messages (common.xml / minimal.xml; offsets in MAVLINK.md §1.4) ----------------------

namespace mode {  // HEARTBEAT.base_mode bits and custom modes (§1.5, §1.6)
constexpr std::uint8_t kCustomModeEnabled = 1, kGuidedEnabled = 8, kStabilizeEnabled = 16, kSafetyArmed = 128;
constexpr std::uint32_t kPx4Offboard = 6u << 16;     // main mode 6
constexpr std::uint32_t kPx4AutoLand = 0x06040000u;  // AUTO (4) sub-mode LAND (6)
constexpr std::uint32_t kPx4AutoTakeoff = 0x02040000u;
constexpr std::uint32_t kPx4AutoLoiter = 0x03040000u;
constexpr std::uint32_t kPx4Position = 3u << 16;
constexpr std::uint32_t kArduGuided = 4, kArduLand = 9, kArduLoiter = 5;
}  // namespace mode
namespace autopilot {
constexpr std::uint8_t kGeneric = 0, kArdupilot = 3, kInvalid = 8, kPx4 = 12;
}
namespace cmd {  // MAV_CMD
constexpr std::uint16_t kNavLand = 21, kNavTakeoff = 22, kDoSetMode = 176, kArmDisarm = 400, kSetMessageInterval = 511;
}
namespace result {  // MAV_RESULT
constexpr std::uint8_t kAccepted = 0, kTemporarilyRejected = 1, kDenied = 2, kUnsupported = 3, kFailed = 4, kInProgress = 5;
}
namespace landed {  // MAV_LANDED_STATE
constexpr std::uint8_t kUndefined = 0, kOnGround = 1, kInAir = 2, kTakeoff = 3, kLanding = 4;
}
namespace frame {  // MAV_FRAME
constexpr std::uint8_t kLocalNed = 1, kBodyNed = 8;
}
// POSITION_TARGET_TYPEMASK (a set bit = ignore): velocity + yaw rate.
constexpr std::uint16_t kVelocityYawRate = 0x05C7;

struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0, mavlink_version = 3;
  void pack(std::uint8_t* p) const;
  static Heartbeat unpack(const std::uint8_t* p);
  bool armed() const { return base_mode & mode::kSafetyArmed; }
};

struct SysStatus {
  static constexpr std::uint32_t kId = 1;
  std::uint32_t sensors_present = 0, sensors_enabled = 0, sensors_health = 0;
  std::uint16_t load = 0, voltage_battery = 0;
  std::int16_t current_battery = -1;
  std::uint16_t drop_rate_comm = 0, errors_comm = 0;
  std::int8_t battery_remaining = -1;  // %, -1 unknown
  void pack(std::uint8_t* p) const;
  static SysStatus unpack(const std::uint8_t* p);
};

struct Attitude {
  static constexpr std::uint32_t kId = 30;
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0;  // rad: right wing down, nose up, clockwise from north
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  void pack(std::uint8_t* p) const;
  static Attitude unpack(const std::uint8_t* p);
};

struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;  // m, m/s: north, east, down
  void pack(std::uint8_t* p) const;
  static LocalPositionNed unpack(const std::uint8_t* p);
};

struct GlobalPositionInt {
  static constexpr std::uint32_t kId = 33;
  std::uint32_t time_boot_ms = 0;
  std::int32_t lat = 0, lon = 0, alt = 0, relative_alt = 0;  // degE7, mm
  std::int16_t vx = 0, vy = 0, vz = 0;                       // cm/s
  std::uint16_t hdg = 65535;                                 // cdeg
  void pack(std::uint8_t* p) const;
  static GlobalPositionInt unpack(const std::uint8_t* p);
};

struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  std::array<float, 7> param{};
  std::uint16_t command = 0;
  std::uint8_t target_system = 0, target_component = 0, confirmation = 0;
  void pack(std::uint8_t* p) const;
  static CommandLong unpack(const std::uint8_t* p);
};

struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  std::uint16_t command = 0;
  std::uint8_t result = 0, progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0, target_component = 0;
  void pack(std::uint8_t* p) const;
  static CommandAck unpack(const std::uint8_t* p);
};

struct SetPositionTargetLocalNed {
  static constexpr std::uint32_t kId = 84;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0, yaw_rate = 0;
  std::uint16_t type_mask = kVelocityYawRate;
  std::uint8_t target_system = 0, target_component = 0, coordinate_frame = frame::kBodyNed;
  void pack(std::uint8_t* p) const;
  static SetPositionTargetLocalNed unpack(const std::uint8_t* p);
};

struct PositionTargetLocalNed {
  static constexpr std::uint32_t kId = 85;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0, yaw_rate = 0;
  std::uint16_t type_mask = 0;
  std::uint8_t coordinate_frame = 0;
  void pack(std::uint8_t* p) const;
  static PositionTargetLocalNed unpack(const std::uint8_t* p);
};

struct ExtendedSysState {
  static constexpr std::uint32_t kId = 245;
  std::uint8_t vtol_state = 0, landed_state = 0;
  void pack(std::uint8_t* p) const;
  static ExtendedSysState unpack(const std::uint8_t* p);
};

// One frame as read: header fields and the payload zero-filled to the message's full length.
struct Message {
  std::uint8_t seq = 0, sysid = 0, compid = 0;
  std::uint32_t msgid = 0;
  bool is_signed = false;
  std::vector<std::uint8_t> payload;
  template <class M>
  std::optional<M> as() const {
    if (msgid != M::kId) return std::nullopt;
    return M::unpack(payload.data());
  }
};

// The v2 frame of a payload (trailing zeros stripped, at least one byte kept).
std::vector<std::uint8_t> frame_bytes(std::uint32_t msgid, std::span<const std::uint8_t> payload, std::uint8_t seq,
                                      std::uint8_t sysid, std::uint8_t compid);
template <class M>
std::vector<std::uint8_t> encode(const M& m, std::uint8_t seq, std::uint8_t sysid, std::uint8_t compid) {
  std::array<std::uint8_t, 255> p{};
  m.pack(p.data());
  return frame_bytes(M::kId, std::span(p.data(), message_info(M::kId)->length), seq, sysid, compid);
}

// Bytes in (any chunking: a stream, or one datagram after another), whole checked frames out.
class Parser {
 public:
  struct Counts {
    std::uint64_t frames = 0;       // checked and handed out
    std::uint64_t bad_crc = 0;      // known message, wrong checksum: dropped
    std::uint64_t unknown = 0;      // v2 message we do not know: skipped by length
    std::uint64_t v1 = 0;           // MAVLink 1 frames: skipped by length
    std::uint64_t bad_flags = 0;    // unknown incompat_flags bits: dropped (the C parser does)
    std::uint64_t junk_bytes = 0;   // bytes before a magic byte
  };
  void feed(std::span<const std::uint8_t> bytes);
  // The next whole frame, or nullopt until more bytes come. `why`, when given, says what the
  // last bytes given up on were (a bad CRC, a v1 frame, ...), for logs and the fuzzer.
  std::optional<Message> next(std::string* why = nullptr);
  const Counts& counts() const { return counts_; }

 private:
  std::vector<std::uint8_t> buf_;
  std::size_t at_ = 0;
  Counts counts_;
};

}  // namespace skygraph::mavlink

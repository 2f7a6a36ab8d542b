#include "mavlink.hpp"

#include <algorithm>

namespace skygraph::mavlink {

namespace {
constexpr std::uint8_t kMagicV2 = 0xFD, kMagicV1 = 0xFE;
constexpr std::uint8_t kSigned = 0x01;  // the one incompat flag defined
constexpr std::size_t kHeaderV2 = 10, kHeaderV1 = 6, kSignature = 13;

std::uint16_t accumulate(std::uint8_t b, std::uint16_t crc) {
  std::uint8_t t = b ^ std::uint8_t(crc & 0xFF);
  t ^= std::uint8_t(t << 4);
  return std::uint16_t((crc >> 8) ^ (std::uint16_t(t) << 8) ^ (std::uint16_t(t) << 3) ^ (t >> 4));
}
std::uint16_t accumulate(std::string_view s, std::uint16_t crc) {
  for (char c : s) crc = accumulate(std::uint8_t(c), crc);
  return crc;
}
int type_size(std::string_view t) {
  if (t.starts_with("uint8_t") || t == "int8_t" || t == "char") return 1;  // uint8_t_mavlink_version too
  if (t == "uint16_t" || t == "int16_t") return 2;
  if (t == "uint64_t" || t == "int64_t" || t == "double") return 8;
  return 4;
}

// The messages we use (CRC_EXTRA as MAVLINK.md §1.4 lists them; the unit test recomputes them).
constexpr MessageInfo kMessages[] = {
    {0, "HEARTBEAT", 50, 9},
    {1, "SYS_STATUS", 124, 43},
    {30, "ATTITUDE", 39, 28},
    {32, "LOCAL_POSITION_NED", 185, 28},
    {33, "GLOBAL_POSITION_INT", 104, 28},
    {76, "COMMAND_LONG", 152, 33},
    {77, "COMMAND_ACK", 143, 10},
    {84, "SET_POSITION_TARGET_LOCAL_NED", 143, 53},
    {85, "POSITION_TARGET_LOCAL_NED", 140, 51},
    {245, "EXTENDED_SYS_STATE", 130, 2},
};
}  // namespace

std::uint16_t crc16(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (std::uint8_t b : bytes) crc = accumulate(b, crc);
  return crc;
}

std::uint8_t crc_extra(std::string_view message_name, std::span<const FieldDef> xml_fields) {
  std::vector<FieldDef> wire(xml_fields.begin(), xml_fields.end());
  std::stable_sort(wire.begin(), wire.end(), [](const FieldDef& a, const FieldDef& b) { return type_size(a.type) > type_size(b.type); });
  std::uint16_t crc = accumulate(std::string(message_name) + " ", 0xFFFF);
  for (const auto& f : wire) {
    const std::string_view type = f.type.starts_with("uint8_t") ? std::string_view("uint8_t") : f.type;
    crc = accumulate(std::string(type) + " ", crc);
    crc = accumulate(std::string(f.name) + " ", crc);
    if (f.array_length > 0) crc = accumulate(std::uint8_t(f.array_length), crc);
  }
  return std::uint8_t((crc & 0xFF) ^ (crc >> 8));
}

const MessageInfo* message_info(std::uint32_t id) {
  for (const auto& m : kMessages)
    if (m.id == id) return &m;
  return nullptr;
}

// ---- messages ----------------------------------------------------------------------------

void Heartbeat::pack(std::uint8_t* p) const {
  put(p, 0, custom_mode), put(p, 4, type), put(p, 5, autopilot), put(p, 6, base_mode), put(p, 7, system_status);
  put(p, 8, mavlink_version);
}
Heartbeat Heartbeat::unpack(const std::uint8_t* p) {
  return {get<std::uint32_t>(p, 0), p[4], p[5], p[6], p[7], p[8]};
}

void SysStatus::pack(std::uint8_t* p) const {
  put(p, 0, sensors_present), put(p, 4, sensors_enabled), put(p, 8, sensors_health), put(p, 12, load);
  put(p, 14, voltage_battery), put(p, 16, current_battery), put(p, 18, drop_rate_comm), put(p, 20, errors_comm);
  put(p, 30, battery_remaining);
}
SysStatus SysStatus::unpack(const std::uint8_t* p) {
  SysStatus s;
  s.sensors_present = get<std::uint32_t>(p, 0), s.sensors_enabled = get<std::uint32_t>(p, 4);
  s.sensors_health = get<std::uint32_t>(p, 8), s.load = get<std::uint16_t>(p, 12);
  s.voltage_battery = get<std::uint16_t>(p, 14), s.current_battery = get<std::int16_t>(p, 16);
  s.drop_rate_comm = get<std::uint16_t>(p, 18), s.errors_comm = get<std::uint16_t>(p, 20);
  s.battery_remaining = get<std::int8_t>(p, 30);
  return s;
}

void Attitude::pack(std::uint8_t* p) const {
  put(p, 0, time_boot_ms), put(p, 4, roll), put(p, 8, pitch), put(p, 12, yaw);
  put(p, 16, rollspeed), put(p, 20, pitchspeed), put(p, 24, yawspeed);
}
Attitude Attitude::unpack(const std::uint8_t* p) {
  return {get<std::uint32_t>(p, 0), get<float>(p, 4),  get<float>(p, 8), get<float>(p, 12),
          get<float>(p, 16),        get<float>(p, 20), get<float>(p, 24)};
}

void LocalPositionNed::pack(std::uint8_t* p) const {
  put(p, 0, time_boot_ms), put(p, 4, x), put(p, 8, y), put(p, 12, z), put(p, 16, vx), put(p, 20, vy), put(p, 24, vz);
}
LocalPositionNed LocalPositionNed::unpack(const std::uint8_t* p) {
  return {get<std::uint32_t>(p, 0), get<float>(p, 4),  get<float>(p, 8), get<float>(p, 12),
          get<float>(p, 16),        get<float>(p, 20), get<float>(p, 24)};
}

void GlobalPositionInt::pack(std::uint8_t* p) const {
  put(p, 0, time_boot_ms), put(p, 4, lat), put(p, 8, lon), put(p, 12, alt), put(p, 16, relative_alt);
  put(p, 20, vx), put(p, 22, vy), put(p, 24, vz), put(p, 26, hdg);
}
GlobalPositionInt GlobalPositionInt::unpack(const std::uint8_t* p) {
  return {get<std::uint32_t>(p, 0), get<std::int32_t>(p, 4),  get<std::int32_t>(p, 8),  get<std::int32_t>(p, 12),
          get<std::int32_t>(p, 16), get<std::int16_t>(p, 20), get<std::int16_t>(p, 22), get<std::int16_t>(p, 24),
          get<std::uint16_t>(p, 26)};
}

void CommandLong::pack(std::uint8_t* p) const {
  for (int i = 0; i < 7; ++i) put(p, 4 * i, param[size_t(i)]);
  put(p, 28, command), put(p, 30, target_system), put(p, 31, target_component), put(p, 32, confirmation);
}
CommandLong CommandLong::unpack(const std::uint8_t* p) {
  CommandLong c;
  for (int i = 0; i < 7; ++i) c.param[size_t(i)] = get<float>(p, 4 * i);
  c.command = get<std::uint16_t>(p, 28), c.target_system = p[30], c.target_component = p[31], c.confirmation = p[32];
  return c;
}

void CommandAck::pack(std::uint8_t* p) const {
  put(p, 0, command), put(p, 2, result), put(p, 3, progress), put(p, 4, result_param2);
  put(p, 8, target_system), put(p, 9, target_component);
}
CommandAck CommandAck::unpack(const std::uint8_t* p) {
  return {get<std::uint16_t>(p, 0), p[2], p[3], get<std::int32_t>(p, 4), p[8], p[9]};
}

namespace {
template <class T>
void pack_target(const T& s, std::uint8_t* p) {  // the fields 84 and 85 share
  put(p, 0, s.time_boot_ms);
  const float f[11] = {s.x, s.y, s.z, s.vx, s.vy, s.vz, s.afx, s.afy, s.afz, s.yaw, s.yaw_rate};
  for (int i = 0; i < 11; ++i) put(p, 4 + 4 * i, f[i]);
  put(p, 48, s.type_mask);
}
template <class T>
void unpack_target(T& s, const std::uint8_t* p) {
  s.time_boot_ms = get<std::uint32_t>(p, 0);
  float* f[11] = {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.afx, &s.afy, &s.afz, &s.yaw, &s.yaw_rate};
  for (int i = 0; i < 11; ++i) *f[i] = get<float>(p, 4 + 4 * i);
  s.type_mask = get<std::uint16_t>(p, 48);
}
}  // namespace

void SetPositionTargetLocalNed::pack(std::uint8_t* p) const {
  pack_target(*this, p);
  put(p, 50, target_system), put(p, 51, target_component), put(p, 52, coordinate_frame);
}
SetPositionTargetLocalNed SetPositionTargetLocalNed::unpack(const std::uint8_t* p) {
  SetPositionTargetLocalNed s;
  unpack_target(s, p);
  s.target_system = p[50], s.target_component = p[51], s.coordinate_frame = p[52];
  return s;
}

void PositionTargetLocalNed::pack(std::uint8_t* p) const {
  pack_target(*this, p);
  put(p, 50, coordinate_frame);
}
PositionTargetLocalNed PositionTargetLocalNed::unpack(const std::uint8_t* p) {
  PositionTargetLocalNed s;
  unpack_target(s, p);
  s.coordinate_frame = p[50];
  return s;
}

void ExtendedSysState::pack(std::uint8_t* p) const { put(p, 0, vtol_state), put(p, 1, landed_state); }
ExtendedSysState ExtendedSysState::unpack(const std::uint8_t* p) { return {p[0], p[1]}; }

// ---- frames ------------------------------------------------------------------------------

std::vector<std::uint8_t> frame_bytes(std::uint32_t msgid, std::span<const std::uint8_t> payload, std::uint8_t seq,
                                      std::uint8_t sysid, std::uint8_t compid) {
  std::size_t n = std::min<std::size_t>(payload.size(), 255);
  while (n > 1 && payload[n - 1] == 0) --n;  // the first byte is never truncated
  std::vector<std::uint8_t> f(kHeaderV2 + n + 2);
  f[0] = kMagicV2, f[1] = std::uint8_t(n), f[2] = 0, f[3] = 0, f[4] = seq, f[5] = sysid, f[6] = compid;
  f[7] = std::uint8_t(msgid), f[8] = std::uint8_t(msgid >> 8), f[9] = std::uint8_t(msgid >> 16);
  std::copy_n(payload.begin(), n, f.begin() + kHeaderV2);
  std::uint16_t crc = crc16(std::span(f.data() + 1, kHeaderV2 - 1 + n));
  const MessageInfo* info = message_info(msgid);
  crc = accumulate(info ? info->crc_extra : 0, crc);
  f[kHeaderV2 + n] = std::uint8_t(crc), f[kHeaderV2 + n + 1] = std::uint8_t(crc >> 8);
  return f;
}

void Parser::feed(std::span<const std::uint8_t> bytes) {
  if (at_ > 0 && at_ * 2 >= buf_.size()) {  // consumed bytes go before the buffer grows
    buf_.erase(buf_.begin(), buf_.begin() + std::ptrdiff_t(at_));
    at_ = 0;
  }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

std::optional<Message> Parser::next(std::string* why) {
  while (at_ < buf_.size()) {
    const std::uint8_t* b = buf_.data() + at_;
    const std::size_t have = buf_.size() - at_;
    if (b[0] != kMagicV2 && b[0] != kMagicV1) {
      ++at_, ++counts_.junk_bytes;
      continue;
    }
    if (b[0] == kMagicV1) {
      if (have < 2) return std::nullopt;
      const std::size_t total = kHeaderV1 + b[1] + 2;
      if (have < total) return std::nullopt;
      // A v1 frame of a message we know must check, else the 0xFE was a stray byte: resync.
      if (const MessageInfo* info = message_info(b[5])) {
        std::uint16_t crc = accumulate(info->crc_extra, crc16(std::span(b + 1, kHeaderV1 - 1 + b[1])));
        if (crc != (b[total - 2] | b[total - 1] << 8)) {
          ++at_, ++counts_.junk_bytes;
          continue;
        }
      }
      at_ += total, ++counts_.v1;
      if (why) *why = "MAVLink 1 frame (msgid " + std::to_string(b[5]) + "): skipped";
      continue;
    }
    if (have < kHeaderV2) return std::nullopt;
    const std::size_t len = b[1];
    const bool is_signed = b[2] & kSigned;
    const std::size_t total = kHeaderV2 + len + 2 + (is_signed ? kSignature : 0);
    if (have < total) return std::nullopt;
    const std::uint32_t msgid = b[7] | std::uint32_t(b[8]) << 8 | std::uint32_t(b[9]) << 16;
    if (b[2] & ~kSigned) {
      at_ += total, ++counts_.bad_flags;
      if (why) *why = "unknown incompat_flags 0x" + std::to_string(b[2]) + ": frame dropped";
      continue;
    }
    const MessageInfo* info = message_info(msgid);
    if (!info) {  // cannot be checked without its CRC_EXTRA: skipped by length, as a router forwards it
      at_ += total, ++counts_.unknown;
      if (why) *why = "unknown message " + std::to_string(msgid) + ": skipped";
      continue;
    }
    const std::uint16_t crc = accumulate(info->crc_extra, crc16(std::span(b + 1, kHeaderV2 - 1 + len)));
    if (crc != (b[kHeaderV2 + len] | b[kHeaderV2 + len + 1] << 8)) {
      at_ += total, ++counts_.bad_crc;
      if (why) *why = "bad CRC on " + std::string(info->name) + ": frame dropped";
      continue;
    }
    Message m;
    m.seq = b[4], m.sysid = b[5], m.compid = b[6], m.msgid = msgid, m.is_signed = is_signed;
    m.payload.assign(std::max<std::size_t>(info->length, 1), 0);  // zero-filled; a longer one is cut to what we know
    std::copy_n(b + kHeaderV2, std::min<std::size_t>(len, info->length), m.payload.begin());
    at_ += total, ++counts_.frames;
    return m;
  }
  buf_.clear(), at_ = 0;
  return std::nullopt;
}

}  // namespace skygraph::mavlink

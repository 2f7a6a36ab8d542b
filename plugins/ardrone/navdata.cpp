#include "navdata.hpp"

#include <cstring>

namespace skygraph::ardrone {

namespace {
template <class T>
T get(std::span<const std::uint8_t> b, size_t off) {
  T v;
  std::memcpy(&v, b.data() + off, sizeof v);  // the drone and x86 are both little-endian
  return v;
}
template <class T>
void put(std::vector<std::uint8_t>& b, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  b.insert(b.end(), p, p + sizeof v);
}
std::uint32_t checksum(std::span<const std::uint8_t> b) {
  std::uint32_t s = 0;
  for (auto c : b) s += c;
  return s;
}
std::optional<Navdata> fail(std::string* why, const std::string& w) {
  if (why) *why = w;
  return std::nullopt;
}
}  // namespace

std::optional<Navdata> parse_navdata(std::span<const std::uint8_t> b, std::string* why) {
  if (b.size() < 24) return fail(why, "navdata: " + std::to_string(b.size()) + " bytes, shorter than header + checksum");
  Navdata n;
  n.header = get<std::uint32_t>(b, 0);
  if (n.header != kNavdataHeader && n.header != kNavdataHeader + 1) return fail(why, "navdata: bad header");
  n.state = get<std::uint32_t>(b, 4);
  n.seq = get<std::uint32_t>(b, 8);
  n.vision = get<std::uint32_t>(b, 12);
  size_t off = 16;
  while (true) {
    if (off + 4 > b.size()) return fail(why, "navdata: no checksum option");
    const auto tag = get<std::uint16_t>(b, off), size = get<std::uint16_t>(b, off + 2);
    if (size < 4 || off + size > b.size()) return fail(why, "navdata: option " + std::to_string(tag) + " runs past the end");
    if (tag == 0xFFFF) {
      if (size != 8) return fail(why, "navdata: checksum option of size " + std::to_string(size));
      if (get<std::uint32_t>(b, off + 4) != checksum(b.first(off))) return fail(why, "navdata: wrong checksum");
      break;
    }
    if (tag == 0) {
      if (size < 148) return fail(why, "navdata: demo option of " + std::to_string(size) + " bytes, needs 148");
      NavdataDemo d;
      d.ctrl_minor = get<std::uint16_t>(b, off + 4);
      d.ctrl = CtrlState(get<std::uint16_t>(b, off + 6));
      d.battery_pct = get<std::uint32_t>(b, off + 8);
      d.theta_mdeg = get<float>(b, off + 12);
      d.phi_mdeg = get<float>(b, off + 16);
      d.psi_mdeg = get<float>(b, off + 20);
      d.altitude_mm = get<std::int32_t>(b, off + 24);
      d.vx_mmps = get<float>(b, off + 28);
      d.vy_mmps = get<float>(b, off + 32);
      d.vz_mmps = get<float>(b, off + 36);
      d.num_frames = get<std::uint32_t>(b, off + 40);
      n.demo = d;
    }
    n.tags.push_back(tag);
    off += size;
  }
  return n;
}

std::vector<std::uint8_t> build_navdata(std::uint32_t st, std::uint32_t seq, const NavdataDemo* d) {
  std::vector<std::uint8_t> b;
  b.reserve(172);
  put(b, kNavdataHeader);
  put(b, st);
  put(b, seq);
  put(b, std::uint32_t(0));
  if (d) {
    put(b, std::uint16_t(0));
    put(b, std::uint16_t(148));
    put(b, d->ctrl_minor);
    put(b, std::uint16_t(d->ctrl));
    put(b, d->battery_pct);
    for (float f : {d->theta_mdeg, d->phi_mdeg, d->psi_mdeg}) put(b, f);
    put(b, d->altitude_mm);
    for (float f : {d->vx_mmps, d->vy_mmps, d->vz_mmps}) put(b, f);
    put(b, d->num_frames);
    // Deprecated detection/camera matrices: identity rotations, as the real drone sends.
    const float eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (float f : eye) put(b, f);
    for (int i = 0; i < 3; ++i) put(b, 0.f);
    put(b, std::uint32_t(0));
    put(b, std::uint32_t(3));
    for (float f : eye) put(b, f);
    for (int i = 0; i < 3; ++i) put(b, 0.f);
  }
  const std::uint32_t cks = checksum(b);
  put(b, std::uint16_t(0xFFFF));
  put(b, std::uint16_t(8));
  put(b, cks);
  return b;
}

}  // namespace skygraph::ardrone

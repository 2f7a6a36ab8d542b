// AR.Drone AT commands (PROTOCOL.md §2): what a client sends on UDP 5556, and the
// parser the simulated drone reads them with.
//
//   AtEncoder at;                     // sequence numbers start at 1
//   std::string d = at.ref(kRefTakeoff) + at.pcmd(1, 0.f, -0.3f, 0.f, 0.f);   // one datagram
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace skygraph::ardrone {

constexpr std::uint32_t kRefBase = 0x11540000;  // bits 18, 20, 22, 24, 28 "set to 1" (guide >= 1.5)
constexpr std::uint32_t kRefTakeoff = 1u << 9, kRefEmergency = 1u << 8;

// Floats travel as the decimal int32 with the same bits (0.3 -> 1050253722, -0.0 -> -2147483648).
std::int32_t float_bits(float f);
float bits_float(std::int32_t i);

class AtEncoder {
 public:
  std::string ref(std::uint32_t bits);  // kRefBase is or-ed in
  std::string pcmd(int flag, float roll, float pitch, float gaz, float yaw);
  std::string hover() { return pcmd(0, 0, 0, 0, 0); }
  std::string ftrim();
  std::string config(std::string_view key, std::string_view value);
  std::string config_ids(std::string_view session, std::string_view profile, std::string_view application);
  std::string comwdg();
  std::string ctrl(int mode);
  std::uint32_t last_seq() const { return seq_; }
  void restart() { seq_ = 0; }  // the next command is seq 1, which resets the drone's counter
  void set_next(std::uint32_t seq) { seq_ = seq - 1; }

 private:
  std::string cmd(std::string_view name, const std::string& args);
  std::uint32_t seq_ = 0;
};

struct AtCommand {
  std::string name;  // REF, PCMD, CONFIG, ...
  std::int64_t seq = 0;
  std::vector<std::string> args;  // quotes removed from string arguments
  std::int64_t int_arg(size_t i, std::int64_t fallback = 0) const;
  float float_arg(size_t i) const { return bits_float(std::int32_t(int_arg(i))); }
};

// Every well-formed command in a datagram. Terminators \r, \n or \0; arguments split on
// commas outside quotes. Malformed pieces are skipped (a drone ignores them), never thrown.
std::vector<AtCommand> parse_at(std::string_view datagram);

}  // namespace skygraph::ardrone

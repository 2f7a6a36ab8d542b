#include "at.hpp"

#include <charconv>
#include <cstring>

namespace skygraph::ardrone {

std::int32_t float_bits(float f) {
  std::int32_t i;
  std::memcpy(&i, &f, sizeof i);
  return i;
}

float bits_float(std::int32_t i) {
  float f;
  std::memcpy(&f, &i, sizeof f);
  return f;
}

std::string AtEncoder::cmd(std::string_view name, const std::string& args) {
  std::string s = "AT*";
  s += name;
  s += "=" + std::to_string(++seq_);
  if (!args.empty()) s += "," + args;
  return s + "\r";
}

std::string AtEncoder::ref(std::uint32_t bits) { return cmd("REF", std::to_string(kRefBase | bits)); }

std::string AtEncoder::pcmd(int flag, float roll, float pitch, float gaz, float yaw) {
  return cmd("PCMD", std::to_string(flag) + "," + std::to_string(float_bits(roll)) + "," +
                         std::to_string(float_bits(pitch)) + "," + std::to_string(float_bits(gaz)) + "," +
                         std::to_string(float_bits(yaw)));
}

std::string AtEncoder::ftrim() { return cmd("FTRIM", ""); }

std::string AtEncoder::config(std::string_view key, std::string_view value) {
  return cmd("CONFIG", "\"" + std::string(key) + "\",\"" + std::string(value) + "\"");
}

std::string AtEncoder::config_ids(std::string_view s, std::string_view p, std::string_view a) {
  return cmd("CONFIG_IDS", "\"" + std::string(s) + "\",\"" + std::string(p) + "\",\"" + std::string(a) + "\"");
}

std::string AtEncoder::comwdg() { return cmd("COMWDG", ""); }
std::string AtEncoder::ctrl(int mode) { return cmd("CTRL", std::to_string(mode) + ",0"); }

std::int64_t AtCommand::int_arg(size_t i, std::int64_t fallback) const {
  if (i >= args.size()) return fallback;
  std::int64_t v = 0;
  const auto& a = args[i];
  const auto r = std::from_chars(a.data(), a.data() + a.size(), v);
  return (r.ec == std::errc() && r.ptr == a.data() + a.size()) ? v : fallback;
}

namespace {
bool parse_one(std::string_view s, AtCommand& out) {
  if (s.size() < 5 || s.substr(0, 3) != "AT*") return false;
  const size_t eq = s.find('=');
  if (eq == std::string_view::npos || eq == 3) return false;
  out.name = std::string(s.substr(3, eq - 3));
  for (char c : out.name)
    if (!((c >= 'A' && c <= 'Z') || c == '_' || (c >= '0' && c <= '9'))) return false;
  std::vector<std::string> fields;
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (char c : s.substr(eq + 1)) {
    if (c == '"') {
      quoted = !quoted, was_quoted = true;
    } else if (c == ',' && !quoted) {
      fields.push_back(cur), cur.clear(), was_quoted = false;
    } else {
      cur += c;
    }
  }
  if (quoted) return false;  // unterminated string
  fields.push_back(cur);
  (void)was_quoted;
  const auto& q = fields[0];
  std::int64_t seq = 0;
  const auto r = std::from_chars(q.data(), q.data() + q.size(), seq);
  if (r.ec != std::errc() || r.ptr != q.data() + q.size() || seq < 0) return false;
  out.seq = seq;
  out.args.assign(fields.begin() + 1, fields.end());
  return true;
}
}  // namespace

std::vector<AtCommand> parse_at(std::string_view d) {
  std::vector<AtCommand> out;
  size_t start = 0;
  for (size_t i = 0; i <= d.size(); ++i) {
    if (i == d.size() || d[i] == '\r' || d[i] == '\n' || d[i] == '\0') {
      if (i > start) {
        AtCommand c;
        if (parse_one(d.substr(start, i - start), c)) out.push_back(std::move(c));
      }
      start = i + 1;
    }
  }
  return out;
}

}  // namespace skygraph::ardrone

#include "cli/sweep.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <skygraph/node.hpp>

namespace skygraph::cli {

namespace {

bool number(const std::string& s, double& v) {
  if (s.empty()) return false;
  size_t used = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size() && std::isfinite(v);
}

// The shortest text that reads back as v: 0.1 + 0.2 is written "0.3", not "0.30000000000000004".
std::string shortest(double v) {
  char buf[32];
  if (v == std::floor(v) && std::abs(v) < 1e15) {  // an integer is written as one: 10, not 1e+01
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::abs(std::stod(buf) - v) <= 1e-9 * std::max(1.0, std::abs(v))) break;
  }
  return buf;
}

constexpr size_t kMaxValues = 10000;  // an axis longer than this is a typo in a range

}  // namespace

SweepAxis parse_sweep(const std::string& flag) {
  const auto bad = [&](const std::string& why) { return Error("--sweep " + flag + ": " + why); };
  const size_t eq = flag.find('=');
  if (eq == std::string::npos) throw bad("expected node.param=v1,v2,... or node.param=from:to:step");
  SweepAxis a{flag.substr(0, eq), {}};
  const std::string rest = flag.substr(eq + 1);
  const size_t dot = a.key.find('.');
  if (dot == 0 || dot == std::string::npos || dot + 1 == a.key.size()) throw bad("the key must be node.param");
  if (rest.find(':') != std::string::npos && rest.find(',') == std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(rest);
    for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
    double from = 0, to = 0, step = 0;
    if (parts.size() != 3 || !number(parts[0], from) || !number(parts[1], to) || !number(parts[2], step))
      throw bad("a range is from:to:step, three numbers");
    if (step <= 0) throw bad("a range's step must be > 0");
    if (to < from) throw bad("a range's end is below its start");
    const double n = std::floor((to - from) / step + 1e-9);
    if (n + 1 > double(kMaxValues)) throw bad("more than " + std::to_string(kMaxValues) + " values");
    for (int i = 0; i <= int(n); ++i) a.values.push_back(shortest(from + i * step));
  } else {
    std::stringstream ss(rest);
    for (std::string v; std::getline(ss, v, ',');) {
      if (v.empty()) throw bad("an empty value");
      a.values.push_back(v);
    }
    if (!rest.empty() && rest.back() == ',') throw bad("an empty value");
  }
  if (a.values.empty()) throw bad("no values");
  for (size_t i = 0; i < a.values.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (a.values[i] == a.values[j]) throw bad("the value " + a.values[i] + " twice");
  return a;
}

std::vector<Combination> sweep_grid(const std::vector<SweepAxis>& axes) {
  std::vector<Combination> grid{{}};
  for (size_t i = 0; i < axes.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (axes[i].key == axes[j].key) throw Error("--sweep " + axes[i].key + " given twice: put its values in one flag");
  for (const auto& a : axes) {
    std::vector<Combination> next;
    next.reserve(grid.size() * a.values.size());
    for (const auto& c : grid)
      for (const auto& v : a.values) {
        Combination n = c;
        n.emplace_back(a.key, v);
        next.push_back(std::move(n));
      }
    grid = std::move(next);
  }
  return grid;
}

std::vector<std::string> as_sets(const Combination& c) {
  std::vector<std::string> s;
  for (const auto& [k, v] : c) s.push_back(k + "=" + v);
  return s;
}

std::string label(const Combination& c) {
  std::string s;
  for (const auto& [k, v] : c) s += (s.empty() ? "" : ",") + k + "=" + v;
  return s;
}

std::string identity(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace skygraph::cli

#include "skygraph/detail/yaml_params.hpp"

#include <algorithm>
#include <cmath>

namespace skygraph::detail {

std::optional<std::string> parse_param(const ParamSpec& spec, const YAML::Node& node, Value& out) {
  if (!node.IsScalar())
    return "expects a " + std::string(to_string(spec.type)) + " scalar, got a " +
           (node.IsSequence() ? "list" : node.IsMap() ? "map" : "null");
  const std::string text = node.Scalar();
  try {
    switch (spec.type) {
      case ParamType::boolean: out = node.as<bool>(); break;
      case ParamType::integer: {
        // yaml-cpp's as<int64_t> accepts "12.5" as 12 on some inputs; be strict.
        size_t used = 0;
        long long v = std::stoll(text, &used, 0);
        if (used != text.size()) throw YAML::BadConversion(node.Mark());
        out = std::int64_t(v);
        break;
      }
      case ParamType::real: {
        size_t used = 0;
        double v = std::stod(text, &used);
        if (used != text.size()) throw YAML::BadConversion(node.Mark());
        out = v;
        break;
      }
      case ParamType::string: out = text; break;
    }
  } catch (const std::exception&) {
    const char* what = spec.type == ParamType::boolean   ? "a bool (true/false)"
                       : spec.type == ParamType::integer ? "an integer"
                                                         : "a number";
    return "expects " + std::string(what) + ", got '" + text + "'";
  }
  if (auto bad = spec.check(out)) return bad;
  return std::nullopt;
}

Params parse_params(const NodeSpec& spec, const YAML::Node& map, std::string_view where) {
  Params params(spec);
  if (!map || map.IsNull()) return params;
  if (!map.IsMap()) throw Error(std::string(where) + ": params must be a map of name: value");
  std::vector<std::string> names;
  for (const auto& p : spec.params) names.push_back(p.name);
  std::string errors;
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    const ParamSpec* ps = spec.param(key);
    const auto m = kv.first.Mark();
    const std::string loc = std::string(where) + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
    if (!ps) {
      errors += loc + ": unknown parameter '" + key + "' of " + spec.type + did_you_mean(key, names) + "\n";
      continue;
    }
    Value v;
    if (auto bad = parse_param(*ps, kv.second, v)) {
      errors += loc + ": parameter '" + key + "' of " + spec.type + " " + *bad + "\n";
      continue;
    }
    params.set(key, std::move(v));
  }
  if (!errors.empty()) {
    errors.pop_back();
    throw Error(errors);
  }
  return params;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, name.size() / 3) + 1;
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(name, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates) {
  std::string n = nearest(name, candidates);
  return n.empty() ? "" : "; did you mean '" + n + "'?";
}

}  // namespace skygraph::detail

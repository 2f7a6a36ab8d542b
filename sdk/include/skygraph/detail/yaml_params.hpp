// Shared by the graph loader and the harness: one way to read a parameter value
// from YAML and to suggest the nearest valid name.
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "skygraph/node.hpp"

namespace skygraph::detail {

// Converts and range-checks; on failure returns the reason ("expects an integer, got 'abc'").
std::optional<std::string> parse_param(const ParamSpec& spec, const YAML::Node& node, Value& out);

// Builds Params from a YAML map of name: value; throws Error listing every problem.
Params parse_params(const NodeSpec& spec, const YAML::Node& map, std::string_view where);

std::size_t edit_distance(std::string_view a, std::string_view b);
// "" when nothing is close enough to be a likely typo.
std::string nearest(std::string_view name, const std::vector<std::string>& candidates);
// "; did you mean 'x'?" or "".
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace skygraph::detail

// Parameter grids for `skygraph compare --sweep`: each flag is one axis, several multiply.
//
//   auto a = parse_sweep("heads.votes=20,30,40");     // {"heads.votes", {"20", "30", "40"}}
//   auto b = parse_sweep("body.learn_size=0:0.2:0.1"); // a range, both ends in: 0, 0.1, 0.2
//   for (const Combination& c : sweep_grid({a, b})) ...  // 3 x 3 = 9, the first axis slowest
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace skygraph::cli {

struct SweepAxis {
  std::string key;  // node.param, as for --set
  std::vector<std::string> values;
};

// One point of the grid: (key, value) per axis, in the flags' order.
using Combination = std::vector<std::pair<std::string, std::string>>;

// "node.param=v1,v2,..." or "node.param=a:b:step"; throws skygraph::Error naming the flag.
SweepAxis parse_sweep(const std::string& flag);
// Every combination of the axes (one empty combination when there are none).
std::vector<Combination> sweep_grid(const std::vector<SweepAxis>& axes);
// The combination as --set overrides ("node.param=value").
std::vector<std::string> as_sets(const Combination& c);
// "heads.votes=30,body.learn_size=0.1": a table's label and a run folder's name.
std::string label(const Combination& c);

// FNV-1a, 64 bit: a cell's identity (its graph's resolved text and its sequence), in hex.
std::string identity(const std::string& text);

}  // namespace skygraph::cli

// Graph files as written: YAML → GraphDoc, with `extends:` merged and `--set` applied.
// Every item keeps where it came from, so validation can point at file:line:column.
//
//   GraphDoc doc = load_graph_file("graphs/demo.yaml");
//   apply_set(doc, "tracker.type=trackers.kcf");
//   apply_set(doc, "head.min_radius=12");
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "loader/diagnostics.hpp"

namespace skygraph::engine {

namespace fs = std::filesystem;

struct ParamEntry {
  std::string name;
  YAML::Node value;  // a scalar
  Loc loc;
  bool carried_over = false;  // inherited across a type change: dropped if the new type lacks it
};

struct InputEntry {
  std::string port;
  std::string src_node, src_port;
  int delay = 0;       // 1 for "node.port@-1"
  std::string policy;  // "", "fifo" or "latest" (cross-thread edges)
  int capacity = 0;    // 0: the executor's default
  Loc loc;             // of the port key
  Loc src_loc;         // of the "node.port" text
};

struct NodeEntry {
  std::string name;
  std::string type;
  Loc loc, type_loc;
  std::vector<ParamEntry> params;
  std::vector<InputEntry> inputs;
  std::string thread;
  Loc thread_loc;
};

struct ThreadEntry {
  std::string name;
  double rate_hz = 0;  // 0: run when inputs arrive
  Loc loc;
};

struct GraphDoc {
  fs::path file;
  std::vector<fs::path> files;  // this file, then the files it extends (nearest first)
  std::string name;
  std::string executor = "sync";
  Loc executor_loc;
  std::vector<fs::path> plugin_dirs;
  std::vector<ThreadEntry> threads;
  std::vector<NodeEntry> nodes;

  NodeEntry* node(std::string_view n);
  const NodeEntry* node(std::string_view n) const;
};

GraphDoc load_graph_file(const fs::path& file);
// Parses a graph from text (tests, fuzzing); `name` is used in locations and
// relative paths resolve against `base_dir`.
GraphDoc load_graph_text(const std::string& text, const std::string& name, const fs::path& base_dir = ".");
void apply_set(GraphDoc& doc, const std::string& assignment);
// The resolved graph (after extends and --set) as YAML, loadable again.
std::string to_yaml(const GraphDoc& doc);

}  // namespace skygraph::engine

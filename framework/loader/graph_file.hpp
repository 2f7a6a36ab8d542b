// Graph files as written: YAML → GraphDoc, with `extends:` merged, subgraphs expanded and
// `--set` applied. Every item keeps where it came from, so validation can point at file:line:column.
//
//   GraphDoc doc = load_graph_file("graphs/demo.yaml", {"tracker.type=trackers.kcf", "head.min_radius=12"});
//
// A subgraph is a file with inputs: and outputs: used as a node (`type: chains/study.yaml`):
//
//   inputs:  { frame: { doc: camera picture }, state: { optional: true } }
//   outputs: { target: kalman.target }
//   nodes:   { heads: { type: vision.hough_head, inputs: { frame: in.frame, state: in.state } }, ... }
//
// It is expanded where it is used: its nodes join the graph under their own names (so `--set
// person.merge=1.5`, a variant's `head: { type: trackers.kcf }` and other nodes' inputs reach them
// as if written out), `in.X` becomes what the user connected to X (an optional X left unconnected
// drops the inputs fed by it), `chain.target` names the output, and the use's `thread:` applies
// to every node that does not name its own.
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
  std::string group;  // the subgraph use it came from ("chain"; nested "outer/inner"), "" if written here
};

// A subgraph's declared input or output port.
struct SubgraphPort {
  std::string name, doc;
  bool optional = false;
  std::string node, port;  // outputs: the inner node.port it names
  Loc loc;
};

// A subgraph used as a node: what its name stands for in other nodes' inputs.
struct SubgraphUse {
  std::string name;
  fs::path file;
  Loc loc;
  std::vector<SubgraphPort> outputs;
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
  std::vector<SubgraphUse> subgraphs;
  std::vector<SubgraphPort> sub_inputs, sub_outputs;  // declared by a subgraph file (empty in a graph)

  NodeEntry* node(std::string_view n);
  const NodeEntry* node(std::string_view n) const;
  const SubgraphUse* subgraph(std::string_view use) const;  // by the use's name ("chain"), or nullptr
};

GraphDoc load_graph_file(const fs::path& file, const std::vector<std::string>& sets = {});
// Parses a graph from text (tests, fuzzing); `name` is used in locations and
// relative paths resolve against `base_dir`.
GraphDoc load_graph_text(const std::string& text, const std::string& name, const fs::path& base_dir = ".");
void apply_set(GraphDoc& doc, const std::string& assignment);
// The resolved graph (after extends and --set) as YAML, loadable again.
std::string to_yaml(const GraphDoc& doc);

}  // namespace skygraph::engine

// A validated, instantiated graph: what the executors run.
#pragma once

#include <string>
#include <vector>

#include "registry/registry.hpp"

namespace skygraph::engine {

enum class Policy { fifo, latest };

struct Binding {
  int node = -1;  // upstream node index, -1 when unconnected
  int port = -1;  // upstream output index
  int delay = 0;  // 1: previous tick's packet (@-1)
  Policy policy = Policy::fifo;
  std::size_t capacity = 8;  // cross-thread queue bound
  bool connected() const { return node >= 0; }
};

struct GraphNode {
  std::string name;
  NodeSpec spec;
  std::string library;
  NodeHandle node;
  std::vector<Binding> inputs;  // one per spec input
  std::string thread;           // realtime thread group
  RunInfo run;
};

struct ThreadGroup {
  std::string name;
  double rate_hz = 0;
};

// A pairing by name outside the ports (a node's `link:` or `world:`): provider -> user.
struct LinkEdge {
  std::size_t provider, user;
  std::string kind, name;
};

struct Graph {
  std::string name;
  std::string executor = "sync";
  std::vector<ThreadGroup> threads;  // declared groups (realtime)
  std::vector<GraphNode> nodes;
  std::vector<int> order;  // topological over same-tick edges; sources first
  std::vector<LinkEdge> links;
};

}  // namespace skygraph::engine

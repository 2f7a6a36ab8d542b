// Validation + instantiation: GraphDoc (as written) → Graph (ready to run).
// Every problem is reported with its file:line:column before anything runs.
#pragma once

#include "executor/graph.hpp"
#include "loader/graph_file.hpp"
#include "registry/registry.hpp"

namespace skygraph::engine {

struct BuildOptions {
  bool instantiate = true;  // false: validate only (no node objects are made)
  fs::path out_dir;
  std::uint64_t seed = 0;
};

// Scans the graph's plugins: folders into `registry`, then checks and builds.
// Throws GraphError listing every problem found.
Graph build_graph(const GraphDoc& doc, Registry& registry, const BuildOptions& opt = {});

// Convenience: file (+ --set overrides) → validated graph.
Graph load_graph(const fs::path& file, const std::vector<std::string>& sets, Registry& registry,
                 const BuildOptions& opt = {});

}  // namespace skygraph::engine

#include "loader/build.hpp"

#include <algorithm>
#include <set>
#include <functional>
#include <map>
#include <optional>

#include <skygraph/detail/yaml_params.hpp>

namespace skygraph::engine {

namespace {

using detail::did_you_mean;

std::vector<std::string> port_names(const std::vector<PortSpec>& ports) {
  std::vector<std::string> r;
  for (const auto& p : ports) r.push_back(p.name);
  return r;
}

std::string describe(const NodeEntry& n) { return n.name + " (" + n.type + ")"; }

std::uint64_t node_seed(std::uint64_t seed, const std::string& name) { return seed ^ fnv1a(name); }

// Orders same-tick edges topologically, sources (no same-tick inputs) first, in
// declaration order. On a cycle returns the nodes on one cycle.
bool topo_order(const std::vector<std::vector<int>>& deps, std::vector<int>& order, std::vector<int>& cycle) {
  const int n = int(deps.size());
  std::vector<int> indeg(n, 0);
  std::vector<std::vector<int>> users(n);
  for (int i = 0; i < n; ++i)
    for (int d : deps[i]) {
      ++indeg[i];
      users[d].push_back(i);
    }
  // Of the nodes whose inputs are ready, the one declared first runs first: the graph's author
  // decides, e.g. the controller right after Kalman, before the overlay is drawn.
  std::set<int> ready;
  for (int i = 0; i < n; ++i)
    if (indeg[i] == 0) ready.insert(i);
  while (!ready.empty()) {
    const int i = *ready.begin();
    ready.erase(ready.begin());
    order.push_back(i);
    for (int u : users[i])
      if (--indeg[u] == 0) ready.insert(u);
  }
  if (int(order.size()) == n) return true;
  // Walk dependencies among the leftovers until a node repeats.
  int start = 0;
  while (indeg[start] == 0) ++start;
  std::vector<int> path;
  std::vector<int> pos(n, -1);
  int cur = start;
  while (pos[cur] < 0) {
    pos[cur] = int(path.size());
    path.push_back(cur);
    for (int d : deps[cur])
      if (indeg[d] > 0) {
        cur = d;
        break;
      }
  }
  cycle.assign(path.begin() + pos[cur], path.end());
  std::reverse(cycle.begin(), cycle.end());  // upstream → downstream
  return false;
}

// A file parameter that names nothing: bad input, found before anything runs.
std::optional<std::string> missing_path(const ParamSpec& ps, const Value& v, const GraphDoc& doc) {
  if (ps.path == PathCheck::none) return std::nullopt;
  const auto& s = std::get<std::string>(v);
  if (s.empty()) return std::nullopt;
  if (ps.path == PathCheck::existing_or_camera && std::all_of(s.begin(), s.end(), ::isdigit)) return std::nullopt;
  const fs::path p(s);
  // A name the filesystem refuses (too long, bad bytes) names nothing: never an exception here.
  auto exists = [](const fs::path& q) {
    std::error_code ec;
    return fs::exists(q, ec);
  };
  if (p.is_absolute() ? exists(p) : exists(p) || std::any_of(doc.files.begin(), doc.files.end(), [&](const fs::path& f) {
        return exists((f.has_parent_path() ? f.parent_path() : fs::path(".")) / p);
      }))
    return std::nullopt;
  return "'" + s + "' does not exist (relative paths: from the current folder or the graph's)";
}

// Pairings by name outside the ports (LinkRole): each user needs exactly one provider in the graph.
template <class Err>
void check_links(const GraphDoc& doc, const std::vector<const NodeType*>& types, const std::vector<Params>& params, Graph& g,
                 Err& err) {
  auto where = [&](size_t i, const std::string& param) {
    for (const auto& p : doc.nodes[i].params)
      if (p.name == param) return p.loc;
    return doc.nodes[i].loc;  // the default value: the node itself
  };
  std::map<std::pair<std::string, std::string>, size_t> providers;  // (kind, name) -> node
  for (int role : {0, 1})
    for (size_t i = 0; i < doc.nodes.size(); ++i) {
      if (!types[i]) continue;
      for (const auto& ps : types[i]->spec.params) {
        if (ps.link == LinkRole::none || (ps.link == LinkRole::provides) != (role == 0)) continue;
        const std::string name = std::get<std::string>(params[i].find(ps.name));
        const auto key = std::make_pair(ps.link_kind, name);
        if (role == 0) {
          auto [it, fresh] = providers.emplace(key, i);
          if (!fresh)
            err(where(i, ps.name), describe(doc.nodes[i]) + " provides " + ps.link_kind + " '" + name + "', as " +
                                       describe(doc.nodes[it->second]) + " (" + doc.nodes[it->second].loc.str() +
                                       ") already does: give one another " + ps.name + ":");
          continue;
        }
        auto it = providers.find(key);
        if (it != providers.end()) {
          g.links.push_back({it->second, i, ps.link_kind, name});
          continue;
        }
        std::vector<std::string> offered;
        for (const auto& [k, n] : providers)
          if (k.first == ps.link_kind) offered.push_back(k.second);
        err(where(i, ps.name), describe(doc.nodes[i]) + " uses " + ps.link_kind + " '" + name + "' (" + ps.name +
                                   ":), which no node in the graph provides: everything it gets would be lost" +
                                   (offered.empty() ? std::string(" (no node provides a ") + ps.link_kind + ")"
                                                    : did_you_mean(name, offered)));
      }
    }
}

}  // namespace

Graph build_graph(const GraphDoc& doc, Registry& registry, const BuildOptions& opt) {
  registry.scan(doc.plugin_dirs);
  std::vector<Diagnostic> errors;
  auto err = [&](const Loc& l, std::string m) { errors.push_back({l, std::move(m)}); };

  Graph g;
  g.name = doc.name.empty() ? doc.file.stem().string() : doc.name;
  g.executor = doc.executor;
  for (const auto& t : doc.threads) g.threads.push_back({t.name, t.rate_hz});

  std::vector<std::string> node_names, thread_names;
  for (const auto& n : doc.nodes) node_names.push_back(n.name);
  for (const auto& t : doc.threads) thread_names.push_back(t.name);

  // Types and params first: ports need the specs of both ends.
  std::vector<const NodeType*> types(doc.nodes.size(), nullptr);
  std::vector<Params> params(doc.nodes.size());
  for (size_t i = 0; i < doc.nodes.size(); ++i) {
    const NodeEntry& n = doc.nodes[i];
    const NodeType* t = registry.find(n.type);
    if (!t) {
      std::string msg = "unknown node type '" + n.type + "' for node '" + n.name + "'" + did_you_mean(n.type, registry.type_names());
      for (const auto& s : registry.skipped()) msg += "\n  note: skipped plugin " + s.path.string() + ": " + s.reason;
      err(n.type_loc.file.empty() ? n.loc : n.type_loc, msg);
      continue;
    }
    types[i] = t;
    params[i] = Params(t->spec);
    std::vector<std::string> pnames;
    for (const auto& p : t->spec.params) pnames.push_back(p.name);
    for (const auto& p : n.params) {
      const ParamSpec* ps = t->spec.param(p.name);
      if (!ps) {
        if (!p.carried_over)
          err(p.loc, "unknown parameter '" + p.name + "' of " + describe(n) + did_you_mean(p.name, pnames));
        continue;  // carried over from the replaced type: not this type's business
      }
      Value v;
      if (auto bad = detail::parse_param(*ps, p.value, v)) {
        if (p.carried_over) continue;
        err(p.loc, "parameter '" + p.name + "' of " + describe(n) + " " + *bad);
        continue;
      }
      if (auto bad = missing_path(*ps, v, doc)) {
        err(p.loc, "parameter '" + p.name + "' of " + describe(n) + ": " + *bad);
        continue;
      }
      params[i].set(p.name, std::move(v));
    }
    if (!n.thread.empty() && !doc.threads.empty() &&
        std::find(thread_names.begin(), thread_names.end(), n.thread) == thread_names.end())
      err(n.thread_loc, "node '" + n.name + "' names thread '" + n.thread + "', which threads: does not declare" +
                            did_you_mean(n.thread, thread_names));
  }

  check_links(doc, types, params, g, err);

  // Edges.
  std::vector<std::vector<Binding>> bindings(doc.nodes.size());
  std::vector<std::vector<int>> deps(doc.nodes.size());
  for (size_t i = 0; i < doc.nodes.size(); ++i) {
    const NodeEntry& n = doc.nodes[i];
    if (!types[i]) continue;
    const NodeSpec& spec = types[i]->spec;
    bindings[i].resize(spec.inputs.size());
    for (const auto& in : n.inputs) {
      int k = spec.input_index(in.port);
      if (k < 0) {
        err(in.loc, "no input port '" + in.port + "' on " + describe(n) + did_you_mean(in.port, port_names(spec.inputs)));
        continue;
      }
      auto it = std::find(node_names.begin(), node_names.end(), in.src_node);
      if (it == node_names.end()) {
        err(in.src_loc, "input '" + in.port + "' of " + n.name + " names node '" + in.src_node + "', which is not in the graph" +
                            did_you_mean(in.src_node, node_names));
        continue;
      }
      const int src = int(it - node_names.begin());
      if (!types[src]) continue;  // already reported
      const NodeSpec& sspec = types[src]->spec;
      int sp = sspec.output_index(in.src_port);
      if (sp < 0) {
        err(in.src_loc, "no output port '" + in.src_port + "' on " + describe(doc.nodes[src]) +
                            did_you_mean(in.src_port, port_names(sspec.outputs)));
        continue;
      }
      if (!(sspec.outputs[sp].type == spec.inputs[k].type)) {
        err(in.src_loc, "type mismatch: " + in.src_node + "." + in.src_port + " is " + sspec.outputs[sp].type_name + " but input '" +
                            in.port + "' of " + describe(n) + " takes " + spec.inputs[k].type_name);
        continue;
      }
      Binding b;
      b.node = src;
      b.port = sp;
      b.delay = in.delay;
      b.policy = in.policy == "latest" ? Policy::latest : Policy::fifo;
      b.capacity = in.capacity > 0 ? std::size_t(in.capacity) : (b.policy == Policy::latest ? 1 : 8);
      bindings[i][k] = b;
      if (!in.delay) deps[i].push_back(src);
    }
    for (size_t k = 0; k < spec.inputs.size(); ++k)
      if (!spec.inputs[k].optional && !bindings[i][k].connected() &&
          std::none_of(n.inputs.begin(), n.inputs.end(), [&](auto& e) { return e.port == spec.inputs[k].name; }))
        err(n.loc, "required input '" + spec.inputs[k].name + "' (" + spec.inputs[k].type_name + ") of " + describe(n) +
                       " is not connected");
  }

  if (errors.empty()) {
    std::vector<int> cycle;
    if (!topo_order(deps, g.order, cycle)) {
      std::string path;
      for (int c : cycle) path += doc.nodes[c].name + " -> ";
      path += doc.nodes[cycle.front()].name;
      err(doc.nodes[cycle.front()].loc, "cycle without a back edge: " + path + "; mark one input with @-1 to take the previous tick's packet");
    }
  }
  if (!errors.empty()) throw GraphError(errors);

  g.nodes.resize(doc.nodes.size());
  for (size_t i = 0; i < doc.nodes.size(); ++i) {
    GraphNode& gn = g.nodes[i];
    gn.name = doc.nodes[i].name;
    gn.spec = types[i]->spec;
    gn.library = types[i]->library.string();
    gn.inputs = bindings[i];
    gn.thread = doc.nodes[i].thread.empty() ? (doc.threads.empty() ? "main" : doc.threads.front().name) : doc.nodes[i].thread;
    std::vector<fs::path> dirs;
    for (const auto& f : doc.files) dirs.push_back(f.has_parent_path() ? f.parent_path() : fs::path("."));
    gn.run = RunInfo{gn.name, opt.out_dir, dirs, node_seed(opt.seed, gn.name)};
    if (opt.instantiate) {
      gn.node = registry.create(*types[i]);
      NodeAccess::set_params(*gn.node, std::move(params[i]));
    }
  }
  return g;
}

Graph load_graph(const fs::path& file, const std::vector<std::string>& sets, Registry& registry, const BuildOptions& opt) {
  return build_graph(load_graph_file(file, sets), registry, opt);
}

}  // namespace skygraph::engine

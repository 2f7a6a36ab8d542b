#include "loader/graph_file.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <skygraph/detail/yaml_params.hpp>

namespace skygraph::engine {

namespace {

using detail::did_you_mean;

const std::vector<std::string> kTopKeys = {"graph", "description", "extends", "plugins", "executor", "threads", "nodes"};
const std::vector<std::string> kSubgraphKeys = {"graph", "description", "plugins", "inputs", "outputs", "nodes"};
const std::vector<std::string> kPortKeys = {"doc", "optional", "from"};
// Inside a subgraph, `in.frame` is the subgraph's own input `frame`.
constexpr const char* kIn = "in";
const std::vector<std::string> kNodeKeys = {"type", "params", "inputs", "thread", "replace", "doc"};
const std::vector<std::string> kInputKeys = {"from", "policy", "capacity"};
const std::vector<std::string> kThreadKeys = {"rate_hz"};

struct Reader {
  std::string file;
  fs::path dir;
  std::vector<Diagnostic> errors;
  bool subgraph = false;  // a file with inputs:/outputs:, read to be used as a node

  Loc at(const YAML::Node& n) const {
    auto m = n.Mark();
    if (m.line < 0) return {file, 1, 1};
    return {file, m.line + 1, m.column + 1};
  }
  void error(const YAML::Node& n, std::string msg) { errors.push_back({at(n), std::move(msg)}); }

  // Iterates a map, reporting duplicate and unknown keys; calls f(key, keynode, value).
  template <class F>
  void each(const YAML::Node& map, const std::vector<std::string>& allowed, const std::string& what, F f) {
    std::map<std::string, int> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) {
        error(kv.first, what + ": keys must be plain names");
        continue;
      }
      const std::string key = kv.first.Scalar();
      auto [it, fresh] = seen.emplace(key, at(kv.first).line);
      if (!fresh) {
        error(kv.first, (what == "nodes" ? "duplicate node name '" + key + "'" : "duplicate key '" + key + "' in " + what) +
                           " (first at line " + std::to_string(it->second) + ")");
        continue;
      }
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        error(kv.first, "unknown key '" + key + "' in " + what + did_you_mean(key, allowed));
        continue;
      }
      f(key, kv.first, kv.second);
    }
  }

  bool scalar(const YAML::Node& n, const std::string& what, std::string& out) {
    if (!n.IsScalar()) {
      error(n, what + " must be a single value");
      return false;
    }
    out = n.Scalar();
    return true;
  }
};

bool valid_name(const std::string& s) {
  static const std::regex re("[A-Za-z_][A-Za-z0-9_-]*");
  return std::regex_match(s, re);
}

// "node.port" or "node.port@-1"
bool parse_source(const std::string& text, InputEntry& in) {
  static const std::regex re(R"(\s*([A-Za-z_][A-Za-z0-9_-]*)\.([A-Za-z_][A-Za-z0-9_]*)\s*(@\s*-1)?\s*)");
  std::smatch m;
  if (!std::regex_match(text, m, re)) return false;
  in.src_node = m[1];
  in.src_port = m[2];
  in.delay = m[3].matched ? 1 : 0;
  return true;
}

void read_input(Reader& r, const std::string& port, const YAML::Node& key, const YAML::Node& v, InputEntry& in) {
  in.port = port;
  in.loc = r.at(key);
  // yaml-cpp nodes are references: rebind with reset(), never assign.
  YAML::Node from;
  if (!v.IsMap()) from.reset(v);
  if (v.IsMap()) {
    r.each(v, kInputKeys, "input '" + port + "'", [&](const std::string& k, const YAML::Node&, const YAML::Node& val) {
      std::string s;
      if (!r.scalar(val, "input '" + port + "' " + k, s)) return;
      if (k == "from") from.reset(val);
      else if (k == "policy") {
        if (s != "fifo" && s != "latest") r.error(val, "policy of input '" + port + "' must be fifo or latest, got '" + s + "'");
        in.policy = s;
      } else if (k == "capacity") {
        try {
          in.capacity = std::stoi(s);
        } catch (...) {
          in.capacity = -1;
        }
        if (in.capacity < 1) r.error(val, "capacity of input '" + port + "' must be an integer >= 1, got '" + s + "'");
      }
    });
    if (!from) {
      r.error(key, "input '" + port + "' needs from: node.port");
      return;
    }
  }
  std::string text;
  if (!r.scalar(from, "input '" + port + "'", text)) return;
  in.src_loc = r.at(from);
  if (!parse_source(text, in))
    r.error(from, "input '" + port + "': expected node.port or node.port@-1, got '" + text + "'");
}

void read_node(Reader& r, const std::string& name, const YAML::Node& key, const YAML::Node& v, NodeEntry& n,
               bool& replace) {
  n.name = name;
  n.loc = r.at(key);
  if (!valid_name(name)) r.error(key, "node name '" + name + "' must be letters, digits, _ or - (no dots)");
  if (!v.IsMap()) {
    r.error(v, "node '" + name + "' must be a map with type:, params:, inputs:");
    return;
  }
  r.each(v, kNodeKeys, "node '" + name + "'", [&](const std::string& k, const YAML::Node& kn, const YAML::Node& val) {
    if (k == "type") {
      if (r.scalar(val, "type of node '" + name + "'", n.type)) n.type_loc = r.at(val);
    } else if (k == "thread") {
      if (r.scalar(val, "thread of node '" + name + "'", n.thread)) n.thread_loc = r.at(val);
    } else if (k == "replace") {
      replace = val.IsScalar() && val.as<std::string>() == "true";
    } else if (k == "doc") {
    } else if (k == "params") {
      if (val.IsNull()) return;
      if (!val.IsMap()) return r.error(val, "params of node '" + name + "' must be a map of name: value");
      r.each(val, {}, "params of node '" + name + "'", [&](const std::string& pk, const YAML::Node& pkn, const YAML::Node& pv) {
        n.params.push_back({pk, pv, r.at(pkn), false});
      });
    } else if (k == "inputs") {
      if (val.IsNull()) return;
      if (!val.IsMap()) return r.error(val, "inputs of node '" + name + "' must be a map of port: node.port");
      r.each(val, {}, "inputs of node '" + name + "'", [&](const std::string& ik, const YAML::Node& ikn, const YAML::Node& iv) {
        InputEntry in;
        read_input(r, ik, ikn, iv, in);
        n.inputs.push_back(std::move(in));
      });
    }
    (void)kn;
  });
}

// Overlays `child` onto `base` (same node name): a variant is a small diff.
void merge_node(NodeEntry& base, NodeEntry&& child) {
  if (!child.type.empty() && child.type != base.type) {
    for (auto& p : base.params) p.carried_over = true;
    base.type = child.type;
    base.type_loc = child.type_loc;
  }
  for (auto& p : child.params) {
    auto it = std::find_if(base.params.begin(), base.params.end(), [&](auto& q) { return q.name == p.name; });
    if (it != base.params.end()) *it = std::move(p);
    else base.params.push_back(std::move(p));
  }
  for (auto& in : child.inputs) {
    auto it = std::find_if(base.inputs.begin(), base.inputs.end(), [&](auto& q) { return q.port == in.port; });
    if (it != base.inputs.end()) *it = std::move(in);
    else base.inputs.push_back(std::move(in));
  }
  if (!child.thread.empty()) {
    base.thread = child.thread;
    base.thread_loc = child.thread_loc;
  }
}

GraphDoc parse(const YAML::Node& root, Reader& r, std::vector<fs::path>& stack);

bool declares_ports(const YAML::Node& root) { return root.IsMap() && (root["inputs"] || root["outputs"]); }
GraphError not_a_graph(const Loc& at, const std::string& file) {
  return GraphError(at, "'" + file + "' is a subgraph (it declares inputs:/outputs:): use it as a node of a graph, "
                        "type: <its path from that graph's folder>");
}

GraphDoc load_file(const fs::path& file, std::vector<fs::path>& stack, const Loc& from, bool subgraph = false) {
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(file, ec);
  if (ec) canon = file;
  if (std::find(stack.begin(), stack.end(), canon) != stack.end()) {
    std::string chain;
    for (const auto& s : stack) chain += s.filename().string() + " -> ";
    throw GraphError(from, std::string(subgraph ? "subgraph" : "extends") + " loop: " + chain + canon.filename().string());
  }
  if (fs::exists(file, ec) && !fs::is_regular_file(file, ec))  // a folder, /dev/zero, a FIFO: would fail or never end
    throw GraphError(from, "graph file '" + file.string() + "' is not a regular file");
  std::ifstream in(file);
  if (!in) throw GraphError(from, "cannot open graph file '" + file.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  Reader r{file.string(), file.parent_path(), {}, subgraph};
  YAML::Node root;
  try {
    root = YAML::Load(ss.str());
  } catch (const YAML::ParserException& e) {
    throw GraphError(Loc{file.string(), e.mark.line + 1, e.mark.column + 1}, "malformed YAML: " + e.msg);
  }
  if (subgraph && !declares_ports(root))
    throw GraphError(from, "'" + file.string() + "' is a graph, not a subgraph: a subgraph file declares inputs: and outputs:");
  if (!subgraph && declares_ports(root)) throw not_a_graph(from.line ? from : Loc{file.string(), 1, 1}, file.string());
  stack.push_back(canon);
  GraphDoc d = parse(root, r, stack);
  stack.pop_back();
  d.file = file;
  d.files.insert(d.files.begin(), file);
  return d;
}

bool is_subgraph_type(const std::string& type) {
  return type.size() > 5 && (type.ends_with(".yaml") || type.ends_with(".yml"));
}

bool has_port(const std::vector<SubgraphPort>& ports, const std::string& name) {
  return std::any_of(ports.begin(), ports.end(), [&](const SubgraphPort& p) { return p.name == name; });
}

std::vector<std::string> names_of(const std::vector<SubgraphPort>& ports) {
  std::vector<std::string> v;
  for (const auto& p : ports) v.push_back(p.name);
  return v;
}

// inputs: { frame: { doc: ..., optional: true } } or outputs: { target: kalman.target }
void read_ports(Reader& r, const YAML::Node& v, bool outputs, std::vector<SubgraphPort>& ports) {
  const std::string what = outputs ? "outputs" : "inputs";
  if (!v.IsMap()) return r.error(v, what + " must be a map of port: " + (outputs ? "node.port" : "{doc: ..., optional: true}"));
  r.each(v, {}, what, [&](const std::string& name, const YAML::Node& kn, const YAML::Node& pv) {
    SubgraphPort p{name, "", false, "", "", r.at(kn)};
    if (!valid_name(name)) r.error(kn, what + " name '" + name + "' must be letters, digits, _ or -");
    YAML::Node from;  // a default Node counts as defined: `has_from` says whether one was given
    bool has_from = false;
    if (pv.IsMap()) {
      r.each(pv, kPortKeys, what + " '" + name + "'", [&](const std::string& k, const YAML::Node&, const YAML::Node& x) {
        std::string text;
        if (!r.scalar(x, what + " '" + name + "' " + k, text)) return;
        if (k == "doc") p.doc = text;
        else if (k == "optional") p.optional = text == "true";
        else from.reset(x), has_from = true;
      });
    } else if (pv.IsScalar()) {
      if (outputs) from.reset(pv), has_from = true;
      else p.doc = pv.Scalar();
    } else if (!pv.IsNull()) {
      r.error(pv, what + " '" + name + "' must be " + (outputs ? "node.port" : "a map {doc:, optional:}"));
    }
    if (outputs) {
      InputEntry src;
      if (!has_from) return r.error(kn, "output '" + name + "' needs the inner node.port it stands for");
      if (!parse_source(from.Scalar(), src) || src.delay)
        return r.error(from, "output '" + name + "': expected node.port, got '" + from.Scalar() + "'");
      p.node = src.src_node, p.port = src.src_port, p.loc = r.at(from);
    } else if (has_from) {
      r.error(from, "input '" + name + "' of a subgraph is connected where the subgraph is used, not here");
    }
    ports.push_back(std::move(p));
  });
}

// `use` (type: some/chain.yaml) replaced by the subgraph's nodes; see the header for the rules.
void expand(GraphDoc& doc, NodeEntry&& use, Reader& r, std::vector<fs::path>& stack, std::set<std::string>& expanded) {
  const Loc at_type = use.type_loc.file.empty() ? use.loc : use.type_loc;
  const fs::path file = fs::path(use.type).is_absolute() ? fs::path(use.type) : r.dir / use.type;
  GraphDoc sub = load_file(file, stack, at_type, true);
  const std::string where = "subgraph '" + use.name + "' (" + use.type + ")";
  for (const auto& p : use.params)
    r.errors.push_back({p.loc, where + " takes no params: its nodes keep their names, set them there (--set " +
                                   (sub.nodes.empty() ? std::string("node") : sub.nodes.back().name) + "." + p.name + "=...)"});
  std::map<std::string, const InputEntry*> given;
  for (const auto& in : use.inputs) {
    if (!has_port(sub.sub_inputs, in.port))
      r.errors.push_back({in.loc, "no input '" + in.port + "' on " + where + detail::did_you_mean(in.port, names_of(sub.sub_inputs))});
    given[in.port] = &in;
  }
  for (const auto& p : sub.sub_inputs)
    if (!p.optional && !given.count(p.name))
      r.errors.push_back({use.loc, "required input '" + p.name + "' of " + where + " is not connected (declared at " +
                                       p.loc.str() + (p.doc.empty() ? "" : ": " + p.doc) + ")"});
  for (auto& n : sub.nodes) {
    if (const NodeEntry* other = doc.node(n.name))
      r.errors.push_back({use.loc, where + " brings node '" + n.name + "' (" + n.loc.str() + "), but the graph has one (" +
                                       other->loc.str() + "): a subgraph's nodes keep their names"});
    for (auto it = n.inputs.begin(); it != n.inputs.end();) {
      if (it->src_node != kIn) {
        ++it;
        continue;
      }
      auto g = given.find(it->src_port);
      if (g == given.end()) {  // an optional input left unconnected: as if never written
        it = n.inputs.erase(it);
        continue;
      }
      const InputEntry& from = *g->second;
      if (it->delay && from.delay)
        r.errors.push_back({from.src_loc, "input '" + from.port + "' of " + where + " is read @-1 inside (" + it->src_loc.str() +
                                              "): connect it without @-1"});
      it->src_node = from.src_node, it->src_port = from.src_port, it->src_loc = from.src_loc;
      it->delay = it->delay || from.delay;
      if (!from.policy.empty()) it->policy = from.policy;
      if (from.capacity) it->capacity = from.capacity;
      ++it;
    }
    if (n.thread.empty()) n.thread = use.thread, n.thread_loc = use.thread_loc;
    n.group = n.group.empty() ? use.name : use.name + "/" + n.group;
    expanded.insert(n.name);
    doc.nodes.push_back(std::move(n));
  }
  for (const auto& d : sub.plugin_dirs)
    if (std::find(doc.plugin_dirs.begin(), doc.plugin_dirs.end(), d) == doc.plugin_dirs.end()) doc.plugin_dirs.push_back(d);
  for (const auto& f : sub.files) doc.files.push_back(f);  // its relative paths resolve against its folder
  doc.subgraphs.push_back({use.name, file, use.loc, sub.sub_outputs});
}

// Inputs naming a subgraph use (`chain.target`) name the inner node.port its output stands for.
void resolve_outputs(const GraphDoc& doc, InputEntry& in, std::vector<Diagnostic>& errors) {
  const SubgraphUse* u = doc.subgraph(in.src_node);
  if (!u) return;
  auto o = std::find_if(u->outputs.begin(), u->outputs.end(), [&](auto& p) { return p.name == in.src_port; });
  if (o == u->outputs.end()) {
    errors.push_back({in.src_loc, "no output '" + in.src_port + "' on subgraph '" + u->name + "' (" + u->file.string() + ")" +
                                      detail::did_you_mean(in.src_port, names_of(u->outputs))});
    return;
  }
  in.src_node = o->node, in.src_port = o->port;
}

GraphDoc parse(const YAML::Node& root, Reader& r, std::vector<fs::path>& stack) {
  GraphDoc doc;
  if (!root.IsMap()) throw GraphError(Loc{r.file, 1, 1}, "a graph file must be a YAML map with nodes:");
  // extends first: this file is a diff on top of it.
  bool has_base = false;
  if (auto ext = root["extends"]; ext && !r.subgraph) {
    std::string base;
    if (!r.scalar(ext, "extends", base)) throw GraphError(r.errors);
    doc = load_file(r.dir / base, stack, r.at(ext));
    has_base = true;
  }
  std::vector<std::pair<std::string, Loc>> removals;
  std::vector<NodeEntry> later;                   // overrides of nodes a subgraph further down brings
  std::set<std::string> expanded;                 // nodes this file's subgraph uses brought
  bool saw_nodes = false;
  r.each(root, r.subgraph ? kSubgraphKeys : kTopKeys, r.subgraph ? "subgraph" : "graph",
         [&](const std::string& k, const YAML::Node& kn, const YAML::Node& v) {
    if (k == "graph") r.scalar(v, "graph", doc.name);
    else if (k == "inputs") read_ports(r, v, false, doc.sub_inputs);
    else if (k == "outputs") read_ports(r, v, true, doc.sub_outputs);
    else if (k == "executor") {
      std::string e;
      if (!r.scalar(v, "executor", e)) return;
      if (e != "sync" && e != "realtime")
        return r.error(v, "executor must be sync or realtime, got '" + e + "'" + did_you_mean(e, {"sync", "realtime"}));
      doc.executor = e;
      doc.executor_loc = r.at(v);
    } else if (k == "plugins") {
      if (!v.IsSequence()) return r.error(v, "plugins must be a list of folders");
      for (const auto& p : v) {
        std::string s;
        if (r.scalar(p, "plugins entry", s)) doc.plugin_dirs.push_back(fs::path(s).is_absolute() ? fs::path(s) : r.dir / s);
      }
    } else if (k == "threads") {
      if (!v.IsMap()) return r.error(v, "threads must be a map of name: {rate_hz: N}");
      r.each(v, {}, "threads", [&](const std::string& tn, const YAML::Node& tkn, const YAML::Node& tv) {
        ThreadEntry t{tn, 0, r.at(tkn)};
        if (tv.IsMap()) {
          r.each(tv, kThreadKeys, "thread '" + tn + "'", [&](const std::string&, const YAML::Node&, const YAML::Node& rv) {
            try {
              t.rate_hz = rv.as<double>();
            } catch (...) {
              t.rate_hz = -1;
            }
            if (!(t.rate_hz >= 0)) r.error(rv, "rate_hz of thread '" + tn + "' must be a number >= 0");
          });
        } else if (!tv.IsNull()) {
          r.error(tv, "thread '" + tn + "' must be a map (or empty)");
        }
        auto it = std::find_if(doc.threads.begin(), doc.threads.end(), [&](auto& x) { return x.name == tn; });
        if (it != doc.threads.end()) *it = t;
        else doc.threads.push_back(t);
      });
    } else if (k == "nodes") {
      saw_nodes = true;
      if (!v.IsMap()) return r.error(v, "nodes must be a map of name: {type: ..., params: ..., inputs: ...}");
      r.each(v, {}, "nodes", [&](const std::string& nn, const YAML::Node& nkn, const YAML::Node& nv) {
        if (nv.IsNull()) {
          removals.emplace_back(nn, r.at(nkn));
          return;
        }
        NodeEntry n;
        bool replace = false;
        read_node(r, nn, nkn, nv, n, replace);
        if (r.subgraph && nn == kIn) return r.error(nkn, "'in' names the subgraph's own inputs (in.frame): choose another node name");
        if (const SubgraphUse* u = doc.subgraph(nn))
          return r.error(nkn, "'" + nn + "' is the subgraph " + u->file.string() + " (" + u->loc.str() +
                                  "): its nodes keep their own names, override them by those");
        NodeEntry* base = doc.node(nn);
        if (is_subgraph_type(n.type)) {
          if (base) return r.error(nkn, "subgraph use '" + nn + "' has the name of node '" + nn + "' (" + base->loc.str() + ")");
          return expand(doc, std::move(n), r, stack, expanded);
        }
        if (base && expanded.count(nn) && !n.type.empty() && !replace)
          return r.error(nkn, "node '" + nn + "' is already brought by subgraph '" + base->group + "' (" + base->loc.str() +
                                  "): leave out type: to override it, or say replace: true");
        if (base && !replace) merge_node(*base, std::move(n));
        else if (base) *base = std::move(n);
        else if (n.type.empty()) later.push_back(std::move(n));
        else doc.nodes.push_back(std::move(n));
      });
    }
    (void)kn;
  });
  for (auto& n : later) {  // an override written above the subgraph use that brings its node
    if (NodeEntry* base = doc.node(n.name)) merge_node(*base, std::move(n));
    else r.errors.push_back({n.loc, "node '" + n.name + "' has no type:"});
  }
  for (auto& n : doc.nodes)
    for (auto& in : n.inputs) resolve_outputs(doc, in, r.errors);
  if (r.subgraph) {  // what it declares must exist: found here, not at every use
    for (const auto& n : doc.nodes)
      for (const auto& in : n.inputs)
        if (in.src_node == kIn && !has_port(doc.sub_inputs, in.src_port))
          r.errors.push_back({in.src_loc, "input '" + in.port + "' of " + n.name + " reads in." + in.src_port +
                                              ", which inputs: does not declare" + did_you_mean(in.src_port, names_of(doc.sub_inputs))});
    for (const auto& o : doc.sub_outputs)
      if (!doc.node(o.node))
        r.errors.push_back({o.loc, "output '" + o.name + "' names node '" + o.node + "', which is not in the subgraph"});
  }
  for (const auto& removal : removals) {
    const auto& [name, loc] = removal;
    auto it = std::find_if(doc.nodes.begin(), doc.nodes.end(), [&](auto& n) { return n.name == removal.first; });
    if (it == doc.nodes.end()) r.errors.push_back({loc, "node '" + name + "' is removed (null) but the base graph has no such node"});
    else doc.nodes.erase(it);
  }
  if (!saw_nodes && !has_base) r.errors.push_back({Loc{r.file, 1, 1}, "graph has no nodes: section"});
  if (!r.errors.empty()) throw GraphError(r.errors);
  return doc;
}

}  // namespace

NodeEntry* GraphDoc::node(std::string_view n) {
  for (auto& x : nodes)
    if (x.name == n) return &x;
  return nullptr;
}
const NodeEntry* GraphDoc::node(std::string_view n) const { return const_cast<GraphDoc*>(this)->node(n); }
const SubgraphUse* GraphDoc::subgraph(std::string_view use) const {
  for (const auto& u : subgraphs)
    if (u.name == use) return &u;
  return nullptr;
}

GraphDoc load_graph_file(const fs::path& file, const std::vector<std::string>& sets) {
  std::vector<fs::path> stack;
  GraphDoc doc = load_file(file, stack, Loc{file.string(), 0, 0});
  for (const auto& s : sets) apply_set(doc, s);
  return doc;
}

GraphDoc load_graph_text(const std::string& text, const std::string& name, const fs::path& base_dir) {
  Reader r{name, base_dir, {}};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw GraphError(Loc{name, e.mark.line + 1, e.mark.column + 1}, "malformed YAML: " + e.msg);
  }
  if (declares_ports(root)) throw not_a_graph(Loc{name, 1, 1}, name);
  std::vector<fs::path> stack;
  GraphDoc d = parse(root, r, stack);
  d.file = name;
  d.files.insert(d.files.begin(), base_dir / "graph.yaml");
  return d;
}

void apply_set(GraphDoc& doc, const std::string& assignment) {
  const Loc loc{"--set " + assignment, 0, 0};
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw GraphError(loc, "expected node.param=value, node.type=family.name or executor=sync|realtime");
  const std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  if (key == "executor") {
    if (value != "sync" && value != "realtime") throw GraphError(loc, "executor must be sync or realtime, got '" + value + "'");
    doc.executor = value;
    doc.executor_loc = loc;
    return;
  }
  auto dot = key.find('.');
  if (dot == std::string::npos) throw GraphError(loc, "expected node.key=value, got no '.' in '" + key + "'");
  const std::string node = key.substr(0, dot), what = key.substr(dot + 1);
  NodeEntry* n = doc.node(node);
  if (const SubgraphUse* u = doc.subgraph(node); !n && u)
    throw GraphError(loc, "'" + node + "' is the subgraph " + u->file.string() + ": its nodes keep their own names, so --set " +
                              (what.find('.') != std::string::npos ? what : "NODE." + what) + "=" + value + " reaches inside");
  if (!n) {
    std::vector<std::string> names;
    for (auto& x : doc.nodes) names.push_back(x.name);
    throw GraphError(loc, "no node '" + node + "' in graph" + did_you_mean(node, names));
  }
  if (what == "type") {
    NodeEntry child;
    child.type = value;
    child.type_loc = loc;
    merge_node(*n, std::move(child));
  } else if (what == "thread") {
    n->thread = value;
    n->thread_loc = loc;
  } else if (what.rfind("inputs.", 0) == 0) {
    InputEntry in;
    in.port = what.substr(7);
    in.loc = in.src_loc = loc;
    if (!parse_source(value, in)) throw GraphError(loc, "expected node.port or node.port@-1, got '" + value + "'");
    std::vector<Diagnostic> errors;
    resolve_outputs(doc, in, errors);
    if (!errors.empty()) throw GraphError(errors);
    NodeEntry child;
    child.inputs.push_back(in);
    merge_node(*n, std::move(child));
  } else {
    YAML::Node v;
    try {
      v = YAML::Load(value);
    } catch (const YAML::Exception&) {
      v = YAML::Node(value);
    }
    if (!v.IsScalar()) v = YAML::Node(value);
    NodeEntry child;
    child.params.push_back({what, v, loc, false});
    merge_node(*n, std::move(child));
  }
}

std::string to_yaml(const GraphDoc& doc) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  if (!doc.name.empty()) e << YAML::Key << "graph" << YAML::Value << doc.name;
  e << YAML::Key << "executor" << YAML::Value << doc.executor;
  if (!doc.plugin_dirs.empty()) {
    e << YAML::Key << "plugins" << YAML::Value << YAML::BeginSeq;
    for (const auto& p : doc.plugin_dirs) e << fs::absolute(p).lexically_normal().string();
    e << YAML::EndSeq;
  }
  if (!doc.threads.empty()) {
    e << YAML::Key << "threads" << YAML::Value << YAML::BeginMap;
    for (const auto& t : doc.threads) {
      e << YAML::Key << t.name << YAML::Value << YAML::BeginMap;
      if (t.rate_hz > 0) e << YAML::Key << "rate_hz" << YAML::Value << t.rate_hz;
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  }
  e << YAML::Key << "nodes" << YAML::Value << YAML::BeginMap;
  for (const auto& n : doc.nodes) {
    e << YAML::Key << n.name << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "type" << YAML::Value << n.type;
    if (!n.thread.empty()) e << YAML::Key << "thread" << YAML::Value << n.thread;
    if (!n.params.empty()) {
      e << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
      for (const auto& p : n.params) e << YAML::Key << p.name << YAML::Value << p.value;
      e << YAML::EndMap;
    }
    if (!n.inputs.empty()) {
      e << YAML::Key << "inputs" << YAML::Value << YAML::BeginMap;
      for (const auto& in : n.inputs) {
        std::string src = in.src_node + "." + in.src_port + (in.delay ? "@-1" : "");
        e << YAML::Key << in.port << YAML::Value;
        if (in.policy.empty() && in.capacity == 0) e << src;
        else {
          e << YAML::BeginMap << YAML::Key << "from" << YAML::Value << src;
          if (!in.policy.empty()) e << YAML::Key << "policy" << YAML::Value << in.policy;
          if (in.capacity) e << YAML::Key << "capacity" << YAML::Value << in.capacity;
          e << YAML::EndMap;
        }
      }
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap << YAML::EndMap;
  // Expanded subgraphs: a comment line above the first node of each says where its nodes came from
  // (yaml-cpp would put a comment at the end of the previous value's line).
  std::istringstream lines(e.c_str());
  std::string out, line, group;
  bool in_nodes = false;
  while (std::getline(lines, line)) {
    if (line == "nodes:") in_nodes = true;
    else if (in_nodes && line.size() > 3 && line[0] == ' ' && line[1] == ' ' && line[2] != ' ' && line.back() == ':') {
      const NodeEntry* n = doc.node(line.substr(2, line.size() - 3));
      if (n && n->group != group && !n->group.empty()) {
        const SubgraphUse* u = doc.subgraph(n->group.substr(0, n->group.find('/')));
        out += "  # from subgraph " + n->group + (u ? " (" + u->file.lexically_normal().string() + ")" : "") + "\n";
      } else if (n && n->group != group) {
        out += "  # end of subgraph " + group + "\n";
      }
      if (n) group = n->group;
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace skygraph::engine

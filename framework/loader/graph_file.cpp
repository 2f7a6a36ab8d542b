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
const std::vector<std::string> kNodeKeys = {"type", "params", "inputs", "thread", "replace", "doc"};
const std::vector<std::string> kInputKeys = {"from", "policy", "capacity"};
const std::vector<std::string> kThreadKeys = {"rate_hz"};

struct Reader {
  std::string file;
  fs::path dir;
  std::vector<Diagnostic> errors;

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

GraphDoc load_file(const fs::path& file, std::vector<fs::path>& stack, const Loc& from) {
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(file, ec);
  if (ec) canon = file;
  if (std::find(stack.begin(), stack.end(), canon) != stack.end()) {
    std::string chain;
    for (const auto& s : stack) chain += s.filename().string() + " -> ";
    throw GraphError(from, "extends loop: " + chain + canon.filename().string());
  }
  if (fs::exists(file, ec) && !fs::is_regular_file(file, ec))  // a folder, /dev/zero, a FIFO: would fail or never end
    throw GraphError(from, "graph file '" + file.string() + "' is not a regular file");
  std::ifstream in(file);
  if (!in) throw GraphError(from, "cannot open graph file '" + file.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  Reader r{file.string(), file.parent_path(), {}};
  YAML::Node root;
  try {
    root = YAML::Load(ss.str());
  } catch (const YAML::ParserException& e) {
    throw GraphError(Loc{file.string(), e.mark.line + 1, e.mark.column + 1}, "malformed YAML: " + e.msg);
  }
  stack.push_back(canon);
  GraphDoc d = parse(root, r, stack);
  stack.pop_back();
  d.file = file;
  d.files.insert(d.files.begin(), file);
  return d;
}

GraphDoc parse(const YAML::Node& root, Reader& r, std::vector<fs::path>& stack) {
  GraphDoc doc;
  if (!root.IsMap()) throw GraphError(Loc{r.file, 1, 1}, "a graph file must be a YAML map with nodes:");
  // extends first: this file is a diff on top of it.
  bool has_base = false;
  if (auto ext = root["extends"]) {
    std::string base;
    if (!r.scalar(ext, "extends", base)) throw GraphError(r.errors);
    doc = load_file(r.dir / base, stack, r.at(ext));
    has_base = true;
  }
  std::vector<NodeEntry> nodes;
  std::vector<std::pair<std::string, Loc>> removals;
  bool saw_nodes = false;
  r.each(root, kTopKeys, "graph", [&](const std::string& k, const YAML::Node& kn, const YAML::Node& v) {
    if (k == "graph") r.scalar(v, "graph", doc.name);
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
        NodeEntry* base = doc.node(nn);
        if (base && !replace) merge_node(*base, std::move(n));
        else if (base) *base = std::move(n);
        else {
          if (n.type.empty()) r.error(nkn, "node '" + nn + "' has no type:");
          doc.nodes.push_back(std::move(n));
        }
      });
    }
    (void)kn;
  });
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

GraphDoc load_graph_file(const fs::path& file) {
  std::vector<fs::path> stack;
  return load_file(file, stack, Loc{file.string(), 0, 0});
}

GraphDoc load_graph_text(const std::string& text, const std::string& name, const fs::path& base_dir) {
  Reader r{name, base_dir, {}};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw GraphError(Loc{name, e.mark.line + 1, e.mark.column + 1}, "malformed YAML: " + e.msg);
  }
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
  return std::string(e.c_str()) + "\n";
}

}  // namespace skygraph::engine

// The plugin registry: finds plugin libraries, checks their stamp, and makes nodes.
//
//   Registry reg;
//   reg.scan(Registry::default_dirs());        // build/lib/skygraph, then SKYGRAPH_PLUGIN_PATH
//   if (const auto* t = reg.find("util.passthrough")) auto node = reg.create(*t);
//
// Libraries stay loaded as long as the registry or any node made from them lives:
// every NodeHandle holds its library.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <skygraph/plugin.hpp>

namespace boost::dll {
class shared_library;
}

namespace skygraph::engine {

namespace fs = std::filesystem;

struct NodeType {
  NodeSpec spec;
  NodeFactory factory;
  fs::path library;
  std::shared_ptr<boost::dll::shared_library> lib;
};

struct SkippedLibrary {
  fs::path path;
  std::string reason;
};

// A node object and the library its code lives in; the node dies first.
class NodeHandle {
 public:
  NodeHandle() = default;
  NodeHandle(std::shared_ptr<boost::dll::shared_library> lib, std::unique_ptr<Node> node)
      : lib_(std::move(lib)), node_(std::move(node)) {}
  NodeHandle(NodeHandle&&) = default;
  NodeHandle& operator=(NodeHandle&& o) noexcept {
    node_ = std::move(o.node_);  // destroy our old node before dropping its library
    lib_ = std::move(o.lib_);
    return *this;
  }
  ~NodeHandle() { node_.reset(); }
  Node* operator->() const { return node_.get(); }
  Node& operator*() const { return *node_; }
  Node* get() const { return node_.get(); }

 private:
  std::shared_ptr<boost::dll::shared_library> lib_;
  std::unique_ptr<Node> node_;
};

class Registry {
 public:
  Registry() = default;
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // The build's (or installation's) plugin folder, then SKYGRAPH_PLUGIN_PATH entries.
  static std::vector<fs::path> default_dirs();

  void scan(const std::vector<fs::path>& dirs);
  void scan_dir(const fs::path& dir);
  // Loads one library; on any problem records it in skipped() and returns false.
  bool load(const fs::path& library);

  // Registers node classes compiled into this program (tests, embedders);
  // `origin` stands in for the library path in messages.
  bool add(const NodeFactory& f, const std::string& origin);
  template <class N>
  bool add(const std::string& origin = "<built in>") {
    return add(NodeFactory{&N::spec, &detail::create_node<N>}, origin);
  }

  const NodeType* find(std::string_view type) const;
  std::vector<std::string> type_names() const;
  const std::map<std::string, NodeType>& types() const { return types_; }
  const std::vector<SkippedLibrary>& skipped() const { return skipped_; }
  const std::vector<fs::path>& scanned_dirs() const { return dirs_; }

  NodeHandle create(const NodeType& t) const;

 private:
  // The one place a type is registered: refuses a name already taken.
  bool insert(NodeSpec spec, const NodeFactory& f, const fs::path& origin, std::shared_ptr<boost::dll::shared_library> lib);
  std::map<std::string, NodeType> types_;
  std::vector<SkippedLibrary> skipped_;
  std::vector<fs::path> loaded_, dirs_;
};

}  // namespace skygraph::engine

#include "registry/registry.hpp"

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace skygraph::engine {

std::vector<fs::path> Registry::default_dirs() {
  std::vector<fs::path> dirs;
  boost::system::error_code ec;
  auto exe = boost::dll::program_location(ec);
  if (!ec) dirs.push_back(fs::path(exe.parent_path().string()) / ".." / "lib" / "skygraph");
  if (const char* env = std::getenv("SKYGRAPH_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) dirs.emplace_back(item);
  }
  return dirs;
}

void Registry::scan(const std::vector<fs::path>& dirs) {
  for (const auto& d : dirs) scan_dir(d);
}

void Registry::scan_dir(const fs::path& dir) {
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(dir, ec);
  if (ec) canon = dir;
  if (std::find(dirs_.begin(), dirs_.end(), canon) != dirs_.end()) return;
  dirs_.push_back(canon);
  if (!fs::is_directory(canon, ec)) return;  // a missing folder on the path is not an error
  std::vector<fs::path> libs;
  for (const auto& e : fs::directory_iterator(canon, ec))
    if (e.is_regular_file() && e.path().extension() == ".so") libs.push_back(e.path());
  std::sort(libs.begin(), libs.end());  // deterministic order decides duplicate winners
  for (const auto& l : libs) load(l);
}

bool Registry::load(const fs::path& library) {
  std::error_code ec;
  fs::path path = fs::weakly_canonical(library, ec);
  if (ec) path = library;
  if (std::find(loaded_.begin(), loaded_.end(), path) != loaded_.end()) return true;
  loaded_.push_back(path);
  auto skip = [&](std::string why) {
    skipped_.push_back({path, std::move(why)});
    return false;
  };

  auto lib = std::make_shared<boost::dll::shared_library>();
  boost::system::error_code lec;
  lib->load(boost::dll::fs::path(path.string()), boost::dll::load_mode::rtld_lazy, lec);
  if (lec || !lib->is_loaded()) {
    // Boost hides dlerror() behind a generic code; ask the loader itself.
    std::string msg = lec ? lec.message() : "not loaded";
    try {
      boost::dll::shared_library probe(boost::dll::fs::path(path.string()), boost::dll::load_mode::rtld_lazy);
    } catch (const std::exception& e) {
      msg = e.what();
    }
    return skip("cannot be loaded: " + msg);
  }
  if (!lib->has("skygraph_plugin"))
    return skip("has no skygraph_plugin entry (not built with SKYGRAPH_PLUGIN)");

  const PluginManifest* m = nullptr;
  try {
    auto entry = lib->get_alias<const PluginManifest*()>("skygraph_plugin");
    m = entry();
  } catch (const std::exception& e) {
    return skip(std::string("entry failed: ") + e.what());
  }
  if (!m || m->magic != kManifestMagic) return skip("entry returned no valid manifest");
  if (m->sdk_abi != SKYGRAPH_ABI_VERSION)
    return skip("built for SDK ABI " + std::to_string(m->sdk_abi) + ", this skygraph has ABI " +
                std::to_string(SKYGRAPH_ABI_VERSION));
  if (std::strcmp(m->compiler_abi, SKYGRAPH_COMPILER_ABI) != 0)
    return skip(std::string("built with C++ ABI ") + m->compiler_abi + ", this skygraph has " +
                SKYGRAPH_COMPILER_ABI);
  if (std::strcmp(m->opencv_abi, SKYGRAPH_OPENCV_ABI) != 0)
    return skip(std::string("built against OpenCV ") + m->opencv_abi + ", this skygraph uses " +
                SKYGRAPH_OPENCV_ABI);

  for (std::uint32_t i = 0; i < m->count; ++i) {
    NodeSpec spec;
    try {
      spec = m->factories[i].spec();
    } catch (const std::exception& e) {
      skipped_.push_back({path, std::string("a node spec threw: ") + e.what()});
      continue;
    }
    insert(std::move(spec), m->factories[i], path, lib);
  }
  return true;
}

bool Registry::insert(NodeSpec spec, const NodeFactory& f, const fs::path& origin,
                      std::shared_ptr<boost::dll::shared_library> lib) {
  auto it = types_.find(spec.type);
  if (it != types_.end()) {
    skipped_.push_back({origin, "registers type '" + spec.type + "', already registered by " +
                                    it->second.library.string() + "; this one is skipped"});
    return false;
  }
  if (std::string why = spec.contract_violation(); !why.empty()) {
    skipped_.push_back({origin, "type '" + spec.type + "' claims a contract it does not keep: " + why + "; it is skipped"});
    return false;
  }
  std::string type = spec.type;
  types_.emplace(type, NodeType{std::move(spec), f, origin, std::move(lib)});
  return true;
}

bool Registry::add(const NodeFactory& f, const std::string& origin) { return insert(f.spec(), f, origin, nullptr); }

const NodeType* Registry::find(std::string_view type) const {
  auto it = types_.find(std::string(type));
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> Registry::type_names() const {
  std::vector<std::string> r;
  for (const auto& [k, v] : types_) r.push_back(k);
  return r;
}

NodeHandle Registry::create(const NodeType& t) const {
  std::unique_ptr<Node> n;
  try {
    n.reset(t.factory.create());
  } catch (const std::exception& e) {
    throw Error("creating " + t.spec.type + " failed: " + e.what());
  }
  return NodeHandle(t.lib, std::move(n));
}

}  // namespace skygraph::engine

// Fuzz target: graph text → GraphDoc (extends merged) → `--set` lines applied → resolved YAML
// loads again → validated against every in-tree plugin's spec. A GraphError (file:line:col
// diagnostics) is a correct answer to bad input; any other exception or a sanitizer report is a bug.
//
// Lines of the form `#set node.key=value` (YAML comments) are also applied as --set strings, so
// one input exercises both. `extends:` resolves against graphs/variants/, where the seeds live.
#include <cstdint>
#include <sstream>
#include <string>

#include "loader/build.hpp"
#include "loader/graph_file.hpp"

using namespace skygraph::engine;

namespace {
// The resolved YAML without its comment lines (those mark expanded subgraphs: the reloaded,
// already flat graph has none to mark).
std::string uncommented(const std::string& yaml) {
  std::istringstream in(yaml);
  std::string out;
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(' ') == std::string::npos || line[line.find_first_not_of(' ')] != '#') out += line + "\n";
  return out;
}

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry;  // lives for the whole run: nodes' code stays loaded
    reg->scan({SKYGRAPH_BUILD_PLUGIN_DIR});
    return reg;
  }();
  return *r;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Registry& reg = registry();
  try {
    GraphDoc doc = load_graph_text(text, "fuzz.yaml", fs::path(SKYGRAPH_SOURCE_DIR) / "graphs" / "variants");
    doc.plugin_dirs.clear();  // never load libraries from a folder the input names
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("#set ", 0) == 0) apply_set(doc, line.substr(5));
    // What `skygraph run` saves beside its outputs must load again and say the same.
    const std::string resolved = to_yaml(doc);
    GraphDoc again = load_graph_text(resolved, "resolved.yaml", doc.file.parent_path());
    if (to_yaml(again) != uncommented(resolved)) __builtin_trap();
    BuildOptions validate_only;
    validate_only.instantiate = false;
    build_graph(doc, reg, validate_only);
  } catch (const GraphError&) {
  }
  return 0;
}

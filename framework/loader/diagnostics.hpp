// Errors that point at a place: file:line:column (1-based) and a message.
#pragma once

#include <string>
#include <vector>

#include <skygraph/node.hpp>

namespace skygraph::engine {

struct Loc {
  std::string file;  // a path, or "--set k=v" for a command-line override
  int line = 0;      // 0: no line (the whole file or a --set argument)
  int col = 0;
  std::string str() const {
    if (line <= 0) return file;
    return file + ":" + std::to_string(line) + ":" + std::to_string(col);
  }
};

struct Diagnostic {
  Loc loc;
  std::string message;
  std::string str() const { return loc.str() + ": error: " + message; }
};

// Thrown for anything wrong with a graph before it runs; the CLI exits with 2.
class GraphError : public Error {
 public:
  explicit GraphError(std::vector<Diagnostic> d) : Error(join(d)), diagnostics(std::move(d)) {}
  GraphError(Loc loc, std::string msg) : GraphError(std::vector<Diagnostic>{{std::move(loc), std::move(msg)}}) {}
  std::vector<Diagnostic> diagnostics;

 private:
  static std::string join(const std::vector<Diagnostic>& d) {
    std::string s;
    for (const auto& x : d) s += (s.empty() ? "" : "\n") + x.str();
    return s;
  }
};

}  // namespace skygraph::engine

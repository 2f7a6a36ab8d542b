// The two ends of a device link (a source node that owns the sockets, a sink node that hands it
// commands; the `link:` name pairs them, checked when the graph loads): the core shared by name,
// and what the sink says when it finds no open core.
//
//   open():    LinkCores<Core>::put(param(kLink), core_);
//   process(): if (auto c = LinkCores<Core>::find(param(kLink))) c->set_command(cmd); else unsent_.count("x.command", param(kLink));
//   close():   unsent_.report("x.command", param(kLink));
#pragma once

#include <cstdint>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

namespace skygraph {

template <class Core>
class LinkCores {
 public:
  static void put(const std::string& name, const std::shared_ptr<Core>& core) {
    std::lock_guard lk(mu());
    map()[name] = core;
  }
  // The open core of that name, or nullptr (not open yet, or closed already).
  static std::shared_ptr<Core> find(const std::string& name) {
    std::lock_guard lk(mu());
    const auto it = map().find(name);
    return it == map().end() ? nullptr : it->second.lock();
  }

 private:
  static std::mutex& mu() {
    static std::mutex m;
    return m;
  }
  static std::map<std::string, std::weak_ptr<Core>>& map() {
    static std::map<std::string, std::weak_ptr<Core>> m;
    return m;
  }
};

// Commands that found no open link: said once, counted, the count said at close.
class UnsentCommands {
 public:
  void count(std::string_view node_type, const std::string& link) {
    if (n_++ == 0) std::cerr << node_type << ": link '" << link << "' is not open: command not sent (counted until close)\n";
  }
  void report(std::string_view node_type, const std::string& link) {
    if (n_ > 0) std::cerr << node_type << ": " << n_ << " command(s) not sent: link '" << link << "' was not open\n";
    n_ = 0;
  }

 private:
  std::int64_t n_ = 0;
};

}  // namespace skygraph

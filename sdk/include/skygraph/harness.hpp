// Test one node without a graph (cf. MediaPipe's CalculatorRunner, GstHarness):
//
//   sg::Harness<Threshold> h("level: 100");          // params as a YAML snippet
//   h.push(Threshold::kFrame, sg::Frame{img}).tick();  // one tick: open (first time) + process
//   const sg::Frame* mask = h.last(Threshold::kMask);   // what it emitted at that tick
//   auto all = h.outputs(Threshold::kMask);             // everything emitted so far
//
// Like the engine, a tick with a required input absent skips process(). Invalid
// params throw skygraph::Error naming the key. close() runs at destruction.
//
// A node that reads or writes files gets a folder of its own:
//   auto dir = sg::scratch_dir("recorder");  // empty, removed when the test process ends
// and one that serves on loopback gets ports of its own:
//   const int base = sg::free_ports(3);       // base, base+1, base+2: free for UDP and TCP
#pragma once

#include <filesystem>
#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "skygraph/node.hpp"

namespace skygraph {

// A fresh, empty folder under the system's temporary one, named after `name` and the process;
// every one made is removed when the process ends (kept when SKYGRAPH_KEEP_TEST_OUTPUT is set,
// to look at a failure). Tests run in parallel processes: the names never collide.
std::filesystem::path scratch_dir(std::string_view name);

// The first of `count` (1-16) consecutive 127.0.0.1 ports that UDP and TCP can both bind now.
// They lie below the kernel's ephemeral range (32768 up), where any process's outgoing socket
// may hold a port for a moment, and start at a place drawn from the process id, so parallel
// test processes look in different places; a process never gets the same ports twice. Throws
// skygraph::Error when none are free.
int free_ports(int count);

class HarnessCore {
 public:
  HarnessCore(NodeSpec spec, std::unique_ptr<Node> node, std::string_view params_yaml, RunInfo run);
  HarnessCore(const HarnessCore&) = delete;
  HarnessCore& operator=(const HarnessCore&) = delete;
  virtual ~HarnessCore();

  HarnessCore& push(const InputDecl& in, Packet p);  // delivered at the next tick()
  HarnessCore& tick();
  void close();

  bool ended() const { return ended_; }
  bool ran_last_tick() const { return ran_; }  // false when skipped for a missing input
  std::int64_t ticks() const { return tick_; }
  const NodeSpec& spec() const { return spec_; }
  Node& base_node() { return *node_; }
  // (tick, packet) pairs emitted on one output.
  const std::vector<std::pair<std::int64_t, Packet>>& emitted(const OutputDecl& out) const;

 private:
  NodeSpec spec_;
  std::unique_ptr<Node> node_;
  RunInfo run_;
  std::vector<Packet> pending_;
  std::vector<std::vector<std::pair<std::int64_t, Packet>>> emitted_;
  std::int64_t tick_ = 0;
  bool opened_ = false, closed_ = false, ended_ = false, ran_ = false;
};

template <class N>
class Harness : public HarnessCore {
 public:
  explicit Harness(std::string_view params_yaml = "", RunInfo run = {})
      : HarnessCore(N::spec(), std::make_unique<N>(), params_yaml, std::move(run)) {}

  template <class In>
  Harness& push(const In& in, typename In::type value) {
    HarnessCore::push(in, Packet::make(std::move(value)));
    return *this;
  }
  Harness& tick() {
    HarnessCore::tick();
    return *this;
  }
  template <class T>
  std::vector<T> outputs(const Output<T>& out) const {
    std::vector<T> r;
    for (const auto& e : emitted(out)) r.push_back(*e.second.template get<T>());
    return r;
  }
  template <class T>
  const T* last(const Output<T>& out) const {
    const auto& e = emitted(out);
    return (!e.empty() && e.back().first == ticks() - 1) ? e.back().second.template get<T>() : nullptr;
  }
  N& node() { return static_cast<N&>(base_node()); }
};

}  // namespace skygraph

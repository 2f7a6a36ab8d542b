// The node base class and what a node sees while it runs.
//
//   class Threshold : public sg::Node {
//    public:
//     static constexpr sg::Input<sg::Frame>  kFrame{"frame"};
//     static constexpr sg::Output<sg::Frame> kMask{"mask"};
//     static constexpr sg::Param<double>     kLevel{"level", 128.0, "threshold", sg::range(0, 255)};
//     static sg::NodeSpec spec() { return sg::spec("example.threshold", sg::Kind::utility, "...", kFrame, kMask, kLevel); }
//
//     void process(sg::Context& ctx) override {
//       cv::Mat out;
//       cv::threshold(ctx.get(kFrame).image, out, param(kLevel), 255, cv::THRESH_BINARY);
//       ctx.emit(kMask, sg::Frame{out, ctx.get(kFrame).index});
//     }
//   };
//
// Lifecycle: constructed → params set (validated against the spec) → open(run) →
// process(ctx) once per tick → close(). close() runs even when another node failed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "skygraph/spec.hpp"

namespace skygraph {

// Every error the SDK or engine raises on purpose.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parameter values of one node, in spec order, already validated.
class Params {
 public:
  Params() = default;
  explicit Params(const NodeSpec& spec);  // all defaults

  template <class T>
  T get(const Param<T>& p) const {
    const Value& v = find(p.name);
    if constexpr (std::is_same_v<T, bool>) return std::get<bool>(v);
    else if constexpr (std::is_same_v<T, std::string>) return std::get<std::string>(v);
    else if constexpr (std::is_integral_v<T>) return static_cast<T>(std::get<std::int64_t>(v));
    else return std::get<double>(v);
  }

  const Value& find(std::string_view name) const;  // throws Error for an undeclared name
  void set(std::string_view name, Value v);
  const std::vector<std::pair<std::string, Value>>& items() const { return items_; }

 private:
  std::vector<std::pair<std::string, Value>> items_;
};

// Facts of the run a node may need: where to write, which seed to use.
struct RunInfo {
  std::string node_name;
  std::filesystem::path out_dir;    // empty: current directory
  std::vector<std::filesystem::path> graph_dirs;  // folders of the graph file and the files it extends
  std::uint64_t seed = 0;           // run seed mixed with the node name

  // An input path: absolute as is; relative to the current directory if it exists
  // there, else to the first graph file's folder (variant first, then its bases) that has it.
  std::filesystem::path input_file(const std::filesystem::path& p) const {
    if (p.is_absolute() || std::filesystem::exists(p)) return p;
    for (const auto& d : graph_dirs)
      if (std::filesystem::exists(d / p)) return d / p;
    return p;
  }

  // Relative paths land in out_dir; absolute paths are kept.
  std::filesystem::path output_file(const std::filesystem::path& p) const {
    return (p.is_absolute() || out_dir.empty()) ? p : out_dir / p;
  }
};

// What process() reads and writes for one tick. Inputs are looked up by the
// identity of the declared constant; nothing is copied.
class Context {
 public:
  Context(const NodeSpec& spec, const Packet* inputs, Packet* outputs, const RunInfo& run, std::int64_t tick)
      : spec_(&spec), in_(inputs), out_(outputs), run_(&run), tick_(tick) {}

  std::int64_t tick() const { return tick_; }
  const RunInfo& run() const { return *run_; }

  bool has(const InputDecl& in) const { return !in_[input_index(in)].empty(); }

  // The input's value; throws Error when absent (only possible on optional inputs).
  template <class In>
  const typename In::type& get(const In& in) const {
    const auto* v = try_get(in);
    if (!v) throw Error(std::string("input '") + in.name + "' is absent at this tick");
    return *v;
  }
  template <class In>
  const typename In::type* try_get(const In& in) const {
    return in_[input_index(in)].template get<typename In::type>();
  }
  const Packet& packet(const InputDecl& in) const { return in_[input_index(in)]; }

  template <class T>
  void emit(const Output<T>& out, T value) {
    out_[output_index(out)] = Packet::make(std::move(value));
  }
  // Forward a packet as it is (zero copy). The type is checked against the port.
  void emit(const OutputDecl& out, Packet p);

  // Sources: no more data. A source that emitted nothing this tick ends the run at once.
  void end_of_stream() { eos_ = true; }
  bool ended() const { return eos_; }

 private:
  int input_index(const InputDecl& d) const;
  int output_index(const OutputDecl& d) const;

  const NodeSpec* spec_;
  const Packet* in_;
  Packet* out_;
  const RunInfo* run_;
  std::int64_t tick_;
  bool eos_ = false;
};

class Node {
 public:
  virtual ~Node() = default;
  virtual void open(const RunInfo&) {}
  virtual void process(Context& ctx) = 0;
  virtual void close() {}

  template <class T>
  T param(const Param<T>& p) const { return params_.get(p); }
  const Params& params() const { return params_; }

 private:
  friend struct NodeAccess;
  Params params_;
};

// Engine-side access; plugin authors do not need it.
struct NodeAccess {
  static void set_params(Node& n, Params p) { n.params_ = std::move(p); }
};

}  // namespace skygraph

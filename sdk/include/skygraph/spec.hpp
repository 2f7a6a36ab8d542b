// A node's static contract: ports and parameters, each declared once as a typed
// constant that is used both in the spec and for access at run time.
//
//   static constexpr sg::Input<sg::Frame>    kFrame{"frame", "image to threshold"};
//   static constexpr sg::Output<sg::Frame>   kMask{"mask", "binary mask"};
//   static constexpr sg::Param<double>       kLevel{"level", 128.0, "threshold", sg::range(0, 255)};
//   static constexpr sg::Param<std::string>  kMode{"mode", "binary", "kind", sg::one_of("binary|otsu")};
//
//   static sg::NodeSpec spec() {
//     return sg::spec("example.threshold", sg::Kind::utility, "Binary threshold", kFrame, kMask, kLevel, kMode);
//   }
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "skygraph/packet.hpp"

namespace skygraph {

enum class Kind { source, detector, tracker, redetector, predictor, controller, sink, utility };
std::string_view to_string(Kind k);

// ---- ports -----------------------------------------------------------------

struct PortDecl {
  const char* name;
  TypeId type;
  bool optional;
  const char* doc;
};

struct InputDecl : PortDecl {};
struct OutputDecl : PortDecl {};

template <class T>
struct Input : InputDecl {
  using type = T;
  constexpr Input(const char* n, const char* d = "") : InputDecl{{n, type_id<T>(), false, d}} {}
};

// Absent at a tick is normal for an optional input; the node still runs.
template <class T>
struct OptionalInput : InputDecl {
  using type = T;
  constexpr OptionalInput(const char* n, const char* d = "") : InputDecl{{n, type_id<T>(), true, d}} {}
};

template <class T>
struct Output : OutputDecl {
  using type = T;
  constexpr Output(const char* n, const char* d = "") : OutputDecl{{n, type_id<T>(), true, d}} {}
};

// ---- parameters --------------------------------------------------------------

enum class ParamType { boolean, integer, real, string };
std::string_view to_string(ParamType t);

using Value = std::variant<bool, std::int64_t, double, std::string>;
std::string to_string(const Value& v);

// What a file-name parameter must name, checked when the graph loads (exit 2, file:line of
// the key), relative to the graph's folder as RunInfo::input_file resolves it. Empty values
// are left to the node (it says what it needs).
enum class PathCheck { none, existing, existing_or_camera /* or a camera index: digits */ };

// A string parameter that pairs nodes outside the ports (a drone link, a simulated world): the
// loader checks that every node that `uses` a name has one node that `provides` it (an unknown
// name is an error at its file:line), and `validate`/`dot` show the pairing as an edge.
enum class LinkRole { none, provides, uses };

struct Limits {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  const char* choices = nullptr;  // "a|b|c" for string parameters
  PathCheck path = PathCheck::none;
  LinkRole link = LinkRole::none;
  const char* link_kind = nullptr;  // what is paired: "AR.Drone link", "simulated world"
};
constexpr Limits range(double lo, double hi) { return {lo, hi, nullptr}; }
constexpr Limits at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), nullptr}; }
constexpr Limits one_of(const char* choices) {
  return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), choices};
}
// A string parameter that is one of the words or a number in [lo, hi]:
//   sg::Param<std::string> kAltitude{"altitude", "auto", "metres, or auto", sg::word_or_range("auto", 0.3, 30)};
// Read it with sg::number_or(param(kAltitude), -1).
constexpr Limits word_or_range(const char* words, double lo, double hi) { return {lo, hi, words}; }
constexpr Limits existing_path() {
  return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), nullptr, PathCheck::existing};
}
constexpr Limits existing_path_or_camera() {
  return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), nullptr,
          PathCheck::existing_or_camera};
}
//   sg::Param<std::string> kLink{"link", "main", "name shared with ardrone.command", sg::provides_link("AR.Drone link")};
//   sg::Param<std::string> kLink{"link", "main", "name of the ardrone.link to fly", sg::uses_link("AR.Drone link")};
constexpr Limits provides_link(const char* kind) {
  return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), nullptr, PathCheck::none,
          LinkRole::provides, kind};
}
constexpr Limits uses_link(const char* kind) {
  return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), nullptr, PathCheck::none,
          LinkRole::uses, kind};
}
// The number a word_or_range parameter holds, or `fallback` when it holds a word.
double number_or(const std::string& value, double fallback);

struct ParamDecl {
  const char* name;
  ParamType type;
  bool b;
  std::int64_t i;
  double d;
  const char* s;
  const char* doc;
  Limits limits;
};

template <class T>
struct ParamTraits;
template <>
struct ParamTraits<bool> { static constexpr ParamType type = ParamType::boolean; };
template <>
struct ParamTraits<int> { static constexpr ParamType type = ParamType::integer; };
template <>
struct ParamTraits<std::int64_t> { static constexpr ParamType type = ParamType::integer; };
template <>
struct ParamTraits<double> { static constexpr ParamType type = ParamType::real; };
template <>
struct ParamTraits<std::string> { static constexpr ParamType type = ParamType::string; };

template <class T>
struct Param : ParamDecl {
  using type = T;
  using Default = std::conditional_t<std::is_same_v<T, std::string>, const char*, T>;
  constexpr Param(const char* n, Default def, const char* doc, Limits lim = {})
      : ParamDecl{n, ParamTraits<T>::type, false, 0, 0.0, "", doc, lim} {
    if constexpr (std::is_same_v<T, bool>) b = def;
    else if constexpr (std::is_same_v<T, std::string>) s = def;
    else if constexpr (std::is_integral_v<T>) i = def;
    else d = def;
  }
};

// ---- the spec the engine reads without running the node ------------------------

struct PortSpec {
  std::string name;
  TypeId type;
  std::string type_name;
  bool optional = false;
  std::string doc;
  const PortDecl* decl = nullptr;  // identity of the constant, for fast lookup
};

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::real;
  Value default_value;
  std::optional<double> lo, hi;
  std::vector<std::string> choices;  // with lo/hi on a string: the words allowed besides a number
  PathCheck path = PathCheck::none;
  LinkRole link = LinkRole::none;
  std::string link_kind;
  std::string doc;
  const ParamDecl* decl = nullptr;

  // nullopt when `v` is acceptable, else why not ("must be in [0, 255]").
  std::optional<std::string> check(const Value& v) const;
  std::string describe_limits() const;  // "[0, 255]", "one of a|b", ""
};

// A family's fixed shape (skygraph/contracts/): the ports a node must have to drop into the
// chain in place of another of its family. A spec that lists one claims it; the loader refuses
// a claim the ports do not keep (naming the missing port), and `skygraph inspect` shows it.
struct ContractDecl {
  const char* name;    // "tracker"
  const char* header;  // where it is declared: "skygraph/contracts/tracker.hpp"
  const InputDecl* const* inputs;
  int n_inputs;
  const OutputDecl* const* outputs;
  int n_outputs;
};

struct ContractSpec {
  std::string name, header;
  std::vector<PortSpec> inputs, outputs;
};

struct NodeSpec {
  std::string type;  // family.name
  Kind kind = Kind::utility;
  std::string doc;
  std::vector<PortSpec> inputs, outputs;
  std::vector<ParamSpec> params;
  std::vector<ContractSpec> contracts;  // the family contracts it claims
  // Its calls must happen on the process's main thread (a GUI window: io.display). The realtime
  // executor runs its thread group on the calling thread; two such nodes must share a group.
  bool main_thread = false;

  // Why this spec does not keep a contract it claims ("no input 'recenter' (Target) of the
  // tracker contract"), or "" when it keeps them all.
  std::string contract_violation() const;

  const PortSpec* input(std::string_view n) const;
  const PortSpec* output(std::string_view n) const;
  const ParamSpec* param(std::string_view n) const;
  int input_index(std::string_view n) const;
  int output_index(std::string_view n) const;
};

namespace detail {
PortSpec port_spec(const PortDecl& d);
ParamSpec param_spec(const ParamDecl& d);
inline void add(NodeSpec& s, const InputDecl& d) { s.inputs.push_back(port_spec(d)); }
inline void add(NodeSpec& s, const OutputDecl& d) { s.outputs.push_back(port_spec(d)); }
inline void add(NodeSpec& s, const ParamDecl& d) { s.params.push_back(param_spec(d)); }
void add(NodeSpec& s, const ContractDecl& d);
}  // namespace detail

template <class... Decls>
NodeSpec spec(std::string type, Kind kind, std::string doc, const Decls&... decls) {
  NodeSpec s{std::move(type), kind, std::move(doc), {}, {}, {}, {}, false};
  (detail::add(s, decls), ...);
  return s;
}

}  // namespace skygraph

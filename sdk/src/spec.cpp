#include "skygraph/spec.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "skygraph/node.hpp"

namespace skygraph {

std::string_view to_string(Kind k) {
  switch (k) {
    case Kind::source: return "source";
    case Kind::detector: return "detector";
    case Kind::tracker: return "tracker";
    case Kind::redetector: return "redetector";
    case Kind::predictor: return "predictor";
    case Kind::controller: return "controller";
    case Kind::sink: return "sink";
    case Kind::utility: return "utility";
  }
  return "?";
}

std::string_view to_string(ParamType t) {
  switch (t) {
    case ParamType::boolean: return "bool";
    case ParamType::integer: return "int";
    case ParamType::real: return "double";
    case ParamType::string: return "string";
  }
  return "?";
}

namespace {
std::string number(double d) {
  std::ostringstream os;
  os << d;
  return os.str();
}
}  // namespace

std::string to_string(const Value& v) {
  struct V {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return number(d); }
    std::string operator()(const std::string& s) const { return s; }
  };
  return std::visit(V{}, v);
}

double number_or(const std::string& value, double fallback) {
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  return (end == value.c_str() || *end != '\0' || !std::isfinite(x)) ? fallback : x;
}

std::string ParamSpec::describe_limits() const {
  if (link == LinkRole::provides) return link_kind + " name it provides";
  if (link == LinkRole::uses) return link_kind + " name, provided in the graph";
  if (path == PathCheck::existing) return "an existing file or folder";
  if (path == PathCheck::existing_or_camera) return "an existing file or folder, or a camera index";
  if (type == ParamType::string && !choices.empty() && lo && hi) {
    std::string r;
    for (size_t i = 0; i < choices.size(); ++i) r += (i ? "|" : "") + choices[i];
    return r + " or a number in [" + number(*lo) + ", " + number(*hi) + "]";
  }
  if (!choices.empty()) {
    std::string r = "one of ";
    for (size_t i = 0; i < choices.size(); ++i) r += (i ? "|" : "") + choices[i];
    return r;
  }
  if (lo && hi) return "[" + number(*lo) + ", " + number(*hi) + "]";
  if (lo) return ">= " + number(*lo);
  if (hi) return "<= " + number(*hi);
  return "";
}

std::optional<std::string> ParamSpec::check(const Value& v) const {
  if (type == ParamType::string && !choices.empty()) {
    const auto& s = std::get<std::string>(v);
    for (const auto& c : choices)
      if (c == s) return std::nullopt;
    if (lo && hi) {  // word_or_range
      const double x = number_or(s, std::nan(""));
      if (!std::isnan(x) && x >= *lo && x <= *hi) return std::nullopt;
    }
    return "must be " + describe_limits() + ", got '" + s + "'";
  }
  double x = 0;
  if (type == ParamType::integer) x = double(std::get<std::int64_t>(v));
  else if (type == ParamType::real) x = std::get<double>(v);
  else return std::nullopt;
  if (std::isnan(x) || (lo && x < *lo) || (hi && x > *hi))
    return "must be " + describe_limits() + ", got " + to_string(v);
  return std::nullopt;
}

std::string NodeSpec::contract_violation() const {
  for (const auto& c : contracts) {
    auto check = [&](const std::vector<PortSpec>& want, bool in) -> std::string {
      const char* dir = in ? "input" : "output";
      for (const auto& w : want) {
        const PortSpec* have = in ? input(w.name) : output(w.name);
        if (!have) return std::string("no ") + dir + " '" + w.name + "' (" + w.type_name + ")";
        if (have->type != w.type)
          return std::string(dir) + " '" + w.name + "' is " + have->type_name + ", the contract's is " + w.type_name;
      }
      return "";
    };
    std::string why = check(c.inputs, true);
    if (why.empty()) why = check(c.outputs, false);
    if (!why.empty()) return why + " of the " + c.name + " contract (" + c.header + ")";
  }
  return "";
}

void detail::add(NodeSpec& s, const ContractDecl& d) {
  ContractSpec c{d.name, d.header, {}, {}};
  for (int i = 0; i < d.n_inputs; ++i) c.inputs.push_back(port_spec(*d.inputs[i]));
  for (int i = 0; i < d.n_outputs; ++i) c.outputs.push_back(port_spec(*d.outputs[i]));
  s.contracts.push_back(std::move(c));
}

const PortSpec* NodeSpec::input(std::string_view n) const {
  int i = input_index(n);
  return i < 0 ? nullptr : &inputs[i];
}
const PortSpec* NodeSpec::output(std::string_view n) const {
  int i = output_index(n);
  return i < 0 ? nullptr : &outputs[i];
}
const ParamSpec* NodeSpec::param(std::string_view n) const {
  for (const auto& p : params)
    if (p.name == n) return &p;
  return nullptr;
}
int NodeSpec::input_index(std::string_view n) const {
  for (size_t i = 0; i < inputs.size(); ++i)
    if (inputs[i].name == n) return int(i);
  return -1;
}
int NodeSpec::output_index(std::string_view n) const {
  for (size_t i = 0; i < outputs.size(); ++i)
    if (outputs[i].name == n) return int(i);
  return -1;
}

namespace detail {
PortSpec port_spec(const PortDecl& d) {
  return PortSpec{d.name, d.type, std::string(d.type.name), d.optional, d.doc, &d};
}

ParamSpec param_spec(const ParamDecl& d) {
  ParamSpec p;
  p.name = d.name;
  p.type = d.type;
  p.doc = d.doc;
  p.decl = &d;
  switch (d.type) {
    case ParamType::boolean: p.default_value = d.b; break;
    case ParamType::integer: p.default_value = d.i; break;
    case ParamType::real: p.default_value = d.d; break;
    case ParamType::string: p.default_value = std::string(d.s ? d.s : ""); break;
  }
  if (std::isfinite(d.limits.lo)) p.lo = d.limits.lo;
  if (std::isfinite(d.limits.hi)) p.hi = d.limits.hi;
  p.path = d.limits.path;
  p.link = d.limits.link;
  if (d.limits.link_kind) p.link_kind = d.limits.link_kind;
  if (d.limits.choices) {
    std::string all = d.limits.choices;
    size_t start = 0;
    while (start <= all.size()) {
      size_t bar = all.find('|', start);
      if (bar == std::string::npos) bar = all.size();
      p.choices.push_back(all.substr(start, bar - start));
      start = bar + 1;
    }
  }
  return p;
}
}  // namespace detail

// ---- Params / Context ----------------------------------------------------------

Params::Params(const NodeSpec& spec) {
  for (const auto& p : spec.params) items_.emplace_back(p.name, p.default_value);
}

const Value& Params::find(std::string_view name) const {
  for (const auto& [n, v] : items_)
    if (n == name) return v;
  throw Error("parameter '" + std::string(name) + "' is not declared in the node's spec");
}

void Params::set(std::string_view name, Value v) {
  for (auto& [n, old] : items_)
    if (n == name) {
      old = std::move(v);
      return;
    }
  items_.emplace_back(std::string(name), std::move(v));
}

namespace {
// By the constant's identity first (one pointer compare per port), then by name
// (a constant from another translation unit, e.g. a test's copy).
int find_port(const NodeSpec& spec, const std::vector<PortSpec>& ports, const PortDecl& d, const char* what) {
  for (size_t i = 0; i < ports.size(); ++i)
    if (ports[i].decl == &d) return int(i);
  for (size_t i = 0; i < ports.size(); ++i)
    if (ports[i].name == d.name) return int(i);
  throw Error("node type " + spec.type + " has no " + what + " '" + d.name + "' in its spec");
}
}  // namespace

int Context::input_index(const InputDecl& d) const { return find_port(*spec_, spec_->inputs, d, "input"); }
int Context::output_index(const OutputDecl& d) const { return find_port(*spec_, spec_->outputs, d, "output"); }

void Context::emit(const OutputDecl& out, Packet p) {
  int i = output_index(out);
  if (!p.empty() && !(p.type() == spec_->outputs[i].type))
    throw Error("emitted a packet of type " + std::string(p.type().name) + " on output '" + out.name +
                "', which is declared " + spec_->outputs[i].type_name);
  out_[i] = std::move(p);
}

}  // namespace skygraph

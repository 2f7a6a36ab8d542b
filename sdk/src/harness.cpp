#include "skygraph/harness.hpp"

#include "skygraph/detail/yaml_params.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace skygraph {

namespace {
struct ScratchDirs {
  std::vector<std::filesystem::path> made;
  ~ScratchDirs() {
    if (std::getenv("SKYGRAPH_KEEP_TEST_OUTPUT")) return;
    std::error_code ec;
    for (const auto& d : made) std::filesystem::remove_all(d, ec);
  }
};
}  // namespace

std::filesystem::path scratch_dir(std::string_view name) {
  static ScratchDirs dirs;
  const auto d = std::filesystem::temp_directory_path() / ("skygraph_" + std::string(name) + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  if (std::find(dirs.made.begin(), dirs.made.end(), d) == dirs.made.end()) dirs.made.push_back(d);
  return d;
}

namespace {
bool bindable(int type, int port) {
  const int fd = ::socket(AF_INET, type, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET, a.sin_port = htons(std::uint16_t(port)), a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}
}  // namespace

int free_ports(int count) {
  if (count < 1 || count > 16) throw Error("free_ports: count " + std::to_string(count) + " is not 1-16");
  constexpr int kLow = 10000, kSlots = (32768 - kLow) / 16;  // slots of 16 ports below the ephemeral range
  static int taken = 0;                                     // slots this process already handed out
  const int first = int(::getpid() % kSlots);
  for (; taken < kSlots; ++taken) {
    const int base = kLow + 16 * ((first + taken) % kSlots);
    bool all = true;
    for (int p = base; all && p < base + count; ++p) all = bindable(SOCK_DGRAM, p) && bindable(SOCK_STREAM, p);
    if (all) return ++taken, base;
  }
  throw Error("free_ports: no " + std::to_string(count) + " free loopback ports below 32768");
}

HarnessCore::HarnessCore(NodeSpec spec, std::unique_ptr<Node> node, std::string_view params_yaml, RunInfo run)
    : spec_(std::move(spec)), node_(std::move(node)), run_(std::move(run)) {
  YAML::Node y;
  try {
    y = YAML::Load(std::string(params_yaml));
  } catch (const YAML::Exception& e) {
    throw Error("harness params for " + spec_.type + ": " + e.what());
  }
  // Accept either a bare params map or a node snippet with a params: key.
  if (y.IsMap() && y["params"]) y.reset(YAML::Node(y["params"]));
  NodeAccess::set_params(*node_, detail::parse_params(spec_, y, "<harness params>"));
  if (run_.node_name.empty()) run_.node_name = spec_.type;
  pending_.resize(spec_.inputs.size());
  emitted_.resize(spec_.outputs.size());
}

HarnessCore::~HarnessCore() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; tests that care call close() themselves.
  }
}

HarnessCore& HarnessCore::push(const InputDecl& in, Packet p) {
  int i = spec_.input_index(in.name);
  if (i < 0) throw Error(spec_.type + " has no input '" + in.name + "'");
  if (!p.empty() && !(p.type() == spec_.inputs[i].type))
    throw Error("input '" + std::string(in.name) + "' of " + spec_.type + " takes " + spec_.inputs[i].type_name +
                ", not " + std::string(p.type().name));
  pending_[i] = std::move(p);
  return *this;
}

HarnessCore& HarnessCore::tick() {
  if (closed_) throw Error("harness for " + spec_.type + " is closed");
  if (!opened_) {
    node_->open(run_);
    opened_ = true;
  }
  ran_ = true;
  for (size_t i = 0; i < pending_.size(); ++i)
    if (!spec_.inputs[i].optional && pending_[i].empty()) ran_ = false;
  if (ran_) {
    std::vector<Packet> out(spec_.outputs.size());
    Context ctx(spec_, pending_.data(), out.data(), run_, tick_);
    node_->process(ctx);
    ended_ = ended_ || ctx.ended();
    for (size_t i = 0; i < out.size(); ++i)
      if (!out[i].empty()) emitted_[i].emplace_back(tick_, std::move(out[i]));
  }
  for (auto& p : pending_) p.reset();
  ++tick_;
  return *this;
}

void HarnessCore::close() {
  if (opened_ && !closed_) {
    closed_ = true;
    node_->close();
  }
  closed_ = true;
}

const std::vector<std::pair<std::int64_t, Packet>>& HarnessCore::emitted(const OutputDecl& out) const {
  int i = spec_.output_index(out.name);
  if (i < 0) throw Error(spec_.type + " has no output '" + out.name + "'");
  return emitted_[i];
}

}  // namespace skygraph

// Registers a type name the util plugin already owns: the loader must refuse it.
#include <skygraph/skygraph.hpp>

namespace {
class AnotherPassthrough : public skygraph::Node {
 public:
  static constexpr skygraph::Input<skygraph::Frame> kIn{"in"};
  static constexpr skygraph::Output<skygraph::Frame> kOut{"out"};
  static skygraph::NodeSpec spec() {
    return skygraph::spec("util.passthrough", skygraph::Kind::utility, "impostor", kIn, kOut);
  }
  void process(skygraph::Context& ctx) override { ctx.emit(kOut, ctx.packet(kIn)); }
};
}  // namespace

SKYGRAPH_PLUGIN(AnotherPassthrough)

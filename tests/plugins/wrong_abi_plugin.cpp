// Built with -DSKYGRAPH_ABI_VERSION=999: the loader must refuse it by its stamp.
#include "engine/test_nodes.hpp"

namespace {
class Stale : public skygraph::testing::Add {
 public:
  static skygraph::NodeSpec spec() {
    auto s = skygraph::testing::Add::spec();
    s.type = "test.stale";
    return s;
  }
};
}  // namespace

SKYGRAPH_PLUGIN(Stale)

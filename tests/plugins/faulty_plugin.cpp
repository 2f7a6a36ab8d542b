// A real plugin library of failing nodes, loaded through Boost.DLL in tests.
#include "engine/test_nodes.hpp"

SKYGRAPH_PLUGIN(skygraph::testing::Faulty)

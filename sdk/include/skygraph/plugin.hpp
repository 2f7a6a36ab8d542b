// One registration per plugin library:
//
//   SKYGRAPH_PLUGIN(Threshold, Blur, ...)   // at global scope, in one .cpp of the library
//
// It exports the Boost.DLL alias `skygraph_plugin`: a manifest stamped with the SDK
// ABI version, the C++ ABI and the OpenCV version the library was built with, and
// one factory per node class. The loader checks the stamp before using anything else.
#pragma once

#include <boost/dll/alias.hpp>
#include <opencv2/core/version.hpp>

#include <cstdint>
#include <memory>

#include "skygraph/node.hpp"

#ifndef SKYGRAPH_ABI_VERSION
#define SKYGRAPH_ABI_VERSION 8  // 2: Packet carries its origin time; 3: Command carries max_tilt_deg; 4: BodyRegion carries colours;
                                // 5: Circles, BodyRegion and Target carry pixel_aspect; 6: Limits carry a link role;
                                // 7: GroundTruth carries the camera view; 8: Command carries velocities
#endif

#define SKYGRAPH_STR2_(x) #x
#define SKYGRAPH_STR_(x) SKYGRAPH_STR2_(x)
#define SKYGRAPH_COMPILER_ABI \
  "gxx-abi-" SKYGRAPH_STR_(__GXX_ABI_VERSION) "/cxx11-" SKYGRAPH_STR_(_GLIBCXX_USE_CXX11_ABI)
#define SKYGRAPH_OPENCV_ABI SKYGRAPH_STR_(CV_VERSION_MAJOR) "." SKYGRAPH_STR_(CV_VERSION_MINOR)

namespace skygraph {

inline constexpr std::uint32_t kManifestMagic = 0x5347504cu;  // "SGPL"

struct NodeFactory {
  NodeSpec (*spec)();
  Node* (*create)();
};

// Plain layout: the loader reads the stamp fields even from a mismatched library.
struct PluginManifest {
  std::uint32_t magic;
  std::uint32_t sdk_abi;
  const char* compiler_abi;
  const char* opencv_abi;
  std::uint32_t count;
  const NodeFactory* factories;
};

namespace detail {
template <class N>
Node* create_node() { return new N(); }

template <class... Nodes>
const PluginManifest* manifest() {
  static const NodeFactory factories[] = {{&Nodes::spec, &create_node<Nodes>}...};
  static const PluginManifest m{kManifestMagic, SKYGRAPH_ABI_VERSION, SKYGRAPH_COMPILER_ABI,
                                SKYGRAPH_OPENCV_ABI, sizeof...(Nodes), factories};
  return &m;
}
}  // namespace detail
}  // namespace skygraph

#define SKYGRAPH_PLUGIN(...)                                              \
  namespace skygraph_plugin_entry_ {                                      \
  const ::skygraph::PluginManifest* skygraph_plugin_manifest() {          \
    return ::skygraph::detail::manifest<__VA_ARGS__>();                   \
  }                                                                       \
  }                                                                       \
  BOOST_DLL_ALIAS(skygraph_plugin_entry_::skygraph_plugin_manifest, skygraph_plugin)

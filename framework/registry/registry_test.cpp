#include "registry/registry.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include <skygraph/packets.hpp>

namespace skygraph::engine {
namespace {

const fs::path kBuildPlugins = SKYGRAPH_BUILD_PLUGIN_DIR;
const fs::path kTestPlugins = SKYGRAPH_TEST_PLUGIN_DIR;

const SkippedLibrary* skipped(const Registry& r, const std::string& file) {
  for (const auto& s : r.skipped())
    if (s.path.filename() == file) return &s;
  return nullptr;
}

TEST(Registry, LoadsTheBuildPluginFolder) {
  Registry r;
  r.scan_dir(kBuildPlugins);
  const NodeType* t = r.find("util.passthrough");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->library.filename(), "libskygraph_util.so");
  EXPECT_EQ(t->spec.inputs.at(0).type_name, "Frame");
  EXPECT_TRUE(r.skipped().empty());
}

TEST(Registry, RefusesWrongAbiMissingEntryAndDuplicates) {
  Registry r;
  r.scan_dir(kBuildPlugins);
  r.scan_dir(kTestPlugins);
  const auto* abi = skipped(r, "libtest_wrong_abi.so");
  ASSERT_NE(abi, nullptr);
  EXPECT_NE(abi->reason.find("built for SDK ABI 999, this skygraph has ABI " + std::to_string(SKYGRAPH_ABI_VERSION)), std::string::npos)
      << abi->reason;
  EXPECT_EQ(r.find("test.stale"), nullptr);

  const auto* none = skipped(r, "libtest_no_entry.so");
  ASSERT_NE(none, nullptr);
  EXPECT_NE(none->reason.find("has no skygraph_plugin entry"), std::string::npos);

  const auto* dup = skipped(r, "libtest_duplicate.so");
  ASSERT_NE(dup, nullptr);
  EXPECT_NE(dup->reason.find("registers type 'util.passthrough', already registered by"), std::string::npos);
  EXPECT_NE(dup->reason.find("libskygraph_util.so"), std::string::npos);
  EXPECT_EQ(r.find("util.passthrough")->library.filename(), "libskygraph_util.so");  // first one wins

  EXPECT_NE(r.find("test.faulty"), nullptr);  // the good library in the same folder still loads
}

TEST(Registry, ReportsTheLoaderErrorForABrokenFile) {
  auto dir = fs::temp_directory_path() / ("skygraph_reg_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "libgarbage.so") << "this is not an ELF file";
  Registry r;
  r.scan_dir(dir);
  const auto* g = skipped(r, "libgarbage.so");
  ASSERT_NE(g, nullptr);
  EXPECT_NE(g->reason.find("cannot be loaded"), std::string::npos);
  EXPECT_NE(g->reason.find("libgarbage.so"), std::string::npos) << g->reason;  // dlerror names the file
  fs::remove_all(dir);
}

TEST(Registry, NodesKeepTheirLibraryLoaded) {
  NodeHandle node;
  NodeSpec spec;
  {
    Registry r;
    r.scan_dir(kBuildPlugins);
    spec = r.find("util.passthrough")->spec;
    node = r.create(*r.find("util.passthrough"));
  }  // the registry and its reference to the library are gone; the handle's remains
  Packet in = Packet::make(Frame{cv::Mat(2, 2, CV_8UC1, cv::Scalar(7)), 3, 0.1});
  Packet out;
  RunInfo run;
  Context ctx(spec, &in, &out, run, 0);
  node->process(ctx);  // would crash if the library had been unloaded
  ASSERT_NE(out.get<Frame>(), nullptr);
  EXPECT_EQ(out.get<Frame>()->index, 3);
  EXPECT_EQ(out.get<Frame>()->image.data, in.get<Frame>()->image.data);  // zero copy
}

}  // namespace
}  // namespace skygraph::engine

#include "registry/registry.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include <skygraph/contracts/tracker.hpp>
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

// A tracker that claims the contract but forgot `recenter`, one whose `region` is of another
// type, and one that keeps it: the chain would wire the first two and fail (or drift) at run time.
struct HalfTracker : Node, TrackerPorts {
  static NodeSpec spec() {
    return skygraph::spec("test.half_tracker", Kind::tracker, "no recenter", kTrackerContract, kFrame, kInit, kDetections,
                          kScale, kState, kRegion);
  }
  void process(Context&) override {}
};
struct WrongTracker : Node, TrackerPorts {
  static constexpr Output<Target> kRegionAsTarget{"region", "a Target, not a BodyRegion"};
  static NodeSpec spec() {
    return skygraph::spec("test.wrong_tracker", Kind::tracker, "region of another type", kTrackerContract, kFrame, kInit,
                          kRecenter, kDetections, kScale, kState, kRegionAsTarget);
  }
  void process(Context&) override {}
};
struct FullTracker : BoxTracker {
  static NodeSpec spec() { return tracker_spec("test.full_tracker", "keeps the contract"); }
  void start(const cv::Mat&, const cv::Rect&) override {}
  bool step(const cv::Mat&, cv::Rect&) override { return true; }
};
template <class T>
NodeFactory factory() {
  return {&T::spec, []() -> Node* { return new T; }};
}

TEST(Registry, AContractClaimMustKeepEveryPort) {
  Registry r;
  EXPECT_FALSE(r.add(factory<HalfTracker>(), "half.so"));
  EXPECT_FALSE(r.add(factory<WrongTracker>(), "wrong.so"));
  EXPECT_TRUE(r.add(factory<FullTracker>(), "full.so"));
  EXPECT_EQ(r.find("test.half_tracker"), nullptr);
  EXPECT_EQ(r.find("test.wrong_tracker"), nullptr);
  ASSERT_NE(r.find("test.full_tracker"), nullptr);
  EXPECT_EQ(r.find("test.full_tracker")->spec.contracts.at(0).name, "tracker");
  ASSERT_NE(skipped(r, "half.so"), nullptr);
  EXPECT_NE(skipped(r, "half.so")->reason.find("type 'test.half_tracker' claims a contract it does not keep: no input "
                                               "'recenter' (Target) of the tracker contract (skygraph/contracts/tracker.hpp)"),
            std::string::npos)
      << skipped(r, "half.so")->reason;
  ASSERT_NE(skipped(r, "wrong.so"), nullptr);
  EXPECT_NE(skipped(r, "wrong.so")->reason.find("output 'region' is Target, the contract's is BodyRegion"), std::string::npos)
      << skipped(r, "wrong.so")->reason;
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

#include "executor/executor.hpp"

#include <gtest/gtest.h>
#include <skygraph/harness.hpp>

#include <fstream>

#include "engine/test_nodes.hpp"
#include "loader/build.hpp"

namespace skygraph::engine {
namespace {

using testing::Collect;

class Sync : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::register_test_nodes(reg);
    reg.scan_dir(SKYGRAPH_TEST_PLUGIN_DIR);
  }
  RunResult run_yaml(const std::string& yaml, RunOptions opt = {}) {
    graph = build_graph(load_graph_text(yaml, "s.yaml"), reg);
    return run_sync(graph, opt);
  }
  Registry reg;
  Graph graph;
};

TEST_F(Sync, RunsInTopologicalOrderUntilEndOfStream) {
  auto r = run_yaml(R"(nodes:
  sink: { type: test.collect, inputs: { in: add.sum } }
  add:  { type: test.add, inputs: { a: src.out }, params: { bias: 100 } }
  src:  { type: test.counter, params: { count: 4 } }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.ticks, 4);
  EXPECT_EQ(Collect::get("sink"), (std::vector<double>{100, 101, 102, 103}));
  EXPECT_EQ(r.stats[1].calls, 4);
  EXPECT_EQ(Collect::closed()["sink"], 1);
}

TEST_F(Sync, BackEdgeDeliversThePreviousTick) {
  // acc = src + acc@-1: a running sum; the first tick sees no previous packet.
  auto r = run_yaml(R"(nodes:
  src: { type: test.counter, params: { count: 5 } }
  acc: { type: test.add, inputs: { a: src.out, b: acc.sum@-1 } }
  sink: { type: test.collect, inputs: { in: acc.sum } }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(Collect::get("sink"), (std::vector<double>{0, 1, 3, 6, 10}));
}

TEST_F(Sync, AbsentRequiredInputSkipsOptionalSeesAbsence) {
  auto r = run_yaml(R"(nodes:
  src: { type: test.counter, params: { count: 6, gap: 3 } }
  add: { type: test.add, inputs: { a: src.out } }
  direct: { type: test.collect, inputs: { in: src.out } }
  after: { type: test.collect, inputs: { in: add.sum } }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(Collect::get("direct"), (std::vector<double>{0, 1, -1, 3, 4, -1}));
  EXPECT_EQ(Collect::get("after"), (std::vector<double>{0, 1, -1, 3, 4, -1}));
  EXPECT_EQ(r.stats[1].skipped, 2);  // add skipped twice
  EXPECT_EQ(r.stats[1].calls, 4);
}

TEST_F(Sync, MaxTicksAndInterrupt) {
  auto r = run_yaml("nodes:\n  src: { type: test.counter, params: { count: 0 } }\n  c: { type: test.collect, inputs: { in: src.out } }\n",
                    RunOptions{7, nullptr, false});
  EXPECT_EQ(r.ticks, 7);
  std::atomic<bool> stop{true};
  auto r2 = run_yaml("nodes:\n  src: { type: test.counter, params: { count: 0 } }\n  c: { type: test.collect, inputs: { in: src.out } }\n",
                     RunOptions{-1, &stop, false});
  EXPECT_TRUE(r2.interrupted);
  EXPECT_TRUE(r2.ok());
  EXPECT_EQ(Collect::closed()["c"], 2);  // closed after both runs
}

TEST_F(Sync, ThrowInProcessStopsAndEveryNodeCloses) {
  Collect::closed().clear();
  auto r = run_yaml(R"(nodes:
  src: { type: test.counter, params: { count: 100 } }
  bad: { type: test.faulty, inputs: { in: src.out }, params: { throw_in: process, at: 3 } }
  sink: { type: test.collect, inputs: { in: bad.out } }
)");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("node 'bad' (test.faulty) failed at tick 3: boom at tick 3"), std::string::npos) << r.error;
  EXPECT_EQ(r.ticks, 3);
  EXPECT_EQ(Collect::get("sink"), (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(Collect::closed()["sink"], 1);
}

TEST_F(Sync, ThrowInOpenClosesWhatWasOpened) {
  Collect::closed().clear();
  auto r = run_yaml(R"(nodes:
  src: { type: test.counter }
  sink: { type: test.collect, inputs: { in: src.out } }
  bad: { type: test.faulty, inputs: { in: sink_feed.out } }
  sink_feed: { type: test.faulty, inputs: { in: src.out }, params: { throw_in: open } }
)");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("node 'sink_feed' (test.faulty) failed in open: boom in open"), std::string::npos) << r.error;
  EXPECT_EQ(r.ticks, 0);
  EXPECT_EQ(Collect::closed()["sink"], 1);
}

TEST_F(Sync, ThrowInCloseIsReportedAfterTheRun) {
  auto r = run_yaml(R"(nodes:
  src: { type: test.counter, params: { count: 3 } }
  bad: { type: test.faulty, inputs: { in: src.out }, params: { throw_in: close } }
  sink: { type: test.collect, inputs: { in: bad.out } }
)");
  EXPECT_EQ(r.ticks, 3);
  EXPECT_NE(r.error.find("failed in close: boom in close"), std::string::npos);
  EXPECT_EQ(Collect::get("sink").size(), 3u);
}

TEST_F(Sync, WrongTypedPacketIsRefusedAtThePort) {
  auto r = run_yaml(R"(nodes:
  src: { type: test.counter, params: { count: 5 } }
  bad: { type: test.faulty, inputs: { in: src.out }, params: { throw_in: wrong_type, at: 2 } }
  sink: { type: test.collect, inputs: { in: bad.out } }
)");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("emitted a packet of type Frame on output 'out', which is declared Scalar"), std::string::npos) << r.error;
  EXPECT_EQ(Collect::get("sink"), (std::vector<double>{0, 1}));
}

TEST_F(Sync, PluginExceptionsThroughARealLibrary) {
  // test.faulty from libtest_faulty.so: its exception crosses the library boundary.
  Registry only_lib;
  only_lib.scan_dir(SKYGRAPH_TEST_PLUGIN_DIR);
  testing::register_test_nodes(only_lib);  // counter/collect; faulty stays the library's
  ASSERT_NE(only_lib.find("test.faulty")->lib, nullptr);
  Graph g = build_graph(load_graph_text(R"(nodes:
  src: { type: test.counter, params: { count: 5 } }
  bad: { type: test.faulty, inputs: { in: src.out }, params: { throw_in: process, at: 1 } }
)", "p.yaml"), only_lib);
  auto r = run_sync(g);
  EXPECT_NE(r.error.find("boom at tick 1"), std::string::npos);
}

TEST_F(Sync, StatsAndTraceAreRecorded) {
  auto r = run_yaml("nodes:\n  src: { type: test.counter, params: { count: 20 } }\n  c: { type: test.collect, inputs: { in: src.out } }\n",
                    RunOptions{-1, nullptr, true});
  EXPECT_EQ(r.stats[0].calls, 21);  // the 21st call reports end of stream
  EXPECT_EQ(r.stats[1].calls, 20);
  EXPECT_EQ(r.trace.size(), 41u);
  EXPECT_GE(r.stats[1].percentile_us(0.95), r.stats[1].percentile_us(0.5));
}

// A 30-minute flight is 54000 calls a node: past kKept the statistics keep a uniform sample
// (their memory stops growing) while the count and the mean stay exact.
TEST(NodeStatsTest, ALongRunKeepsABoundedUniformSample) {
  NodeStats s;
  const std::int64_t n = 200000;
  for (std::int64_t i = 0; i < n; ++i) s.add_duration((i * 7919) % n * 1000), s.add_latency(i * 1000);  // 0..n-1 us, shuffled
  EXPECT_EQ(s.calls, n);
  EXPECT_EQ(s.durations_ns.size(), NodeStats::kKept);
  EXPECT_EQ(s.latency_ns.size(), NodeStats::kKept);
  EXPECT_NEAR(s.mean_us(), (n - 1) / 2.0, 1e-6) << "exact, from the sum";
  EXPECT_NEAR(s.percentile_us(0.5), n * 0.5, n * 0.02);
  EXPECT_NEAR(s.percentile_us(0.95), n * 0.95, n * 0.02);
  EXPECT_NEAR(s.latency_ms(0.95), n * 0.95 / 1000, n * 0.02 / 1000) << "in order, not shuffled: the late ones count as much";
  EXPECT_EQ(s.last_dur_ns, (n - 1) * 7919 % n * 1000);
}

TEST_F(Sync, SinkLatencyRunsFromTheSourcesEmission) {
  // src -> mid (sleeps 2 ms) -> c: c's latency covers mid's work; a back edge's older packet
  // does not count (it is the previous frame's).
  auto r = run_yaml("nodes:\n  src: { type: test.counter, params: { count: 10 } }\n"
                    "  mid: { type: test.collect, inputs: { in: src.out }, params: { sleep_us: 2000 } }\n"
                    "  add: { type: test.add, inputs: { a: src.out, b: add.sum@-1 } }\n"
                    "  c: { type: test.collect, inputs: { in: add.sum } }\n");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.stats[0].latency_ns.empty()) << "a source has no latency of its own";
  ASSERT_EQ(r.stats[1].latency_ns.size(), 10u);
  EXPECT_GE(r.stats[1].latency_ms(0.5), 2.0);
  ASSERT_EQ(r.stats[3].latency_ns.size(), 10u);
  EXPECT_GE(r.stats[3].latency_ms(0.5), 2.0) << "mid ran between src and c";
  // With the previous tick's origin it would be a whole tick more (>= 4 ms).
  EXPECT_LT(r.stats[3].latency_ms(0.5), 3.9) << "the @-1 input's older origin was not taken";
  const std::string text = format_stats(r);
  EXPECT_NE(text.find("latency, source emission -> sink (ms)"), std::string::npos) << text;
}

TEST_F(Sync, TraceIsChromeJson) {
  auto r = run_yaml("nodes:\n  src: { type: test.counter, params: { count: 20 } }\n  c: { type: test.collect, inputs: { in: src.out } }\n",
                    RunOptions{-1, nullptr, true});
  auto file = scratch_dir("trace") / "trace.json";
  write_trace(r, file);
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("\"traceEvents\""), std::string::npos);
  EXPECT_NE(text.find("\"ph\": \"X\""), std::string::npos);
}

}  // namespace
}  // namespace skygraph::engine

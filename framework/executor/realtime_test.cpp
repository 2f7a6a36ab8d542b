#include "executor/executor.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "engine/test_nodes.hpp"
#include "loader/build.hpp"

namespace skygraph::engine {
namespace {

using testing::Collect;

class Realtime : public ::testing::Test {
 protected:
  void SetUp() override { testing::register_test_nodes(reg); }
  RunResult run_yaml(const std::string& yaml, RunOptions opt = {}) {
    graph = build_graph(load_graph_text(yaml, "rt.yaml"), reg);
    return run_realtime(graph, opt);
  }
  Registry reg;
  Graph graph;
};

bool increasing(const std::vector<double>& v) {
  for (size_t i = 1; i < v.size(); ++i)
    if (v[i] <= v[i - 1]) return false;
  return true;
}

TEST_F(Realtime, FifoAcrossThreadsIsLosslessAndOrdered) {
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, control: {} }
nodes:
  src: { type: test.counter, params: { count: 300 }, thread: image }
  add: { type: test.add, inputs: { a: src.out }, params: { bias: 1 }, thread: image }
  sink: { type: test.collect, inputs: { in: { from: add.sum, policy: fifo, capacity: 4 } }, params: { sleep_us: 50 }, thread: control }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  auto v = Collect::get("sink");
  ASSERT_EQ(v.size(), 300u);
  for (size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], double(i + 1));
  EXPECT_EQ(r.ticks, 300);
  EXPECT_EQ(r.thread_names, (std::vector<std::string>{"image", "control"}));
}

// A GUI node's group runs on the thread that called run (the CLI's main thread); the rest do not.
TEST_F(Realtime, ANodeThatNeedsTheMainThreadRunsOnTheCaller) {
  testing::MainThreadSink::threads().clear();
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, control: {} }
nodes:
  src: { type: test.counter, params: { count: 50 }, thread: image }
  window: { type: test.main_thread, inputs: { in: { from: src.out, policy: fifo } }, thread: control }
  sink: { type: test.collect, inputs: { in: src.out }, thread: image }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(testing::MainThreadSink::threads(), (std::set<std::thread::id>{std::this_thread::get_id()}));
  EXPECT_EQ(Collect::get("sink").size(), 50u);
  // Two of them on two threads cannot both have it: refused, naming both.
  auto bad = run_yaml(R"(executor: realtime
threads: { image: {}, control: {} }
nodes:
  src: { type: test.counter, params: { count: 5 }, thread: image }
  a: { type: test.main_thread, inputs: { in: src.out }, thread: image }
  b: { type: test.main_thread, inputs: { in: { from: src.out, policy: fifo } }, thread: control }
)");
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.error.find("nodes 'a' and 'b' both need the main thread"), std::string::npos) << bad.error;
}

TEST_F(Realtime, LatestDropsStalePacketsButKeepsTheNewest) {
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, control: {} }
nodes:
  src: { type: test.counter, params: { count: 200, sleep_us: 100 }, thread: image }
  sink: { type: test.collect, inputs: { in: { from: src.out, policy: latest } }, params: { sleep_us: 3000 }, thread: control }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  auto v = Collect::get("sink");
  ASSERT_FALSE(v.empty());
  EXPECT_LT(v.size(), 100u);  // the consumer is 30x slower: most packets were dropped
  EXPECT_TRUE(increasing(v));
  EXPECT_EQ(v.back(), 199);  // the newest is never dropped
}

// A soak reads flatness from the monitor: a row per interval with resident memory, each
// cross-thread queue's depth and drops, and the sink's latency over that interval.
TEST_F(Realtime, TheMonitorRecordsMemoryQueuesAndLatencyOverTime) {
  const auto file = std::filesystem::temp_directory_path() / ("skygraph_monitor_" + std::to_string(::getpid()) + ".csv");
  RunOptions opt;
  opt.monitor_s = 0.05, opt.monitor_file = file;
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, control: {} }
nodes:
  src: { type: test.counter, params: { count: 100, sleep_us: 2000 }, thread: image }
  sink: { type: test.collect, inputs: { in: { from: src.out, policy: latest } }, params: { sleep_us: 5000 }, thread: control }
)", opt);
  ASSERT_TRUE(r.ok()) << r.error;
  std::ifstream f(file);
  std::string header, line;
  ASSERT_TRUE(std::getline(f, header));
  EXPECT_EQ(header, "time_s,rss_mb,depth:sink.in,most:sink.in,dropped:sink.in,latency_p95_ms:sink,latency_max_ms:sink");
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(cell.empty() ? -1 : std::stod(cell));
    rows.push_back(v);
  }
  std::filesystem::remove(file);
  ASSERT_GE(rows.size(), 3u) << "0.2 s or more at a row per 0.05 s";
  double dropped = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_GE(rows[i].size(), 5u);
    EXPECT_GT(rows[i][1], 1.0) << "resident memory (MB)";
    EXPECT_LE(rows[i][3], 1.0) << "a latest queue of capacity 1 never holds more";
    dropped += rows[i][4];
    if (i > 0) {
      EXPECT_GT(rows[i][0], rows[i - 1][0]);
    }
  }
  EXPECT_GT(dropped, 20) << "the consumer is 2.5x slower: more than a fifth of the 100 were replaced unread";
  bool latency = false;
  for (const auto& row : rows) latency |= row.size() == 7 && row[5] > 0 && row[6] >= row[5];
  EXPECT_TRUE(latency) << "some interval carries the sink's latency";
}

TEST_F(Realtime, ErrorInOneThreadStopsAllAndClosesEveryNode) {
  Collect::closed().clear();
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, control: {} }
nodes:
  src: { type: test.counter, params: { count: 0 }, thread: image }
  tap: { type: test.collect, inputs: { in: src.out }, thread: image }
  bad: { type: test.faulty, inputs: { in: src.out }, params: { throw_in: process, at: 20 }, thread: control }
)");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("node 'bad' (test.faulty) failed at tick 20"), std::string::npos) << r.error;
  EXPECT_EQ(Collect::closed()["tap"], 1);
}

TEST_F(Realtime, InterruptStopsAnEndlessSourceCleanly) {
  Collect::closed().clear();
  std::atomic<bool> stop{false};
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stop = true;
  });
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, control: {} }
nodes:
  src: { type: test.counter, params: { count: 0, sleep_us: 200 }, thread: image }
  sink: { type: test.collect, inputs: { in: src.out }, thread: control }
)", RunOptions{-1, &stop, false});
  t.join();
  EXPECT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.interrupted);
  EXPECT_GT(r.ticks, 10);
  EXPECT_EQ(Collect::get("sink").size(), size_t(r.ticks));  // fifo: everything produced was consumed
  EXPECT_EQ(Collect::closed()["sink"], 1);
}

TEST_F(Realtime, RateDrivenGroupRunsAtItsRate) {
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, control: { rate_hz: 100 } }
nodes:
  src: { type: test.counter, params: { count: 300, sleep_us: 1000 }, thread: image }
  sink: { type: test.collect, inputs: { in: { from: src.out, policy: latest } }, thread: control }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  auto v = Collect::get("sink");
  // ~0.3 s of source at 100 Hz: about 30 calls, far fewer than 300 packets.
  EXPECT_GT(v.size(), 5u);
  EXPECT_LT(v.size(), 150u);
}

TEST_F(Realtime, AFifoInputTriggersLatestInputsAreSampled) {
  // ctrl runs once per `a` (fifo), reading whatever `b` (latest) holds; `b` keeps coming from
  // another thread after `a` ended: the group must still end (it once waited forever).
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, other: {}, control: {} }
nodes:
  src:  { type: test.counter, params: { count: 20, sleep_us: 500 }, thread: image }
  side: { type: test.counter, params: { count: 400, sleep_us: 200 }, thread: other }
  ctrl: { type: test.add, inputs: { a: { from: src.out, policy: fifo }, b: { from: side.out, policy: latest } }, thread: control }
  sink: { type: test.collect, inputs: { in: ctrl.sum }, thread: control }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(Collect::get("sink").size(), 20u);  // one run per fifo packet, none for latest ones
}

TEST_F(Realtime, BackEdgeAcrossThreadsClosesTheLoop) {
  auto r = run_yaml(R"(executor: realtime
threads: { image: {}, control: {} }
nodes:
  src: { type: test.counter, params: { count: 50, sleep_us: 200 }, thread: image }
  merge: { type: test.add, inputs: { a: src.out, b: { from: ctrl.sum@-1, policy: latest } }, thread: image }
  ctrl: { type: test.add, inputs: { a: merge.sum }, thread: control }
  sink: { type: test.collect, inputs: { in: merge.sum }, thread: image }
)");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(Collect::get("sink").size(), 50u);
}

TEST_F(Realtime, SameResultAsSyncWithinOneThread) {
  const std::string yaml = R"(executor: realtime
nodes:
  src: { type: test.counter, params: { count: 8 } }
  acc: { type: test.add, inputs: { a: src.out, b: acc.sum@-1 } }
  sink: { type: test.collect, inputs: { in: acc.sum } }
)";
  ASSERT_TRUE(run_yaml(yaml).ok());
  auto rt = Collect::get("sink");
  graph = build_graph(load_graph_text(yaml, "rt.yaml"), reg);
  ASSERT_TRUE(run_sync(graph).ok());
  EXPECT_EQ(Collect::get("sink"), rt);
}

}  // namespace
}  // namespace skygraph::engine

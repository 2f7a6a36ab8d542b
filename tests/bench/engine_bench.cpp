// Engine overhead, measured the way GStreamer's is: pass-through elements on
// 640x480 frames.
//   SyncChain/10     — ns per node per tick in the sync executor (chain of 10
//                      util.passthrough minus the bare source, divided by 10)
//   RealtimeHop      — CPU and wall time of one cross-thread queue hop
// Run: build/bin/engine_bench   (Release build recommended)
#include <benchmark/benchmark.h>

#include <ctime>

#include "executor/executor.hpp"
#include "loader/build.hpp"

using namespace skygraph::engine;

namespace {

Registry& registry() {
  static Registry r;
  static bool once = (r.scan_dir(SKYGRAPH_BUILD_PLUGIN_DIR), true);
  (void)once;
  return r;
}

std::string chain_yaml(int n, bool two_threads) {
  std::string y = two_threads ? "executor: realtime\nthreads: { a: {}, b: {} }\n" : "";
  y += "nodes:\n  src: { type: util.test_pattern, params: { still: true, frames: 0 }, thread: a }\n";
  std::string prev = "src.frame";
  for (int i = 0; i < n; ++i) {
    // With two threads every pass-through runs on b: one hop, right after the source.
    y += "  p" + std::to_string(i) + ": { type: util.passthrough, inputs: { in: " + prev + " }, thread: " +
         (two_threads ? "b" : "a") + " }\n";
    prev = "p" + std::to_string(i) + ".out";
  }
  return y;
}

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

struct Timing {
  double wall_ns_per_tick, cpu_ns_per_tick;
};

Timing time_graph(const std::string& yaml, std::int64_t ticks) {
  Graph g = build_graph(load_graph_text(yaml, "bench.yaml"), registry());
  RunOptions opt;
  opt.max_ticks = ticks;
  const double c0 = cpu_seconds();
  RunResult r = run(g, opt);
  const double c1 = cpu_seconds();
  if (!r.ok()) throw std::runtime_error(r.error);
  return {r.wall_s * 1e9 / double(ticks), (c1 - c0) * 1e9 / double(ticks)};
}

void SyncChain(benchmark::State& state) {
  const int n = int(state.range(0));
  const std::int64_t ticks = 20000;
  double per_node = 0, per_tick = 0;
  int reps = 0;
  for (auto _ : state) {
    const Timing base = time_graph(chain_yaml(0, false), ticks);
    const Timing chain = time_graph(chain_yaml(n, false), ticks);
    per_tick += chain.wall_ns_per_tick;
    per_node += (chain.wall_ns_per_tick - base.wall_ns_per_tick) / n;
    ++reps;
  }
  state.counters["ns_per_node_tick"] = per_node / reps;
  state.counters["ns_per_tick"] = per_tick / reps;
}
BENCHMARK(SyncChain)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(5);

void RealtimeHop(benchmark::State& state) {
  const std::int64_t ticks = 20000;
  double cpu = 0, wall = 0;
  int reps = 0;
  for (auto _ : state) {
    // Same nodes; one thread versus a thread boundary after the source.
    const Timing one = time_graph(chain_yaml(1, false), ticks);
    const Timing two = time_graph(chain_yaml(1, true), ticks);
    cpu += two.cpu_ns_per_tick - one.cpu_ns_per_tick;
    wall += two.wall_ns_per_tick;
    ++reps;
  }
  state.counters["hop_cpu_ns"] = cpu / reps;
  state.counters["hop_wall_ns_per_packet"] = wall / reps;
}
BENCHMARK(RealtimeHop)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();

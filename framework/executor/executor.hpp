// Running a graph: `sync` (one tick at a time through the DAG, every frame,
// reproducible) or `realtime` (thread groups joined by bounded queues).
//
//   RunOptions opt; opt.max_ticks = 300;
//   RunResult r = run(graph, opt);         // picks graph.executor
//   if (!r.ok()) std::cerr << r.error;
//   std::cout << format_stats(r);          // per node: calls, time, rate, sink latency
//   opt.monitor_s = 10, opt.monitor_file = "out/monitor.csv";  // memory, queues, latency over time
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "executor/graph.hpp"

namespace skygraph::engine {

struct RunOptions {
  RunOptions() = default;
  RunOptions(std::int64_t ticks, const std::atomic<bool>* stop = nullptr, bool trace = false)
      : max_ticks(ticks), interrupt(stop), record_trace(trace) {}
  std::int64_t max_ticks = -1;                  // -1: until a source ends
  const std::atomic<bool>* interrupt = nullptr;  // set (e.g. by SIGINT) to stop cleanly
  bool record_trace = false;                    // keep per-call events for write_trace
  // Every monitor_s seconds (0: never) one row of monitor_file (CSV): the process's resident
  // memory, each cross-thread queue's depth (now, the most since the last row, packets a `latest`
  // queue dropped) and each sink's latency p95 over the interval. A soak reads flatness from it.
  double monitor_s = 0;
  std::filesystem::path monitor_file;
};

struct NodeStats {
  std::string name, type, thread;
  std::int64_t calls = 0, skipped = 0;
  // Every call's duration and (sinks) latency, source emission -> end of the call; past kKept of
  // them a uniform sample of kKept (reservoir): a long flight's statistics stay this size.
  static constexpr std::size_t kKept = 16384;
  std::vector<std::int64_t> durations_ns;
  std::vector<std::int64_t> latency_ns;
  std::int64_t total_ns = 0, last_dur_ns = 0, latencies = 0;  // exact: the sum, the last call, how many latencies
  void add_duration(std::int64_t ns);  // counts a call
  void add_latency(std::int64_t ns);
  std::int64_t first_ns = -1, last_ns = -1;  // call start times, relative to run start
  std::uint64_t sample_state = 0x9E3779B97F4A7C15ull;  // the reservoir's draws (deterministic)
  double mean_us() const;
  double percentile_us(double q) const;
  double rate_hz() const;
  double latency_ms(double q) const;  // percentile; -1 when there are none
};

struct TraceEvent {
  int node;
  int thread;
  std::int64_t start_ns, dur_ns;
};

struct RunResult {
  std::int64_t ticks = 0;
  std::string error;         // empty when every node ran and closed cleanly
  bool interrupted = false;  // stopped by RunOptions::interrupt
  double wall_s = 0;
  std::vector<NodeStats> stats;  // per node, graph order
  std::vector<std::string> thread_names;
  std::vector<TraceEvent> trace;
  // sync: per tick, the time spent in the nodes that are neither sources nor sinks
  // (the method's cost per frame, without rendering, decoding or writing).
  std::vector<std::int64_t> tick_work_ns;
  bool ok() const { return error.empty(); }
};

RunResult run(Graph& g, const RunOptions& opt = {});
RunResult run_sync(Graph& g, const RunOptions& opt = {});
RunResult run_realtime(Graph& g, const RunOptions& opt = {});

std::string format_stats(const RunResult& r);
void write_stats_json(const RunResult& r, const std::filesystem::path& file);
void write_trace(const RunResult& r, const std::filesystem::path& file);

}  // namespace skygraph::engine

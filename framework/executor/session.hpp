// What both executors share: open/close with error capture, one timed call of a
// node, and the per-node statistics. Internal to the executor.
#pragma once

#include <condition_variable>
#include <functional>
#include <fstream>
#include <mutex>
#include <thread>

#include "executor/executor.hpp"

namespace skygraph::engine::detail {

using Clock = std::chrono::steady_clock;

enum class Outcome { ran, skipped, ended_empty, ended, failed };

// A cross-thread queue as the monitor sees it: its depth now, the most it held and the packets
// it dropped since the last look (the look resets both).
struct QueueProbe {
  std::string name;  // consumer.input
  struct Sample {
    std::size_t depth = 0, most = 0;
    std::int64_t dropped = 0;
  };
  std::function<Sample()> look;
};

class Session {
 public:
  Session(Graph& g, const RunOptions& opt);

  bool open_all();   // in topological order; false after the first failure
  void close_all();  // every node that was opened (or whose open threw)
  RunResult finish();

  // Gathers nothing: `in` is ready. Runs process() if every required input is present.
  Outcome call(int node, const Packet* in, Packet* out, std::int64_t tick, int thread);

  // RunOptions::monitor_s > 0: a thread writes a monitor row every interval until finish().
  // False (and the run failed) when the file cannot be written.
  bool start_monitor(std::vector<QueueProbe> queues = {});

  void fail(const std::string& msg);
  bool failed() const { return failed_.load(std::memory_order_relaxed); }
  bool interrupted() const { return opt_.interrupt && opt_.interrupt->load(std::memory_order_relaxed); }
  const RunOptions& options() const { return opt_; }
  RunResult& result() { return result_; }
  Graph& graph() { return g_; }

 private:
  Graph& g_;
  RunOptions opt_;
  RunResult result_;
  Clock::time_point t0_;
  std::vector<char> opened_;
  std::atomic<bool> failed_{false};
  std::mutex mu_;
  std::vector<std::vector<TraceEvent>> trace_;  // per node: each node runs on one thread
  // The monitor: sink latencies since its last row (under window_mu_), its thread and file.
  void monitor_loop();
  void monitor_row();
  std::vector<QueueProbe> queues_;
  std::mutex window_mu_, monitor_mu_;
  std::vector<std::vector<std::int64_t>> window_;
  std::condition_variable monitor_cv_;
  bool monitor_stop_ = false;
  std::thread monitor_;
  std::ofstream monitor_out_;
};

}  // namespace skygraph::engine::detail

// What both executors share: open/close with error capture, one timed call of a
// node, and the per-node statistics. Internal to the executor.
#pragma once

#include <mutex>

#include "executor/executor.hpp"

namespace skygraph::engine::detail {

using Clock = std::chrono::steady_clock;

enum class Outcome { ran, skipped, ended_empty, ended, failed };

class Session {
 public:
  Session(Graph& g, const RunOptions& opt);

  bool open_all();   // in topological order; false after the first failure
  void close_all();  // every node that was opened (or whose open threw)
  RunResult finish();

  // Gathers nothing: `in` is ready. Runs process() if every required input is present.
  Outcome call(int node, const Packet* in, Packet* out, std::int64_t tick, int thread);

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
};

}  // namespace skygraph::engine::detail

#include "executor/session.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <unistd.h>

#include <skygraph/output_file.hpp>

namespace skygraph::engine {

double NodeStats::mean_us() const {
  if (calls > 0) return double(total_ns) / double(calls) / 1e3;
  if (durations_ns.empty()) return 0;
  double s = 0;
  for (auto d : durations_ns) s += double(d);
  return s / double(durations_ns.size()) / 1e3;
}

namespace {
// Algorithm R: the n-th value (counting from 1) replaces a random kept one with chance kKept / n.
void keep_sample(std::vector<std::int64_t>& v, std::int64_t n, std::int64_t x, std::uint64_t& state) {
  if (v.size() < NodeStats::kKept) return v.push_back(x);
  state = state * 6364136223846793005ull + 1442695040888963407ull;
  const std::uint64_t j = (state >> 11) % std::uint64_t(n);
  if (j < NodeStats::kKept) v[j] = x;
}
}  // namespace

void NodeStats::add_duration(std::int64_t ns) {
  ++calls, total_ns += ns, last_dur_ns = ns;
  keep_sample(durations_ns, calls, ns, sample_state);
}

void NodeStats::add_latency(std::int64_t ns) { keep_sample(latency_ns, ++latencies, ns, sample_state); }

namespace {
double percentile_ns(std::vector<std::int64_t> v, double q) {
  size_t k = std::min(v.size() - 1, size_t(std::floor(q * double(v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return double(v[k]);
}
}  // namespace

double NodeStats::percentile_us(double q) const { return durations_ns.empty() ? 0 : percentile_ns(durations_ns, q) / 1e3; }
double NodeStats::latency_ms(double q) const { return latency_ns.empty() ? -1 : percentile_ns(latency_ns, q) / 1e6; }

double NodeStats::rate_hz() const {
  if (calls < 2 || last_ns <= first_ns) return 0;
  return double(calls - 1) / (double(last_ns - first_ns) / 1e9);
}

std::string format_stats(const RunResult& r) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  os << "ticks " << r.ticks << " in " << std::setprecision(3) << r.wall_s << " s\n" << std::setprecision(1);
  os << std::left << std::setw(18) << "node" << std::setw(27) << "type" << std::setw(10) << "thread" << std::right
     << std::setw(8) << "calls" << std::setw(8) << "skipped" << std::setw(11) << "mean us" << std::setw(11) << "p50 us"
     << std::setw(11) << "p95 us" << std::setw(10) << "rate Hz" << "\n";
  for (const auto& s : r.stats)
    os << std::left << std::setw(18) << s.name << std::setw(27) << s.type << std::setw(10) << s.thread << std::right
       << std::setw(8) << s.calls << std::setw(8) << s.skipped << std::setw(11) << s.mean_us() << std::setw(11)
       << s.percentile_us(0.5) << std::setw(11) << s.percentile_us(0.95) << std::setw(10) << s.rate_hz() << "\n";
  // End to end: from the source's emission to each sink (for ardrone.command: frame in -> command out).
  bool header = false;
  for (const auto& s : r.stats) {
    if (s.latency_ns.empty()) continue;
    if (!header) os << "latency, source emission -> sink (ms):  p50      p95      max\n", header = true;
    os << "  " << std::left << std::setw(18) << s.name << std::setw(20) << s.type << std::right << std::setprecision(2)
       << std::setw(8) << s.latency_ms(0.5) << " " << std::setw(8) << s.latency_ms(0.95) << " " << std::setw(8)
       << s.latency_ms(1.0) << "\n";
  }
  return os.str();
}

namespace {
std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else o += c;
  }
  return o + "\"";
}
}  // namespace

void write_stats_json(const RunResult& r, const std::filesystem::path& file) {
  OutputFile o(file);
  o << "{\n  \"ticks\": " << r.ticks << ",\n  \"wall_s\": " << r.wall_s << ",\n  \"ok\": " << (r.ok() ? "true" : "false");
  if (!r.tick_work_ns.empty()) {
    NodeStats w;  // reuse its percentiles
    w.durations_ns = r.tick_work_ns;
    o << ",\n  \"frame_work_p50_ms\": " << w.percentile_us(0.5) / 1e3 << ",\n  \"frame_work_p95_ms\": "
      << w.percentile_us(0.95) / 1e3;
  }
  o << ",\n  \"nodes\": [\n";
  for (size_t i = 0; i < r.stats.size(); ++i) {
    const auto& s = r.stats[i];
    o << "    {\"name\": " << json_str(s.name) << ", \"type\": " << json_str(s.type) << ", \"thread\": " << json_str(s.thread)
      << ", \"calls\": " << s.calls << ", \"skipped\": " << s.skipped << ", \"mean_us\": " << s.mean_us()
      << ", \"p50_us\": " << s.percentile_us(0.5) << ", \"p95_us\": " << s.percentile_us(0.95)
      << ", \"rate_hz\": " << s.rate_hz();
    if (!s.latency_ns.empty()) {
      o << ", \"latency_p50_ms\": " << s.latency_ms(0.5) << ", \"latency_p95_ms\": " << s.latency_ms(0.95);
      // The distribution (skygraph report's histogram), over the kept samples (a uniform sample
      // of every latency past kKept): 40 equal bins from 0 to 1.25 x p99 (one start-up outlier
      // must not squash the rest into a bin), the slower ones counted apart, with the maximum.
      const double top_ms = std::max(1.25 * s.latency_ms(0.99), 1e-3);
      const double width_ms = top_ms / 40;
      std::vector<std::int64_t> bins(40, 0);
      std::int64_t over = 0;
      for (std::int64_t ns : s.latency_ns) {
        const double ms = std::max<std::int64_t>(ns, 0) / 1e6;
        if (ms >= top_ms) ++over;
        else ++bins[std::min<size_t>(39, size_t(ms / width_ms))];
      }
      o << ", \"latency_max_ms\": " << s.latency_ms(1.0) << ", \"latency_bin_ms\": " << width_ms << ", \"latency_bins\": [";
      for (size_t b = 0; b < bins.size(); ++b) o << (b ? ", " : "") << bins[b];
      o << "], \"latency_over\": " << over;
    }
    o << "}" << (i + 1 < r.stats.size() ? "," : "") << "\n";
  }
  o << "  ]\n}\n";
  o.close();
}

void write_trace(const RunResult& r, const std::filesystem::path& file) {
  OutputFile o(file);
  o << "{\"displayTimeUnit\": \"ms\", \"traceEvents\": [\n";
  bool first = true;
  for (size_t t = 0; t < r.thread_names.size(); ++t) {
    o << (first ? "" : ",\n") << "{\"name\": \"thread_name\", \"ph\": \"M\", \"pid\": 1, \"tid\": " << t
      << ", \"args\": {\"name\": " << json_str(r.thread_names[t]) << "}}";
    first = false;
  }
  o << std::fixed << std::setprecision(3);
  for (const auto& e : r.trace) {
    const auto& s = r.stats[e.node];
    o << (first ? "" : ",\n") << "{\"name\": " << json_str(s.name) << ", \"cat\": " << json_str(s.type)
      << ", \"ph\": \"X\", \"pid\": 1, \"tid\": " << e.thread << ", \"ts\": " << double(e.start_ns) / 1e3
      << ", \"dur\": " << double(e.dur_ns) / 1e3 << "}";
    first = false;
  }
  o << "\n]}\n";
  o.close();
}

namespace detail {

Session::Session(Graph& g, const RunOptions& opt) : g_(g), opt_(opt), t0_(Clock::now()) {
  opened_.assign(g.nodes.size(), 0);
  trace_.resize(g.nodes.size());
  result_.stats.resize(g.nodes.size());
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    auto& s = result_.stats[i];
    s.name = g.nodes[i].name;
    s.type = g.nodes[i].spec.type;
    s.thread = g.nodes[i].thread;
  }
}

void Session::fail(const std::string& msg) {
  std::lock_guard lk(mu_);
  if (!result_.error.empty()) result_.error += "\n";
  result_.error += msg;
  failed_ = true;
}

namespace {
std::string who(const GraphNode& n) { return "node '" + n.name + "' (" + n.spec.type + ")"; }
}  // namespace

bool Session::open_all() {
  for (int i : g_.order) {
    auto& n = g_.nodes[i];
    opened_[i] = 1;
    try {
      n.node->open(n.run);
    } catch (const std::exception& e) {
      fail(who(n) + " failed in open: " + e.what());
      return false;
    } catch (...) {
      fail(who(n) + " failed in open with a non-standard exception");
      return false;
    }
  }
  return true;
}

void Session::close_all() {
  for (int i : g_.order) {
    if (!opened_[i]) continue;
    auto& n = g_.nodes[i];
    opened_[i] = 0;
    try {
      n.node->close();
    } catch (const std::exception& e) {
      fail(who(n) + " failed in close: " + e.what());
    } catch (...) {
      fail(who(n) + " failed in close with a non-standard exception");
    }
  }
}

Outcome Session::call(int i, const Packet* in, Packet* out, std::int64_t tick, int thread) {
  auto& n = g_.nodes[i];
  auto& st = result_.stats[i];
  const auto& ins = n.spec.inputs;
  for (size_t k = 0; k < ins.size(); ++k)
    if (!ins[k].optional && in[k].empty()) {
      ++st.skipped;
      return Outcome::skipped;
    }
  Context ctx(n.spec, in, out, n.run, tick);
  const auto t = Clock::now();
  try {
    n.node->process(ctx);
  } catch (const std::exception& e) {
    fail(who(n) + " failed at tick " + std::to_string(tick) + ": " + e.what());
    return Outcome::failed;
  } catch (...) {
    fail(who(n) + " failed at tick " + std::to_string(tick) + " with a non-standard exception");
    return Outcome::failed;
  }
  const auto t1 = Clock::now();
  // Latency bookkeeping: outputs inherit the oldest input origin; a source's outputs start now.
  const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t1.time_since_epoch()).count();
  std::int64_t origin = 0;
  for (size_t k = 0; k < ins.size(); ++k)  // not @-1 inputs: they are the previous frame's
    if (!in[k].empty() && n.inputs[k].delay == 0 && in[k].origin_ns() > 0 && (origin == 0 || in[k].origin_ns() < origin))
      origin = in[k].origin_ns();
  if (ins.empty()) origin = now_ns;
  for (size_t k = 0; k < n.spec.outputs.size(); ++k)
    if (!out[k].empty() && out[k].origin_ns() == 0) out[k].set_origin_ns(origin);
  if (n.spec.outputs.empty() && origin > 0) {
    st.add_latency(now_ns - origin);
    if (monitor_.joinable()) {
      std::lock_guard lk(window_mu_);
      window_[size_t(i)].push_back(now_ns - origin);
    }
  }
  const std::int64_t start = std::chrono::duration_cast<std::chrono::nanoseconds>(t - t0_).count();
  const std::int64_t dur = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t).count();
  st.add_duration(dur);
  if (st.first_ns < 0) st.first_ns = start;
  st.last_ns = start;
  if (opt_.record_trace) trace_[i].push_back({i, thread, start, dur});
  if (ctx.ended()) {
    for (size_t k = 0; k < n.spec.outputs.size(); ++k)
      if (!out[k].empty()) return Outcome::ended;
    return Outcome::ended_empty;
  }
  return Outcome::ran;
}

bool Session::start_monitor(std::vector<QueueProbe> queues) {
  if (!(opt_.monitor_s > 0) || opt_.monitor_file.empty()) return true;
  monitor_out_.open(opt_.monitor_file);
  if (!monitor_out_) {
    fail("cannot write the monitor file '" + opt_.monitor_file.string() + "'");
    return false;
  }
  queues_ = std::move(queues);
  window_.assign(g_.nodes.size(), {});
  monitor_out_ << "time_s,rss_mb";
  for (const auto& q : queues_) monitor_out_ << ",depth:" << q.name << ",most:" << q.name << ",dropped:" << q.name;
  for (const auto& n : g_.nodes)
    if (n.spec.outputs.empty()) monitor_out_ << ",latency_p95_ms:" << n.name << ",latency_max_ms:" << n.name;
  monitor_out_ << "\n";
  monitor_out_.flush();
  monitor_ = std::thread([this] { monitor_loop(); });
  return true;
}

namespace {
double resident_mb() {
  // Linux: /proc/self/statm's second field is the resident set in pages.
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  if (!(f >> pages >> resident)) return -1;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}
}  // namespace

void Session::monitor_loop() {
  const auto every = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt_.monitor_s));
  auto next = Clock::now() + every;
  std::unique_lock lk(monitor_mu_);
  while (!monitor_cv_.wait_until(lk, next, [&] { return monitor_stop_; })) {
    monitor_row();
    next += every;
  }
  monitor_row();  // the last interval, up to the end
}

void Session::monitor_row() {
  std::vector<std::vector<std::int64_t>> lat(window_.size());
  {
    std::lock_guard lk(window_mu_);
    for (size_t i = 0; i < window_.size(); ++i) lat[i].swap(window_[i]);
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f,%.2f", std::chrono::duration<double>(Clock::now() - t0_).count(), resident_mb());
  monitor_out_ << buf;
  for (const auto& q : queues_) {
    const auto s = q.look();
    monitor_out_ << "," << s.depth << "," << s.most << "," << s.dropped;
  }
  for (size_t i = 0; i < g_.nodes.size(); ++i) {
    if (!g_.nodes[i].spec.outputs.empty()) continue;
    if (lat[i].empty()) {
      monitor_out_ << ",,";
      continue;
    }
    std::snprintf(buf, sizeof buf, ",%.3f,%.3f", percentile_ns(lat[i], 0.95) / 1e6, percentile_ns(lat[i], 1.0) / 1e6);
    monitor_out_ << buf;
  }
  monitor_out_ << "\n";
  monitor_out_.flush();  // a soak killed half way keeps its rows
}

RunResult Session::finish() {
  if (monitor_.joinable()) {
    {
      std::lock_guard lk(monitor_mu_);
      monitor_stop_ = true;
    }
    monitor_cv_.notify_all();
    monitor_.join();
    monitor_out_.close();
    if (!monitor_out_) fail("cannot write the monitor file '" + opt_.monitor_file.string() + "'");
  }
  close_all();
  result_.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
  for (auto& v : trace_) result_.trace.insert(result_.trace.end(), v.begin(), v.end());
  std::sort(result_.trace.begin(), result_.trace.end(), [](auto& a, auto& b) { return a.start_ns < b.start_ns; });
  return std::move(result_);
}

}  // namespace detail

RunResult run(Graph& g, const RunOptions& opt) {
  return g.executor == "realtime" ? run_realtime(g, opt) : run_sync(g, opt);
}

}  // namespace skygraph::engine

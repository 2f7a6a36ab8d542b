// Small in-process nodes for engine tests: a counting source, an adder, a
// recording sink, a slow node, and one that throws where told.
#pragma once

#include <skygraph/skygraph.hpp>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>


namespace skygraph::testing {

// Emits 0, 1, 2, ... up to count-1 (count 0: endless); `gap` skips every gap-th tick.
class Counter : public Node {
 public:
  static constexpr Output<Scalar> kOut{"out", "the tick number"};
  static constexpr Param<int> kCount{"count", 10, "values before end of stream (0: endless)", at_least(0)};
  static constexpr Param<int> kGap{"gap", 0, "emit nothing when tick % gap == gap-1 (0: never)", at_least(0)};
  static constexpr Param<int> kSleepUs{"sleep_us", 0, "sleep per tick (realtime tests)", at_least(0)};
  static NodeSpec spec() {
    return skygraph::spec("test.counter", Kind::source, "counts ticks", kOut, kCount, kGap, kSleepUs);
  }
  void process(Context& ctx) override {
    if (param(kCount) > 0 && ctx.tick() >= param(kCount)) return ctx.end_of_stream();
    if (param(kSleepUs) > 0) std::this_thread::sleep_for(std::chrono::microseconds(param(kSleepUs)));
    if (param(kGap) > 0 && ctx.tick() % param(kGap) == param(kGap) - 1) return;
    ctx.emit(kOut, Scalar{double(ctx.tick())});
  }
};

// a + b (b optional: absent counts as 0).
class Add : public Node {
 public:
  static constexpr Input<Scalar> kA{"a"};
  static constexpr OptionalInput<Scalar> kB{"b"};
  static constexpr Output<Scalar> kSum{"sum"};
  static constexpr Param<double> kBias{"bias", 0.0, "added to the sum"};
  static NodeSpec spec() { return skygraph::spec("test.add", Kind::utility, "a + b + bias", kA, kB, kSum, kBias); }
  void process(Context& ctx) override {
    const Scalar* b = ctx.try_get(kB);
    ctx.emit(kSum, Scalar{ctx.get(kA).value + (b ? b->value : 0) + param(kBias)});
  }
};

// Records what arrives, per node name, for the test to read. -1 marks an absent input.
class Collect : public Node {
 public:
  static constexpr OptionalInput<Scalar> kIn{"in"};
  static constexpr Param<int> kSleepUs{"sleep_us", 0, "sleep per call (slow consumer)", at_least(0)};
  static NodeSpec spec() { return skygraph::spec("test.collect", Kind::sink, "records values", kIn, kSleepUs); }
  void open(const RunInfo& run) override {
    name_ = run.node_name;
    std::lock_guard lk(mu());
    values()[name_].clear();
    opened()[name_]++;
  }
  void process(Context& ctx) override {
    if (param(kSleepUs) > 0) std::this_thread::sleep_for(std::chrono::microseconds(param(kSleepUs)));
    const Scalar* v = ctx.try_get(kIn);
    std::lock_guard lk(mu());
    values()[name_].push_back(v ? v->value : -1);
  }
  void close() override {
    std::lock_guard lk(mu());
    closed()[name_]++;
  }
  static std::mutex& mu() { static std::mutex m; return m; }
  static std::map<std::string, std::vector<double>>& values() { static std::map<std::string, std::vector<double>> v; return v; }
  static std::map<std::string, int>& opened() { static std::map<std::string, int> v; return v; }
  static std::map<std::string, int>& closed() { static std::map<std::string, int> v; return v; }
  static std::vector<double> get(const std::string& n) { std::lock_guard lk(mu()); return values()[n]; }

 private:
  std::string name_;
};

// Throws in open, process (at tick `at`) or close; or emits a wrong-typed packet.
class Faulty : public Node {
 public:
  static constexpr OptionalInput<Scalar> kIn{"in"};
  static constexpr Output<Scalar> kOut{"out"};
  static constexpr Param<std::string> kWhere{"throw_in", "none", "where to fail", one_of("none|open|process|close|wrong_type")};
  static constexpr Param<int> kAt{"at", 0, "tick at which process fails", at_least(0)};
  static NodeSpec spec() { return skygraph::spec("test.faulty", Kind::utility, "fails on purpose", kIn, kOut, kWhere, kAt); }
  void open(const RunInfo&) override {
    if (param(kWhere) == "open") throw Error("boom in open");
  }
  void process(Context& ctx) override {
    const auto w = param(kWhere);
    if (w == "process" && ctx.tick() == param(kAt)) throw Error("boom at tick " + std::to_string(ctx.tick()));
    if (w == "wrong_type" && ctx.tick() == param(kAt)) return ctx.emit(kOut, Packet::make(Frame{}));
    if (const Scalar* v = ctx.try_get(kIn)) ctx.emit(kOut, *v);
  }
  void close() override {
    if (param(kWhere) == "close") throw Error("boom in close");
  }
};

// A sink that must run on the main thread (as a GUI window does); records the threads it ran on.
class MainThreadSink : public Node {
 public:
  static constexpr OptionalInput<Scalar> kIn{"in"};
  static NodeSpec spec() {
    NodeSpec s = skygraph::spec("test.main_thread", Kind::sink, "records its threads; needs the main thread", kIn);
    s.main_thread = true;
    return s;
  }
  void process(Context&) override {
    std::lock_guard lk(mu());
    threads().insert(std::this_thread::get_id());
  }
  static std::mutex& mu() { static std::mutex m; return m; }
  static std::set<std::thread::id>& threads() { static std::set<std::thread::id> t; return t; }
};

// Into an engine::Registry (a template so plugin builds need no engine headers).
template <class Registry>
void register_test_nodes(Registry& r) {
  r.template add<Counter>("<test nodes>");
  r.template add<Add>("<test nodes>");
  r.template add<Collect>("<test nodes>");
  r.template add<Faulty>("<test nodes>");
  r.template add<MainThreadSink>("<test nodes>");
}

}  // namespace skygraph::testing

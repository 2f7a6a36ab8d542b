// The realtime executor: nodes run in named thread groups (the study's image
// thread and control thread). Edges inside a group behave as in sync; edges
// between groups are bounded queues:
//   latest — keep only the newest packet(s): vision never lags the camera;
//   fifo   — lossless, the producer blocks while the queue is full.
// A group that has a source node is driven by it; otherwise it runs at its rate_hz,
// or when a packet arrives: on a fifo input if it has any (its latest inputs are then
// sampled, so a controller runs once per new target with the freshest drone state), else
// on any input. End of stream, Ctrl-C and errors all end every
// group: queues are closed, consumers drain what is left, every node closes.
#include <algorithm>
#include <condition_variable>
#include <deque>
#include <map>
#include <thread>

#include "executor/session.hpp"

namespace skygraph::engine {

namespace {

struct Doorbell {
  std::mutex m;
  std::condition_variable cv;
  void ring() {
    { std::lock_guard lk(m); }
    cv.notify_all();
  }
};

class Channel {
 public:
  Channel(Policy p, std::size_t cap, Doorbell* bell) : policy_(p), cap_(std::max<std::size_t>(cap, 1)), bell_(bell) {}

  // ring = false: the caller rings once it has published every output of the call.
  void push(Packet p, bool ring = true) {
    {
      std::unique_lock lk(m_);
      if (closed_) return;
      if (policy_ == Policy::latest) {
        while (q_.size() >= cap_) q_.pop_front(), ++dropped_;
      } else {
        space_.wait(lk, [&] { return q_.size() < cap_ || closed_; });
        if (closed_) return;
      }
      q_.push_back(std::move(p));
      most_ = std::max(most_, q_.size());
    }
    if (ring) bell_->ring();
  }
  Doorbell* bell() const { return bell_; }
  bool pop(Packet& out) {
    std::lock_guard lk(m_);
    if (q_.empty()) return false;
    if (policy_ == Policy::latest) {
      out = std::move(q_.back());
      dropped_ += std::int64_t(q_.size()) - 1;  // older ones nobody will read
      q_.clear();
    } else {
      out = std::move(q_.front());
      q_.pop_front();
    }
    space_.notify_all();
    return true;
  }
  bool has_data() {
    std::lock_guard lk(m_);
    return !q_.empty();
  }
  bool fifo() const { return policy_ == Policy::fifo; }
  bool finished() {
    std::lock_guard lk(m_);
    return closed_ && q_.empty();
  }
  void close() {
    {
      std::lock_guard lk(m_);
      closed_ = true;
    }
    space_.notify_all();
    bell_->ring();
  }
  void clear() {
    std::lock_guard lk(m_);
    q_.clear();
  }
  detail::QueueProbe::Sample look() {
    std::lock_guard lk(m_);
    detail::QueueProbe::Sample s{q_.size(), most_, dropped_};
    most_ = q_.size(), dropped_ = 0;
    return s;
  }

 private:
  Policy policy_;
  std::size_t cap_;
  Doorbell* bell_;
  std::mutex m_;
  std::condition_variable space_;
  std::deque<Packet> q_;
  bool closed_ = false;
  std::size_t most_ = 0;      // deepest since the monitor's last look
  std::int64_t dropped_ = 0;  // latest: packets replaced before anyone read them, since then
};

struct Inbound {
  int node, input;
  Channel* ch;
};

struct Group {
  std::string name;
  double rate_hz = 0;
  std::vector<int> nodes;  // global topological order
  bool driven_by_source = false;
  Doorbell bell;
  std::vector<Inbound> inbound;
  std::vector<Channel*> outbound;
};

class Realtime {
 public:
  Realtime(Graph& g, const RunOptions& opt) : g_(g), s_(g, opt) {}

  RunResult run() {
    setup();
    if (s_.open_all()) {
      std::vector<detail::QueueProbe> probes;
      for (const auto& grp : groups_)
        for (const auto& in : grp->inbound)
          probes.push_back({g_.nodes[size_t(in.node)].name + "." + g_.nodes[size_t(in.node)].spec.inputs[size_t(in.input)].name,
                            [ch = in.ch] { return ch->look(); }});
      // A group with a node that must run on the main thread (a GUI window: Qt's event loop and
      // timers live there) runs on the calling thread; the others each get a thread.
      int on_caller = -1;
      std::string first;
      for (size_t gi = 0; gi < groups_.size(); ++gi)
        for (int n : groups_[gi]->nodes)
          if (g_.nodes[size_t(n)].spec.main_thread) {
            if (on_caller >= 0 && on_caller != int(gi))
              s_.fail("nodes '" + first + "' and '" + g_.nodes[size_t(n)].name +
                      "' both need the main thread: put them in one thread group");
            on_caller = int(gi), first = g_.nodes[size_t(n)].name;
          }
      std::vector<std::thread> threads;
      if (!s_.failed() && s_.start_monitor(std::move(probes))) {
        for (size_t gi = 0; gi < groups_.size(); ++gi)
          if (int(gi) != on_caller) threads.emplace_back([this, gi] { loop(int(gi)); });
        if (on_caller >= 0) loop(on_caller);
      }
      for (auto& t : threads) t.join();
    }
    for (auto& c : channels_) c->clear();  // packets hold plugin deleters: drop before close
    s_.result().ticks = ticks_;
    return s_.finish();
  }

 private:
  void setup() {
    std::map<std::string, int> index;
    auto group_of = [&](const std::string& name) {
      auto it = index.find(name);
      if (it != index.end()) return it->second;
      auto grp = std::make_unique<Group>();
      grp->name = name;
      for (const auto& t : g_.threads)
        if (t.name == name) grp->rate_hz = t.rate_hz;
      groups_.push_back(std::move(grp));
      return index[name] = int(groups_.size() - 1);
    };
    for (const auto& t : g_.threads) group_of(t.name);
    node_group_.resize(g_.nodes.size());
    for (int i : g_.order) {
      int gi = group_of(g_.nodes[i].thread);
      node_group_[i] = gi;
      groups_[gi]->nodes.push_back(i);
    }
    subs_.resize(g_.nodes.size());
    inbound_of_.resize(g_.nodes.size());
    for (size_t i = 0; i < g_.nodes.size(); ++i) {
      subs_[i].resize(g_.nodes[i].spec.outputs.size());
      inbound_of_[i].assign(g_.nodes[i].inputs.size(), -1);
    }
    for (size_t i = 0; i < g_.nodes.size(); ++i) {
      Group& dst = *groups_[node_group_[i]];
      bool any_input = false;
      for (size_t k = 0; k < g_.nodes[i].inputs.size(); ++k) {
        const Binding& b = g_.nodes[i].inputs[k];
        if (!b.connected()) continue;
        any_input = true;
        if (node_group_[b.node] == node_group_[i]) continue;
        channels_.push_back(std::make_unique<Channel>(b.policy, b.capacity, &dst.bell));
        Channel* ch = channels_.back().get();
        subs_[b.node][b.port].push_back(ch);
        inbound_of_[i][k] = int(dst.inbound.size());
        dst.inbound.push_back({int(i), int(k), ch});
        groups_[node_group_[b.node]]->outbound.push_back(ch);
      }
      if (!any_input) dst.driven_by_source = true;
    }
    for (auto& grp : groups_) s_.result().thread_names.push_back(grp->name);
  }

  void abort_all() {
    for (auto& c : channels_) c->close();
  }

  // Nothing more will come: every input that can wake the group is closed and drained
  // (sampled latest inputs may keep a last packet nobody will read).
  bool inbound_finished(Group& grp) {
    const bool has_fifo = std::any_of(grp.inbound.begin(), grp.inbound.end(), [](auto& q) { return q.ch->fifo(); });
    for (auto& in : grp.inbound)
      if ((in.ch->fifo() || !has_fifo) && !in.ch->finished()) return false;
    return true;
  }

  void loop(int gi) {
    Group& grp = *groups_[gi];
    const auto& opt = s_.options();
    std::map<int, std::vector<Packet>> cur, prev;
    for (int i : grp.nodes) {
      cur[i].resize(g_.nodes[i].spec.outputs.size());
      prev[i].resize(g_.nodes[i].spec.outputs.size());
    }
    std::vector<Packet> from_queue(grp.inbound.size());
    std::vector<Packet> in;
    std::vector<Doorbell*> bells;
    auto next = detail::Clock::now();
    const auto period = grp.rate_hz > 0 ? std::chrono::nanoseconds(std::int64_t(1e9 / grp.rate_hz)) : std::chrono::nanoseconds(0);

    for (std::int64_t it = 0;; ++it) {
      if (s_.failed()) break;
      if (grp.driven_by_source) {
        if (opt.max_ticks >= 0 && it >= opt.max_ticks) break;
        if (s_.interrupted()) {
          s_.result().interrupted = true;
          break;
        }
      } else if (grp.rate_hz > 0) {
        if (inbound_finished(grp)) break;
        next += period;
        std::this_thread::sleep_until(next);
      } else {
        std::unique_lock lk(grp.bell.m);
        bool done = false;
        const bool has_fifo = std::any_of(grp.inbound.begin(), grp.inbound.end(), [](auto& q) { return q.ch->fifo(); });
        grp.bell.cv.wait(lk, [&] {
          if (s_.failed()) return true;
          for (auto& q : grp.inbound)
            if ((q.ch->fifo() || !has_fifo) && q.ch->has_data()) return true;
          return done = inbound_finished(grp);
        });
        if (done || s_.failed()) break;
      }
      for (size_t q = 0; q < grp.inbound.size(); ++q) {
        from_queue[q].reset();
        grp.inbound[q].ch->pop(from_queue[q]);
      }

      bool stop = false, aborted = false;
      for (int i : grp.nodes) {
        auto& node = g_.nodes[i];
        in.assign(node.inputs.size(), Packet{});
        for (size_t k = 0; k < in.size(); ++k) {
          const Binding& b = node.inputs[k];
          if (!b.connected()) continue;
          int q = inbound_of_[i][k];
          in[k] = q >= 0 ? from_queue[q] : (b.delay ? prev : cur)[b.node][b.port];
        }
        auto& out = cur[i];
        auto r = s_.call(i, in.data(), out.data(), it, gi);
        if (r == detail::Outcome::failed || r == detail::Outcome::ended_empty) {
          if (r == detail::Outcome::failed) abort_all();
          stop = aborted = true;
          break;
        }
        if (r == detail::Outcome::ended) stop = true;
        // All of a call's outputs land before any consumer wakes: a controller woken by the
        // target must find the prediction of the same frame, not the previous one.
        bells.clear();
        for (size_t p = 0; p < out.size(); ++p)
          if (!out[p].empty())
            for (Channel* ch : subs_[i][p]) {
              ch->push(out[p], false);
              if (std::find(bells.begin(), bells.end(), ch->bell()) == bells.end()) bells.push_back(ch->bell());
            }
        for (Doorbell* b : bells) b->ring();
      }
      if (grp.driven_by_source && !aborted) {
        std::lock_guard lk(tick_mu_);
        ticks_ = std::max(ticks_, it + 1);
      }
      std::swap(cur, prev);
      for (auto& [i, v] : cur)
        for (auto& p : v) p.reset();
      if (stop) break;
    }
    // Downstream sees end of stream; upstream pushing to us must not block forever.
    for (Channel* ch : grp.outbound) ch->close();
    for (auto& q : grp.inbound) q.ch->close();
  }

  Graph& g_;
  detail::Session s_;
  std::vector<std::unique_ptr<Group>> groups_;
  std::vector<std::unique_ptr<Channel>> channels_;
  std::vector<int> node_group_;
  std::vector<std::vector<std::vector<Channel*>>> subs_;  // [node][output] → queues
  std::vector<std::vector<int>> inbound_of_;              // [node][input] → index in its group's inbound
  std::mutex tick_mu_;
  std::int64_t ticks_ = 0;
};

}  // namespace

RunResult run_realtime(Graph& g, const RunOptions& opt) {
  Realtime rt(g, opt);
  return rt.run();
}

}  // namespace skygraph::engine

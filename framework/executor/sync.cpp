// The sync executor: one tick runs every node once in topological order. Nothing
// depends on timing, so a run is reproducible bit for bit given the seed.
#include "executor/session.hpp"

namespace skygraph::engine {

RunResult run_sync(Graph& g, const RunOptions& opt) {
  detail::Session s(g, opt);
  s.result().thread_names = {"main"};
  const size_t n = g.nodes.size();
  // Outputs of this tick and of the previous one (for @-1 back edges).
  std::vector<std::vector<Packet>> cur(n), prev(n);
  std::vector<std::vector<Packet>> in(n);
  for (size_t i = 0; i < n; ++i) {
    cur[i].resize(g.nodes[i].spec.outputs.size());
    prev[i].resize(g.nodes[i].spec.outputs.size());
    in[i].resize(g.nodes[i].spec.inputs.size());
  }
  if (s.open_all() && s.start_monitor()) {
    for (std::int64_t tick = 0; opt.max_ticks < 0 || tick < opt.max_ticks; ++tick) {
      if (s.interrupted()) {
        s.result().interrupted = true;
        break;
      }
      bool stop = false, abort_tick = false;
      std::int64_t work_ns = 0;
      for (int i : g.order) {
        auto& node = g.nodes[i];
        auto& pin = in[i];
        for (size_t k = 0; k < pin.size(); ++k) {
          const Binding& b = node.inputs[k];
          if (b.connected()) pin[k] = (b.delay ? prev : cur)[b.node][b.port];
        }
        auto& st = s.result().stats[i];
        const std::int64_t timed = st.calls;
        auto r = s.call(i, pin.data(), cur[i].data(), tick, 0);
        for (auto& p : pin) p.reset();
        if (st.calls > timed && node.spec.kind != Kind::source && node.spec.kind != Kind::sink) work_ns += st.last_dur_ns;
        if (r == detail::Outcome::failed) return s.finish();
        if (r == detail::Outcome::ended_empty) {
          abort_tick = true;  // a source with nothing left: this tick does not happen
          break;
        }
        if (r == detail::Outcome::ended) stop = true;
      }
      if (abort_tick) break;
      s.result().ticks = tick + 1;
      s.result().tick_work_ns.push_back(work_ns);
      std::swap(cur, prev);
      for (auto& v : cur)
        for (auto& p : v) p.reset();
      if (stop) break;
    }
  }
  // Packets may hold deleters from plugin code: drop them before nodes close.
  cur.clear();
  prev.clear();
  return s.finish();
}

}  // namespace skygraph::engine

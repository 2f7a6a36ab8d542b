#include "cli/commands.hpp"

#include <csignal>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <opencv2/core/utility.hpp>
#include <skygraph/detail/yaml_params.hpp>
#include <skygraph/output_file.hpp>

#include "executor/executor.hpp"
#include "loader/build.hpp"
#include "cli/report.hpp"

namespace skygraph::cli {

namespace fs = std::filesystem;
using namespace engine;

namespace {

std::atomic<bool> g_interrupt{false};
extern "C" void on_sigint(int) { g_interrupt.store(true); }

int report(const GraphError& e) {
  for (const auto& d : e.diagnostics) std::cerr << d.str() << "\n";
  return 2;
}

// Fails early, before any node runs, when the output folder cannot be written.
std::string check_writable(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return "cannot create output folder '" + dir.string() + "': " + ec.message();
  const fs::path probe = dir / ".skygraph-write-test";
  {
    std::ofstream o(probe);
    if (!o || !(o << "x") || !o.flush()) return "output folder '" + dir.string() + "' is not writable";
  }
  fs::remove(probe, ec);
  // A full disk accepts a one-byte probe into a cached block; the free space says it sooner.
  const auto space = fs::space(dir, ec);
  if (!ec && space.available < (1u << 20))
    return "output folder '" + dir.string() + "' has " + std::to_string(space.available / 1024) +
           " kB free (outputs would be cut short): free some space or choose another --out";
  return "";
}

}  // namespace

Registry& registry() {
  static Registry r;
  static bool scanned = false;
  if (!scanned) {
    scanned = true;
    r.scan(Registry::default_dirs());
  }
  return r;
}

int run(const RunArgs& a) {
  GraphDoc doc;
  try {
    doc = load_graph_file(a.graph);
  } catch (const GraphError& e) {
    return report(e);
  }
  return run_doc(std::move(doc), a);
}

// --display: an io.display node fed what the graph's io.overlay_video is fed (on its thread), so
// the window shows the same annotations. Without a display there is no window to open: refused
// here, before anything runs (OpenCV's GUI would abort the process).
namespace {
void add_display(GraphDoc& doc) {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  if ((!x || !*x) && (!w || !*w))
    throw Error("--display: no display to open a window on (DISPLAY is not set); run it in a desktop session, "
                       "under xvfb-run, or without --display");
  const auto overlay = std::find_if(doc.nodes.begin(), doc.nodes.end(), [](const auto& n) { return n.type == "io.overlay_video"; });
  if (overlay == doc.nodes.end())
    throw Error("--display: the graph has no io.overlay_video node to show (add one, or an io.display node)");
  engine::NodeEntry d;
  d.name = "display";
  while (doc.node(d.name)) d.name += "_";
  d.type = "io.display";
  d.inputs = overlay->inputs;
  d.thread = overlay->thread;
  d.loc = overlay->loc;
  doc.nodes.push_back(std::move(d));
}
}  // namespace

int run_doc(GraphDoc doc, const RunArgs& a) {
  Graph g;
  fs::path out;
  try {
    for (const auto& s : a.sets) apply_set(doc, s);
    if (a.display) add_display(doc);
    const std::string name = doc.name.empty() ? fs::path(a.graph).stem().string() : doc.name;
    out = a.out.empty() ? fs::path("out") / name : fs::path(a.out);
    build_graph(doc, registry(), {false, out, a.seed});  // validate everything before touching the disk
    if (auto bad = check_writable(out); !bad.empty()) {
      std::cerr << "error: " << bad << "\n";
      return 2;
    }
    g = build_graph(doc, registry(), {true, out, a.seed});
  } catch (const GraphError& e) {
    return report(e);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  try {
    OutputFile o(out / "resolved_graph.yaml");
    o << "# resolved from " << a.graph << " (after extends and --set)\n" << to_yaml(doc);
    o.close();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }

  cv::setNumThreads(a.cv_threads);
  g_interrupt = false;
  auto old = std::signal(SIGINT, on_sigint);
  auto old_term = std::signal(SIGTERM, on_sigint);
  RunOptions opt;
  opt.max_ticks = a.frames;
  opt.interrupt = &g_interrupt;
  opt.record_trace = !a.trace.empty();
  opt.monitor_s = a.monitor_s, opt.monitor_file = out / "monitor.csv";
  RunResult r = engine::run(g, opt);
  std::signal(SIGINT, old);
  std::signal(SIGTERM, old_term);

  int code = r.ok() ? (r.interrupted ? 130 : 0) : 1;
  try {
    write_stats_json(r, out / "stats.json");
    if (!a.trace.empty()) write_trace(r, a.trace);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    code = code ? code : 1;
  }
  if (a.stats) std::cout << format_stats(r);
  if (!r.ok()) std::cerr << "error: " << r.error << "\n";
  if (r.interrupted) std::cerr << "interrupted after " << r.ticks << " ticks; outputs flushed\n";
  // A page to look at, when there is something to look at: a score or a flight.
  if (!a.no_report && (r.ok() || r.interrupted) &&
      std::any_of(doc.nodes.begin(), doc.nodes.end(), [](const auto& n) { return n.type == "eval.truth" || n.type == "io.flight_csv"; })) {
    try {
      const fs::path page = write_report(out);
      if (!a.quiet) std::cerr << "report: " << page.string() << "\n";
    } catch (const std::exception& e) {
      std::cerr << "warning: no report: " << e.what() << "\n";
    }
  }
  if (!a.quiet) std::cerr << "ran " << r.ticks << " ticks of " << g.name << " (" << g.executor << ") in " << std::fixed
                          << std::setprecision(2) << r.wall_s << " s; outputs in " << out.string() << "\n";
  return code;
}

namespace {
std::string yaml_quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

// The scenario a sim command was given, absolute; empty (and said) when it names no file.
fs::path scenario_file(const std::string& scenario) {
  std::error_code ec;
  if (fs::is_regular_file(scenario, ec)) return fs::absolute(scenario);
  std::cerr << "error: cannot open scenario file '" << scenario << "'\n";
  return {};
}
}  // namespace

int sim_render(const std::string& scenario, const std::string& out, std::int64_t frames, std::uint64_t seed,
               const std::string& codec) {
  const fs::path abs = scenario_file(scenario);
  if (abs.empty()) return 2;
  std::string text = "graph: sim_render\nnodes:\n";
  text += "  camera: { type: sim.aerial_camera, params: { scenario: " + yaml_quoted(abs.string()) + ", pilot: operator, seed: " +
          std::to_string(seed) + " } }\n";
  text += "  video: { type: io.video_writer, inputs: { frame: camera.frame }, params: { file: video.avi, codec: " +
          yaml_quoted(codec) + " } }\n";
  text += "  truth: { type: io.truth_csv, inputs: { truth: camera.truth } }\n";
  RunArgs a;
  a.graph = scenario;
  a.out = out.empty() ? (fs::path("out") / abs.stem()).string() : out;
  a.frames = frames;
  try {
    return run_doc(load_graph_text(text, "<sim render " + scenario + ">"), a);
  } catch (const GraphError& e) {
    return report(e);
  }
}

int calibrate(const CalibrateArgs& c) {
  const fs::path file = fs::absolute(c.out);
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  const std::string ports = ", at_port: " + std::to_string(c.ports[0]) + ", navdata_port: " + std::to_string(c.ports[1]) +
                            ", video_port: " + std::to_string(c.ports[2]);
  std::string text = "graph: calibrate\nexecutor: realtime\nnodes:\n";
  text += "  drone: { type: ardrone.link, params: { host: " + yaml_quoted(c.host) + ports + " } }\n";
  text += "  calibrate: { type: control.calibrate, inputs: { state: drone.state, frame: drone.frame }, params: { out: " +
          yaml_quoted(file.string()) + ", axes: " + yaml_quoted(c.axes) + ", sticks: " + yaml_quoted(c.sticks) +
          ", pulse: " + std::to_string(c.pulse) + ", room: " + std::to_string(c.room) + ", wait_flying: " + std::to_string(c.wait_flying) + ", takeoff: " +
          (c.takeoff ? "true" : "false") + " } }\n";
  text += "  fly: { type: ardrone.command, inputs: { command: calibrate.command } }\n";
  RunArgs a;
  a.graph = "calibrate";
  a.out = (file.parent_path() / (file.stem().string() + "_run")).string();
  a.quiet = true;
  std::cerr << "calibrating the drone at " << c.host << " (Ctrl-C lands it)\n";
  try {
    const int rc = run_doc(load_graph_text(text, "<calibrate>"), a);
    if (rc == 0 && fs::exists(file)) std::cerr << "profile: " << file.string() << "  (use: --set follow.profile=" << file.string() << ")\n";
    return rc;
  } catch (const GraphError& e) {
    return report(e);
  }
}

int sim_serve(const std::string& scenario, const std::string& out, std::int64_t frames, std::uint64_t seed,
              const std::string& host, const std::array<int, 3>& ports, const std::string& profile, bool hovering, bool wait,
              const MavlinkServe& mavlink) {
  const fs::path abs = scenario_file(scenario);
  if (abs.empty()) return 2;
  std::string text = "graph: sim_serve\nnodes:\n";
  const std::string ports_yaml = mavlink.on ? ", autopilot: " + mavlink.autopilot + ", port: " + std::to_string(mavlink.port) +
                                                  ", video_port: " + std::to_string(mavlink.video_port) + (wait ? "" : ", wait_for_client: false")
                                            : ", at_port: " + std::to_string(ports[0]) + ", navdata_port: " + std::to_string(ports[1]) +
                                                  ", video_port: " + std::to_string(ports[2]) + (wait ? ", wait_for_client: true" : "");
  text += "  drone: { type: " + std::string(mavlink.on ? "sim.mavlink" : "sim.ardrone") + ", params: { scenario: " +
          yaml_quoted(abs.string()) + ", host: " + yaml_quoted(host) + ", seed: " + std::to_string(seed) + ports_yaml +
          (profile.empty() ? std::string() : ", profile: " + yaml_quoted(fs::exists(profile) ? fs::absolute(profile).string() : profile)) +
          (frames > 0 ? ", frames: " + std::to_string(frames) : std::string()) +
          (hovering ? ", start_landed: false" : "") + " } }\n";
  text += "  truth: { type: io.truth_csv, inputs: { truth: drone.truth } }\n";
  RunArgs a;
  a.graph = scenario;
  a.out = out.empty() ? (fs::path("out") / ("serve_" + abs.stem().string())).string() : out;
  // The node counts --frames itself: ticks spent waiting for a client are not simulated frames.
  std::cerr << (mavlink.on ? "simulated MAVLink multicopter (" + mavlink.autopilot + ")" : std::string("simulated AR.Drone 2.0"))
            << ", scenario " << abs.stem().string() << "; Ctrl-C stops\n";
  try {
    return run_doc(load_graph_text(text, "<sim serve " + scenario + ">"), a);
  } catch (const GraphError& e) {
    return report(e);
  }
}

int learn_cap(const std::vector<std::string>& images, const std::string& out) {
  std::string list;
  for (const auto& i : images) {
    std::error_code ec;
    if (!fs::is_regular_file(i, ec)) {
      std::cerr << "error: reference image '" << i << "' does not exist\n";
      return 2;
    }
    list += (list.empty() ? "" : ";") + fs::absolute(i).string();
  }
  const fs::path file = fs::absolute(out);
  const std::string text = "graph: learn_cap\nnodes:\n  cap: { type: vision.cap_model, params: { images: " + yaml_quoted(list) +
                           ", out: " + yaml_quoted(file.string()) + " } }\n";
  RunArgs a;
  a.graph = "learn-cap";
  a.out = (file.parent_path() / ".skygraph-learn-cap").string();
  a.quiet = true;
  int code;
  try {
    code = run_doc(load_graph_text(text, "<learn-cap>"), a);
  } catch (const GraphError& e) {
    return report(e);
  }
  std::error_code ec;
  fs::remove_all(a.out, ec);
  if (code == 0) std::cout << "cap model from " << images.size() << " image(s) -> " << file.string() << "\n";
  return code;
}

int validate(const std::vector<std::string>& graphs, const std::vector<std::string>& sets) {
  int code = 0;
  for (const auto& graph : graphs) {  // every one checked: a user fixing variants sees them all
    try {
      Graph g = load_graph(graph, sets, registry(), {false, {}, 0});
      size_t edges = 0;
      for (const auto& n : g.nodes)
        for (const auto& b : n.inputs) edges += b.connected();
      std::cout << graph << ": ok (" << g.nodes.size() << " nodes, " << edges << " edges, ";
      if (!g.links.empty()) std::cout << g.links.size() << (g.links.size() == 1 ? " link, " : " links, ");
      std::cout << g.executor << ")\n";
      for (const auto& l : g.links)
        std::cout << "  " << l.kind << " '" << l.name << "': " << g.nodes[l.provider].name << " -> " << g.nodes[l.user].name << "\n";
    } catch (const GraphError& e) {
      code = std::max(code, report(e));
    }
  }
  return code;
}

int plugins() {
  auto& r = registry();
  std::cout << std::left;
  for (const auto& [name, t] : r.types())
    std::cout << std::setw(28) << name << std::setw(12) << to_string(t.spec.kind) << t.library.string() << "\n";
  for (const auto& s : r.skipped()) std::cout << "skipped " << s.path.string() << ": " << s.reason << "\n";
  if (r.types().empty()) std::cout << "no plugins found in:" << "\n";
  if (r.types().empty())
    for (const auto& d : r.scanned_dirs()) std::cout << "  " << d.string() << "\n";
  return 0;
}

std::string inspect_text(const NodeSpec& spec, const std::string& library) {
  std::ostringstream os;
  os << spec.type << " — " << spec.doc << "\n";
  os << "  kind:    " << to_string(spec.kind) << "\n";
  if (spec.main_thread) os << "  thread:  the main thread (realtime: its group runs on the caller)\n";
  for (const auto& c : spec.contracts) os << "  contract: " << c.name << " (" << c.header << ")\n";
  if (!library.empty()) os << "  library: " << library << "\n";
  auto ports = [&](const char* title, const std::vector<PortSpec>& ps, bool in) {
    os << "\n" << title << ":\n";
    if (ps.empty()) os << "  (none)\n";
    for (const auto& p : ps)
      os << "  " << std::left << std::setw(16) << p.name << std::setw(14) << p.type_name << std::setw(10)
         << (in ? (p.optional ? "optional" : "required") : "") << p.doc << "\n";
  };
  ports("Inputs", spec.inputs, true);
  ports("Outputs", spec.outputs, false);
  os << "\nParameters:\n";
  if (spec.params.empty()) os << "  (none)\n";
  // Columns as wide as their longest entry, so long names never run into the next column.
  size_t wn = 16, wd = 10, wl = 20;
  for (const auto& p : spec.params) {
    wn = std::max(wn, p.name.size() + 2);
    wd = std::max(wd, to_string(p.default_value).size() + 2);
    wl = std::max(wl, p.describe_limits().size() + 2);
  }
  for (const auto& p : spec.params) {
    os << "  " << std::left << std::setw(int(wn)) << p.name << std::setw(8) << to_string(p.type) << "default "
       << std::setw(int(wd)) << to_string(p.default_value) << std::setw(int(wl)) << p.describe_limits() << p.doc << "\n";
  }
  return os.str();
}

std::string inspect_markdown(const NodeSpec& spec) {
  std::ostringstream os;
  os << "### `" << spec.type << "` (" << to_string(spec.kind) << ")\n\n" << spec.doc << "\n\n";
  for (const auto& c : spec.contracts) os << "Implements the " << c.name << " contract (`" << c.header << "`).\n\n";
  os << "| port | direction | type | required | doc |\n|---|---|---|---|---|\n";
  for (const auto& p : spec.inputs)
    os << "| `" << p.name << "` | in | " << p.type_name << " | " << (p.optional ? "no" : "yes") << " | " << p.doc << " |\n";
  for (const auto& p : spec.outputs) os << "| `" << p.name << "` | out | " << p.type_name << " | | " << p.doc << " |\n";
  if (!spec.params.empty()) {
    os << "\n| param | type | default | range | doc |\n|---|---|---|---|---|\n";
    for (const auto& p : spec.params)
      os << "| `" << p.name << "` | " << to_string(p.type) << " | `" << to_string(p.default_value) << "` | "
         << p.describe_limits() << " | " << p.doc << " |\n";
  }
  return os.str() + "\n";
}

int inspect(const std::string& type, bool markdown) {
  auto& r = registry();
  if (type.empty()) {
    for (const auto& [name, t] : r.types())
      std::cout << (markdown ? inspect_markdown(t.spec) : inspect_text(t.spec, t.library.string()) + "\n");
    return 0;
  }
  const NodeType* t = r.find(type);
  if (!t) {
    std::cerr << "error: unknown node type '" << type << "'" << detail::did_you_mean(type, r.type_names())
              << " (skygraph plugins lists them)\n";
    return 2;
  }
  std::cout << (markdown ? inspect_markdown(t->spec) : inspect_text(t->spec, t->library.string()));
  return 0;
}

int dot(const std::string& graph, const std::vector<std::string>& sets, const std::string& out) {
  Graph g;
  GraphDoc doc;
  try {
    doc = load_graph_file(graph, sets);
    g = build_graph(doc, registry(), {false, {}, 0});
  } catch (const GraphError& e) {
    return report(e);
  }
  std::ostringstream os;
  os << "digraph \"" << g.name << "\" {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n";
  // Realtime threads are clusters; inside them (or alone) each expanded subgraph is one too.
  std::map<std::string, std::map<std::string, std::vector<size_t>>> by_thread;  // thread -> subgraph use -> nodes
  for (size_t i = 0; i < g.nodes.size(); ++i) by_thread[g.nodes[i].thread][doc.nodes[i].group].push_back(i);
  const bool clusters = g.executor == "realtime";
  int ci = 0;
  for (const auto& [th, groups] : by_thread) {
    if (clusters) os << "  subgraph cluster_" << ci++ << " {\n    label=\"thread " << th << "\";\n";
    const std::string indent = clusters ? "    " : "  ";
    for (const auto& [group, ids] : groups) {
      const bool boxed = !group.empty();
      if (boxed) {
        const SubgraphUse* u = doc.subgraph(group.substr(0, group.find('/')));
        const std::string file = u ? u->file.lexically_normal().string() : "";
        os << indent << "subgraph cluster_" << ci++ << " {\n" << indent << "  label=\"" << group << " (" << file
           << ")\";\n" << indent << "  style=rounded;\n";
      }
      for (size_t i : ids)
        os << indent << (boxed ? "  " : "") << "\"" << g.nodes[i].name << "\" [label=\"" << g.nodes[i].name << "\\n"
           << g.nodes[i].spec.type << "\"];\n";
      if (boxed) os << indent << "}\n";
    }
    if (clusters) os << "  }\n";
  }
  for (const auto& n : g.nodes)
    for (size_t k = 0; k < n.inputs.size(); ++k) {
      const auto& b = n.inputs[k];
      if (!b.connected()) continue;
      const auto& src = g.nodes[b.node];
      os << "  \"" << src.name << "\" -> \"" << n.name << "\" [label=\"" << src.spec.outputs[b.port].name << " → "
         << n.spec.inputs[k].name << "\\n" << n.spec.inputs[k].type_name << "\"";
      if (b.delay) os << ", style=dashed, constraint=false";
      os << "];\n";
    }
  for (const auto& l : g.links)  // pairings by name (link:, world:): no packets flow, the nodes share a connection
    os << "  \"" << g.nodes[l.provider].name << "\" -> \"" << g.nodes[l.user].name << "\" [label=\"" << l.kind << " '"
       << l.name << "'\", style=dashed, color=gray40, arrowhead=odot, constraint=false];\n";
  os << "}\n";
  if (out.empty()) std::cout << os.str();
  else {
    try {  // a full disk or a folder that is not there: an error, not a silently short file
      OutputFile o(out);
      o << os.str();
      o.close();
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
  }
  return 0;
}

}  // namespace skygraph::cli

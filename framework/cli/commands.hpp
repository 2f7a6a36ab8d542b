// The `skygraph` subcommands, each a function so tests can call them in-process.
#pragma once

#include <array>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "cli/slurm.hpp"
#include "loader/graph_file.hpp"
#include "registry/registry.hpp"

namespace skygraph::cli {

// Exit codes: 0 ok, 1 a node failed at run time, 2 bad input (graph, flags, type), 130 interrupted.
struct RunArgs {
  std::string graph;
  std::vector<std::string> sets;
  std::string out;  // "" → out/<graph name>
  std::int64_t frames = -1;
  bool stats = false;
  std::string trace;
  double monitor_s = 0;  // > 0: OUT/monitor.csv, a row every monitor_s seconds
  std::uint64_t seed = 0;
  bool quiet = false;
  int cv_threads = 1;  // OpenCV's own pool: 1 keeps nodes from competing with the executor's threads
  bool no_report = false;  // OUT/report.html is written when the graph has eval.truth or io.flight_csv
  bool display = false;    // an io.display window beside the graph's io.overlay_video (or its source)
};

int run(const RunArgs& a);
// Runs an already-loaded graph (a.graph only labels it).
int run_doc(engine::GraphDoc doc, const RunArgs& a);
// skygraph sim render SCENARIO --out DIR: video.avi + truth.csv + drone_truth.csv,
// flown by the scripted imperfect operator.
int sim_render(const std::string& scenario, const std::string& out, std::int64_t frames, std::uint64_t seed,
               const std::string& codec);
// skygraph sim serve SCENARIO: the simulated AR.Drone on the real ports of `host`, in real
// time, until the scenario ends or Ctrl-C; the truth goes to OUT/truth.csv. The drone starts on
// the floor, or `hovering` at the scenario's altitude; with `wait`, the scenario's clock starts
// when a client first connects.
// With a MavlinkServe that is on: the simulated MAVLink multicopter (sim.mavlink) instead, on
// UDP `port`, its camera as RTP/H.264 to the client's address at `video_port`.
struct MavlinkServe {
  bool on = false;
  std::string autopilot = "px4";
  int port = 14580, video_port = 5600;
};
int sim_serve(const std::string& scenario, const std::string& out, std::int64_t frames, std::uint64_t seed,
              const std::string& host, const std::array<int, 3>& ports = {5556, 5554, 5555},
              const std::string& profile = "", bool hovering = false, bool wait = true, const MavlinkServe& mavlink = {});
// skygraph calibrate: ardrone.link -> control.calibrate -> ardrone.command in the realtime
// executor; the profile goes to `out`.
struct CalibrateArgs {
  std::string host = "192.168.1.1", out = "drone_profile.yaml", axes = "lateral,forward,vertical,yaw", sticks = "0.05,0.1,0.2";
  double pulse = 2.5, room = 4, wait_flying = 15;
  bool takeoff = false;
  std::array<int, 3> ports{5556, 5554, 5555};
};
int calibrate(const CalibrateArgs& a);
// skygraph learn-cap IMAGES... --out cap.yaml: the study's prior learning of a cap's colour.
int learn_cap(const std::vector<std::string>& images, const std::string& out);
// skygraph compare GRAPH... --scenarios DIR_OR_LIST: every graph over every sequence,
// one table (stdout, OUT/compare.md, OUT/compare.csv, OUT/sequences.csv).
struct CompareArgs {
  std::vector<std::string> graphs;
  std::string scenarios;
  std::string out;  // "" → out/compare
  int jobs = 1;
  std::int64_t frames = -1;
  std::vector<std::string> sets;  // applied to every graph
  std::vector<std::string> sweeps;  // --sweep node.param=v1,v2 | from:to:step: the grid's axes
  bool resume = false;  // a cell whose folder holds its finished result is not run again
  bool slurm = false;   // the cells as one Slurm job array (cli/slurm.hpp)
  SlurmOptions slurm_opts;
  bool no_wait = false;  // --slurm: print the job id and return; --gather later
  std::string gather;    // --gather OUT: the table from OUT's run folders, nothing run
};
int compare(const CompareArgs& a);
int validate(const std::vector<std::string>& graphs, const std::vector<std::string>& sets);
int plugins();
int inspect(const std::string& type, bool markdown);
int dot(const std::string& graph, const std::vector<std::string>& sets, const std::string& out);

// Plugin folders: the build's/installation's own, then SKYGRAPH_PLUGIN_PATH.
engine::Registry& registry();
std::string inspect_text(const NodeSpec& spec, const std::string& library);
std::string inspect_markdown(const NodeSpec& spec);

}  // namespace skygraph::cli

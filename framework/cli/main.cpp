// skygraph — run, check and look at dataflow graphs of aerial-vision plugins.
#include <CLI/CLI.hpp>

#include <iostream>
#include <thread>

#include "cli/commands.hpp"
#include "cli/report.hpp"

int main(int argc, char** argv) {
  namespace c = skygraph::cli;
  CLI::App app{"skygraph: plugin-based dataflow graphs for aerial situation recognition"};
  app.require_subcommand(1);

  c::RunArgs ra;
  auto* run = app.add_subcommand("run", "Run a graph");
  run->add_option("graph", ra.graph, "Graph YAML file")->required();
  run->add_option("--set", ra.sets, "Override: node.param=value, node.type=family.name, node.thread=T, executor=E");
  run->add_option("--out", ra.out, "Output folder (default out/<graph name>)");
  run->add_option("--frames", ra.frames, "Stop after N ticks");
  run->add_flag("--stats", ra.stats, "Print per-node calls, mean/p50/p95 time and rate at the end");
  run->add_option("--trace", ra.trace, "Write a Chrome trace JSON to this file");
  run->add_option("--monitor", ra.monitor_s, "Every SECONDS, a row of OUT/monitor.csv: resident memory, queue depths and drops, sink latency p95 (a soak's record)")
      ->check(CLI::Range(0.05, 86400.0));
  run->add_option("--seed", ra.seed, "Run seed (each node gets it mixed with its name)");
  run->add_option("--cv-threads", ra.cv_threads, "OpenCV worker threads inside nodes (default 1: no gain measured from more)")
      ->check(CLI::Range(0, 64));
  run->add_flag("-q,--quiet", ra.quiet, "No summary line");
  run->add_flag("--no-report", ra.no_report, "Do not write OUT/report.html (written when the graph has eval.truth or io.flight_csv)");
  run->add_flag("--display", ra.display,
                "A window with the overlay (head, body box, direction, prediction, controller state, fps, latency); q or Esc "
                "ends the run as Ctrl-C does");

  std::string graph, out, type;
  std::vector<std::string> sets;
  bool markdown = false;
  std::vector<std::string> graphs_to_check;
  auto* val = app.add_subcommand("validate", "Check graphs without running them (each reported; exit 2 if any is refused)");
  val->add_option("graph", graphs_to_check, "Graph YAML file(s)")->required();
  val->add_option("--set", sets, "Overrides, as for run");

  std::string report_dir, report_out;
  auto* rep = app.add_subcommand("report", "One offline HTML page of a run or comparison folder (tables, plots, failure frames)");
  rep->add_option("dir", report_dir, "A run folder (skygraph run --out) or a comparison folder (skygraph compare --out)")->required();
  rep->add_option("-o,--output", report_out, "The page (default DIR/report.html)");

  auto* plg = app.add_subcommand("plugins", "List every node type with its library");

  auto* ins = app.add_subcommand("inspect", "Show a node type's ports and parameters");
  ins->add_option("type", type, "Node type (family.name); omit for all");
  ins->add_flag("--markdown", markdown, "Markdown instead of text (for docs)");

  auto* dot = app.add_subcommand("dot", "Print the graph in Graphviz dot");
  dot->add_option("graph", graph, "Graph YAML file")->required();
  dot->add_option("--set", sets, "Overrides, as for run");
  dot->add_option("-o,--output", out, "Write to this file instead of stdout");

  auto* sim = app.add_subcommand("sim", "The simulated world");
  sim->require_subcommand(1);
  std::string scenario, sim_out, codec = "MJPG";
  std::int64_t sim_frames = -1;
  std::uint64_t sim_seed = 0;
  auto* render = sim->add_subcommand("render", "Render a scenario to DIR/video.avi + DIR/truth.csv (scripted operator flies)");
  render->add_option("scenario", scenario, "Scenario YAML (graphs/scenarios/...)")->required();
  render->add_option("--out", sim_out, "Output folder (default out/<scenario>)");
  render->add_option("--frames", sim_frames, "Frames (default: the scenario's length)");
  render->add_option("--seed", sim_seed, "World seed (default: the scenario's)");
  render->add_option("--codec", codec, "FourCC: MJPG (default) or FFV1 (lossless)")->check(CLI::IsMember({"MJPG", "FFV1", "XVID", "mp4v"}));

  std::string serve_host = "127.0.0.1";
  auto* serve = sim->add_subcommand("serve", "Run the simulated AR.Drone 2.0 on its real ports (a client flies it)");
  serve->add_option("scenario", scenario, "Scenario YAML (graphs/scenarios/...)")->required();
  serve->add_option("--out", sim_out, "Output folder for truth.csv (default out/serve_<scenario>)");
  serve->add_option("--frames", sim_frames, "Frames (default: the scenario's length)");
  serve->add_option("--seed", sim_seed, "World seed (default: the scenario's)");
  serve->add_option("--host", serve_host, "Address to listen on (default 127.0.0.1)");
  std::string serve_profile;
  serve->add_option("--profile", serve_profile,
                    "How the drone flies: study, ardrone2_indoor, ardrone2_outdoor, sluggish, twitchy, or a profile YAML "
                    "(default: the scenario's drone.profile, else study)");
  std::array<int, 3> serve_ports{5556, 5554, 5555};  // the drone's own: AT, navdata, video
  serve->add_option("--at-port", serve_ports[0], "AT commands, UDP (default 5556)")->check(CLI::Range(1, 65535));
  serve->add_option("--navdata-port", serve_ports[1], "Navdata, UDP (default 5554)")->check(CLI::Range(1, 65535));
  auto* serve_video = serve->add_option("--video-port", serve_ports[2], "Video, TCP (default 5555; with --mavlink: RTP over UDP, default 5600)")
                          ->check(CLI::Range(1, 65535));
  bool serve_hovering = false;
  serve->add_flag("--hovering", serve_hovering,
                  "Start hovering at the scenario's altitude, as graphs/ardrone_tracking.yaml's own simulator does "
                  "(default: on the floor, a client takes off)");
  bool serve_no_wait = false;
  serve->add_flag("--no-wait", serve_no_wait,
                  "Start the scenario's clock at once (default: when a client first connects, so walkers wait for it)");
  c::MavlinkServe serve_mavlink;
  serve->add_flag("--mavlink", serve_mavlink.on,
                  "A MAVLink v2 multicopter instead (PX4 or ArduPilot rules; UDP 14580, camera RTP/H.264 to the client's port 5600)");
  auto* serve_autopilot = serve->add_option("--autopilot", serve_mavlink.autopilot, "With --mavlink: px4 (default) or ardupilot")
                              ->check(CLI::IsMember({"px4", "ardupilot"}));
  serve->add_option("--mavlink-port", serve_mavlink.port, "With --mavlink: its MAVLink port, UDP (default 14580)")->check(CLI::Range(1, 65535));

  std::vector<std::string> cap_images;
  std::string cap_out = "cap.yaml";
  auto* learn = app.add_subcommand("learn-cap", "Learn a cap/hat colour model from reference images (the cap filling the middle)");
  learn->add_option("images", cap_images, "Reference images")->required();
  learn->add_option("--out", cap_out, "Model file (default cap.yaml); use with --set heads.model=FILE");

  c::CalibrateArgs cal;
  auto* calib = app.add_subcommand("calibrate",
                                   "Measure a flying AR.Drone's stick-to-speed curve per axis (the study's Fig. 28) into a "
                                   "profile for control.follow (--set follow.profile=FILE); lands on any failsafe");
  calib->add_option("--host", cal.host, "The drone (default 192.168.1.1; 127.0.0.1 for `skygraph sim serve`)");
  calib->add_option("--out", cal.out, "Profile YAML to write (default drone_profile.yaml)");
  calib->add_option("--axes", cal.axes, "Axes, in order (default lateral,forward,vertical,yaw)");
  calib->add_option("--sticks", cal.sticks, "Stick values of the pulses, each also negated (default 0.05,0.1,0.2)");
  calib->add_option("--pulse", cal.pulse, "Seconds per pulse (default 2.5; shortened for a fast drone)")->check(CLI::Range(0.3, 10.0));
  calib->add_option("--room", cal.room, "Free space around the drone, metres (default 4): travel stays within half")->check(CLI::Range(0.5, 100.0));
  calib->add_option("--wait-flying", cal.wait_flying, "Give up when the drone is not flying after this long, s (default 15)")
      ->check(CLI::Range(0.5, 600.0));
  calib->add_flag("--takeoff", cal.takeoff, "Take off first if landed (else it refuses to start on a landed drone)");
  calib->add_option("--at-port", cal.ports[0], "AT commands, UDP (default 5556)")->check(CLI::Range(1, 65535));
  calib->add_option("--navdata-port", cal.ports[1], "Navdata, UDP (default 5554)")->check(CLI::Range(1, 65535));
  calib->add_option("--video-port", cal.ports[2], "Video, TCP (default 5555)")->check(CLI::Range(1, 65535));

  c::CompareArgs ca;
  ca.jobs = int(std::max(1u, std::thread::hardware_concurrency()));
  auto* cmp = app.add_subcommand("compare", "Run every graph over every scenario/recording and print one table");
  cmp->add_option("graphs", ca.graphs, "Graphs or variants (graphs/variants/*.yaml)");
  cmp->add_option("--scenarios", ca.scenarios, "Folder of scenario YAMLs / recordings (video + truth.csv), or a comma list");
  cmp->add_option("--out", ca.out, "Output folder (default out/compare)");
  cmp->add_option("--jobs", ca.jobs, "Runs in parallel (default: cores)")->check(CLI::Range(1, 256));
  cmp->add_option("--frames", ca.frames, "Stop each run after N frames");
  cmp->add_option("--set", ca.sets, "Override applied to every graph, as for run");
  cmp->add_option("--sweep", ca.sweeps,
                  "node.param=v1,v2,... or node.param=from:to:step: one row per value (several flags: every "
                  "combination), for every graph");
  cmp->add_flag("--resume", ca.resume,
                "Do not run again a cell whose run folder holds its finished result for the same resolved graph and "
                "sequence (an interrupted or partly failed comparison continues)");
  cmp->add_flag("--slurm", ca.slurm,
                "Run the cells as one Slurm job array (sbatch --array), poll squeue, then build the same table. Assumes "
                "a filesystem shared with the nodes for --out, the graphs, the sequences and this binary");
  cmp->add_option("--slurm-partition", ca.slurm_opts.partition, "--slurm: sbatch --partition");
  cmp->add_option("--slurm-time", ca.slurm_opts.time, "--slurm: sbatch --time, per array task");
  cmp->add_option("--slurm-max-running", ca.slurm_opts.max_running, "--slurm: at most this many tasks at once (--array=...%K)")
      ->check(CLI::Range(1, 1000000));
  cmp->add_option("--slurm-extra", ca.slurm_opts.extra, "--slurm: one more sbatch argument as it is (repeat: --slurm-extra=--mem=2G)");
  cmp->add_flag("--no-wait", ca.no_wait, "--slurm: print the job id and return; the table later with --gather OUT");
  cmp->add_option("--gather", ca.gather, "The table of an earlier --slurm comparison from its folder OUT, running nothing");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*run) return c::run(ra);
    if (*val) return c::validate(graphs_to_check, sets);
    if (*cmp) {
      if (ca.gather.empty() && (ca.graphs.empty() || ca.scenarios.empty())) {
        std::cerr << "compare: GRAPH... and --scenarios are required (or --gather OUT)\n";
        return 2;
      }
      if (!ca.gather.empty() && (!ca.graphs.empty() || ca.slurm)) {
        std::cerr << "compare: --gather OUT takes the comparison as it was submitted: no GRAPH, no --slurm\n";
        return 2;
      }
      if ((ca.no_wait || !ca.slurm_opts.partition.empty() || !ca.slurm_opts.time.empty() || ca.slurm_opts.max_running ||
           !ca.slurm_opts.extra.empty()) && !ca.slurm) {
        std::cerr << "compare: --no-wait and --slurm-* go with --slurm\n";
        return 2;
      }
      return c::compare(ca);
    }
    if (*rep) return c::report(report_dir, report_out);
    if (*plg) return c::plugins();
    if (*ins) return c::inspect(type, markdown);
    if (*dot) return c::dot(graph, sets, out);
    if (*learn) return c::learn_cap(cap_images, cap_out);
    if (*calib) return c::calibrate(cal);
    if (*render) return c::sim_render(scenario, sim_out, sim_frames, sim_seed, codec);
    if (*serve) {
      if (serve_autopilot->count() && !serve_mavlink.on) {
        std::cerr << "error: --autopilot needs --mavlink (the AR.Drone has no autopilot to choose)\n";
        return 2;
      }
      if (serve_mavlink.on && serve_video->count()) serve_mavlink.video_port = serve_ports[2];
      return c::sim_serve(scenario, sim_out, sim_frames, sim_seed, serve_host, serve_ports, serve_profile, serve_hovering, !serve_no_wait,
                          serve_mavlink);
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}

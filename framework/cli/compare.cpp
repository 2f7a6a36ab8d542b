// skygraph compare: every graph over every sequence, one table. Each run is a child
// `skygraph run` process: runs cannot share state (the simulator's named worlds, a
// plugin's globals), a crash costs one cell, and --jobs parallelism is plain processes.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <chrono>
#include <thread>

#include <skygraph/csv.hpp>
#include <skygraph/output_file.hpp>

#include "cli/commands.hpp"
#include "cli/report.hpp"
#include "cli/slurm.hpp"
#include "cli/sweep.hpp"
#include "loader/build.hpp"

extern char** environ;

namespace skygraph::cli {

namespace fs = std::filesystem;
using engine::GraphDoc;
using engine::GraphError;
using engine::load_graph_file;

namespace {

struct Sequence {
  std::string name, ground;  // ground: simple | cluttered | outdoors | other
  fs::path path;
  bool recording = false;  // a folder with video + truth.csv, else a simulator scenario
};

struct Cell {
  int exit = -1;
  double frames = 0, head = 0, track = 0, dir = 0, ms50 = 0, ms95 = 0;
  std::map<std::string, double> lost;  // diagnosis: frames first lost at each stage
  double diag_frames = 0;
  std::vector<std::string> stages;     // its stages in chain order
  double body_scale = NAN;             // diagnosis: the final box against the person's, median
};

// A CSV field, quoted when it must be (RFC 4180).
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string ground_of_name(const std::string& n) {
  for (const char* g : {"simple", "cluttered", "outdoors"})
    if (n.find(g) != std::string::npos) return g;
  return "other";
}

Sequence scenario_seq(const fs::path& p) {
  Sequence s{p.stem().string(), "other", fs::absolute(p), false};
  try {
    const YAML::Node y = YAML::LoadFile(p.string());
    if (y["scenario"]) s.name = y["scenario"].as<std::string>();
    if (y["ground"]) s.ground = y["ground"].as<std::string>();
  } catch (const YAML::Exception& e) {
    throw Error(p.string() + ":" + std::to_string(e.mark.line + 1) + ": not a scenario: " + e.msg);
  }
  return s;
}

bool is_recording(const fs::path& d) {
  return fs::is_directory(d) && fs::exists(d / "truth.csv") &&
         (fs::exists(d / "video.avi") || fs::exists(d / "video.mp4") || fs::exists(d / "video.mkv"));
}

std::vector<Sequence> sequences(const std::string& arg) {
  std::vector<fs::path> items;
  if (fs::is_directory(arg) && !is_recording(arg)) {
    for (const auto& e : fs::directory_iterator(arg))
      if (e.path().extension() == ".yaml" || is_recording(e.path())) items.push_back(e.path());
    std::sort(items.begin(), items.end());
    if (items.empty()) throw Error("--scenarios " + arg + ": no scenario .yaml files or recordings (video + truth.csv) in it");
  } else {
    std::stringstream ss(arg);
    for (std::string x; std::getline(ss, x, ',');)
      if (!x.empty()) items.emplace_back(x);
  }
  std::vector<Sequence> out;
  for (const auto& p : items) {
    if (is_recording(p)) {
      out.push_back({p.filename().string(), ground_of_name(p.filename().string()), fs::absolute(p), true});
    } else if (fs::is_regular_file(p)) {
      out.push_back(scenario_seq(p));
    } else {
      throw Error("--scenarios: '" + p.string() + "' is neither a scenario file nor a folder with video + truth.csv");
    }
  }
  return out;
}

// The node that the sequences feed: the simulator camera or a recording.
std::string source_node(const GraphDoc& doc) {
  for (const auto& n : doc.nodes)
    if (n.type == "sim.aerial_camera" || n.type == "io.recording") return n.name;
  return {};
}

int spawn_run(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

Cell read_cell(const fs::path& dir, int exit) {
  Cell c;
  c.exit = exit;
  if (exit != 0) return c;
  try {
    c.lost = read_diagnosis(dir / "diagnosis.csv", c.diag_frames, c.stages, &c.body_scale);
  } catch (const std::exception& e) {
    std::cerr << "warning: " << (dir / "diagnosis.csv").string() << ": " << e.what() << "\n";
  }
  try {
    const YAML::Node m = YAML::LoadFile((dir / "metrics.json").string());
    c.frames = m["frames"].as<double>();
    c.head = m["head_sr"].as<double>() * 100, c.track = m["tracking_sr"].as<double>() * 100;
    c.dir = m["direction_sr"].as<double>() * 100;
    const YAML::Node s = YAML::LoadFile((dir / "stats.json").string());
    if (s["frame_work_p50_ms"]) c.ms50 = s["frame_work_p50_ms"].as<double>(), c.ms95 = s["frame_work_p95_ms"].as<double>();
  } catch (const std::exception& e) {
    std::cerr << "warning: " << dir.string() << ": unreadable results (" << e.what() << ")\n";
    c.exit = 1;
  }
  return c;
}

// One row of the table: a graph at one combination of the swept parameters.
struct Row {
  std::string name;  // the graph's name
  Combination combo;
  GraphDoc doc;
  std::string source;  // the node the sequences feed
  fs::path runs;       // its run folders' parent
  std::string label() const { return combo.empty() ? name : name + " [" + cli::label(combo) + "]"; }
};

// The run folder's name for a combination: its label, or its identity when that is too long
// for a file name.
std::string combo_folder(const Combination& c) {
  const std::string l = label(c);
  return l.size() <= 200 ? l : "combination-" + identity(l);
}

// The terminal's status line for a long comparison: cells done / failed / running, and when the
// rest should be done at the pace so far.
class Progress {
 public:
  explicit Progress(size_t total) : total_(total), start_(std::chrono::steady_clock::now()), tty_(::isatty(STDERR_FILENO)) {}
  void reused() { ++reused_, ++done_; }
  void started() { ++running_; }
  void finished(bool ok) {
    --running_, ++done_, ++ran_;
    if (!ok) ++failed_;
    if (!tty_) {  // a log, not a terminal: a line at every tenth of the cells, and the last
      const size_t d = done_, step = std::max<size_t>(1, total_ / 10);
      if (d % step == 0 && d < total_) std::cerr << line() << "\n";
    }
  }
  std::string line() const {
    std::ostringstream o;
    o << done_ << "/" << total_ << " cells done, " << failed_ << " failed, " << running_ << " running";
    if (reused_) o << ", " << reused_ << " reused";
    const size_t left = total_ - done_;
    if (ran_ > 0 && left > 0) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() / double(ran_) * double(left);
      o << ", ETA " << int(s) / 60 << "m" << std::setw(2) << std::setfill('0') << int(s) % 60 << "s";
    }
    return o.str();
  }
  void set_running(size_t n) { running_ = n; }
  // The status line now, on a terminal (a log has its tenths from finished()).
  void paint() const {
    if (tty_) std::cerr << "\r" << line() << "\033[K" << std::flush;
  }
  void end() const { std::cerr << (tty_ ? "\r" : "") << line() << (tty_ ? "\033[K\n" : "\n"); }
  // While `work` runs: the status line redrawn each second on a terminal.
  template <class F>
  void show_while(F&& work) {
    std::atomic<bool> stop{false};
    std::thread painter;
    if (tty_)
      painter = std::thread([&] {
        while (!stop) {
          paint();
          for (int i = 0; i < 10 && !stop; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      });
    work();
    stop = true;
    if (painter.joinable()) painter.join();
    end();
  }

 private:
  const size_t total_;
  const std::chrono::steady_clock::time_point start_;
  const bool tty_;
  std::atomic<size_t> done_{0}, failed_{0}, running_{0}, ran_{0}, reused_{0};
};

// --slurm keeps what it was asked in OUT/slurm/compare.yaml, so --gather OUT builds the same table.
void save_request(const CompareArgs& a, const fs::path& file) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "cwd" << YAML::Value << fs::current_path().string();
  e << YAML::Key << "graphs" << YAML::Value << a.graphs << YAML::Key << "scenarios" << YAML::Value << a.scenarios;
  e << YAML::Key << "sets" << YAML::Value << a.sets << YAML::Key << "sweeps" << YAML::Value << a.sweeps;
  e << YAML::Key << "frames" << YAML::Value << a.frames << YAML::EndMap;
  OutputFile f(file);
  f << e.c_str() << "\n";
  f.close();
}

CompareArgs load_request(const fs::path& out) {
  const fs::path file = out / "slurm" / "compare.yaml";
  if (!fs::exists(file)) throw Error("--gather " + out.string() + ": no " + file.string() + " (not a --slurm comparison's folder)");
  CompareArgs a;
  try {
    const YAML::Node y = YAML::LoadFile(file.string());
    fs::current_path(y["cwd"].as<std::string>());  // the request's relative paths are the submitter's
    a.graphs = y["graphs"].as<std::vector<std::string>>();
    a.scenarios = y["scenarios"].as<std::string>();
    a.sets = y["sets"].as<std::vector<std::string>>();
    a.sweeps = y["sweeps"].as<std::vector<std::string>>();
    a.frames = y["frames"].as<std::int64_t>();
  } catch (const std::exception& e) {
    throw Error(file.string() + ": unreadable (" + e.what() + ")");
  }
  return a;
}

}  // namespace

int compare(const CompareArgs& in) {
  if (!in.gather.empty() && in.graphs.empty()) {
    CompareArgs a;
    try {
      const fs::path out = fs::absolute(in.gather);
      a = load_request(out);
      a.gather = a.out = out.string();
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
    return compare(a);
  }
  const CompareArgs& a = in;
  if (a.slurm)
    if (const std::string why = slurm_missing(); !why.empty()) {
      std::cerr << "error: " << why << "\n";
      return 2;
    }
  std::vector<Sequence> seqs;
  std::vector<Row> rows;
  std::vector<SweepAxis> axes;
  const fs::path out = a.out.empty() ? fs::path("out/compare") : fs::path(a.out);
  try {
    for (const auto& f : a.sweeps) axes.push_back(parse_sweep(f));
    const std::vector<Combination> grid = sweep_grid(axes);
    seqs = sequences(a.scenarios);
    std::vector<std::string> names;
    for (const auto& g : a.graphs) {
      std::string name = fs::path(g).stem().string();
      while (std::find(names.begin(), names.end(), name) != names.end()) name += "'";
      names.push_back(name);
      for (const auto& combo : grid) {
        std::vector<std::string> sets = a.sets;
        for (const auto& s : as_sets(combo)) sets.push_back(s);
        GraphDoc doc = load_graph_file(g, sets);
        if (!combo.empty()) engine::build_graph(doc, registry(), {false, {}, 0});  // a swept value a node refuses: named here
        const std::string src = source_node(doc);
        if (src.empty()) throw Error(g + ": no sim.aerial_camera or io.recording node for the sequences to feed");
        if (std::none_of(doc.nodes.begin(), doc.nodes.end(), [](const auto& n) { return n.type == "eval.truth"; }))
          throw Error(g + ": no eval.truth node: nothing would score the runs");
        const fs::path runs = combo.empty() ? out / "runs" / name : out / "runs" / name / combo_folder(combo);
        rows.push_back({name, combo, std::move(doc), src, runs});
      }
    }
  } catch (const GraphError& e) {
    for (const auto& d : e.diagnostics) std::cerr << d.str() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec || access(out.c_str(), W_OK) != 0) {
    std::cerr << "error: --out " << out.string() << ": cannot write there\n";
    return 2;
  }
  // Identical inputs for every row: the same scenario file and seed, the same frames.
  struct Job { size_t r, s; };
  std::vector<Job> jobs;
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t s = 0; s < seqs.size(); ++s) jobs.push_back({r, s});
  std::vector<Cell> cells(jobs.size());
  // Every cell's folder, identity and `skygraph run` arguments: the same for both paths.
  struct Plan { fs::path dir; std::string graph_text, id; std::vector<std::string> args; };
  std::vector<Plan> plan(jobs.size());
  for (size_t j = 0; j < jobs.size(); ++j) {
    const Row& row = rows[jobs[j].r];
    const Sequence& seq = seqs[jobs[j].s];
    Plan& p = plan[j];
    p.dir = fs::absolute(row.runs / seq.name);
    p.graph_text = engine::to_yaml(row.doc);
    // A cell is the graph's resolved text on one sequence: an edited graph is another cell.
    p.id = identity(p.graph_text + "\n" + seq.path.string() + "\n" + (seq.recording ? "recording" : "scenario") + "\n" +
                    std::to_string(a.frames));
    p.args = {"run", (p.dir / "graph.yaml").string(), "--out", p.dir.string(), "-q", "--no-report"};  // one page for the whole comparison, at the end
    const std::string& src = row.source;
    if (seq.recording) p.args.insert(p.args.end(), {"--set", src + ".type=io.recording", "--set", src + ".path=" + seq.path.string()});
    else p.args.insert(p.args.end(), {"--set", src + ".type=sim.aerial_camera", "--set", src + ".scenario=" + seq.path.string()});
    if (a.frames > 0) p.args.insert(p.args.end(), {"--frames", std::to_string(a.frames)});
  }
  auto finished = [&](size_t j) {  // the cell's folder holds its own finished result
    std::ifstream done_file(plan[j].dir / "cell.done");
    std::string was;
    if (!(done_file >> was) || was != plan[j].id) return false;
    cells[j] = read_cell(plan[j].dir, 0);
    return cells[j].exit == 0;
  };
  auto failed_line = [&](size_t j) {
    return "compare: " + rows[jobs[j].r].label() + " on " + seqs[jobs[j].s].name + " failed (exit " +
           std::to_string(cells[j].exit) + ")";
  };
  // A cell about to run: its folder, the graph exactly as compared, no result of an earlier run.
  auto prepare = [&](size_t j, bool for_slurm) {
    std::error_code e;  // one per call: the threads must not share it
    fs::create_directories(plan[j].dir, e);
    for (const char* f : {"cell.done", "cell.exit"}) fs::remove(plan[j].dir / f, e);
    OutputFile gy(plan[j].dir / "graph.yaml");
    gy << plan[j].graph_text;
    gy.close();
    if (!for_slurm) return;
    OutputFile args(plan[j].dir / "cell.args");  // one argument a line, read by the task's mapfile
    for (const auto& x : plan[j].args) {
      if (x.find('\n') != std::string::npos) throw Error("--slurm: an argument holds a newline: " + x);
      args << x << "\n";
    }
    args.close();
    OutputFile id(plan[j].dir / "cell.id");
    id << plan[j].id << "\n";
    id.close();
  };
  // A cell an array task left without a result: failed as its cell.exit says (the task's job,
  // index and log named), else `missing`.
  auto settle = [&](size_t j, const std::string& missing) {
    std::ifstream ex(plan[j].dir / "cell.exit");
    int c = -1;
    std::string job, task;
    if (ex >> c >> job >> task) {
      cells[j].exit = c == 0 ? 1 : c;  // exit 0 but no readable result: a failure all the same
      std::cerr << failed_line(j) << ", Slurm job " << job << " array index " << task << ", see "
                << (plan[j].dir / "log.txt").string() << " and "
                << fs::absolute(out / "slurm" / "logs" / (job + "_" + task + ".out")).string() << "\n";
    } else {
      cells[j].exit = -1;
      std::cerr << "compare: " << rows[jobs[j].r].label() << " on " << seqs[jobs[j].s].name << ": " << missing << "\n";
    }
  };
  Progress progress(jobs.size());
  int code = 0;  // beyond failed runs: 130 when interrupted
  if (!a.gather.empty()) {
    // The folders as the array left them: finished, failed (cell.exit) or not run yet.
    for (size_t j = 0; j < jobs.size(); ++j)
      if (!finished(j)) settle(j, "no result yet (still queued or running, or its task was lost)");
  } else if (a.slurm) {
    std::vector<size_t> to_run;
    try {
      fs::create_directories(out / "slurm");
      save_request(a, out / "slurm" / "compare.yaml");
      for (size_t j = 0; j < jobs.size(); ++j) {
        if (a.resume && finished(j)) {
          progress.reused();
          continue;
        }
        prepare(j, true);
        to_run.push_back(j);
      }
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
    if (!to_run.empty()) {
      std::vector<fs::path> dirs;
      for (size_t j : to_run) dirs.push_back(plan[j].dir);
      SlurmJob job;
      try {
        job = slurm_submit(dirs, out / "slurm", a.slurm_opts);
        OutputFile jf(out / "slurm" / "job.txt");
        jf << job.id << "\n";
        jf.close();
      } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 2;
      }
      std::cerr << "submitted Slurm job " << job.id << ": " << job.tasks << " array tasks for " << to_run.size() << " cells"
                << (job.chunk > 1 ? " (" + std::to_string(job.chunk) + " a task: past the cluster's limit of " + std::to_string(job.limit) + " tasks, min(MaxArraySize, MaxJobCount/2))" : std::string()) << "\n";
      if (a.no_wait) {
        std::cout << job.id << "\n";
        std::cerr << "gather the table when it is done: skygraph compare --gather " << out.string() << "\n";
        return 0;
      }
      static std::atomic<bool> interrupted{false};
      interrupted = false;
      auto on_signal = +[](int) { interrupted = true; };
      struct sigaction act {}, old_int {}, old_term {};
      act.sa_handler = on_signal;
      sigaction(SIGINT, &act, &old_int);
      sigaction(SIGTERM, &act, &old_term);
      std::vector<bool> seen(to_run.size(), false);
      const bool done = slurm_wait(job, [&](int running) {
        for (size_t k = 0; k < to_run.size(); ++k)
          if (!seen[k] && fs::exists(plan[to_run[k]].dir / "cell.exit")) {
            seen[k] = true;
            std::ifstream ex(plan[to_run[k]].dir / "cell.exit");
            int c = 1;
            ex >> c;
            progress.started(), progress.finished(c == 0);
          }
        progress.set_running(size_t(running) * size_t(job.chunk));
        progress.paint();
      }, interrupted);
      sigaction(SIGINT, &old_int, nullptr);
      sigaction(SIGTERM, &old_term, nullptr);
      progress.end();
      if (!done) {
        std::cerr << "interrupted: cancelled Slurm job " << job.id << " (scancel); the table has what finished\n";
        code = 130;
      }
      for (size_t k = 0; k < to_run.size(); ++k)
        if (!finished(to_run[k]))
          settle(to_run[k], "did not run (Slurm job " + job.id + " array index " + std::to_string(job.task_of(k)) + ", see " +
                                job.log_of(k).string() + ")");
    }
  } else {
    std::atomic<size_t> next{0};
    const int n_threads = std::max(1, std::min<int>(a.jobs, int(jobs.size())));
    auto worker = [&] {
      for (size_t j; (j = next++) < jobs.size();) {
        if (a.resume && finished(j)) {
          progress.reused();
          continue;
        }
        progress.started();
        try {
          prepare(j, false);
        } catch (const std::exception& e) {
          cells[j].exit = 2;
          progress.finished(false);
          std::cerr << "\ncompare: " << rows[jobs[j].r].label() << " on " << seqs[jobs[j].s].name << ": " << e.what() << "\n";
          continue;
        }
        std::vector<std::string> args = plan[j].args;
        args.insert(args.begin(), "skygraph");
        cells[j] = read_cell(plan[j].dir, spawn_run(args, plan[j].dir / "log.txt"));
        if (cells[j].exit == 0) {
          try {  // finished: --resume takes it as it is
            OutputFile d(plan[j].dir / "cell.done");
            d << plan[j].id << "\n";
            d.close();
          } catch (const std::exception& e) {
            std::cerr << "\nwarning: " << e.what() << "\n";
          }
        } else {
          std::cerr << "\n" << failed_line(j) << ", see " << (plan[j].dir / "log.txt").string() << "\n";
        }
        progress.finished(cells[j].exit == 0);
      }
    };
    progress.show_while([&] {
      std::vector<std::thread> pool;
      for (int i = 0; i < n_threads; ++i) pool.emplace_back(worker);
      for (auto& t : pool) t.join();
    });
  }

  // Per row: tracking SR per ground (frame-weighted), direction and head SR, the method's
  // ms/frame (sources and sinks excluded) as the median over sequences.
  const std::vector<std::string> grounds = {"simple", "cluttered", "outdoors", "other"};
  std::vector<std::string> cols;
  for (const auto& gr : grounds)
    if (std::any_of(seqs.begin(), seqs.end(), [&](const Sequence& s) { return s.ground == gr; })) cols.push_back(gr);
  struct Summary { std::vector<double> v; int failed = 0; };  // cols..., direction, head, ms p50, ms p95
  std::vector<Summary> sums(rows.size());
  std::ostringstream detail;
  detail << "graph,";
  for (const auto& ax : axes) detail << ax.key << ",";
  detail << "sequence,ground,exit,frames,head_sr,tracking_sr,direction_sr,ms_p50,ms_p95,body_scale,run_dir\n";
  detail << std::fixed << std::setprecision(3);
  int failed_total = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    std::map<std::string, std::pair<double, double>> track;  // ground -> (sum sr*frames, frames)
    double dir = 0, head = 0, frames = 0;
    std::vector<double> m50, m95;
    for (size_t j = 0; j < jobs.size(); ++j) {
      if (jobs[j].r != r) continue;
      const Cell& c = cells[j];
      const Sequence& s = seqs[jobs[j].s];
      detail << rows[r].name << ",";
      for (const auto& kv : rows[r].combo) detail << kv.second << ",";
      detail << s.name << "," << s.ground << "," << c.exit << "," << c.frames << "," << c.head / 100 << "," << c.track / 100
             << "," << c.dir / 100 << "," << c.ms50 << "," << c.ms95 << ",";
      if (std::isfinite(c.body_scale)) detail << c.body_scale;  // empty: no diagnosis, or never on the right person
      detail << "," << csv_field(fs::relative(plan[j].dir, fs::absolute(out)).string()) << "\n";
      if (c.exit != 0) {
        ++sums[r].failed;
        continue;
      }
      track[s.ground].first += c.track * c.frames, track[s.ground].second += c.frames;
      dir += c.dir * c.frames, head += c.head * c.frames, frames += c.frames;
      m50.push_back(c.ms50), m95.push_back(c.ms95);
    }
    failed_total += sums[r].failed;
    for (const auto& col : cols) {
      const auto& t = track[col];
      sums[r].v.push_back(t.second > 0 ? t.first / t.second : 0);
    }
    const double f = std::max(frames, 1.0);
    sums[r].v.insert(sums[r].v.end(), {dir / f, head / f, median(m50), median(m95)});
  }
  // The best row of each column (success rates: highest; times: lowest), marked when there is a choice.
  const size_t n_sr = cols.size() + 2;
  std::vector<double> best(n_sr + 2);  // over the rows that ran every sequence
  std::vector<bool> have(best.size(), false);
  for (size_t k = 0; k < best.size(); ++k)
    for (size_t r = 0; r < rows.size(); ++r)
      if (sums[r].failed == 0 && (!have[k] || (k < n_sr ? sums[r].v[k] > best[k] : sums[r].v[k] < best[k])))
        best[k] = sums[r].v[k], have[k] = true;
  std::ostringstream md, csv;
  md << "| graph |";
  csv << "graph";
  for (const auto& ax : axes) md << " " << ax.key << " |", csv << "," << ax.key;
  for (const auto& c : cols) md << " tracking " << c << " |", csv << ",tracking_" << c;
  md << " direction | head | ms/frame p50 | ms/frame p95 | failed |\n|---|";
  csv << ",direction,head,ms_p50,ms_p95,failed\n";
  for (size_t i = 0; i < axes.size() + cols.size() + 5; ++i) md << "---|";
  md << "\n";
  csv << std::fixed << std::setprecision(2);
  for (size_t r = 0; r < rows.size(); ++r) {
    md << "| " << rows[r].name << " |";
    csv << rows[r].name;
    for (const auto& kv : rows[r].combo) md << " " << kv.second << " |", csv << "," << kv.second;
    for (size_t k = 0; k < sums[r].v.size(); ++k) {
      const double v = sums[r].v[k];
      std::ostringstream cell;
      cell << std::fixed << std::setprecision(k < n_sr ? 1 : 2) << v;
      const bool mark = rows.size() > 1 && sums[r].failed == 0 && have[k] && v == best[k];
      md << " " << (mark ? "**" + cell.str() + "**" : cell.str()) << " |";
      csv << "," << v;
    }
    md << " " << sums[r].failed << " |\n";
    csv << "," << sums[r].failed << "\n";
  }
  if (rows.size() > 1) md << "\n(**bold**: the best row of each column)\n";
  // Where the target was lost, per sequence (diagnosis.csv of each run): failures are read, not guessed.
  // Each row's sum over its sequences says which stage to work on across a whole split.
  std::ostringstream diag;
  diag << std::fixed << std::setprecision(1);
  auto lost_line = [&](const std::string& what, const std::map<std::string, double>& lost, double frames,
                       const std::vector<std::string>& stages) {
    diag << "- " << what << ": ";
    double total = 0;
    for (const auto& [k, n] : lost) total += n;
    if (total == 0) diag << "never lost";
    else {
      diag << "lost first at: ";
      bool first = true;
      for (const auto& st : stages)
        if (auto it = lost.find(st); it != lost.end()) {
          diag << (first ? "" : ", ") << st << " " << 100 * it->second / frames << " %", first = false;
          // A box on the right person that a box of their own size would have made a success.
          if (auto a = lost.find(kSizeAlone); st == "body_box" && a != lost.end())
            diag << " (its size alone " << 100 * a->second / frames << " %)";
        }
    }
    diag << "\n";
  };
  struct Lost { std::map<std::string, double> lost; double frames = 0; int sequences = 0; std::vector<std::string> stages; };
  std::vector<Lost> lost(rows.size());
  for (size_t j = 0; j < jobs.size(); ++j) {
    const Cell& c = cells[j];
    if (c.diag_frames <= 0) continue;
    if (diag.tellp() == 0) diag << "\n## Where the target was lost first (share of its visible frames, from diagnosis.csv)\n\n";
    lost_line(rows[jobs[j].r].label() + " / " + seqs[jobs[j].s].name, c.lost, c.diag_frames, c.stages);
    Lost& sum = lost[jobs[j].r];
    for (const auto& [k, n] : c.lost) sum.lost[k] += n;
    sum.frames += c.diag_frames, ++sum.sequences;
    if (sum.stages.size() < c.stages.size()) sum.stages = c.stages;
  }
  for (size_t r = 0; r < lost.size(); ++r)
    if (lost[r].sequences > 1)
      lost_line(rows[r].label() + " / all " + std::to_string(lost[r].sequences) + " sequences", lost[r].lost, lost[r].frames,
                lost[r].stages);
  try {
    OutputFile m(out / "compare.md");
    m << md.str() << diag.str();
    m.close();
    OutputFile c(out / "compare.csv");
    c << csv.str();
    c.close();
    OutputFile d(out / "sequences.csv");
    d << detail.str();
    d.close();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  std::cout << md.str() << "(" << jobs.size() << " runs of " << seqs.size() << " sequences";
  if (!axes.empty()) std::cout << " x " << rows.size() << " rows";
  std::cout << "; SR in %, frame-weighted; ms/frame: the method's nodes only, median over sequences; per sequence: "
            << (out / "sequences.csv").string() << ")\n";
  try {  // the page to look at: the same tables, per-sequence bars, the diagnosis, failures named
    std::cerr << "report: " << write_report(out).string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "warning: no report: " << e.what() << "\n";
  }
  return code ? code : failed_total ? 1 : 0;
}

}  // namespace skygraph::cli

#include "cli/slurm.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include <skygraph/node.hpp>
#include <skygraph/output_file.hpp>

extern char** environ;

namespace skygraph::cli {

namespace fs = std::filesystem;

int capture(const std::vector<std::string>& args, std::string& out, bool merge) {
  int fd[2];
  if (pipe(fd) != 0) return 127;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addclose(&fa, fd[0]);
  posix_spawn_file_actions_adddup2(&fa, fd[1], STDOUT_FILENO);
  if (merge) posix_spawn_file_actions_adddup2(&fa, fd[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&fa, fd[1]);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fd[1]);
  out.clear();
  if (rc == 0) {
    char buf[4096];
    for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) != 0;) {
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) break;
      out.append(buf, size_t(n));
    }
  }
  close(fd[0]);
  if (rc != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

namespace {

bool on_path(const std::string& name) {
  const char* p = std::getenv("PATH");
  std::stringstream ss(p ? p : "");
  for (std::string d; std::getline(ss, d, ':');)
    if (!d.empty() && access((fs::path(d) / name).c_str(), X_OK) == 0) return true;
  return false;
}

// A number from `scontrol show config` ("MaxArraySize = 1001"), `fallback` if it cannot be read.
int slurm_config(const std::string& config, const std::string& key, int fallback) {
  std::stringstream ss(config);
  for (std::string line; std::getline(ss, line);)
    if (line.rfind(key + " ", 0) == 0 && line.find('=') != std::string::npos) {
      try {
        return std::max(1, std::stoi(line.substr(line.find('=') + 1)));
      } catch (const std::exception&) {
      }
    }
  return fallback;
}

// How many tasks one array may have here: MaxArraySize (indices 0..N-1), and no more than half of
// MaxJobCount (every array task is a job record; the cluster's other users need the rest).
int max_tasks() {
  std::string cfg;
  if (capture({"scontrol", "show", "config"}, cfg) != 0) cfg.clear();
  return std::max(1, std::min(slurm_config(cfg, "MaxArraySize", 1001), slurm_config(cfg, "MaxJobCount", 10000) / 2));
}

std::string quoted(const std::string& s) {  // for the script: single quotes, ' as '\''
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

fs::path SlurmJob::log_of(size_t cell) const { return logs / (id + "_" + std::to_string(task_of(cell)) + ".out"); }

std::string slurm_missing() {
  for (const char* b : {"sbatch", "squeue", "scancel"})
    if (!on_path(b)) return std::string("--slurm: ") + b + " is not on PATH (run on a Slurm submit host, or without --slurm)";
  return {};
}

SlurmJob slurm_submit(const std::vector<fs::path>& cells, const fs::path& dir, const SlurmOptions& opt) {
  if (cells.empty()) throw Error("--slurm: no cells to submit");
  fs::create_directories(dir / "logs");
  SlurmJob job;
  job.logs = fs::absolute(dir / "logs");
  const int most = job.limit = max_tasks();
  job.chunk = int((cells.size() + size_t(most) - 1) / size_t(most));  // past the limits: several cells a task
  job.tasks = int((cells.size() + size_t(job.chunk) - 1) / size_t(job.chunk));
  {
    OutputFile list(dir / "cells.txt");
    for (const auto& c : cells) {
      if (c.string().find('\n') != std::string::npos) throw Error("--slurm: a run folder's path holds a newline: " + c.string());
      list << fs::absolute(c).string() << "\n";
    }
    list.close();
  }
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  {
    // Each task: its chunk of cells, each `skygraph run` with the arguments the local path uses.
    OutputFile sh(dir / "array.sh");
    sh << "#!/bin/bash\n"
       << "# skygraph compare --slurm: array task i runs cells i*chunk .. i*chunk+chunk-1 of cells.txt.\n"
       << "set -u\n"
       << "cells=" << quoted(fs::absolute(dir / "cells.txt").string()) << "\n"
       << "skygraph=" << quoted(self) << "\n"
       << "chunk=" << job.chunk << "; n=" << cells.size() << "; worst=0\n"
       << "first=$((SLURM_ARRAY_TASK_ID * chunk))\n"
       << "for ((i = first; i < first + chunk && i < n; i++)); do\n"
       << "  dir=$(sed -n \"$((i + 1))p\" \"$cells\")\n"
       << "  mapfile -t args < \"$dir/cell.args\"\n"
       << "  \"$skygraph\" \"${args[@]}\" > \"$dir/log.txt\" 2>&1\n"
       << "  code=$?\n"
       << "  echo \"$code $SLURM_ARRAY_JOB_ID $SLURM_ARRAY_TASK_ID\" > \"$dir/cell.exit\"\n"
       << "  if [ \"$code\" -eq 0 ]; then cp \"$dir/cell.id\" \"$dir/cell.done\"; else worst=$code; fi\n"
       << "done\n"
       << "exit $worst\n";
    sh.close();
  }
  fs::permissions(dir / "array.sh", fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  std::vector<std::string> args = {"sbatch", "--parsable", "--job-name=skygraph-compare",
                                   "--output=" + (job.logs / "%A_%a.out").string()};
  std::string array = "--array=0-" + std::to_string(job.tasks - 1);
  if (opt.max_running > 0) array += "%" + std::to_string(opt.max_running);
  args.push_back(array);
  if (!opt.partition.empty()) args.push_back("--partition=" + opt.partition);
  if (!opt.time.empty()) args.push_back("--time=" + opt.time);
  for (const auto& e : opt.extra) args.push_back(e);
  args.push_back(fs::absolute(dir / "array.sh").string());
  std::string said;
  const int rc = capture(args, said, true);
  // --parsable: "jobid" or "jobid;cluster".
  std::string id = said.substr(0, said.find_first_of(";\n"));
  if (rc != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw Error("--slurm: sbatch refused the array (exit " + std::to_string(rc) + "): " + said);
  job.id = id;
  return job;
}

bool slurm_wait(const SlurmJob& job, const std::function<void(int)>& tick, const std::atomic<bool>& stop) {
  // squeue, not sbatch --wait: that polls after 2, 8, 32 s (a 16 s job returned after 42 s).
  int errors = 0;
  for (;;) {
    if (stop) {
      std::string ignored;
      capture({"scancel", job.id}, ignored, true);
      return false;
    }
    std::string q;
    const int rc = capture({"squeue", "-h", "-j", job.id, "-o", "%T"}, q, true);
    if (rc != 0) {
      // Purged from the controller's memory (MinJobAge): every task has ended. Anything else
      // (the controller busy, restarting) is asked again, for a minute.
      if (q.find("Invalid job id") != std::string::npos) return true;
      if (++errors > 60) throw Error("--slurm: squeue keeps failing for job " + job.id + ": " + q);
    } else {
      errors = 0;
      int left = 0, running = 0;
      std::stringstream ss(q);
      for (std::string st; std::getline(ss, st);)
        if (!st.empty()) ++left, running += st == "RUNNING";
      tick(running);
      if (left == 0) return true;
    }
    for (int i = 0; i < 10 && !stop; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace skygraph::cli

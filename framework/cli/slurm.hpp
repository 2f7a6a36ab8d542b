// `skygraph compare --slurm`: the comparison's cells as one Slurm job array. The head process
// writes each cell's folder as the local path does (graph.yaml) plus the `skygraph run`
// arguments (cell.args) and identity (cell.id), submits one array whose tasks each run a chunk
// of cells with exactly those arguments, polls squeue, and reads the folders back. Assumes a
// filesystem shared by the head and the nodes for the output folder, the graphs and the binary.
//
//   SlurmJob job = slurm_submit(cell_dirs, out / "slurm", {.partition = "short", .max_running = 20});
//   slurm_wait(job, [&] { show progress }, interrupted);   // scancel on interruption
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace skygraph::cli {

struct SlurmOptions {
  std::string partition, time;     // --slurm-partition, --slurm-time ("" : the cluster's default)
  int max_running = 0;             // --slurm-max-running: the array's %K throttle (0: none)
  std::vector<std::string> extra;  // --slurm-extra, passed to sbatch as they are
};

struct SlurmJob {
  std::string id;        // the array's job id
  int tasks = 0, chunk = 1;  // array tasks 0..tasks-1, each running `chunk` consecutive cells
  int limit = 0;             // the most tasks one array may have here: min(MaxArraySize, MaxJobCount / 2)
  std::filesystem::path logs;  // the tasks' own logs: logs / "<id>_<task>.out"
  std::filesystem::path log_of(size_t cell) const;
  int task_of(size_t cell) const { return int(cell / size_t(chunk)); }
};

// Why --slurm cannot be used here ("" : it can): sbatch, squeue and scancel must be on PATH.
std::string slurm_missing();
// Writes dir/slurm/cells.txt and array.sh and submits; throws skygraph::Error with sbatch's words.
SlurmJob slurm_submit(const std::vector<std::filesystem::path>& cells, const std::filesystem::path& dir,
                      const SlurmOptions& opt);
// Until no task of the job is pending or running: `tick` each second. When `stop` turns true the
// array is cancelled (scancel) and false returned.
bool slurm_wait(const SlurmJob& job, const std::function<void(int running)>& tick, const std::atomic<bool>& stop);

// Runs argv (PATH searched), returns its exit code; its stdout into `out`, stderr too with `merge`.
int capture(const std::vector<std::string>& argv, std::string& out, bool merge = false);

}  // namespace skygraph::cli

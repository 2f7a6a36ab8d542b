#!/bin/bash
# skygraph compare --slurm against a real single-machine Slurm cluster (two slurmd nodes) started
# here from Debian's packages, stopped by PID at the end, pass or fail:
#   - a 2-graph x 2-value sweep x 3-sequence comparison runs as one array and gives exactly the
#     success rates `--jobs 2` gives locally (sequences.csv, the time columns aside);
#   - past the cluster's MaxArraySize (set to 8 here) each task runs a chunk of cells;
#   - its tasks ran on both nodes; --no-wait + --gather build the same table;
#   - a cell forced to fail is reported with its job id, array index, exit code and log; the rest completes;
#   - Ctrl-C on the head cancels the array (scancel); --resume then runs only the missing cells;
#   - without sbatch on PATH: a clear refusal, exit 2.
# Usage: slurm.sh SKYGRAPH SOURCE_DIR. Exit 77 (skipped) only when Slurm is not installed.
set -uo pipefail
sky=$1; src=$2
for b in slurmctld slurmd sbatch squeue scancel munged; do
  command -v "$b" >/dev/null || [ -x "/usr/sbin/$b" ] || { echo "SKIPPED: $b is not installed (.ci/dev installs slurmctld slurmd slurm-client munge)"; exit 77; }
done
tmp=$(mktemp -d /tmp/skygraph_slurm.XXXXXX)
cluster="$src/tests/e2e/slurm_cluster.sh"
cleanup() {
  "$cluster" stop "$tmp/cluster"
  [ -n "${SKYGRAPH_KEEP_TEST_OUTPUT:-}" ] || rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
# MaxArraySize 8 (indices 0-7): a 12-cell sweep must be chunked, two cells a task.
eval "$("$cluster" start "$tmp/cluster" 2 8)" || fail "the cluster did not start"
cd "$tmp"

sc="$src/graphs/scenarios"
scenarios="$sc/simple_3m_one.yaml,$sc/cluttered_3m_one.yaml,$sc/outdoors_3m_one.yaml"
graphs="$src/graphs/sim_tracking.yaml $src/graphs/variants/camshift.yaml"
grid=(--sweep heads.votes=20,500 --frames 30)
# The success-rate columns of sequences.csv (graph, heads.votes, sequence .. direction_sr).
rates() { cut -d, -f1-9 "$1/sequences.csv"; }

"$sky" compare $graphs --scenarios "$scenarios" "${grid[@]}" --jobs 2 --out local > local.txt 2>&1 || fail "local: $(cat local.txt)"
"$sky" compare $graphs --scenarios "$scenarios" "${grid[@]}" --slurm --out array > array.txt 2>&1 || fail "slurm: $(cat array.txt)"
grep -q "submitted Slurm job [0-9]*: 6 array tasks for 12 cells (2 a task: past the cluster's limit of 8 tasks" array.txt ||
  fail "not chunked past MaxArraySize: $(cat array.txt)"
[ "$(rates local)" = "$(rates array)" ] || fail "the array's numbers are not the local ones: $(diff <(rates local) <(rates array))"
[ "$(wc -l < array/sequences.csv)" -eq 13 ] || fail "expected 12 cells: $(cat array/sequences.csv)"
job=$(cat array/slurm/job.txt)
nodes=$(grep "ArrayJobId=$job " cluster/log/jobcomp.txt | grep -o 'NodeList=[^ ]*' | sort -u | tr '\n' ' ')
[ "$nodes" = "NodeList=n1 NodeList=n2 " ] || fail "the tasks did not spread over both nodes: $nodes"
echo "ok: 12 cells as array $job of 6 tasks (MaxArraySize 8) on $nodes, the same success rates as --jobs 2"

# --no-wait, then --gather when the queue is empty.
"$sky" compare $graphs --scenarios "$scenarios" "${grid[@]}" --slurm --no-wait --out later > later.txt 2> later.err ||
  fail "--no-wait: $(cat later.err)"
job=$(cat later.txt)
grep -q "skygraph compare --gather" later.err || fail "--no-wait says not how to gather: $(cat later.err)"
for _ in $(seq 300); do [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break; sleep 0.2; done
"$sky" compare --gather later > gather.txt 2>&1 || fail "--gather: $(cat gather.txt)"
[ "$(rates local)" = "$(rates later)" ] || fail "--gather's numbers are not the local ones"
echo "ok: --no-wait printed job $job; --gather built the same table"

# A cell forced to fail: a recording whose video is not one.
mkdir -p broken_clip && echo "not a video" > broken_clip/video.avi
printf 'frame,person_id,is_target,visible,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg,moving\n' > broken_clip/truth.csv
"$sky" compare "$src/graphs/sim_tracking.yaml" --scenarios "$sc/simple_3m_one.yaml,$tmp/broken_clip" --frames 30 --slurm --out failing > failing.txt 2>&1
rc=$?
[ "$rc" -eq 1 ] || fail "a failed cell must exit 1, got $rc: $(cat failing.txt)"
job=$(cat failing/slurm/job.txt)
grep -Eq "sim_tracking on broken_clip failed \(exit [0-9]+\), Slurm job $job array index 1, see .*broken_clip/log.txt and .*/slurm/logs/${job}_1.out" failing.txt ||
  fail "the failure is not reported with job, index, exit code and log: $(cat failing.txt)"
grep -q "^sim_tracking,simple_3m_one,simple,0,30" failing/sequences.csv || fail "the rest is missing: $(cat failing/sequences.csv)"
echo "ok: the failed cell named with job $job, index 1, its exit code and logs; the rest of the table written"

# Ctrl-C on the head: the array is cancelled; --resume runs only what is missing.
"$sky" compare $graphs --scenarios "$scenarios" "${grid[@]}" --slurm --slurm-max-running 1 --out resumed > cancel.txt 2>&1 &
head_pid=$!
for _ in $(seq 300); do [ -n "$(ls resumed/runs/*/*/*/cell.done 2>/dev/null)" ] && break; sleep 0.1; done
kill -INT "$head_pid"
wait "$head_pid"
rc=$?
[ "$rc" -eq 130 ] || fail "Ctrl-C must exit 130, got $rc: $(cat cancel.txt)"
job=$(cat resumed/slurm/job.txt)
grep -q "cancelled Slurm job $job" cancel.txt || fail "no word of the cancel: $(cat cancel.txt)"
for _ in $(seq 100); do [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break; sleep 0.1; done
[ -z "$(squeue -h -j "$job" 2>/dev/null)" ] || fail "the array is still queued after Ctrl-C: $(squeue -j "$job")"
done_before=$(ls resumed/runs/*/*/*/cell.done | wc -l)
[ "$done_before" -ge 1 ] && [ "$done_before" -lt 12 ] || fail "expected a partly done sweep, $done_before cells done"
"$sky" compare $graphs --scenarios "$scenarios" "${grid[@]}" --slurm --resume --out resumed > resume.txt 2>&1 || fail "--resume: $(cat resume.txt)"
grep -q "for $((12 - done_before)) cells" resume.txt || fail "--resume did not submit only the $((12 - done_before)) missing cells: $(cat resume.txt)"
grep -q "$done_before reused" resume.txt || fail "--resume did not reuse $done_before cells: $(cat resume.txt)"
[ "$(rates local)" = "$(rates resumed)" ] || fail "the resumed sweep's numbers are not the local ones"
echo "ok: Ctrl-C cancelled job $job after $done_before cells; --resume ran the other $((12 - done_before))"

# No Slurm on PATH: refused before anything runs.
PATH=/nonexistent "$sky" compare "$src/graphs/sim_tracking.yaml" --scenarios "$sc/simple_3m_one.yaml" --slurm --out none > none.txt 2>&1
rc=$?
[ "$rc" -eq 2 ] && grep -q "sbatch is not on PATH" none.txt || fail "without sbatch: exit $rc, $(cat none.txt)"
echo "ok: without sbatch: exit 2, named"

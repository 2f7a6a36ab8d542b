#!/bin/bash
# Issue 18's bar: graphs/mavlink_tracking.yaml (realtime, its own simulated vehicle on loopback)
# follows the walker of course_turn on the PX4-like and the ArduPilot-like vehicle, RUNS runs each
# (run r: world seed r). A run "keeps the walker" when the target is visible in >= 95 % of the
# vehicle's frames (truth.csv) from the first frame it is 0.5 m up; fly p95 is frame in ->
# setpoint handed to the link (stats.json, sink `fly`).
#   tests/bench/mavlink_follow.sh [BUILD] [RUNS] [AUTOPILOTS...]
# Environment: OUT (default out/mavlink_follow), COURSE (default course_turn), EXTRA (more --set).
set -uo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}; runs=${2:-10}; shift 2 2>/dev/null || shift $#
autopilots=("$@"); [ ${#autopilots[@]} -gt 0 ] || autopilots=(px4 ardupilot)
sky=$build/bin/skygraph
[ -x "$sky" ] || { echo "$0: no $sky (build first)" >&2; exit 2; }
course=${COURSE:-course_turn}
out=${OUT:-$here/out/mavlink_follow}
rm -rf "$out"; mkdir -p "$out"
printf "%-10s %-16s %4s %8s %8s %s\n" autopilot course seed in_view fly_p95 result
for a in "${autopilots[@]}"; do
  for ((r = 1; r <= runs; r++)); do
    d=$out/$a/$r; mkdir -p "$out/$a"
    timeout 300 "$sky" run "$here/graphs/mavlink_tracking.yaml" --quiet --out "$d" --set vehicle.autopilot=$a \
      --set vehicle.seed=$r --set vehicle.scenario="$here/graphs/scenarios/$course.yaml" ${EXTRA:-} >"$d.log" 2>&1
    rc=$?
    view=$(awk -F, -f "$here/tests/bench/in_view.awk" "$d/drone_truth.csv" "$d/truth.csv" 2>/dev/null || echo 0)
    p95=$(grep -o '"name": *"fly"[^}]*' "$d/stats.json" 2>/dev/null | grep -o '"latency_p95_ms": *[0-9.]*' | grep -o '[0-9.]*$')
    ok=$(awk -v v="$view" -v rc=$rc 'BEGIN { print (rc == 0 && v >= 0.95) ? "kept" : (rc == 0 ? "lost" : "error " rc) }')
    printf "%-10s %-16s %4d %8s %8.2f %s\n" "$a" "$course" "$r" "$view" "${p95:-0}" "$ok" | tee -a "$out/runs.txt"
  done
done
echo
echo "| autopilot | runs kept (>= 95 % in view) | in view min / median | fly p95 median / max (ms) |"
echo "|---|---|---|---|"
for a in "${autopilots[@]}"; do
  awk -v a="$a" '$1 == a { n++; k += ($6 == "kept"); v[n] = $4; f[n] = $5 }
    END { sort(v, n); sort(f, n); printf "| %s | %d / %d | %.3f / %.3f | %.2f / %.2f |\n", a, k, n, v[1], v[int((n + 1) / 2)], f[int((n + 1) / 2)], f[n] }
    function sort(a, n,   i, j, t) { for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j - 1] + 0 > a[j] + 0; j--) { t = a[j]; a[j] = a[j - 1]; a[j - 1] = t } }' "$out/runs.txt"
done

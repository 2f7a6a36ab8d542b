#!/bin/bash
# Issue 14's soak: the standard graph (graphs/ardrone_tracking.yaml: the simulated AR.Drone on
# loopback, the link, the vision chain, Kalman, the follow controller, realtime) for MINUTES on
# one long course: the walker goes round a closed loop (9.6 m straight, a 90 degree turn over
# 6 s, four times a lap, a 5 s stop every lap), so the world stays the same size while the chain
# runs; the simulated battery lasts MINUTES + 10 (a real one: about 12). No overlay video (it would be gigabytes). `--monitor 10` records, every 10 s, resident
# memory, every cross-thread queue's depth and drops, and each sink's latency p95.
#   tests/bench/soak.sh [BUILD] [MINUTES]        (default build/, 30)
# Environment: OUT (default out/soak). Prints the first and last five minutes side by side
# (medians of the monitor's rows), the slope of resident memory, and the walker's in-view share.
set -uo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}; minutes=${2:-30}
sky=$build/bin/skygraph
[ -x "$sky" ] || { echo "$0: no $sky (build first)" >&2; exit 2; }
out=${OUT:-$here/out/soak}
rm -rf "$out"; mkdir -p "$out"
frames=$((minutes * 60 * 30 + 300))
laps=$(((minutes * 60) / 61 + 1))
{
  echo "# The soak's course: $laps laps of a closed loop (tests/bench/soak.sh)."
  echo "scenario: soak_loop"
  echo "seed: 5"
  echo "ground: cluttered"
  echo "altitude: 3.0"
  echo "frames: $frames"
  echo "exposure_drift: 0.05"
  echo "noise: 3.5"
  # An AR.Drone 2.0 battery lasts about 12 minutes: this one lasts the soak (and 10 min more).
  echo "drone: { profile: study, flight_minutes: $((minutes + 10)) }"
  echo "people:"
  printf "  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200], path: [ { for: 2, speed: 0 }"
  for ((l = 0; l < laps; l++)); do
    for ((s = 0; s < 4; s++)); do printf ", { for: 8, speed: 1.2 }, { for: 6, speed: 1.2, turn_rate: 15 }"; done
    printf ", { for: 5, speed: 0 }"
  done
  echo " ] }"
} >"$out/soak_loop.yaml"
cat >"$out/soak.yaml" <<EOF
# The standard graph on the soak's course, without the overlay video.
extends: $here/graphs/ardrone_tracking.yaml
nodes:
  simdrone: { params: { scenario: $out/soak_loop.yaml } }
  overlay: null
EOF
echo "soak: $minutes min of graphs/ardrone_tracking.yaml on $out/soak_loop.yaml; started $(date +%T)"
"$sky" run "$out/soak.yaml" --monitor 10 --stats --quiet --out "$out/run" >"$out/run.log" 2>&1
rc=$?
echo "soak: exit $rc at $(date +%T)"
m=$out/run/monitor.csv
[ -s "$m" ] || { echo "$0: no $m" >&2; exit 1; }
# Columns by name; medians of the first and the last five minutes of rows (30 rows of 10 s).
awk -F, -v minutes="$minutes" '
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  { t[NR - 1] = $1; n = NR - 1; for (i = 1; i <= NF; i++) v[n, i] = $i }
  function median(c, a, b,   k, m, x, i, j, tmp) {
    m = 0
    for (k = a; k <= b; k++) if (v[k, c] != "") x[++m] = v[k, c] + 0
    for (i = 2; i <= m; i++) for (j = i; j > 1 && x[j - 1] > x[j]; j--) { tmp = x[j]; x[j] = x[j - 1]; x[j - 1] = tmp }
    return m ? x[int((m + 1) / 2)] : "-"
  }
  function most(c, a, b,   k, r) { r = 0; for (k = a; k <= b; k++) if (v[k, c] + 0 > r) r = v[k, c] + 0; return r }
  END {
    w = 30; if (n < 2 * w) w = int(n / 2); if (w < 1) { print "too few rows"; exit 1 }
    a1 = 1; b1 = w; a2 = n - w; b2 = n - 1  # the last row is the partial interval at the end
    if (a2 <= b1) a2 = b1 + 1
    printf "| measure | first %d min | last %d min |\n|---|---|---|\n", w / 6, w / 6
    printf "| resident memory (MB, median) | %s | %s |\n", median(col["rss_mb"], a1, b1), median(col["rss_mb"], a2, b2)
    for (name in col) {
      if (name ~ /^latency_p95_ms:fly$/) printf "| fly latency p95 (ms, median of 10 s windows) | %s | %s |\n", median(col[name], a1, b1), median(col[name], a2, b2)
      if (name ~ /^latency_max_ms:fly$/) printf "| fly latency max (ms, worst window) | %s | %s |\n", most(col[name], a1, b1), most(col[name], a2, b2)
      if (name ~ /^most:/) printf "| queue %s deepest | %s | %s |\n", substr(name, 6), most(col[name], a1, b1), most(col[name], a2, b2)
      if (name ~ /^dropped:/) { d1 = 0; d2 = 0; for (k = a1; k <= b1; k++) d1 += v[k, col[name]]; for (k = a2; k <= b2; k++) d2 += v[k, col[name]]
        printf "| queue %s dropped | %d | %d |\n", substr(name, 9), d1, d2 }
    }
    # Least-squares slope of resident memory over the run (MB per hour).
    c = col["rss_mb"]; st = 0; sv = 0; m = 0
    for (k = 1; k < n; k++) { st += t[k]; sv += v[k, c]; m++ }
    st /= m; sv /= m; num = 0; den = 0
    for (k = 1; k < n; k++) { num += (t[k] - st) * (v[k, c] - sv); den += (t[k] - st) ^ 2 }
    printf "\nresident memory slope: %.2f MB/hour over %d rows (%.0f s)\n", (den > 0 ? num / den * 3600 : 0), n, t[n]
  }' "$m"
awk -F, 'FNR == 1 { next } $3 == 1 { n++; s += $4 } END { printf "walker in view: %.3f of %d target rows (truth.csv)\n", n ? s / n : 0, n }' "$out/run/truth.csv"
grep -A3 "^latency" "$out/run.log" | grep " fly " || true
exit $rc

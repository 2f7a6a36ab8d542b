#!/bin/bash
# Issue 14's realtime table: the standard graph (graphs/variants/external_drone.yaml, realtime)
# flying `skygraph sim serve --profile P` in another process, RUNS runs per profile. Run r flies
# one of four courses (straight 10 m, a 90 degree turn, a sharp turn, two same-clothes walkers
# crossing) with seed r. The drone starts hovering over the walker, as in the standard graph
# (START=floor: on the floor, and the walker waits TAKEOFF_S seconds first... see takeoff courses). A run
# "keeps the walker" when the target is visible in >= 95 % of the server's frames (truth.csv)
# from the first frame the drone is 0.5 m up.
#   tests/bench/realtime_profiles.sh [BUILD] [RUNS] [PROFILES...]
# Environment: OUT (default out/realtime_profiles), EXTRA (more `--set k=v` for the graph).
# Prints one row per run and per profile: runs kept, in-view fraction (min / median), fly p95 (ms).
set -uo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}; runs=${2:-10}; shift 2 2>/dev/null || shift $#
profiles=("$@"); [ ${#profiles[@]} -gt 0 ] || profiles=(study ardrone2_indoor ardrone2_outdoor sluggish twitchy)
sky=$build/bin/skygraph
[ -x "$sky" ] || { echo "$0: no $sky (build first)" >&2; exit 2; }
hover=--hovering; [ "${START:-hover}" = floor ] && hover=
courses=(course_sheet_10m course_turn course_sudden_turn course_sheet_10m_several)
out=${OUT:-$here/out/realtime_profiles}
rm -rf "$out"; mkdir -p "$out"
# Ports away from the drone's own, so a run never talks to a stale server.
at=15556 nav=15554 vid=15555
printf "%-18s %-28s %4s %8s %8s %s\n" profile course seed in_view fly_p95 result
for p in "${profiles[@]}"; do
  for ((r = 1; r <= runs; r++)); do
    c=${courses[$(((r - 1) % ${#courses[@]}))]}; d=$out/$p/$r
    mkdir -p "$d"
    "$sky" sim serve "$here/graphs/scenarios/$c.yaml" --profile "$p" --seed "$r" --out "$d/serve" ${hover} \
      --at-port $at --navdata-port $nav --video-port $vid >"$d/serve.log" 2>&1 &
    spid=$!
    sleep 0.5
    timeout 300 "$sky" run "$here/graphs/variants/external_drone.yaml" --quiet --out "$d/graph" \
      --set drone.at_port=$at --set drone.navdata_port=$nav --set drone.video_port=$vid ${EXTRA:-} >"$d/run.log" 2>&1
    rc=$?
    wait $spid
    # In view: target rows with visible=1 over the frames from take-off (drone up 0.5 m) on.
    view=$(awk -F, -f "$here/tests/bench/in_view.awk" "$d/serve/drone_truth.csv" "$d/serve/truth.csv" 2>/dev/null || echo 0)
    p95=$(grep -o '"name": *"fly"[^}]*' "$d/graph/stats.json" 2>/dev/null | grep -o '"latency_p95_ms": *[0-9.]*' | grep -o '[0-9.]*$')
    ok=$(awk -v v="$view" -v rc=$rc 'BEGIN { print (rc == 0 && v >= 0.95) ? "kept" : (rc == 0 ? "lost" : "error " rc) }')
    printf "%-18s %-28s %4d %8s %8s %s\n" "$p" "$c" "$r" "$view" "${p95:--}" "$ok" | tee -a "$out/runs.txt"
  done
done
echo
echo "| profile | runs kept (>= 95 % in view) | in view min / median | fly p95 median (ms) |"
echo "|---|---|---|---|"
for p in "${profiles[@]}"; do
  awk -v p="$p" '$1 == p { n++; k += ($6 == "kept"); v[n] = $4; f[n] = $5 }
    END { sort(v, n); sort(f, n); printf "| %s | %d / %d | %.3f / %.3f | %s |\n", p, k, n, v[1], v[int((n + 1) / 2)], f[int((n + 1) / 2)] }
    function sort(a, n,   i, j, t) { for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j - 1] + 0 > a[j] + 0; j--) { t = a[j]; a[j] = a[j - 1]; a[j - 1] = t } }' "$out/runs.txt"
done

#!/bin/bash
# Issue 16's figure: how fast a large report is written and opens in headless Chromium.
#   - a real 500-cell comparison: graphs/sim_tracking.yaml over 5 scenarios x a 100-value sweep
#     of the scorer's episode_tail (100 rows that run the same chain: the cells are real runs,
#     --frames 10 each to keep it minutes);
#   - a 30-minute run: RUN_DIR if given (e.g. tests/bench/soak.sh's OUT/run), else the soak is run.
# For each: `skygraph report` wall time, page size, and the browser's time from navigation to
# every plot drawn (tests/e2e/report_browser.js, which also checks the page).
#   tests/bench/report_load.sh [BUILD]      Environment: OUT (default out/report_load), RUN_DIR, JOBS (2)
set -uo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}
sky=$build/bin/skygraph
[ -x "$sky" ] || { echo "$0: no $sky (build first)" >&2; exit 2; }
out=${OUT:-$here/out/report_load}
mkdir -p "$out"
sc=$here/graphs/scenarios
scen="$sc/simple_3m_one.yaml,$sc/cluttered_3m_one.yaml,$sc/outdoors_3m_one.yaml,$sc/simple_3m_several.yaml,$sc/cluttered_4m_one.yaml"
echo "500 cells: compare started $(date +%T)"
"$sky" compare "$here/graphs/sim_tracking.yaml" --scenarios "$scen" --sweep score.episode_tail=1:100:1 --frames 10 \
  --jobs "${JOBS:-2}" --out "$out/cmp500" >"$out/cmp500.log" 2>&1
echo "500 cells: compare exit $? at $(date +%T), $(($(wc -l <"$out/cmp500/sequences.csv") - 1)) cells"
run=${RUN_DIR:-}
if [ -z "$run" ]; then
  OUT="$out/soak" "$here/tests/bench/soak.sh" "$build" 30 || exit 1
  run=$out/soak/run
fi
for d in "$out/cmp500" "$run"; do
  t0=$(date +%s%N)
  "$sky" report "$d" -o "$out/$(basename "$d").html" 2>/dev/null || { echo "report of $d failed" >&2; exit 1; }
  t1=$(date +%s%N)
  echo "$d: skygraph report $(( (t1 - t0) / 1000000 )) ms"
done
echo "frames in the run: $(($(wc -l <"$run/targets.csv") - 1))"
node "$here/tests/e2e/report_browser.js" "$out/cmp500.html" "$out/cmp500.png" "$out/$(basename "$run").html" "$out/run.png"

#!/bin/bash
# skygraph report, end to end and in a real browser:
#   - `skygraph run` of a scored graph (sim_tracking) and of a flight (sim_follow) each write
#     report.html by themselves;
#   - `skygraph compare` of two graphs over three scenarios and a recording whose video is broken
#     writes report.html that renders and names the failed runs (sequence, exit code and log);
#   - `skygraph report DIR -o FILE` writes the same page elsewhere; a folder that is not a run
#     or a comparison is refused with exit 2 and the reason;
#   - each page opened from the file in Debian's Chromium (headless, tests/e2e/report_browser.js):
#     no console error, every plot an SVG with marks, a PNG screenshot in OUTDIR.
# Usage: report.sh SKYGRAPH SOURCE_DIR OUTDIR. Exit 77 (skipped) only when Chromium is not installed.
set -uo pipefail
sky=$1; src=$2; shots=$3
command -v chromium >/dev/null || { echo "SKIPPED: chromium is not installed (.ci/dev installs it)"; exit 77; }
tmp=$(mktemp -d /tmp/skygraph_report.XXXXXX)
trap '[ -n "${SKYGRAPH_KEEP_TEST_OUTPUT:-}" ] || rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$shots"

"$sky" run "$src/graphs/sim_tracking.yaml" --frames 150 --out "$tmp/run" -q || fail "sim_tracking run"
[ -s "$tmp/run/report.html" ] || fail "run did not write report.html"
head -1 "$tmp/run/drone_truth.csv" | grep -q ',u_x,u_y,u_0,v_x,v_y,v_0$' || fail "drone_truth.csv has no view columns"
"$sky" run "$src/graphs/sim_follow.yaml" --frames 150 --out "$tmp/follow" -q || fail "sim_follow run"
[ -s "$tmp/follow/report.html" ] || fail "flight run did not write report.html"
grep -q "Stick commands" "$tmp/follow/report.html" || fail "the flight's page has no stick commands"
"$sky" run "$src/graphs/sim_tracking.yaml" --frames 5 --out "$tmp/noreport" -q --no-report || fail "--no-report run"
[ ! -e "$tmp/noreport/report.html" ] || fail "--no-report wrote report.html"

# A recording that cannot be decoded: its cell fails, the rest of the comparison stands.
mkdir -p "$tmp/rec/broken_walk"
head -c 4096 /dev/urandom >"$tmp/rec/broken_walk/video.avi"
printf 'frame,person_id,is_target,visible,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg,moving\n' \
  >"$tmp/rec/broken_walk/truth.csv"
sc=$src/graphs/scenarios
"$sky" compare "$src/graphs/sim_tracking.yaml" "$src/graphs/variants/kcf.yaml" \
  --scenarios "$sc/simple_3m_one.yaml,$sc/cluttered_3m_several.yaml,$sc/outdoors_4m_one.yaml,$tmp/rec/broken_walk" \
  --frames 60 --jobs 2 --out "$tmp/cmp" >"$tmp/cmp.log" 2>&1
rc=$?
[ $rc = 1 ] || { cat "$tmp/cmp.log"; fail "compare with a failed cell: exit $rc, wanted 1"; }
[ -s "$tmp/cmp/report.html" ] || fail "compare did not write report.html"
grep -q "report: $tmp/cmp/report.html" "$tmp/cmp.log" || fail "compare did not say where the report is"
head -1 "$tmp/cmp/sequences.csv" | grep -q ',run_dir$' || fail "sequences.csv has no run_dir column"

"$sky" report "$tmp/cmp" -o "$tmp/copy.html" 2>"$tmp/rep.log" || fail "skygraph report -o: $(cat "$tmp/rep.log")"
[ -s "$tmp/copy.html" ] || fail "report -o wrote nothing"
mkdir -p "$tmp/empty"
"$sky" report "$tmp/empty" 2>"$tmp/empty.log"
rc=$?
[ $rc = 2 ] && grep -q "not a run folder" "$tmp/empty.log" || fail "an empty folder: exit $rc, $(cat "$tmp/empty.log")"
"$sky" report "$tmp/nowhere" 2>"$tmp/nowhere.log"
rc=$?
[ $rc = 2 ] && grep -q "not a folder" "$tmp/nowhere.log" || fail "a missing folder: exit $rc, $(cat "$tmp/nowhere.log")"

node "$src/tests/e2e/report_browser.js" \
  "$tmp/run/report.html" "$shots/run.png" --expect "Trajectory" --expect "On the ground, metres" --expect "Per node" \
  "$tmp/follow/report.html" "$shots/follow.png" --expect "Stick commands" --expect "controller" \
  "$tmp/cmp/report.html" "$shots/compare.png" --expect "Failed runs (2)" --expect "broken_walk" --expect "exit " \
  --expect "Tracking SR by environment" --expect "study (its footage)" || fail "the browser found problems (above)"
echo "PASS: report pages written by run, compare and report, rendered in Chromium; screenshots in $shots"

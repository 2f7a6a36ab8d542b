#!/bin/bash
# skygraph run --display, under a private Xvfb server:
#   - the window opens and shows the overlay: a screenshot of the X screen (ImageMagick's
#     import) has the overlay's green head circle / body box pixels inside the window;
#   - q in the window (xdotool) ends the run as Ctrl-C does: exit 130, "interrupted", every
#     output flushed (stats.json written, targets.csv rows whole);
#   - the standard realtime graph with --display keeps running (the window's node on the main
#     thread) and Esc ends it, exit 130;
#   - with no display at all: a clear refusal, exit 2, before anything ran (no targets.csv).
# Usage: display.sh SKYGRAPH SOURCE_DIR OUTDIR (the screenshot goes to OUTDIR/display.png).
# Exit 77 (skipped) only when Xvfb, xdotool or ImageMagick is not installed.
set -uo pipefail
sky=$1; src=$2; shots=$3
for b in Xvfb xdotool import /usr/bin/convert /usr/bin/compare; do
  command -v "$b" >/dev/null || { echo "SKIPPED: $b is not installed (.ci/dev installs xvfb xdotool imagemagick)"; exit 77; }
done
tmp=$(mktemp -d /tmp/skygraph_display.XXXXXX)
xpid=; rpid=
cleanup() {
  [ -n "$rpid" ] && kill "$rpid" 2>/dev/null
  [ -n "$xpid" ] && kill "$xpid" 2>/dev/null
  [ -n "${SKYGRAPH_KEEP_TEST_OUTPUT:-}" ] || rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; [ -f "$tmp/run.log" ] && cat "$tmp/run.log"; exit 1; }
mkdir -p "$shots"

# No display: refused before running.
env -u DISPLAY -u WAYLAND_DISPLAY "$sky" run "$src/graphs/sim_tracking.yaml" --display --frames 5 --out "$tmp/none" \
  >"$tmp/none.log" 2>&1
rc=$?
[ $rc = 2 ] || fail "no display: exit $rc, wanted 2 ($(cat "$tmp/none.log"))"
grep -q "no display" "$tmp/none.log" || fail "no display: the message does not say so: $(cat "$tmp/none.log")"
[ ! -e "$tmp/none/targets.csv" ] || fail "no display: the graph ran anyway"

# A private X server. Xvfb picks the display number itself (-displayfd: the first one where every
# listener binds, the abstract socket included) and writes it when it accepts connections: a number
# whose /tmp lock is free can still be held by a server in another mount namespace (a CI sandbox),
# and a client would then reach that one ("could not connect to display").
for attempt in 1 2 3; do
  : >"$tmp/displayfd"
  Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp 3>"$tmp/displayfd" >"$tmp/xvfb.log" 2>&1 &
  xpid=$!
  for _ in $(seq 100); do [ -s "$tmp/displayfd" ] && break; kill -0 "$xpid" 2>/dev/null || break; sleep 0.1; done
  n=$(tr -dc 0-9 <"$tmp/displayfd")
  if [ -n "$n" ] && kill -0 "$xpid" 2>/dev/null && DISPLAY=":$n" xdotool getdisplaygeometry >/dev/null 2>&1; then
    export DISPLAY=":$n"; break
  fi
  echo "Xvfb attempt $attempt: display '${n}' not usable: $(tail -3 "$tmp/xvfb.log")"
  kill "$xpid" 2>/dev/null; wait "$xpid" 2>/dev/null; xpid=
done
[ -n "$xpid" ] || fail "Xvfb did not start ($(cat "$tmp/xvfb.log"))"

# Long enough never to end by itself; the test ends it with q.
"$sky" run "$src/graphs/sim_tracking.yaml" --display --frames 100000 --out "$tmp/run" >"$tmp/run.log" 2>&1 &
rpid=$!
win=
for _ in $(seq 300); do
  win=$(xdotool search --name '^skygraph$' 2>/dev/null | head -1)
  [ -n "$win" ] && [ -s "$tmp/run/targets.csv" ] && [ "$(wc -l <"$tmp/run/targets.csv")" -gt 40 ] && break
  kill -0 "$rpid" 2>/dev/null || fail "the run ended before its window showed"
  sleep 0.1
done
[ -n "$win" ] || fail "no window named skygraph within 30 s"
sleep 0.5
import -window root "$tmp/shot.png" || fail "import could not take the screenshot"
cp "$tmp/shot.png" "$shots/display.png"
# The overlay's green (BGR 60,220,60 = rgb(60,220,60)): the head circle and the body box, drawn 2 px wide.
green=$(/usr/bin/convert "$tmp/shot.png" -fuzz 8% -fill black +opaque "rgb(60,220,60)" -fill white -opaque "rgb(60,220,60)" \
  -colorspace gray -format "%[fx:round(mean*w*h)]" info:)
[ "${green:-0}" -gt 150 ] || fail "the screenshot has $green overlay-green pixels (wanted > 150): no overlay drawn"
# The frame text is white on black (the top-left of the window): some white must be there too.
white=$(/usr/bin/convert "$tmp/shot.png" -fuzz 5% -fill black +opaque white -fill white -opaque white -colorspace gray \
  -format "%[fx:round(mean*w*h)]" info:)
[ "${white:-0}" -gt 50 ] || fail "the screenshot has no overlay text ($white white pixels)"

# No window manager under Xvfb: focus the window directly, then type q through XTEST (a real key press).
xdotool windowfocus --sync "$win" 2>/dev/null || true
xdotool key q
for _ in $(seq 150); do kill -0 "$rpid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$rpid" 2>/dev/null; then fail "q did not end the run within 15 s"; fi
wait "$rpid"
rc=$?
rpid=
[ $rc = 130 ] || fail "after q: exit $rc, wanted 130 (as Ctrl-C)"
grep -q "interrupted after" "$tmp/run.log" || fail "after q: no 'interrupted' line"
[ -s "$tmp/run/stats.json" ] || fail "after q: no stats.json"
awk -F, 'NR > 1 && NF != 11 { bad = 1 } END { exit bad }' "$tmp/run/targets.csv" || fail "after q: targets.csv has a cut row"
# The standard graph (realtime: the window's node runs on the main thread, the rest on theirs): it
# shows, and q ends the flight as Ctrl-C does (the drone lands, exit 130).
"$sky" run "$src/graphs/ardrone_tracking.yaml" --display --out "$tmp/rt" >"$tmp/rt.log" 2>&1 &
rpid=$!
win=
for _ in $(seq 300); do
  win=$(xdotool search --name '^skygraph$' 2>/dev/null | head -1)
  [ -n "$win" ] && [ -s "$tmp/rt/targets.csv" ] && [ "$(wc -l <"$tmp/rt/targets.csv")" -gt 30 ] && break
  kill -0 "$rpid" 2>/dev/null || { cat "$tmp/rt.log"; fail "the realtime run ended before its window showed"; }
  sleep 0.1
done
[ -n "$win" ] || { cat "$tmp/rt.log"; fail "realtime: no window within 30 s"; }
# The window keeps changing (the frame counter, the walker): two screenshots a second apart differ.
import -window root "$tmp/rt1.png" && sleep 1 && import -window root "$tmp/rt2.png" || fail "import could not take the screenshots"
changed=$(/usr/bin/compare -metric AE "$tmp/rt1.png" "$tmp/rt2.png" null: 2>&1 | cut -d' ' -f1)
[ "${changed%.*}" -gt 500 ] || { cat "$tmp/rt.log"; fail "realtime: the window did not change in 1 s ($changed pixels): stalled"; }
xdotool windowfocus --sync "$win" 2>/dev/null || true
xdotool key Escape
for _ in $(seq 200); do kill -0 "$rpid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$rpid" 2>/dev/null; then cat "$tmp/rt.log"; fail "realtime: Esc did not end the run within 20 s"; fi
wait "$rpid"
rc=$?
rpid=
[ $rc = 130 ] || { cat "$tmp/rt.log"; fail "realtime, after Esc: exit $rc, wanted 130"; }

echo "PASS: --display showed the overlay ($green green, $white white pixels; $shots/display.png), q ended the run (exit 130), the realtime graph ran with it ($changed pixels changed in 1 s) and Esc ended it, no display refused (exit 2)"

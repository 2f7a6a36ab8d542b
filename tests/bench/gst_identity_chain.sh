#!/bin/bash
# The GStreamer equivalent of engine_bench's SyncChain and RealtimeHop, on the same
# machine in the same run: 640x480 buffers through 10 `identity` elements, and
# one `queue` hop. Prints ns per element per buffer and CPU us per queue hop,
# then runs engine_bench for skygraph's figures and the ratio.
# Needs gstreamer1.0-tools and gstreamer1.0-plugins-base; skips cleanly without them.
# Usage: tests/bench/gst_identity_chain.sh [build-dir] [buffers]
set -euo pipefail
build=${1:-build}
n=${2:-50000}
if ! command -v gst-launch-1.0 > /dev/null; then
  echo "gst-launch-1.0 not installed (apt-get install gstreamer1.0-tools gstreamer1.0-plugins-base): skipped"
  exit 0
fi
caps="video/x-raw,format=BGR,width=640,height=480,framerate=30/1"
src="videotestsrc num-buffers=$n pattern=black is-live=false ! $caps"
# "CPU-seconds wall-seconds" of one pipeline: the median of 5 runs by wall time.
# CPU from /usr/bin/time (user+sys), wall from nanosecond clocks.
cpu() {
  local runs=()
  for _ in 1 2 3 4 5; do
    local t0 t1 c
    t0=$(date +%s%N)
    c=$( { /usr/bin/time -f "%U %S" gst-launch-1.0 -q $1 > /dev/null; } 2>&1 | tail -1 | awk '{print $1 + $2}')
    t1=$(date +%s%N)
    runs+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN{printf "%.6f", (b - a) / 1e9}') $c")
  done
  printf '%s\n' "${runs[@]}" | sort -n | sed -n 3p | awk '{print $2, $1}'
}
chain() { local c=""; for _ in $(seq "$1"); do c="$c ! identity"; done; echo "$c"; }
base=$(cpu "$src ! fakesink sync=false")
ten=$(cpu "$src $(chain 10) ! fakesink sync=false")
fifty=$(cpu "$src $(chain 50) ! fakesink sync=false")
hop=$(cpu "$src ! queue ! fakesink sync=false")
# The source costs ~25 us a buffer, so ten 0.3 us elements are within its noise:
# take the slope over 0 -> 50 elements, and show the 10-element figure beside it.
per_element=$(awk -v a="${fifty#* }" -v b="${base#* }" -v n="$n" 'BEGIN{printf "%.0f", (a - b) / 50 / n * 1e9}')
per_element10=$(awk -v a="${ten#* }" -v b="${base#* }" -v n="$n" 'BEGIN{printf "%.0f", (a - b) / 10 / n * 1e9}')
per_hop=$(awk -v a="${hop%% *}" -v b="${base%% *}" -v n="$n" 'BEGIN{printf "%.2f", (a - b) / n * 1e6}')
echo "gstreamer: identity ${per_element} ns per element per buffer (wall, 50-element slope; 10 elements: ${per_element10} ns); queue hop ${per_hop} us CPU"
if [ -x "$build/bin/engine_bench" ]; then
  out=$("$build/bin/engine_bench" 2>/dev/null)
  node=$(echo "$out" | grep -o 'ns_per_node_tick=[0-9.k]*' | head -1 | cut -d= -f2)
  hopns=$(echo "$out" | grep -o 'hop_cpu_ns=[0-9.k]*' | head -1 | cut -d= -f2)
  tonum() { awk -v x="$1" 'BEGIN{ if (x ~ /k$/) { sub(/k$/, "", x); x *= 1000 } print x }'; }
  node=$(tonum "$node"); hopns=$(tonum "$hopns")
  echo "skygraph:  passthrough ${node} ns per node per tick; realtime hop $(awk -v h="$hopns" 'BEGIN{printf "%.2f", h / 1000}') us CPU"
  awk -v g="$per_element" -v s="$node" 'BEGIN{printf "ratio per element (gstreamer / skygraph): %.2f\n", g / s}'
  awk -v g="$per_hop" -v s="$hopns" 'BEGIN{printf "ratio per hop (gstreamer / skygraph): %.2f\n", g * 1000 / s}'
fi

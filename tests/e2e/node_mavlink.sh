#!/bin/bash
# The independent MAVLink peer: node-mavlink 2.3.0 (npm, installed by .ci/dev).
#  1. node as the ground station flies `skygraph sim serve --mavlink` (PX4 rules, then ArduPilot's);
#  2. node as a PX4 vehicle that graphs/variants/external_vehicle.yaml commands (the camera: rtp_camera);
#     Ctrl-C ends the run and the link must land it.
#   tests/e2e/node_mavlink.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1; src=$2
pkg=${SKYGRAPH_NODE_MAVLINK_DIR:-/var/cache/skygraph/npm/node_modules/node-mavlink}
command -v node >/dev/null || { echo "node is not installed (run .ci/dev build)"; exit 1; }
[ -f "$pkg/package.json" ] || { echo "node-mavlink@2.3.0 is not installed in $pkg (run .ci/dev build)"; exit 1; }
export NODE_PATH=$(dirname "$pkg")
work=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill $p 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$work"' EXIT
# Ports away from the standard ones, so a run here never meets a vehicle or link elsewhere.
base=$((24000 + $$ % 1000 * 8))
for ap in px4 ardupilot; do
  "$build/bin/skygraph" sim serve "$src/graphs/scenarios/simple_3m_one.yaml" --mavlink --autopilot $ap --no-wait \
    --mavlink-port $base --video-port $((base + 1)) --out "$work/serve_$ap" > "$work/serve_$ap.log" 2>&1 &
  server=$!; pids+=($server)
  for _ in $(seq 300); do grep -q "sim.mavlink: .* listening" "$work/serve_$ap.log" && break; sleep 0.1; done
  grep -q "sim.mavlink: .* listening" "$work/serve_$ap.log" || { echo "sim.mavlink did not come up"; cat "$work/serve_$ap.log"; exit 1; }
  echo "== node-mavlink ground station vs sim.mavlink ($ap)"
  node "$src/tests/e2e/node_mavlink_gcs.js" $base $ap || { cat "$work/serve_$ap.log"; exit 1; }
  kill -INT $server; wait $server || true
done

echo "== mavlink.link vs node-mavlink as a PX4 vehicle"
node "$src/tests/e2e/node_mavlink_vehicle.js" $((base + 2)) > "$work/vehicle.log" 2>&1 &
vehicle=$!; pids+=($vehicle)
"$build/bin/rtp_camera" $((base + 3)) 40 &
pids+=($!)
sleep 0.5
"$build/bin/skygraph" run "$src/graphs/variants/external_vehicle.yaml" --quiet --out "$work/run" --no-report \
  --set drone.port=$((base + 2)) --set drone.local_port=$((base + 4)) --set drone.video_port=$((base + 3)) > "$work/run.log" 2>&1 &
graph=$!; pids+=($graph)
sleep 10
kill -INT $graph
rc=0; wait $graph || rc=$?
wait $vehicle && ok=1 || ok=0
cat "$work/vehicle.log"
grep "mavlink.link" "$work/run.log" || true
[ $ok = 1 ] || { echo "the vehicle's checks failed"; tail -20 "$work/run.log"; exit 1; }
[ $rc = 130 ] || { echo "the graph ended with $rc, not 130 (Ctrl-C)"; tail -20 "$work/run.log"; exit 1; }
[ -s "$work/run/flight.csv" ] || { echo "no flight.csv"; exit 1; }
echo "node-mavlink peer tests passed"

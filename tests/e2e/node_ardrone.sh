#!/bin/bash
# The real third-party client: node-ar-drone 0.3.3 flies `skygraph sim serve` on loopback,
# then our parser and decoder read the video it received (pave_check). Node and the package
# come from the set-up step (.ci/dev); without them this fails and says so.
#   tests/e2e/node_ardrone.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1; src=$2
pkg=${SKYGRAPH_AR_DRONE_DIR:-/var/cache/skygraph/npm/node_modules/ar-drone}
command -v node >/dev/null || { echo "node is not installed (run .ci/dev build)"; exit 1; }
[ -f "$pkg/package.json" ] || { echo "ar-drone@0.3.3 is not installed in $pkg (run .ci/dev build)"; exit 1; }
work=$(mktemp -d)
trap 'kill $server 2>/dev/null || true; wait $server 2>/dev/null || true; rm -rf "$work"' EXIT
"$build/bin/skygraph" sim serve "$src/graphs/scenarios/simple_3m_one.yaml" --out "$work/serve" > "$work/serve.log" 2>&1 &
server=$!
# Bound before the client starts: node sends its one navdata_demo CONFIG ~30 ms in, never again.
for _ in $(seq 600); do
  grep -q "sim.ardrone: listening" "$work/serve.log" && break
  kill -0 $server 2>/dev/null || { cat "$work/serve.log"; exit 1; }
  sleep 0.1
done
grep -q "sim.ardrone: listening" "$work/serve.log" || { echo "sim.ardrone did not come up in 60 s"; cat "$work/serve.log"; exit 1; }
NODE_PATH=$(dirname "$pkg") node "$src/tests/e2e/node_ardrone.js" "$work/video.pave"
"$build/bin/pave_check" "$work/video.pave" 10

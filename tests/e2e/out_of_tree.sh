#!/bin/bash
# Install skygraph, build sdk/examples/hello_plugin and sdk/examples/median_flow (a tracker on
# the SDK's tracker contract) against the installed SDK, drop them on SKYGRAPH_PLUGIN_PATH, run
# graphs that use them: the tracker in the study's chain by one --set, scored.
set -euo pipefail
build=$1 src=$2 sanitize=${3:-}
flags=()
case "$sanitize" in
  address) flags=(-DCMAKE_CXX_FLAGS="-fsanitize=address,undefined" -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined"
                  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined") ;;
  thread) flags=(-DCMAKE_CXX_FLAGS="-fsanitize=thread" -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=thread"
                 -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread") ;;
esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
for f in bin/skygraph lib/skygraph/libskygraph_util.so include/skygraph/skygraph.hpp lib/cmake/skygraph/skygraphConfig.cmake; do
  [ -e "$work/prefix/$f" ] || { echo "install is missing $f"; exit 1; }
done
# Build against the installation only: no path into the source or build tree.
cmake -S "$src/sdk/examples/hello_plugin" -B "$work/hello" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release "${flags[@]}" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/hello" -j2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
if [ -x "$work/hello/hello_test" ]; then "$work/hello/hello_test"; fi
mkdir "$work/plugins"
cp "$work/hello/libhello.so" "$work/plugins/"
export SKYGRAPH_PLUGIN_PATH="$work/plugins"
"$work/prefix/bin/skygraph" plugins | tee "$work/plugins.txt"
grep -q "hello.gamma .*$work/plugins/libhello.so" "$work/plugins.txt"
grep -q "util.dark_blob .*$work/prefix/lib/skygraph/libskygraph_util.so" "$work/plugins.txt"
"$work/prefix/bin/skygraph" inspect hello.gamma | grep -q "gamma           double  default 1"
"$work/prefix/bin/skygraph" run "$src/sdk/examples/hello_plugin/hello.yaml" --out "$work/out" 2>&1 | tee "$work/run.txt"
[ "$(wc -l < "$work/out/track_error.csv")" -eq 61 ]
grep -q "60/60 frames within the true radius" "$work/run.txt"
echo "out-of-tree plugin: ok"

cmake -S "$src/sdk/examples/median_flow" -B "$work/mf" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release "${flags[@]}" > "$work/mf_configure.log" || { cat "$work/mf_configure.log"; exit 1; }
cmake --build "$work/mf" -j2 > "$work/mf_build.log" || { cat "$work/mf_build.log"; exit 1; }
if [ -x "$work/mf/median_flow_test" ]; then "$work/mf/median_flow_test"; fi
cp "$work/mf/libmedian_flow.so" "$work/plugins/"
"$work/prefix/bin/skygraph" inspect example.median_flow | grep -q "contract: tracker (skygraph/contracts/tracker.hpp)"
# Scored in the simulator's chain (eval line: frames, head %, tracking %, direction %) ...
"$work/prefix/bin/skygraph" run "$src/graphs/sim_tracking.yaml" --set body.type=example.median_flow --frames 300 \
  --out "$work/mf_sim" 2>&1 | tee "$work/mf_sim.txt"
tracking=$(sed -n 's/^eval: | score | [0-9]* | [0-9.]* % | \([0-9.]*\) % .*/\1/p' "$work/mf_sim.txt")
echo "example.median_flow in sim_tracking: tracking $tracking %"
awk -v t="$tracking" 'BEGIN { exit !(t >= 90) }'
# ... and dropped into the offline graph on a video file.
"$work/prefix/bin/skygraph" sim render "$src/graphs/scenarios/simple_3m_one.yaml" --frames 60 --out "$work/video" > /dev/null
"$work/prefix/bin/skygraph" run "$src/graphs/offline_tracking.yaml" --set source.path="$work/video/video.avi" \
  --set body.type=example.median_flow --out "$work/mf_offline" -q
[ "$(wc -l < "$work/mf_offline/targets.csv")" -eq 61 ]
grep -q "type: example.median_flow" "$work/mf_offline/resolved_graph.yaml"
echo "out-of-tree tracker: ok"

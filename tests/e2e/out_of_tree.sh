#!/bin/bash
# Install skygraph, build sdk/examples/hello_plugin against the installed SDK,
# drop it on SKYGRAPH_PLUGIN_PATH and run a graph that uses it.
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

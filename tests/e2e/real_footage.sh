#!/bin/bash
# The offline chain on real footage it was not built for: vtest.avi from Debian's
# opencv-doc (real pedestrians, elevated oblique camera, 768x576) must run to the
# end without error; prints its speed. The package is large: only vtest.avi is
# extracted, cached outside the repository. Exit 77 (skipped) if it cannot be had.
set -uo pipefail
bin=$1 src=$2
cache=${SKYGRAPH_DATA_CACHE:-/var/cache/skygraph}/opencv-doc
video=$cache/vtest.avi
if [ ! -s "$video" ]; then
  mkdir -p "$cache" || { echo "SKIP: cannot create $cache"; exit 77; }
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  if ! (cd "$tmp" && timeout 300 apt-get download opencv-doc > /dev/null 2>&1); then
    (apt-get update -qq > /dev/null 2>&1 && cd "$tmp" && timeout 300 apt-get download opencv-doc > /dev/null 2>&1) ||
      { echo "SKIP: apt-get download opencv-doc failed (no network or package)"; exit 77; }
  fi
  dpkg-deb --fsys-tarfile "$tmp"/opencv-doc_*.deb | tar -x -C "$tmp" ./usr/share/doc/opencv-doc/examples/data/vtest.avi ||
    { echo "SKIP: vtest.avi not in opencv-doc"; exit 77; }
  mv "$tmp/usr/share/doc/opencv-doc/examples/data/vtest.avi" "$video"
fi
out=$(mktemp -d)
start=$(date +%s%N)
"$bin" run "$src/graphs/offline_tracking.yaml" --set source.path="$video" --set overlay.file=overlay.avi --out "$out" --stats \
  > "$out/log.txt" 2>&1
code=$?
end=$(date +%s%N)
tail -3 "$out/log.txt"
[ $code -eq 0 ] || { cat "$out/log.txt"; echo "FAIL: exit $code"; exit 1; }
rows=$(($(wc -l < "$out/targets.csv") - 1))
[ "$rows" -eq 795 ] || { echo "FAIL: $rows rows in targets.csv, vtest.avi has 795 frames"; exit 1; }
echo "vtest.avi: $rows frames in $(( (end - start) / 1000000 )) ms ($(awk -v n=$rows -v t=$((end - start)) 'BEGIN{printf "%.1f", t / 1e6 / n}') ms/frame incl. decode and overlay)"
rm -rf "$out"

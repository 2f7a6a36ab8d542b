#!/bin/bash
# The offline chain on real footage it was not built for: vtest.avi from Debian's
# opencv-doc (real pedestrians, elevated oblique camera, 768x576) must run to the
# end without error; prints its speed. The package is large: only vtest.avi is
# extracted, cached outside the repository. Exit 77 (skipped) if it cannot be had.
set -uo pipefail
bin=$1 src=$2
. "$(dirname "$0")/opencv_doc.sh"
opencv_doc_fetch vtest.avi
video=$cache/vtest.avi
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

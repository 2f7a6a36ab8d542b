#!/bin/bash
# The simulator with real aerial photos as the floor (aero1.jpg, aero3.jpg from Debian's
# opencv-doc: roofs, roads, trees, red tiles near the shirts' hue): the tracking graph must
# keep the target through a same-clothes crossing on ground it was never tuned on.
# Prints head / tracking / direction success per photo. Exit 77 (skipped) when the
# package cannot be had.
set -uo pipefail
bin=$1 src=$2 floor=${3:-0.85}
. "$(dirname "$0")/opencv_doc.sh"
opencv_doc_fetch aero1.jpg aero3.jpg
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
for photo in aero1 aero3; do
  cat > "$work/$photo.yaml" <<YAML
scenario: ${photo}_3m_several
seed: 301
ground: outdoors
ground_photo: { file: $cache/$photo.jpg, width: 6 }
altitude: 3.0
frames: 300
noise: 3
people:
  - { id: 1, target: true, start: [0, 0], heading: 0, clothes: [50, 60, 200],
      path: [ { for: 4, speed: 1.1 }, { for: 6, speed: 1.1, turn_rate: 12 } ] }
  - { id: 2, start: [3.5, -2.5], heading: 110, clothes: [50, 60, 200], path: [ { for: 10, speed: 1.0 } ] }
YAML
  "$bin" run "$src/graphs/sim_tracking.yaml" --quiet --set camera.scenario="$work/$photo.yaml" --out "$work/$photo" \
    > "$work/$photo.log" 2>&1 || { cat "$work/$photo.log"; echo "FAIL: $photo: exit $?"; fail=1; continue; }
  sr() { grep -o "\"$1\": [0-9.]*" "$work/$photo/metrics.json" | awk '{print $2}'; }
  echo "$photo: head $(sr head_sr), tracking $(sr tracking_sr), direction $(sr direction_sr)"
  awk -v t="$(sr tracking_sr)" -v f="$floor" 'BEGIN{exit !(t >= f)}' ||
    { echo "FAIL: $photo: tracking $(sr tracking_sr) < $floor"; fail=1; }
done
exit $fail

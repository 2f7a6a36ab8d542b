#!/bin/bash
# Issue 14's sync table: graphs/sim_follow.yaml (deterministic) over every course_* scenario x
# every drone profile x SEEDS seeds, `episode_success` from each run's metrics.json.
#   tests/bench/follow_profiles.sh [BUILD] [SEEDS] [PROFILES...]   (default build/, 10, all five)
# Environment: OUT (default out/follow_profiles), JOBS (default 2), EXTRA (more `--set k=v`), SKY (the
# skygraph binary, default BUILD/bin/skygraph: a snapshot keeps a long sweep off a rebuild).
# Prints episodes kept per profile and per environment (the scenario's `ground:`), then the
# failed episodes (course:seed). Overlay videos are deleted as each run ends (disk).
# The last column is the realtime bar's measure on these deterministic runs: the runs whose walker
# stayed in view >= 95 % of the frames (tests/bench/in_view.awk, as realtime_profiles.sh counts); an
# episode may succeed without it (lost, re-found after rising, followed to the goal).
set -uo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}; seeds=${2:-10}; shift 2 2>/dev/null || shift $#
profiles=("$@"); [ ${#profiles[@]} -gt 0 ] || profiles=(study ardrone2_indoor ardrone2_outdoor sluggish twitchy)
sky=${SKY:-$build/bin/skygraph}
[ -x "$sky" ] || { echo "$0: no $sky (build first)" >&2; exit 2; }
out=${OUT:-$here/out/follow_profiles}
rm -rf "$out"; mkdir -p "$out"
for p in "${profiles[@]}"; do
  for c in "$here"/graphs/scenarios/course_*.yaml; do
    for ((s = 1; s <= seeds; s++)); do echo "$p $(basename "$c" .yaml) $s"; done
  done
done >"$out/jobs"
one() {
  p=$1 c=$2 s=$3 d=$out/$1/$2/$3
  mkdir -p "$d"
  # shellcheck disable=SC2086
  "$sky" run "$here/graphs/sim_follow.yaml" --quiet --set camera.scenario="scenarios/$c.yaml" --set camera.seed="$s" \
    --set camera.profile="$p" ${EXTRA:-} --out "$d" >"$d/log" 2>&1
  rm -f "$d/overlay.avi"
  ok=error
  if [ -f "$d/metrics.json" ]; then grep -q '"episode_success": true' "$d/metrics.json" && ok=1 || ok=0; fi
  env=$(awk '$1 == "ground:" { print $2; exit }' "$here/graphs/scenarios/$c.yaml")
  view=$(awk -F, -f "$here/tests/bench/in_view.awk" "$d/drone_truth.csv" "$d/truth.csv" 2>/dev/null || echo 0)
  echo "$p $c $s ${env:-?} $ok ${view:-0}" >>"$out/results"
}
export -f one; export out sky here EXTRA
xargs -P "${JOBS:-2}" -L 1 bash -c 'one "$@"' _ <"$out/jobs"
sort -o "$out/results" "$out/results"
awk '{ n[$1]++; k[$1] += ($5 == "1"); e[$1 " " $4]++; ke[$1 " " $4] += ($5 == "1"); envs[$4] = 1; iv[$1] += ($6 >= 0.95)
       if ($5 != "1") f[$1] = f[$1] " " $2 ":" $3 ($5 == "error" ? "(error)" : "") }
     END {
       printf "| profile | all |"; for (v in envs) printf " %s |", v; printf " in view >= 95 %% |\n|---|---|"; for (v in envs) printf "---|"; printf "---|\n"
       for (p in n) {
         printf "| %s | %d / %d (%.1f %%) |", p, k[p], n[p], 100 * k[p] / n[p]
         for (v in envs) if (e[p " " v]) printf " %d / %d |", ke[p " " v], e[p " " v]; else printf " - |"
         printf " %d / %d |\n", iv[p], n[p]
       }
       for (p in n) if (f[p] != "") printf "\n%s failed:%s\n", p, f[p]
     }' "$out/results"

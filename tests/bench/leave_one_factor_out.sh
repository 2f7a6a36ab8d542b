#!/bin/bash
# Issue 13's leave-one-factor-out table: for each appearance factor X, the chain is tuned without X
# and measured on scenes with X. "Tuned" is what can be done mechanically and honestly: a choice
# among the configurations of a sweep (SWEEP, default head.snap=1.5,3, the last choice made by
# hand on tune/), taken by the six-cell mean on tune/ draws rendered with `randomize: { except: [X] }`;
# the chosen configuration is then scored on unseen/ (where every scene has every factor). The
# same choice on the same draws with every factor, and the best configuration on unseen/ (the
# oracle nobody may tune on), stand beside it; the "effect" of X is, per configuration, on
# those tune/ draws (the draws with every factor minus the same draws without X).
#   tests/bench/leave_one_factor_out.sh [BUILD]
# Environment: OUT (default out/leave_one_factor_out), SWEEP (a `--sweep` argument), DRAWS (which
# tune/ draws, default "r1 r2": 24 sequences; all six is 72), FACTOR_GROUPS (factor groups, below), JOBS.
# About 4 s of a core per sequence and configuration: the default is ~35 min on 2 cores.
set -uo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}
sky=$build/bin/skygraph
[ -x "$sky" ] || { echo "$0: no $sky (build first)" >&2; exit 2; }
out=${OUT:-$here/out/leave_one_factor_out}
sweep=${SWEEP:-head.snap=1.5,3}
draws=${DRAWS:-r1 r2}
jobs=${JOBS:-2}
# Factor groups: name=factor,factor (the randomize factors, README "randomize").
groups=${FACTOR_GROUPS:-head=hair,caps clothing=clothes,sleeves,pattern,bags,skin ground_hue=ground_hue shadows=shadows
light=lighting,white_balance,exposure sensor=noise,compression,blur camera=camera size=size ground=ground}
mkdir -p "$out"

# One scenario folder per group (and "all"): the chosen tune/ draws, X left out of their randomize.
make_set() {  # make_set NAME EXCEPT
  local d=$out/sets/$1; rm -rf "$d"; mkdir -p "$d"
  for r in $draws; do
    for f in "$here"/graphs/scenarios/tune/*_"$r".yaml; do
      if [ -n "$2" ]; then
        sed -E "s/^randomize: \{ seed: ([0-9]+) \}/randomize: { seed: \1, except: [$2] }/" "$f" >"$d/$(basename "$f")"
        grep -q "except: \[$2\]" "$d/$(basename "$f")" || { echo "$0: $f: no 'randomize: { seed: N }' line" >&2; exit 2; }
      else
        cp "$f" "$d/"
      fi
    done
  done
}
# Six-cell mean per configuration of a compare's sequences.csv: "config mean" lines (config = the
# sweep's columns, between graph and sequence), frame-weighted tracking per ground x one/several.
six() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; nc = col["sequence"]; next }
    { cf = ""; for (i = 2; i < nc; i++) cf = cf (i > 2 ? ";" : "") $i
      k = ($col["sequence"] ~ /several/) ? "several" : "one"; c = cf SUBSEP $col["ground"] SUBSEP k
      t[c] += $col["frames"] * $col["tracking_sr"]; fr[c] += $col["frames"]; cfs[cf] = 1 }
    END { split("one several", K, " "); split("simple cluttered outdoors", G, " ")
      for (cf in cfs) { m = 0; n = 0
        for (a = 1; a <= 2; a++) for (b = 1; b <= 3; b++) { c = cf SUBSEP G[b] SUBSEP K[a]; if (fr[c]) { m += 100 * t[c] / fr[c]; n++ } }
        printf "%s %.1f\n", cf, n ? m / n : 0 } }' "$1" | sort
}
compare() {  # compare NAME SCENARIOS
  [ -s "$out/$1/sequences.csv" ] && return 0  # done by an earlier, interrupted run
  "$sky" compare "$here/graphs/sim_tracking.yaml" --scenarios "$2" --jobs "$jobs" --out "$out/$1" --sweep "$sweep" \
    >"$out/$1.log" 2>&1 || { echo "$0: compare $1 failed (see $out/$1.log)" >&2; exit 1; }
  find "$out/$1" -name overlay.avi -delete
}

make_set all ""
compare tune_all "$out/sets/all"
compare unseen "$here/graphs/scenarios/unseen"
for g in $groups; do
  name=${g%%=*} fs=${g#*=}
  make_set "$name" "${fs//,/, }"
  compare "tune_minus_$name" "$out/sets/$name"
done

# The best configuration of a .six file; configurations within 0.1 of it tie ("a=b"): a tuner
# cannot tell them apart on those draws.
best() { sort -k2,2nr | awk 'NR == 1 { top = $2 } $2 >= top - 0.1 - 1e-6 { s = s (s == "" ? "" : "=") $1 } END { print s }'; }
# The score of configuration(s) c (a=b: each, a/b) in a .six file.
score() { awk -v c="$2" 'BEGIN { n = split(c, w, "=") } { v[$1] = $2 } END { for (i = 1; i <= n; i++) s = s (i > 1 ? "/" : "") v[w[i]]; print s }' "$1"; }
six "$out/tune_all/sequences.csv" >"$out/tune_all.six"
six "$out/unseen/sequences.csv" >"$out/unseen.six"
pick_all=$(best <"$out/tune_all.six") oracle=$(best <"$out/unseen.six")
{
echo "Configurations: --sweep $sweep (six-cell mean, frame-weighted tracking; tune/ draws: $draws)"
echo "unseen/ per configuration: $(tr '\n' ' ' <"$out/unseen.six"); best on unseen (oracle): $oracle"
echo
echo "| left out while tuning | factors | tune without X, per configuration | chosen | its unseen (scenes with X) | chosen with every factor: $pick_all, unseen | effect of X on tune (with X minus without), per configuration |"
echo "|---|---|---|---|---|---|---|"
for g in $groups; do
  name=${g%%=*} fs=${g#*=}
  six "$out/tune_minus_$name/sequences.csv" >"$out/tune_minus_$name.six"
  pick=$(best <"$out/tune_minus_$name.six")
  cost=$(awk 'NR == FNR { a[$1] = $2; next } { s = s (s == "" ? "" : " / ") sprintf("%+.1f", a[$1] - $2) } END { print s }' \
    "$out/tune_all.six" "$out/tune_minus_$name.six")
  printf "| %s | %s | %s | %s | %s | %s | %s |\n" "$name" "$fs" "$(tr '\n' ' ' <"$out/tune_minus_$name.six" | sed 's/ $//')" \
    "$pick" "$(score "$out/unseen.six" "$pick")" "$(score "$out/unseen.six" "$pick_all")" "$cost"
done
} | tee "$out/table.md"

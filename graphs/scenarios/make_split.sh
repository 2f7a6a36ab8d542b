#!/bin/bash
# Writes the frozen split from the twelve hand-written sequences ({simple, cluttered,
# outdoors} x {3m, 4m} x {one, several}): each copy keeps the people and their paths and
# draws every appearance factor from its own randomize seed (and a new ground seed).
#   tune/    6 draws per sequence (seeds 1000+; r3-r6 added later, r1-r2 as first written): tune here
#   unseen/  5 draws per sequence (seeds 9000+): score only; never tune on what it shows
# Run once; the files are committed so that the split stays frozen.
set -euo pipefail
cd "$(dirname "$0")"
write() {  # template split draws first_seed
  local t=$1 split=$2 n=$3 seed=$4
  for ((d = 1; d <= n; d++, seed++)); do
    local name=${t%.yaml}_r$d out=$split/${t%.yaml}_r$d.yaml
    { echo "# $t with every appearance factor drawn from randomize seed $seed (make_split.sh)"
      sed -e "s/^scenario: .*/scenario: $name/" -e "s/^seed: .*/seed: $seed/" -e '/^#/d' "$t"
      echo "randomize: { seed: $seed }"; } > "$out"
  done
}
i=0
for g in simple cluttered outdoors; do
  for a in 3m 4m; do
    for c in one several; do
      write ${g}_${a}_${c}.yaml tune 6 $((1000 + 10 * i))
      write ${g}_${a}_${c}.yaml unseen 5 $((9000 + 10 * i))
      i=$((i + 1))
    done
  done
done

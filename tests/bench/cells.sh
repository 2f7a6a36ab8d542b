#!/bin/bash
# The issue tables from a `skygraph compare` folder: per graph, tracking and direction SR by
# ground x one / several people (mean over the cell's sequences), head SR, and the worst
# single sequence.   tests/bench/cells.sh OUT/sequences.csv
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: $0 COMPARE_OUT/sequences.csv" >&2; exit 2; }
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  $col["exit"] != 0 { failed[$1]++; next }
  {
    g = $1; n = $col["sequence"]; kind = (n ~ /several/) ? "several" : "one"; cell = g SUBSEP $col["ground"] SUBSEP kind
    t[cell] += $col["tracking_sr"]; d[cell] += $col["direction_sr"]; h[cell] += $col["head_sr"]; c[cell]++
    graphs[g] = 1
    if (!(g in worst) || $col["tracking_sr"] < worst[g]) { worst[g] = $col["tracking_sr"]; worst_seq[g] = n }
  }
  END {
    split("simple cluttered outdoors", grounds, " ")
    for (g in graphs) {
      printf "%s\n| cell | simple | cluttered | outdoors |\n|---|---|---|---|\n", g
      split("one several", kinds, " ")
      for (k = 1; k <= 2; k++) for (m = 1; m <= 3; m++) {
        row = ""
        for (q = 1; q <= 3; q++) {
          cell = g SUBSEP grounds[q] SUBSEP kinds[k]
          v = (m == 1 ? t[cell] : m == 2 ? d[cell] : h[cell])
          row = row sprintf(" %s |", c[cell] ? sprintf("%.1f", 100 * v / c[cell]) : "-")
        }
        printf "| %s, %s |%s\n", (m == 1 ? "tracking" : m == 2 ? "direction" : "head"), kinds[k], row
      }
      printf "worst sequence: %s %.1f %%; failed runs: %d\n\n", worst_seq[g], 100 * worst[g], failed[g] + 0
    }
  }' "$1"

# The walker's in-view share of a flight: target rows of truth.csv with visible = 1, over the frames
# from the first one the drone is 0.5 m up (drone_truth.csv). Prints e.g. 0.987.
#   awk -F, -f tests/bench/in_view.awk DIR/drone_truth.csv DIR/truth.csv
FNR == 1 { next }
FILENAME ~ /drone_truth/ { if (!up && $5 >= 0.5) up = $1 + 0; if (up == "") up = 0; next }
$3 == 1 && $1 >= up { n++; v += $4 }
END { printf "%.3f", n ? v / n : 0 }

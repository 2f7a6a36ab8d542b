#!/bin/bash
# Fuzzes skygraph's parsers with libFuzzer. Build the `fuzz` preset first (.ci/dev build fuzz).
#
#   tests/fuzz/run.sh [--seconds N] [--build DIR] [TARGET...]     (default: 600 s, build-fuzz, every target)
#   tests/fuzz/run.sh --seconds 600                               the documented long run
#
# Each target starts from its seed folders (DIR/fuzz/<target>.seeds, written by CMake) plus the corpus
# earlier runs grew (DIR/fuzz/<target>/corpus). A crash, leak, timeout or sanitizer report stops that
# target and leaves the input in DIR/fuzz/<target>/ (crash-*, leak-*, timeout-*): fix it, then copy
# the file to tests/fuzz/regressions/<target>/ so every build replays it.
# Prints one line per target (executions, crashes); exits 1 if any target failed.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
seconds=600
build="$here/../../build-fuzz"
targets=()
while (($#)); do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
if ((${#targets[@]} == 0)); then
  for s in "$build"/fuzz/*.seeds; do [[ -e "$s" ]] && targets+=("$(basename "$s" .seeds)"); done
fi
if ((${#targets[@]} == 0)); then
  echo "run.sh: no fuzz targets in $build (configure and build the fuzz preset: .ci/dev build fuzz)" >&2
  exit 2
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$here/../sanitizers/lsan.supp:print_suppressions=0}"
failed=0
printf '%-12s %10s %12s %8s %s\n' target seconds executions crashes "corpus"
for t in "${targets[@]}"; do
  exe="$build/bin/${t}_fuzz"
  if [[ ! -x "$exe" ]]; then
    echo "run.sh: $exe is missing (not a fuzz build?)" >&2
    failed=1
    continue
  fi
  work="$build/fuzz/$t"
  mkdir -p "$work/corpus"
  seeds=()
  while IFS= read -r d; do [[ -n "$d" && -d "$d" ]] && seeds+=("$d"); done < "$build/fuzz/$t.seeds"
  log="$work/last.log"
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/" "$work/corpus" "${seeds[@]}" > "$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  # libFuzzer stops at the first failing input: a target has 0 or 1 crash per run.
  printf '%-12s %10s %12s %8s %s\n' "$t" "$seconds" "${execs:-?}" "$((rc == 0 ? 0 : 1))" \
    "$(find "$work/corpus" -type f | wc -l) inputs"
  if (( rc != 0 )); then
    failed=1
    echo "--- $t failed (exit $rc); the end of $log:" >&2
    tail -40 "$log" >&2
  fi
done
exit $failed

#!/usr/bin/env bash
# The fuzzers of tests/fuzz/ (scene parser, JSON reader, study file, restart reader, snapshot reader,
# params.json as gouge cosserat reads it) run for longer than CTest's 20 s each, with a fresh random
# seed and their own corpus, one after the other on one core. A crash leaves crash-*, leak-* or
# timeout-* in WORKDIR/TARGET; once the reader is fixed, copy it into tests/fuzz/regressions/TARGET/,
# so that every later CTest run replays it. The last lines of each run (executions, new inputs,
# slowest input, peak memory) are the figures.
# Usage: bench/fuzz_long.sh [SECONDS] [WORKDIR] [scene|json|study|restart|snapshot|params|all]
#   (needs a build folder configured with clang++ installed: build/; or set BUILD=...)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
fuzz_dir=$here/../tests/fuzz
seconds=${1:-600} work=${2:-/tmp/gouge-fuzz-long} which=${3:-all}
build=${BUILD:-$here/../build}
# an input counts as a hang after TIMEOUT s of wall time: the runs are niced, and on a loaded machine
# an input of a second's work can take ten
timeout=${TIMEOUT:-60}
run() {
  local target=$1 max_len=$2; shift 2
  local fuzz=$build/tests/fuzz/fuzz_$target
  [ -x "$fuzz" ] || { echo "fuzz_long.sh: $fuzz not built (cmake needs clang++)" >&2; exit 2; }
  mkdir -p "$work/$target/corpus"
  local seeds=("$@")
  [ -d "$fuzz_dir/regressions/$target" ] && seeds+=("$fuzz_dir/regressions/$target")
  echo "== fuzz_$target, $seconds s"
  (cd "$work/$target" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 nice "$fuzz" \
    -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb=2048 -max_len="$max_len" -print_final_stats=1 \
    "$work/$target/corpus" "${seeds[@]}" 2>&1 | tail -8)
}
case "$which" in scene|all) run scene 8192 -dict="$fuzz_dir/scene.dict" "$here/../data/scenes";; esac
case "$which" in json|all) run json 8192 -dict="$fuzz_dir/json.dict" "$fuzz_dir/json_seeds";; esac
case "$which" in study|all) run study 8192 -dict="$fuzz_dir/study.dict" "$fuzz_dir/study_seeds";; esac
case "$which" in restart|all) run restart 65536 "$fuzz_dir/restart_seeds";; esac
case "$which" in snapshot|all) run snapshot 4096 "$fuzz_dir/snapshot_seeds";; esac
case "$which" in params|all) run params 8192 -dict="$fuzz_dir/json.dict" "$fuzz_dir/json_seeds";; esac

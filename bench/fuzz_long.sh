#!/usr/bin/env bash
# The fuzzers (scene parser, JSON reader) run for longer than CI's 20 s each, with a fresh random seed
# and their own corpus, one after the other on one core. A crash leaves crash-* in WORKDIR/TARGET; copy
# it into tests/fuzz/regressions/ (scene) or tests/fuzz/json_seeds/ (JSON) once fixed, so that every
# later CI run replays it. The last lines of each run (executions, coverage, peak memory) are the figures.
# Usage: bench/fuzz_long.sh [SECONDS] [WORKDIR] [scene|json|all]
#   (needs a build folder with clang++ installed: build/; or set BUILD=...)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
seconds=${1:-600} work=${2:-/tmp/gouge-fuzz-long} which=${3:-all}
build=${BUILD:-$here/../build}
run() {
  local target=$1 dict=$2; shift 2
  local fuzz=$build/tests/fuzz/fuzz_$target
  [ -x "$fuzz" ] || { echo "fuzz_long.sh: $fuzz not built (cmake needs clang++)" >&2; exit 2; }
  mkdir -p "$work/$target/corpus"
  (cd "$work/$target" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 nice "$fuzz" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 -dict="$dict" -print_final_stats=1 \
    "$work/$target/corpus" "$@" 2>&1 | tail -8)
}
case "$which" in scene|all) run scene "$here/../tests/fuzz/scene.dict" "$here/../data/scenes" "$here/../tests/fuzz/regressions";; esac
case "$which" in json|all) run json "$here/../tests/fuzz/json.dict" "$here/../tests/fuzz/json_seeds";; esac

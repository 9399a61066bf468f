#!/usr/bin/env bash
# The scene-parser fuzzer run for longer than CI's 20 s, with a fresh random seed and its own corpus, on
# one core. A crash leaves crash-* in WORKDIR; copy it into tests/fuzz/regressions/ once fixed, so that
# every later CI run replays it.
# Usage: bench/fuzz_long.sh [SECONDS] [WORKDIR]   (needs a build folder with clang++ installed: build/)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
seconds=${1:-600} work=${2:-/tmp/gouge-fuzz-long}
fuzz=${FUZZ:-$here/../build/tests/fuzz/fuzz_scene}
[ -x "$fuzz" ] || { echo "fuzz_long.sh: $fuzz not built (cmake needs clang++; or set FUZZ=...)" >&2; exit 2; }
mkdir -p "$work/corpus"
cd "$work"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 "$fuzz" -max_total_time="$seconds" -timeout=10 \
  -rss_limit_mb=2048 -max_len=8192 -dict="$here/../tests/fuzz/scene.dict" -print_final_stats=1 \
  "$work/corpus" "$here/../data/scenes" "$here/../tests/fuzz/regressions"

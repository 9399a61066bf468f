#!/usr/bin/env bash
# Parse time of the TOML reader against the file size, up to the input limits (common/input_limits.h):
# `gouge check --no-estimate` on the tiny scene grown by N extra [[stages]] entries (many tables, up to
# kMaxSceneStages) and
# by a radii array of N entries over lines of 10 (long arrays, refused after parsing for its length
# mismatch with mass_fractions, so the time is the parse). Prints size in bytes and the median of 3 runs.
# Usage: bench/parse_time.sh [GOUGE]   (default build/apps/gouge)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
gouge=${1:-$here/../build/apps/gouge}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tiny=$here/../data/scenes/tiny.toml
median() { sort -g | sed -n 2p; }
timeit() {
  for _ in 1 2 3; do
    /usr/bin/time -f %e "$gouge" check --no-estimate "$1" >/dev/null 2>"$work/t" || true
    tail -1 "$work/t"
  done | median
}
printf "%-8s %8s %10s %8s\n" kind entries bytes seconds
for n in 30 60 120 250; do
  f=$work/stages_$n.toml
  { cat "$tiny"; for ((i = 0; i < n; i++)); do printf '\n[[stages]]\ntype = "shear"\nvelocity_mm_per_s = 1.5\nstrain = 0.01\n'; done; } > "$f"
  printf "%-8s %8d %10d %8s\n" stages "$n" "$(stat -c %s "$f")" "$(timeit "$f")"
done
for n in 1250 2500 5000 10000; do
  f=$work/radii_$n.toml
  python3 - "$tiny" "$n" "$f" <<'PY'
import sys
text = open(sys.argv[1]).read()
n = int(sys.argv[2])
rows = [", ".join(["0.1"] * 10) for _ in range(n // 10)]
text = text.replace("radii_mm = [0.2, 0.15, 0.1]", "radii_mm = [\n  " + ",\n  ".join(rows) + "]")
open(sys.argv[3], "w").write(text)
PY
  printf "%-8s %8d %10d %8s\n" radii "$n" "$(stat -c %s "$f")" "$(timeit "$f")"
done

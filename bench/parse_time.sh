#!/usr/bin/env bash
# Parse time of the TOML reader against the file size, up to the input limits (common/input_limits.h):
# `gouge check --no-estimate` on the tiny scene grown by N extra [[stages]] entries (many tables, up to
# kMaxSceneStages) and
# by a radii array of N entries over lines of 10 (long arrays, refused after parsing for its length
# mismatch with mass_fractions, so the time is the parse). Prints size in bytes and the median of 3 runs.
# Then the inputs past the limits, each refused before the parser sees it: radii arrays of 20k, 40k and
# 1M entries (past kMaxArrayLength; 1M is also past kMaxTomlBytes), 300 [[stages]] (past
# kMaxSceneStages) and 50 MB of [[stages]] (past kMaxTomlBytes), with the exit code (2: refused).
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
# the start of the binary alone (shared libraries: PETSc, VTK, HDF5, MPI), which every row includes
startup=$(for _ in 1 2 3; do /usr/bin/time -f %e "$gouge" --version 2>&1 >/dev/null | tail -1; done | median)
echo "gouge --version: $startup s (every row below includes it)"
printf "%-8s %8s %10s %8s\n" kind entries bytes seconds
for n in 30 60 120 250; do
  f=$work/stages_$n.toml
  { cat "$tiny"; for ((i = 0; i < n; i++)); do printf '\n[[stages]]\ntype = "shear"\nvelocity_mm_per_s = 1.5\nstrain = 0.01\n'; done; } > "$f"
  printf "%-8s %8d %10d %8s\n" stages "$n" "$(stat -c %s "$f")" "$(timeit "$f")"
done
radii_file() {
  python3 - "$tiny" "$n" "$f" <<'PY'
import sys
text = open(sys.argv[1]).read()
n = int(sys.argv[2])
rows = [", ".join(["0.1"] * 10) for _ in range(n // 10)]
text = text.replace("radii_mm = [0.2, 0.15, 0.1]", "radii_mm = [\n  " + ",\n  ".join(rows) + "]")
open(sys.argv[3], "w").write(text)
PY
}
for n in 1250 2500 5000 10000; do
  f=$work/radii_$n.toml
  radii_file
  printf "%-8s %8d %10d %8s\n" radii "$n" "$(stat -c %s "$f")" "$(timeit "$f")"
done
refused() {
  local code=0
  "$gouge" check --no-estimate "$1" >/dev/null 2>"$work/err" || code=$?
  echo "$code    $(sed -n 's/^gouge: [^ ]* //p' "$work/err" | head -1 | cut -c1-70)"
}
printf "\n%-8s %8s %10s %8s %4s  %s\n" kind entries bytes seconds exit "message"
for n in 20000 40000 1000000; do
  f=$work/radii_$n.toml
  radii_file
  printf "%-8s %8d %10d %8s %s\n" radii "$n" "$(stat -c %s "$f")" "$(timeit "$f")" "$(refused "$f")"
done
stage='\n[[stages]]\ntype = "shear"\nvelocity_mm_per_s = 1.5\nstrain = 0.01\n'
for n in 300 900000; do
  f=$work/stages_$n.toml
  { cat "$tiny"; for ((i = 0; i < n; i += 100)); do printf "$stage%.0s" {1..100}; done; } > "$f"
  printf "%-8s %8d %10d %8s %s\n" stages "$n" "$(stat -c %s "$f")" "$(timeit "$f")" "$(refused "$f")"
done

#!/usr/bin/env bash
# Memory per grain and no growth over a long run, one thread.
#  1. peak RSS (VmHWM) of `gouge bench throughput` at each size, and the per-grain slope between the
#     smallest and largest size (one engine plus the packed copy the bench keeps);
#  2. a long run of the paper scene (0.5, 0.5): ROUNDS windows of STEPS steps, RSS after every window
#     (no growth: the list and scratch arrays grow only when the pair count reaches a new maximum).
# Usage: bench/memory.sh [ROUNDS] [STEPS] [SIZES...]   (default 10 4000 2500 10000 40000)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
rounds=${1:-10} steps=${2:-4000}; shift 2 || true
sizes=("$@"); [ ${#sizes[@]} -gt 0 ] || sizes=(2500 10000 40000)
gouge=${GOUGE:-$here/../build-speed/apps/gouge}
work=${WORKDIR:-/tmp/gouge-bench}
mkdir -p "$work"
echo "machine: $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
for n in "${sizes[@]}"; do
  OMP_NUM_THREADS=1 "$gouge" bench throughput "$here/scenes/wide_$n.toml" --packed "$work/scaling/wide_$n" --threads 1 \
    --steps 200 > "$work/memory_$n.out"
  echo "$n grains: $(grep -m1 '^memory' "$work/memory_$n.out")"
done
python3 - "$work" "${sizes[@]}" <<'PY'
import re, sys
work, sizes = sys.argv[1], [int(s) for s in sys.argv[2:]]
peak = {n: float(re.search(r"peak RSS (\S+) MB", open(f"{work}/memory_{n}.out").read()).group(1)) for n in sizes}
for n in sizes: print(f"{n:>7} grains: peak RSS {peak[n]:.1f} MB")
a, b = sizes[0], sizes[-1]
print(f"peak RSS per grain (slope {a} -> {b} grains, one engine + the packed copy): {(peak[b] - peak[a]) * 1e6 / (b - a):.0f} bytes")
PY
OMP_NUM_THREADS=1 "$gouge" bench throughput "$here/scenes/paper_mur0.5_etar0.5.toml" --packed "$work/mur0.5_etar0.5/gouge_packed" \
  --threads 1 --steps "$steps" --repeat "$rounds" > "$work/memory_long.out"
grep -E "^memory|neighbour builds" "$work/memory_long.out"

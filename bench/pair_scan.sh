#!/usr/bin/env bash
# The two pair scans of the force loop (dem/force_kernel_impl.h: the branch scan, the two-pass scan)
# with one binary, forced by GOUGE_PAIR_SCAN, one thread, alternating within each round on the same
# packed states: where the two-pass scan pays (the engine picks it for thread blocks larger than the
# L2 cache, ChoosePairScan). Prints ns per particle-step (CPU) of each scan, median (min-max), and the
# rate ratio two-pass / branch round by round.
# Usage: bench/pair_scan.sh [ROUNDS] [STEPS] SCENE...   (packed states cached in $WORKDIR/<scene name>)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
rounds=${1:-5} steps=${2:-1000}; shift 2 || true
scenes=("$@"); [ ${#scenes[@]} -gt 0 ] || scenes=("$here/scenes/paper_mur0.5_etar0.toml" "$here/scenes/wide_2500.toml" "$here/scenes/wide_10000.toml" "$here/scenes/wide_40000.toml")
gouge=${GOUGE:-$here/../build-speed/apps/gouge}
work=${WORKDIR:-/tmp/gouge-bench/pair_scan}
mkdir -p "$work"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); L2 $(getconf LEVEL2_CACHE_SIZE) bytes; load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$rounds"); do
  for sc in "${scenes[@]}"; do
    name=$(basename "$sc" .toml)
    for scan in branch two-pass; do
      GOUGE_PAIR_SCAN=$scan OMP_NUM_THREADS=1 "$gouge" bench throughput "$sc" --packed "$work/$name" --threads 1 \
        --steps "$steps" > "$work/round${r}_${name}_$scan.out" 2>&1
    done
    echo "round $r, $name: $(grep -h -m1 'particle-steps per CPU-second median' "$work/round${r}_${name}"_{branch,two-pass}.out | awk '{print $5}' | xargs)"
  done
done
python3 - "$work" "$rounds" "${scenes[@]}" <<'PY'
import os, re, statistics as st, sys
work, rounds, scenes = sys.argv[1], int(sys.argv[2]), [os.path.basename(s)[:-5] for s in sys.argv[3:]]
def ns(name, scan, r):
    t = open(f"{work}/round{r}_{name}_{scan}.out").read()
    return 1e9 / float(re.search(r"particle-steps per CPU-second median (\S+)", t).group(1))
print(f"{'scene':>22} {'branch ns':>22} {'two-pass ns':>22} {'rate two-pass / branch':>26}")
for s in scenes:
    b = [ns(s, "branch", r) for r in range(1, rounds + 1)]
    t = [ns(s, "two-pass", r) for r in range(1, rounds + 1)]
    q = [x / y for x, y in zip(b, t)]
    f = lambda v: f"{st.median(v):.1f} ({min(v):.1f}-{max(v):.1f})"
    print(f"{s:>22} {f(b):>22} {f(t):>22} {st.median(q):>12.3f} ({min(q):.3f}-{max(q):.3f})")
PY

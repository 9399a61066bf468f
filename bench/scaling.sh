#!/usr/bin/env bash
# Cost per particle-step from 2,500 to 40,000 grains (wider periodic x-z box, same height), one
# thread. Each size is packed once (cached); then ROUNDS rounds time every size in turn, so slow
# phases of a loaded machine hit all sizes alike. Prints ns per particle-step (wall and CPU) per size
# with median and spread, relative to the smallest, the contacts per grain, and memory per grain.
# Usage: bench/scaling.sh [ROUNDS] [STEPS] [SIZES...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
rounds=${1:-3} steps=${2:-1000}; shift 2 || true
sizes=("$@"); [ ${#sizes[@]} -gt 0 ] || sizes=(2500 10000 40000)
gouge=${GOUGE:-$here/../build-speed/apps/gouge}
work=${WORKDIR:-/tmp/gouge-bench/scaling}
mkdir -p "$work"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$rounds"); do
  for n in "${sizes[@]}"; do
    OMP_NUM_THREADS=1 "$gouge" bench throughput "$here/scenes/wide_$n.toml" --packed "$work/wide_$n" --threads 1 \
      --steps "$steps" > "$work/round${r}_$n.out"
    echo "round $r, $n grains: $(grep -m1 'particle-steps/s median' "$work/round${r}_$n.out" | xargs)"
  done
done
python3 - "$work" "$rounds" "${sizes[@]}" <<'PY'
import re, statistics as st, sys
work, rounds, sizes = sys.argv[1], int(sys.argv[2]), [int(s) for s in sys.argv[3:]]
rows = {}
for n in sizes:
    wall, cpu, cpg, rss = [], [], [], []
    for r in range(1, rounds + 1):
        t = open(f"{work}/round{r}_{n}.out").read()
        wall.append(1e9 / float(re.search(r"particle-steps/s median (\S+)", t).group(1)))
        cpu.append(1e9 / float(re.search(r"particle-steps per CPU-second median (\S+)", t).group(1)))
        cpg.append(float(re.search(r"\n  contacts per grain (\S+)", t).group(1)))
        rss.append(float(re.search(r"after building 1 of them", t) and re.search(r"RSS (\S+) MB before the engines, (\S+) MB after", t).group(2)))
    rows[n] = (wall, cpu, cpg, rss)
w0, c0 = st.median(rows[sizes[0]][0]), st.median(rows[sizes[0]][1])
print(f"{'grains':>7} {'ns/particle-step wall: median (min-max)':>42} {'rel':>6} {'ns CPU: median (min-max)':>28} {'rel':>6} {'contacts/grain':>15} {'RSS MB':>7}")
for n in sizes:
    wall, cpu, cpg, rss = rows[n]
    print(f"{n:>7} {st.median(wall):>20.1f} ({min(wall):.1f}-{max(wall):.1f}) {st.median(wall)/w0:>12.3f} "
          f"{st.median(cpu):>12.1f} ({min(cpu):.1f}-{max(cpu):.1f}) {st.median(cpu)/c0:>6.3f} {st.median(cpg):>15.3f} {st.median(rss):>7.1f}")
a, b = sizes[0], sizes[-1]
slope = (st.median(rows[b][3]) - st.median(rows[a][3])) * 1e6 / (b - a)
print(f"memory per grain (RSS slope between {a} and {b} grains, engine + the packed copy the bench keeps): {slope:.0f} bytes")
PY

#!/usr/bin/env bash
# Thread speed-up on the paper's scene: one process, engines with 1 and T threads on the same packed
# state, windows alternating round by round; prints the ratio per round (median, spread) and checks
# that both trajectories are bit-identical. Then the same rounds as separate processes: T threads, and
# one thread pinned to each core in turn (taskset), so the speed-up can be read against each core's own
# speed. Usage: bench/threads.sh [T] [ROUNDS] [STEPS] [SCENE] [WORKDIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
t=${1:-2} rounds=${2:-3} steps=${3:-3000} scene=${4:-$here/scenes/paper_mur0.5_etar0.5.toml}
work=${5:-/tmp/gouge-bench/$(basename "$scene" .toml)}
gouge=${GOUGE:-$here/../build-speed/apps/gouge}
# threads that wait sleep instead of spinning: on a shared (oversubscribed) machine spinning workers
# steal the core from the thread they wait for (2 threads ran 20x slower than 1 with the default)
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load $(cut -d' ' -f1-3 /proc/loadavg)"
# How many cores the machine really gives right now: T copies of a busy loop at once against one
# alone. On a virtual machine whose host is oversubscribed this is well below T even at load 0, and
# then no thread count can reach its speed-up; the figure below is only meaningful next to this one.
capacity() {
  local spin='s=0; for ((k = 0; k < 2000000; k++)); do s=$((s + k)); done'
  local t0 t1 t2
  t0=$(date +%s.%N); bash -c "$spin"; t1=$(date +%s.%N)
  for ((c = 0; c < t; c++)); do bash -c "$spin" & done; wait; t2=$(date +%s.%N)
  python3 -c "import sys; one, all_ = $t1 - $t0, $t2 - $t1; print(f'cores available: {$t * one / all_:.2f} of $t (one busy loop {one:.2f} s, $t at once {all_:.2f} s)')"
}
# And how long a cache line takes between the two cores: the threaded step exchanges the ghost copies of the grains on its
# blocks' edges and meets at five synchronisations per step, so its speed-up falls as this grows.
latency() {
  if g++ -O2 -pthread "$here/core_latency.cpp" -o /tmp/gouge_core_latency 2>/dev/null; then /tmp/gouge_core_latency; fi
}
# The one-thread speed of each core against the T-thread speed, processes alternating round by round.
# On the benchmark VM one vCPU ran the step 15-25 % slower than the other, by its caches and not its
# arithmetic (cache_knee.cpp pinned: 27 against 44 GB/s at 1 MB), and the slow one changed within the
# hour; the one-thread engine of the run above lands on either, so its ratio is partly a draw. The
# efficiency is the T-thread rate over the sum of the one-thread rates of the first T cores.
per_core() {
  local ncpu r c out
  ncpu=$(nproc)
  out=$(mktemp -d)
  for r in $(seq 1 "$rounds"); do
    OMP_NUM_THREADS=$t "$gouge" bench throughput "$scene" --packed "$work/gouge_packed" --threads "$t" --steps "$steps" \
      | awk '/^particle-steps\/s:/{print $2}' > "$out/r${r}_team"
    for c in $(seq 0 $((ncpu - 1))); do
      OMP_NUM_THREADS=1 taskset -c "$c" "$gouge" bench throughput "$scene" --packed "$work/gouge_packed" --threads 1 \
        --steps "$steps" | awk '/^particle-steps\/s:/{print $2}' > "$out/r${r}_cpu$c"
    done
  done
  python3 - "$out" "$rounds" "$ncpu" "$t" <<'PY'
import statistics as st, sys
out, rounds, ncpu, t = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
read = lambda name: float(open(f"{out}/{name}").read())
def spread(v, f=".3f"):
    return f"{st.median(v):{f}} ({min(v):{f}}-{max(v):{f}}, {len(v)} rounds)"
team = [read(f"r{r}_team") for r in range(1, rounds + 1)]
core = [[read(f"r{r}_cpu{c}") for r in range(1, rounds + 1)] for c in range(ncpu)]
print(f"separate processes, particle-steps/s: {t} threads {spread(team, '.3e')}")
for c in range(ncpu):
    print(f"  one thread pinned to cpu {c}: {spread(core[c], '.3e')}; {t} threads / this core {spread([a / b for a, b in zip(team, core[c])])}")
fast = [max(core[c][r] for c in range(ncpu)) for r in range(rounds)]
slow = [min(core[c][r] for c in range(ncpu)) for r in range(rounds)]
print(f"  slower core / faster core, round by round: {spread([s / f for s, f in zip(slow, fast)])}")
print(f"  {t} threads / the faster core {spread([a / f for a, f in zip(team, fast)])}")
if t <= ncpu:
    total = [sum(core[c][r] for c in range(t)) for r in range(rounds)]
    print(f"  efficiency: {t} threads / (sum of cpus 0..{t - 1} alone) {spread([a / s for a, s in zip(team, total)])}")
PY
  rm -rf "$out"
}
capacity
latency
"$gouge" bench throughput "$scene" --packed "$work/gouge_packed" --threads "1,$t" --repeat "$rounds" --steps "$steps"
capacity
latency
per_core

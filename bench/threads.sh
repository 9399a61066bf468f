#!/usr/bin/env bash
# Thread speed-up on the paper's scene: one process, engines with 1 and T threads on the same packed
# state, windows alternating round by round; prints the ratio per round (median, spread) and checks
# that both trajectories are bit-identical. Usage: bench/threads.sh [T] [ROUNDS] [STEPS] [SCENE] [WORKDIR]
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
capacity
latency
"$gouge" bench throughput "$scene" --packed "$work/gouge_packed" --threads "1,$t" --repeat "$rounds" --steps "$steps"
capacity
latency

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
"$gouge" bench throughput "$scene" --packed "$work/gouge_packed" --threads "1,$t" --repeat "$rounds" --steps "$steps"

#!/usr/bin/env bash
# "Only the effects a scene calls for", measured: the paper's scene without rolling resistance, timed
# side by side (one process, alternating windows) with the rolling kernel forced on at mu_r = 0 from the
# same packed state; prints the ratio per round and checks that the trajectories are bit-identical.
# Usage: bench/rolling_off.sh [ROUNDS] [STEPS] [WORKDIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
rounds=${1:-3} steps=${2:-5000} work=${3:-/tmp/gouge-bench/paper_norolling}
gouge=${GOUGE:-$here/../build-speed/apps/gouge}
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load $(cut -d' ' -f1-3 /proc/loadavg)"
OMP_NUM_THREADS=1 "$gouge" bench throughput "$here/scenes/paper_norolling.toml" --packed "$work/gouge_packed" \
  --threads 1 --forced-rolling --repeat "$rounds" --steps "$steps"

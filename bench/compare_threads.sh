#!/usr/bin/env bash
# The threaded step of two builds side by side: each build's own 2-thread / 1-thread ratio on the
# paper scene, the builds alternating, with the core-to-core round trip before each (the ratio
# follows it on a virtual machine). Usage: bench/compare_threads.sh GOUGE_A GOUGE_B [PAIRS] [STEPS] [SCENE]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
a=${1:?gouge binary A} b=${2:?gouge binary B} pairs=${3:-2} steps=${4:-1000}
scene=$(realpath "${5:-$here/scenes/paper_mur0.5_etar0.5.toml}")
work=${WORKDIR:-/tmp/gouge-bench/$(basename "$scene" .toml)}
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-ACTIVE}
g++ -O2 -pthread "$here/core_latency.cpp" -o /tmp/gouge_core_latency
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load $(cut -d' ' -f1-3 /proc/loadavg); OMP_WAIT_POLICY=$OMP_WAIT_POLICY"
echo "A = $a"; echo "B = $b"
for r in $(seq 1 "$pairs"); do
  for tag in A B; do
    bin=$a; [ $tag = B ] && bin=$b
    lat=$(/tmp/gouge_core_latency | sed 's/core-to-core round trip: //')
    ratio=$("$bin" bench throughput "$scene" --packed "$work/gouge_packed" --threads 1,2 --repeat 3 --steps "$steps" 2>&1 |
            grep 'ratio to the first variant' | sed 's/.*round by round: //')
    echo "pair $r, $tag: 2 threads / 1 thread $ratio; round trip before: $lat"
  done
done

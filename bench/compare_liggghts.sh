#!/usr/bin/env bash
# gouge vs LIGGGHTS 3.8 on the paper's sheared layer, one core each, side by side on the same machine:
# ROUNDS rounds, each timing LIGGGHTS then gouge (alternating), both from their own packed state
# (cached), same grains, dt, stage (100 um/s shear at 10 MPa with the servo top plate). Prints
# each round, the ratio gouge / LIGGGHTS per round with its median and spread, and the contacts per grain.
# Usage: bench/compare_liggghts.sh MUR ETAR [ROUNDS] [STEPS] [WORKDIR]
#   MUR ETAR: 0.5 0.5 or 0.5 0 (the scenes bench/scenes/paper_mur${MUR}_etar${ETAR}.toml)
# Needs: build-speed/apps/gouge (or GOUGE=...), the Debian package liggghts, installed with
#   apt-get install --no-install-recommends liggghts (its recommends pull ParaView, which removes libvtk9-dev).
set -euo pipefail
mur=${1:?mu_r} etar=${2:?eta_r} rounds=${3:-3} steps=${4:-10000}
here=$(cd "$(dirname "$0")" && pwd)
work=${5:-/tmp/gouge-bench/mur${mur}_etar${etar}}
gouge=${GOUGE:-$here/../build-speed/apps/gouge}
scene=$here/scenes/paper_mur${mur}_etar${etar}.toml
mkdir -p "$work"
log=$work/compare.log; : > "$log"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$log"
echo "gouge $scene, LIGGGHTS $here/liggghts (mu_r $mur, eta_r $etar), $steps timed steps per window, $rounds rounds" | tee -a "$log"
g_rates=() l_rates=() gc_rates=() lc_rates=()
for r in $(seq 1 "$rounds"); do
  # OMP_NUM_THREADS=1: one core, as LIGGGHTS
  l_out=$(bash "$here/liggghts/throughput.sh" "$mur" "$etar" "$work/liggghts" "$steps")
  l=$(echo "$l_out" | awk '/particle-steps\/s:/ {print $2}')
  lc=$(echo "$l_out" | awk '/particle-steps per CPU-second/ {print $(NF-3)}')
  l_cn=$(awk '/TIMING_RUN_2_START/ {on=1} on && $2==2500 {s+=$5; n++} /Loop time/ && on {on=0} END {printf "%.3f", s/n}' "$work/liggghts/logs/timing.log")
  g_out=$(OMP_NUM_THREADS=1 "$gouge" bench throughput "$scene" --packed "$work/gouge_packed" --steps "$steps" --threads 1)
  echo "$g_out" >> "$log"
  g=$(echo "$g_out" | awk '/^particle-steps\/s:/ {print $2}')
  gc=$(echo "$g_out" | awk '/particle-steps per CPU-second/ {print $5; exit}')
  g_cn=$(echo "$g_out" | awk '/contacts per grain/ {print $4; exit}')
  g_cp=$(echo "$g_out" | awk '/pair contacts per grain/ {print $5; exit}')
  echo "round $r: LIGGGHTS $l particle-steps/s (contact/atom mean $l_cn); gouge $g particle-steps/s (contacts per grain $g_cn incl. plates, $g_cp pairs only); ratio $(python3 -c "print(f'{$g/$l:.3f}')"); per CPU-second: LIGGGHTS $lc, gouge $gc, ratio $(python3 -c "print(f'{$gc/$lc:.3f}')")" | tee -a "$log"
  g_rates+=("$g") l_rates+=("$l") gc_rates+=("$gc") lc_rates+=("$lc")
done
python3 - "${g_rates[*]}" "${l_rates[*]}" "${gc_rates[*]}" "${lc_rates[*]}" <<'PY' | tee -a "$log"
import sys, statistics as st
for what, gi, li in (("wall clock", 1, 2), ("CPU time", 3, 4)):
    g = [float(x) for x in sys.argv[gi].split()]; l = [float(x) for x in sys.argv[li].split()]
    r = [a / b for a, b in zip(g, l)]
    print(f"[{what}] gouge    particle-steps/s: median {st.median(g):.4g} (min {min(g):.4g}, max {max(g):.4g})")
    print(f"[{what}] LIGGGHTS particle-steps/s: median {st.median(l):.4g} (min {min(l):.4g}, max {max(l):.4g})")
    print(f"[{what}] ratio gouge/LIGGGHTS: median {st.median(r):.3f} (min {min(r):.3f}, max {max(r):.3f}, {len(r)} rounds)")
PY

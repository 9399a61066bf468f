#!/usr/bin/env bash
# LIGGGHTS 3.8 throughput on the paper's sheared layer (2500 grains, 10 MPa, rho 2e6, dt 1.5e-6 s,
# bottom plate at 100 um/s, servo top plate), one core; also reports the CPU time, which a loaded
# machine disturbs less than the wall time. Usage:
#   throughput.sh MUR ETAR [WORKDIR] [STEPS]
# Packs the layer once per (MUR, ETAR) in WORKDIR (cached), then times STEPS shear steps and prints
# "particle-steps/s: VALUE" last. Needs the Debian package liggghts.
set -euo pipefail
mur=${1:?mu_r} etar=${2:?eta_r} work=${3:-/tmp/liggghts-bench} steps=${4:-20000}
here=$(cd "$(dirname "$0")" && pwd)
command -v liggghts >/dev/null || { echo "liggghts not installed (apt-get install --no-install-recommends liggghts)" >&2; exit 2; }
mkdir -p "$work/meshes" "$work/restart" "$work/logs"
cp "$here"/in.common "$here"/in.compact "$here"/in.timing "$work/"
cd "$work"
[ -f meshes/bot.stl ] || python3 "$here/gen_stl.py" 0.004 0.0024 0.0006 0.0 0.0071 meshes >/dev/null
model="rolling_friction epsd"; [ "$mur" = 0 ] && model=""
packed=restart/packed_mur${mur}_etar${etar}.restart
if [ ! -f "$packed" ]; then
  liggghts -in in.compact -var mur "$mur" -var etar "$etar" -var seed 49979687 -var dtc 1.5e-6 \
    -var nc1 16000 -var nc2 40000 -var pname "packed_mur${mur}_etar${etar}" -var rho 2.0e6 -var vmax 0.5 \
    -log logs/compact.log > logs/compact.out 2>&1
fi
/usr/bin/time -f "%U %S" -o logs/timing.cpu liggghts -in in.timing -var restart "$packed" -var mur "$mur" \
  -var etar "$etar" -var nwarm 2000 -var ntime "$steps" -var model "$model" -log logs/timing.log > logs/timing.out 2>&1
# the second timed run of in.timing is the figure (the first warms caches)
t=$(grep "Loop time" logs/timing.log | tail -1 | awk '{print $4}')
cpu=$(awk '{print $1 + $2}' logs/timing.cpu)
python3 -c "t=float('$t'); c=float('$cpu'); n=2000+2*$steps
print(f'LIGGGHTS loop time {t:.3f} s for $steps steps of 2500 grains')
print(f'LIGGGHTS CPU time {c:.3f} s for the whole timing run ({n} steps and its set-up): {2500*n/c:.4g} particle-steps per CPU-second')
print(f'particle-steps/s: {2500*$steps/t:.4g}')"

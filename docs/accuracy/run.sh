#!/usr/bin/env bash
# The runs behind docs/howto/accuracy.md: `gouge bench accuracy` on docs/accuracy/layer.toml for
# (mu_r, eta_r) = (0.5, 0.5), (0.5, 0), (1, 0.5) at 10 and 100 MPa. The full map (time step, density,
# grains, speed, coarse-graining width) for (0.5, 0.5); the time step alone for the other two.
# Usage: bash docs/accuracy/run.sh OUT [NP]   (OUT: sweep folders; NP MPI ranks, default 2)
# Then the CSVs and PNGs are copied into docs/accuracy/ and scripts/plots/accuracy_dt.py draws mu
# against the time step for the three pairs and both pressures.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:?usage: run.sh OUT [NP]}
np=${2:-2}
gouge=build/apps/gouge
mkdir -p "$out/scenes"
for p in 10 100; do
  for pair in mr0.5_er0.5 mr0.5_er0 mr1_er0.5; do
    s="$out/scenes/${pair}_${p}mpa.toml"
    sed "s/^normal_stress_mpa = 10.0$/normal_stress_mpa = ${p}.0/" docs/accuracy/layer.toml > "$s"
    case $pair in
      mr0.5_er0) sed -i -e 's/^rolling_damping = true$/rolling_damping = false/' -e '/^rolling_damping = 0.5$/d' "$s" ;;
      mr1_er0.5) sed -i 's/^rolling_friction = 0.5$/rolling_friction = 1.0/' "$s" ;;
    esac
  done
done
run() {  # NAME SCENE AXES...
  name=$1; scene=$2; shift 2
  mpirun -np "$np" --allow-run-as-root --oversubscribe "$gouge" bench accuracy "$scene" --out "$out/$name" \
    --reference dt=0.1 --reference density=0.003 --tolerance 0.02 --values dt=0.05,0.1,0.2,0.4 "$@" \
    2>&1 | grep -v '^stage ' | tee "$out/$name.log"
}
for p in 10 100; do
  run "mr0.5_er0.5_${p}mpa" "$out/scenes/mr0.5_er0.5_${p}mpa.toml" --axes dt,density,grains,speed,cg_width \
    --values density=0.003,0.01,0.03 --values grains=1072,1429 --values speed=0.001,0.003 --values cg_width=0.25,0.5,1,2
  run "mr0.5_er0_${p}mpa" "$out/scenes/mr0.5_er0_${p}mpa.toml" --axes dt
  run "mr1_er0.5_${p}mpa" "$out/scenes/mr1_er0.5_${p}mpa.toml" --axes dt
done
for d in "$out"/mr*mpa; do
  n=$(basename "$d")
  mkdir -p "docs/accuracy/$n"
  cp "$d"/accuracy.csv "$d"/summary.txt "$d"/recommended.md "$d"/accuracy_pareto.png "$d"/accuracy_values.png "docs/accuracy/$n/"
done
/usr/bin/python3 scripts/plots/accuracy_dt.py docs/accuracy

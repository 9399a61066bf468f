#!/usr/bin/env bash
# The rolling-dashpot scheme axis behind docs/howto/accuracy.md ("The rolling-dashpot scheme"): on the layer of run.sh
# with (mu_r, eta_r) = (1, 0.5) at 10 MPa, whose explicit dashpot limit is 0.16 Rayleigh steps,
#  - the stable scheme over the same time steps as the explicit dt axis (reference dt = 0.1), and
#  - explicit against stable at dt = 0.4, where the explicit scheme collapses.
# Usage: bash docs/accuracy/run_dashpot.sh OUT [NP]   (NP MPI ranks, default 2)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:?usage: run_dashpot.sh OUT [NP]}
np=${2:-2}
gouge=build/apps/gouge
mkdir -p "$out/scenes"
s="$out/scenes/mr1_er0.5_10mpa.toml"
sed 's/^rolling_friction = 0.5$/rolling_friction = 1.0/' docs/accuracy/layer.toml > "$s"
run() {  # NAME ARGS...
  name=$1; shift
  mpirun -np "$np" --allow-run-as-root --oversubscribe "$gouge" bench accuracy "$s" --out "$out/$name" \
    --reference density=0.003 --tolerance 0.02 "$@" 2>&1 | grep -v '^stage ' | tee "$out/$name.log"
}
run mr1_er0.5_10mpa_stable_dt --reference dashpot=stable --reference dt=0.1 --axes dt --values dt=0.05,0.1,0.2,0.4
run mr1_er0.5_10mpa_dashpot_dt0.4 --reference dt=0.4 --axes dashpot --values dashpot=explicit,stable
for n in mr1_er0.5_10mpa_stable_dt mr1_er0.5_10mpa_dashpot_dt0.4; do
  mkdir -p "docs/accuracy/$n"
  cp "$out/$n"/accuracy.csv "$out/$n"/summary.txt "$out/$n"/recommended.md "$out/$n"/accuracy_pareto.png \
    "$out/$n"/accuracy_values.png "docs/accuracy/$n/"
done

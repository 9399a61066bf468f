#!/usr/bin/env bash
# Does the error bar gouge quotes on mu_ss hold on real runs? Runs an ensemble of seeds of the tiny
# scene at four points (calm: dt 0.2 Rayleigh steps; jittering: dt 0.5, beyond the explicit
# rolling-dashpot bound, where grains spin-jitter; each at two stage strains), homogenizes every
# run, and prints per point the ratio (standard deviation of the seeds' mu_ss / root-mean-square of
# the errors the runs quoted) and the share of seeds within 2 quoted errors of the ensemble mean
# (bench/steady_coverage.py; targets 0.7-1.4 and >= 85 %). Runs one at a time; run it under nice.
# Only the longest of STRAINS is run: a stage of a shorter strain g follows the same trajectory up to g,
# so each shorter point reads the first g of those runs through `gouge check --plan RUN
# --plan-first-strain g` (the same steady-value definition homogenize uses) into g's point folder.
# Usage: bash bench/steady_coverage.sh [BUILD_DIR] [OUT_DIR] [SEEDS] [STRAINS] [DT_FRACTIONS]
#   e.g. nice -n 10 bash bench/steady_coverage.sh build /tmp/coverage 10 "1.5 3.0" "0.2 0.5"
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-runs/steady_coverage}
seeds=${3:-10}
strains=${4:-"1.5 3.0"}
fractions=${5:-"0.2 0.5"}
mkdir -p "$out"
longest=$(printf '%s\n' $strains | sort -g | tail -1)
for f in $fractions; do
  g=$longest
  for s in $(seq 1 "$seeds"); do
    dir="$out/dt${f}_strain${g}/seed$s"
    if [ -f "$dir/homogenize_checks.json" ]; then continue; fi   # rerun continues where it stopped
    mkdir -p "$(dirname "$dir")"
    scene="$out/dt${f}_strain${g}/seed$s.toml"
    # the tiny scene with this seed, time step and stage strain; no VTK, snapshots every 2 % strain
    sed -e "s/^seed = .*/seed = $((1000 + s))/" \
        -e "s/^dt_rayleigh_fraction = .*/dt_rayleigh_fraction = $f/" \
        -e "s/^strain = .*/strain = $g/" \
        -e "s/^snapshot_strain = .*/snapshot_strain = 0.02/" data/scenes/tiny.toml > "$scene"
    "$build/apps/gouge" run "$scene" --out "$dir" --force --quiet > "$dir.run.log" 2>&1
    "$build/apps/gouge" homogenize "$dir" > "$dir.homogenize.log" 2>&1 || true  # exit 1: a check failed
  done
  for g in $strains; do
    [ "$g" = "$longest" ] && continue
    for s in $(seq 1 "$seeds"); do
      run="$out/dt${f}_strain${longest}/seed$s"
      dir="$out/dt${f}_strain${g}/seed$s"
      mkdir -p "$dir"
      "$build/apps/gouge" check "$run.toml" --no-estimate --plan "$run" --plan-first-strain "$g" > "$dir/plan.txt"
      python3 bench/steady_coverage.py --from-plan "$dir/plan.txt" > "$dir/homogenize_checks.json"
    done
  done
done
python3 bench/steady_coverage.py "$out"/*/

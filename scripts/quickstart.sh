#!/usr/bin/env bash
# The README's first command: install, build, run the main job (gouge pipeline) on its built-in default,
# the quick scene: DEM run, homogenization, Cosserat layer, comparison, runs/quick/report.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
out=${1:-runs/quick}
./build/apps/gouge pipeline --out "$out" --force

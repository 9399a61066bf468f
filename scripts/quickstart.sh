#!/usr/bin/env bash
# The README's first command: install, build, run the main job on its built-in default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
out=${1:-runs/quick}
./build/apps/gouge run data/scenes/quick.toml --out "$out" --force

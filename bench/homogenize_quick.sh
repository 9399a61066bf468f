#!/usr/bin/env bash
# homogenize's checks on the real quick scene (too long for CTest: about 10 min on one core): run
# data/scenes/quick.toml, homogenize it, and require for every shear stage the plate-force check C1
# (layer-mean sigma_xy and sigma_yy vs F_top/A within 2 %) and the energy balance C5 (within 1 %,
# over the steady window and over the whole stage). Prints the measured numbers; exit 1 if any fails.
# Usage: bash bench/homogenize_quick.sh [BUILD_DIR] [RUN_DIR]
set -euo pipefail
build=${1:-build}
run=${2:-runs/quick}
"$build/apps/gouge" run data/scenes/quick.toml --out "$run" --force --quiet
"$build/apps/gouge" homogenize "$run" || true   # exit 1 when some other check (steady state, C2) fails
python3 - "$run/homogenize_checks.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
bad = 0
for s in d["stages"]:
    c1s, c1n = s["c1"]["shear_mismatch"], s["c1"]["normal_mismatch"]
    e_st, e_all = s["energy_steady"]["relative_residual"], s["energy_stage"]["relative_residual"]
    ok = abs(c1s) < 0.02 and abs(c1n) < 0.02 and abs(e_st) < 0.01 and abs(e_all) < 0.01
    bad += not ok
    print(f"stage {s['stage']}: C1 shear {c1s:+.2e} normal {c1n:+.2e} (limit 2e-2), "
          f"C5 steady {e_st:+.2e} stage {e_all:+.2e} (limit 1e-2) -> {'ok' if ok else 'FAILED'}")
sys.exit(1 if bad else 0)
PY

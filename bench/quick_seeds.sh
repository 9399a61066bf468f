#!/usr/bin/env bash
# Does the default scene reach a steady state and pass its checks on more than its own seed? Runs
# data/scenes/quick.toml with seeds 1..N (default 5) one at a time, homogenizes each run, and prints
# per seed and shear stage mu's steady value (or "not steady") and the failed checks, the CPU and wall
# time of each DEM run, and how many seeds passed every check (the target: at least 4 of 5). Exit 1
# below that. Run it under nice; a rerun keeps finished runs and homogenizes those without
# homogenize_checks.json (delete those files to redo the analysis with a new build).
# Usage: bash bench/quick_seeds.sh [BUILD_DIR] [OUT_DIR] [SEEDS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-runs/quick_seeds}
seeds=${3:-5}
mkdir -p "$out"
for s in $(seq 1 "$seeds"); do
  dir="$out/seed$s"
  if [ ! -f "$dir.wall" ]; then   # a finished run is kept; its homogenization is redone if missing
    sed -e "s/^seed = .*/seed = $s/" data/scenes/quick.toml > "$out/seed$s.toml"
    start=$(date +%s.%N)
    /usr/bin/env time -f "%U %S" -o "$dir.cpu" "$build/apps/gouge" run "$out/seed$s.toml" --out "$dir" --force --quiet \
      > "$dir.run.log" 2>&1
    echo "$start $(date +%s.%N)" > "$dir.wall"
  fi
  if [ ! -f "$dir/homogenize_checks.json" ]; then
    "$build/apps/gouge" homogenize "$dir" > "$dir.homogenize.log" 2>&1 || true   # exit 1: a check failed
  fi
done
python3 - "$out" "$seeds" <<'PY'
import json, sys
out, seeds = sys.argv[1], int(sys.argv[2])
passed = 0
for s in range(1, seeds + 1):
    d = f"{out}/seed{s}"
    checks = json.load(open(f"{d}/homogenize_checks.json"))
    user, system = (float(x) for x in open(f"{d}.cpu").read().split()[-2:])
    t0, t1 = (float(x) for x in open(f"{d}.wall").read().split())
    ok = all(not c["failures"] for c in checks["stages"])
    passed += ok
    print(f"seed {s}: {'all checks passed' if ok else 'FAILED'}; DEM run {user + system:.0f} s CPU, "
          f"{t1 - t0:.0f} s wall")
    for c in checks["stages"]:
        m = c["mu_ss"]
        mu = (f"{m['value']:.4f} +- {m['standard_error']:.4f} ({m['correlation_lengths']:.0f} correlation strains)"
              if c["steady"]["found"] else f"not steady ({c['steady']['reason']})")
        print(f"  stage {c['stage']}: mu_ss {mu}" + (f"; FAILED: {'; '.join(c['failures'])}" if c["failures"] else ""))
print(f"{passed} of {seeds} seeds passed every check (target: at least {seeds - 1})")
sys.exit(0 if passed >= seeds - 1 else 1)
PY

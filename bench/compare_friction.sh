#!/usr/bin/env bash
# Steady friction of two builds over many packings: the scene run once per seed 1..SEEDS by each build
# (`gouge run`), the shear stage's mu over its second half read from each run's summary.txt; prints
# each build's mean with its standard error over the seeds, and the mean paired difference B - A. For
# a change that alters trajectories (any summation order does, chaotically): is the science moved by
# more than the seed-to-seed scatter? Usage: bench/compare_friction.sh GOUGE_A GOUGE_B [SEEDS] [SCENE]
# (default scene data/scenes/tiny.toml: 400 grains, 4 s a run; the shear stage is the scene's last).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
a=${1:?gouge binary A} b=${2:?gouge binary B} seeds=${3:-30}
scene=$(realpath "${4:-$here/../data/scenes/tiny.toml}")
work=${WORKDIR:-/tmp/gouge-bench/friction}
mkdir -p "$work"
grep -q '^seed = ' "$scene" || { echo "$scene: no 'seed = ' line under [scene] to vary" >&2; exit 2; }
for s in $(seq 1 "$seeds"); do
  sed "s/^seed = .*/seed = $s/" "$scene" > "$work/seed_$s.toml"
  for tag in A B; do
    bin=$a; [ $tag = B ] && bin=$b
    "$bin" run "$work/seed_$s.toml" --out "$work/${tag}_$s" --force --quiet > /dev/null
  done
  echo "seed $s done"
done
python3 - "$work" "$seeds" <<'PY'
import re, statistics as st, sys
work, seeds = sys.argv[1], int(sys.argv[2])
def mu(tag, s):  # the last shear stage's "mu (2nd half)" column
    path, found = f"{work}/{tag}_{s}/summary.txt", None
    for line in open(path):
        m = re.match(r"\d+\s+shear\s+\S+\s+\S+\s+\S+\s+([-0-9.e]+)(?:\+-| not steady)", line)
        if m: found = float(m.group(1))
    if found is None: sys.exit(f"{path}: no shear stage row")
    return found
A = [mu("A", s) for s in range(1, seeds + 1)]
B = [mu("B", s) for s in range(1, seeds + 1)]
for s, (x, y) in enumerate(zip(A, B), 1): print(f"seed {s}: mu A {x:.4f}, B {y:.4f}")
se = lambda v: st.stdev(v) / len(v) ** 0.5
print(f"A: mean mu {st.mean(A):.4f} +- {se(A):.4f} (SE over {seeds} seeds), sd {st.stdev(A):.4f}")
print(f"B: mean mu {st.mean(B):.4f} +- {se(B):.4f} (SE over {seeds} seeds), sd {st.stdev(B):.4f}")
d = [y - x for x, y in zip(A, B)]
print(f"B - A, paired by seed: {st.mean(d):+.4f} +- {se(d):.4f}")
PY

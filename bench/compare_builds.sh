#!/usr/bin/env bash
# Two builds of gouge side by side on the same packed states, one thread: the measured effect of a
# change. ROUNDS rounds; in each, every scene is timed with build A then build B (alternating, so
# slow phases of a loaded machine hit both alike). Prints per scene the ns per particle-step (wall
# and CPU) of each build with median and spread, and the ratio B/A of the rates round by round.
# Usage: bench/compare_builds.sh GOUGE_A GOUGE_B [ROUNDS] [STEPS] SCENE...
#   SCENE: a path to a scene file; its packed state is cached in $WORKDIR/<scene name> (shared by
#   both builds: the packing is the one build A made the first time, or copy one in).
#   THREADS=T (default 1) times both builds on T threads: the threaded step's own cost, build against
#   build, which a 2-thread / 1-thread ratio hides when the host moves the one-thread rate between runs.
#   ENV_A / ENV_B: environment settings for A's / B's runs (e.g. the same binary twice with
#   ENV_A=GOUGE_PAIR_SCAN=branch ENV_B=GOUGE_PAIR_SCAN=two-pass: a run-time setting measured like a build).
set -euo pipefail
a=${1:?gouge binary A} b=${2:?gouge binary B} rounds=${3:-3} steps=${4:-1000}; shift 4
scenes=("$@"); [ ${#scenes[@]} -gt 0 ] || { echo "no scenes" >&2; exit 2; }
for k in "${!scenes[@]}"; do scenes[$k]=$(realpath "${scenes[$k]}"); done  # one spelling: the packed cache is keyed by it
work=${WORKDIR:-/tmp/gouge-bench/builds}
threads=${THREADS:-1}
mkdir -p "$work"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "A = $a ${ENV_A:-}"; echo "B = $b ${ENV_B:-}"; echo "$rounds rounds, $steps steps per window, $threads thread(s)"
for r in $(seq 1 "$rounds"); do
  for sc in "${scenes[@]}"; do
    name=$(basename "$sc" .toml)
    for tag in A B; do
      bin=$a settings=${ENV_A:-}; [ $tag = B ] && bin=$b settings=${ENV_B:-}
      # shellcheck disable=SC2086  # settings: words of NAME=VALUE
      env $settings OMP_NUM_THREADS=$threads "$bin" bench throughput "$sc" --packed "$work/$name" --threads "$threads" --steps "$steps" \
        > "$work/round${r}_${name}_$tag.out"
      echo "round $r, $name, $tag: $(grep -m1 'particle-steps/s median' "$work/round${r}_${name}_$tag.out" | xargs); load $(cut -d' ' -f1 /proc/loadavg)"
    done
  done
done
python3 - "$work" "$rounds" "${scenes[@]}" <<'PY'
import os, re, statistics as st, sys
work, rounds, scenes = sys.argv[1], int(sys.argv[2]), [os.path.basename(s)[:-5] for s in sys.argv[3:]]
def get(name, r, tag):
    t = open(f"{work}/round{r}_{name}_{tag}.out").read()
    wall = float(re.search(r"particle-steps/s median (\S+)", t).group(1))
    cpu = float(re.search(r"particle-steps per CPU-second median (\S+)", t).group(1))
    return wall, cpu
def spread(v, f=".1f"):
    return f"{st.median(v):{f}} ({min(v):{f}}-{max(v):{f}})"
print(f"{'scene':>24} {'A ns CPU':>22} {'B ns CPU':>22} {'rate B/A CPU':>22} {'rate B/A wall':>22}")
for n in scenes:
    A = [get(n, r, "A") for r in range(1, rounds + 1)]
    B = [get(n, r, "B") for r in range(1, rounds + 1)]
    print(f"{n:>24} {spread([1e9 / x[1] for x in A]):>22} {spread([1e9 / x[1] for x in B]):>22} "
          f"{spread([b[1] / a[1] for a, b in zip(A, B)], '.3f'):>22} {spread([b[0] / a[0] for a, b in zip(A, B)], '.3f'):>22}")
PY

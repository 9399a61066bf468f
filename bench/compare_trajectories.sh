#!/usr/bin/env bash
# Two builds of gouge on the same short runs: are the trajectories bit-identical? For a speed change
# that must not change any number (bench/README.md). Runs data/scenes/tiny.toml and
# three variants of it (rolling spring without dashpot, the stable rotation and translation, gravity)
# with each build on 1 and 2 threads for STEPS steps (gouge run --max-steps), then compares
# timeseries.csv byte for byte and restart/latest.restart (the whole engine state: positions,
# velocities, spins, forces, torques, springs, ledger) byte for byte except its header's wall-clock
# fields (the first 300 bytes), and each build's 1-thread state with its 2-thread state.
# Usage: bench/compare_trajectories.sh GOUGE_OLD GOUGE_NEW [STEPS]   (exit 1 if anything differs)
set -euo pipefail
old=${1:?gouge binary OLD} new=${2:?gouge binary NEW} steps=${3:-20000}
here=$(cd "$(dirname "$0")" && pwd)
work=${WORKDIR:-/tmp/gouge-bench/trajectories}
mkdir -p "$work"
tiny="$here/../data/scenes/tiny.toml"
cp "$tiny" "$work/tiny.toml"
sed -e 's/^rolling_damping = true/rolling_damping = false/' -e '/^rolling_damping = 0.5/d' "$tiny" > "$work/tiny_etar0.toml"
sed 's/^dt_rayleigh_fraction = 0.2/dt_rayleigh_fraction = 0.2\nrotation = "stable"\ntranslation = "stable"/' "$tiny" > "$work/tiny_stable.toml"
sed -e '0,/^rolling_damping = true/s//rolling_damping = true\ngravity = true/' \
    -e 's/^\[box\]/[gravity]\nacceleration = [0.3, -9.81, 0.2]\n\n[box]/' "$tiny" > "$work/tiny_gravity.toml"
# state bytes that differ past the header (the header holds wall-clock seconds)
state_diff() { cmp -l "$1/restart/latest.restart" "$2/restart/latest.restart" | awk '$1 >= 300' | wc -l; }
fail=0
for name in tiny tiny_etar0 tiny_stable tiny_gravity; do
  for threads in 1 2; do
    for tag in old new; do
      bin=$old; [ $tag = new ] && bin=$new
      OMP_NUM_THREADS=$threads "$bin" run "$work/$name.toml" --out "$work/$name-$threads-$tag" --force --quiet \
        --max-steps "$steps" --threads "$threads" > "$work/$name-$threads-$tag.log" 2>&1
    done
    a="$work/$name-$threads-old" b="$work/$name-$threads-new"
    if cmp -s "$a/timeseries.csv" "$b/timeseries.csv" && [ "$(state_diff "$a" "$b")" = 0 ]; then
      echo "$name, $threads thread(s): identical ($(($(wc -l < "$b/timeseries.csv") - 1)) timeseries rows, state after $steps steps)"
    else
      echo "$name, $threads thread(s): DIFFER (state bytes: $(state_diff "$a" "$b"))"; fail=1
    fi
  done
  for tag in old new; do
    if [ "$(state_diff "$work/$name-1-$tag" "$work/$name-2-$tag")" = 0 ]; then
      echo "$name, $tag build: 1 and 2 threads identical"
    else
      echo "$name, $tag build: 1 and 2 threads DIFFER"; fail=1
    fi
  done
done
[ $fail = 0 ] && echo "all identical" || { echo "some runs differ"; exit 1; }

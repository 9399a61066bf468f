#!/bin/sh
# gouge bench throughput, small: the tiny scene packed once (cached), timed on 1 and 2 threads side by
# side; the two-thread state must equal the one-thread state bit for bit, every report line the
# benchmark scripts read must be there (bench/*.sh parse them), and a bad thread count is refused with
# exit code 2 before anything is packed. Usage: GOUGE SOURCE_DIR WORK_DIR
set -eu
gouge=$1; src=$2; work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"
for bad in 0 1,x 300 ""; do
  set +e
  "$gouge" bench throughput "$src/data/scenes/tiny.toml" --packed "$work/bad" --threads "$bad" --steps 10 \
    > "$work/bad.txt" 2>&1; code=$?
  set -e
  [ "$code" -eq 2 ] || fail "--threads '$bad' gave exit code $code, not 2"
  grep -q "threads" "$work/bad.txt" || fail "--threads '$bad': the error does not name the option"
  [ ! -e "$work/bad" ] || fail "--threads '$bad' packed a state"
done
OMP_WAIT_POLICY=PASSIVE "$gouge" bench throughput "$src/data/scenes/tiny.toml" --packed "$work/packed" \
  --threads 1,2 --repeat 2 --steps 150 > "$work/out.txt" 2>&1 || { tail -30 "$work/out.txt" >&2; fail "bench throughput"; }
grep -q "state after 300 steps bit-identical to the first variant's: yes" "$work/out.txt" ||
  fail "two threads did not give the one-thread state bit for bit"
grep -q "^  threaded force passes, us per step: thread 0: .*; thread 1: " "$work/out.txt" ||
  fail "no per-thread profile of the threaded passes"
for line in "particle-steps/s median" "particle-steps per CPU-second median" "pair contacts per grain" \
            "step profile: force" "ratio to the first variant, round by round" "memory: peak RSS"; do
  grep -q "$line" "$work/out.txt" || fail "no line '$line'"
done
last=$(tail -1 "$work/out.txt")
echo "$last" | grep -Eq '^particle-steps/s: [0-9.]+e\+[0-9]+$' || fail "last line '$last'"
# the second call reuses the packed state (same scene, same folder)
OMP_WAIT_POLICY=PASSIVE "$gouge" bench throughput "$src/data/scenes/tiny.toml" --packed "$work/packed" \
  --threads 1 --steps 50 > "$work/again.txt" 2>&1 || fail "second call"
grep -q "packed state reused" "$work/again.txt" || fail "the packed state was not reused"
echo "throughput end to end: ok"

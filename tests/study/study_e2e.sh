#!/bin/sh
# gouge study end to end under mpirun -np 2: (a) the CI study straight through; (b) the same study
# killed (SIGTERM to mpirun) once its first run folder is finished, then run again. Checks: (b) resumes
# (the finished folders are skipped and untouched, the interrupted run continues from its restart) and
# its results.csv equals (a)'s byte for byte; the aggregation wrote results.csv/.h5 with one ensemble
# row per point; --dry-run, --slurm and a bad study file behave.
# Usage: study_e2e.sh GOUGE CI_TOML WORK_DIR
set -u
GOUGE=$1
STUDY=$2
WORK=$3
MPI="mpirun -np 2 --allow-run-as-root --oversubscribe"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$WORK"
mkdir -p "$WORK"

# --dry-run and --slurm write nothing but the listing / the scripts
"$GOUGE" study "$STUDY" --out "$WORK/dry" --dry-run > "$WORK/dry.txt" || fail "--dry-run exited $?"
grep -q "4 runs, 3 to compute" "$WORK/dry.txt" || fail "--dry-run: expected 4 runs in 3 folders"
[ ! -e "$WORK/dry" ] || fail "--dry-run wrote $WORK/dry"
"$GOUGE" study "$STUDY" --out "$WORK/slurm" --slurm > /dev/null || fail "--slurm exited $?"
grep -q -- "--array=0-2" "$WORK/slurm/slurm/runs.slurm" || fail "runs.slurm: expected --array=0-2"
grep -q -- "--only-run" "$WORK/slurm/slurm/runs.slurm" || fail "runs.slurm: no --only-run entry"
grep -q -- "--dependency=afterany" "$WORK/slurm/slurm/submit.sh" || fail "submit.sh: no dependent aggregation"
[ ! -e "$WORK/slurm/runs" ] || fail "--slurm ran runs"

# a bad study file: exit 2, one line naming file and key, nothing written
TINY="$(cd "$(dirname "$STUDY")/../../data/scenes" && pwd)/tiny.toml"
printf '[study]\nbase = "%s"\n[[axes]]\nlabel = "x"\nkey = "material.no_such_key"\nvalues = [1]\n' "$TINY" > "$WORK/bad.toml"
"$GOUGE" study "$WORK/bad.toml" --out "$WORK/bad" 2> "$WORK/bad.err"
[ $? -eq 2 ] || fail "bad study file: expected exit 2"
grep -q "bad.toml" "$WORK/bad.err" && grep -q "material.no_such_key" "$WORK/bad.err" || fail "bad study: $(cat "$WORK/bad.err")"
[ ! -e "$WORK/bad" ] || fail "bad study file: wrote $WORK/bad"

# (a) straight through
$MPI "$GOUGE" study "$STUDY" --out "$WORK/a" --no-plots > "$WORK/a.log" 2>&1 || { cat "$WORK/a.log"; fail "study (a) exited $?"; }
grep -q "3 done, 0 resumed, 0 skipped" "$WORK/a.log" || { cat "$WORK/a.log"; fail "(a): expected 3 runs done"; }
[ -s "$WORK/a/results.csv" ] && [ -s "$WORK/a/results.h5" ] || fail "(a): no results.csv / results.h5"
[ "$(grep -c '^ensemble,' "$WORK/a/results.csv")" -eq 4 ] || fail "(a): expected 4 ensemble rows"
[ "$(grep -c '^run,' "$WORK/a/results.csv")" -eq 4 ] || fail "(a): expected 4 run rows"

# (b) killed once the first run folder is finished, then resumed
$MPI "$GOUGE" study "$STUDY" --out "$WORK/b" --no-plots > "$WORK/b1.log" 2>&1 &
pid=$!
i=0
while [ -z "$(ls "$WORK"/b/runs/*/study_done.json 2>/dev/null)" ]; do
  sleep 0.5
  i=$((i + 1))
  [ $i -lt 600 ] || { kill -TERM $pid; fail "(b): no run finished within 300 s"; }
  kill -0 $pid 2>/dev/null || fail "(b): the study ended before it could be killed"
done
kill -TERM $pid
wait $pid
echo "(b) first part exited with $? after the first finished run"
done_before=$(ls "$WORK"/b/runs/*/study_done.json)
n_before=$(echo "$done_before" | wc -l)
[ "$n_before" -lt 3 ] || fail "(b): all runs finished before the kill took effect"
for f in $done_before; do cp "$f" "$f.before"; cp "$(dirname "$f")/timeseries.csv" "$(dirname "$f")/ts.before"; done
$MPI "$GOUGE" study "$STUDY" --out "$WORK/b" --no-plots > "$WORK/b2.log" 2>&1 || { cat "$WORK/b2.log"; fail "study (b) resume exited $?"; }
grep -q "$n_before skipped" "$WORK/b2.log" || { cat "$WORK/b2.log"; fail "(b): expected $n_before skipped runs"; }
grep "^study ci: 4 runs" "$WORK/b2.log"
for f in $done_before; do
  cmp -s "$f" "$f.before" || fail "(b): $f was rewritten (a finished run was recomputed)"
  cmp -s "$(dirname "$f")/timeseries.csv" "$(dirname "$f")/ts.before" || fail "(b): $(dirname "$f") was rerun"
done
cmp "$WORK/a/results.csv" "$WORK/b/results.csv" || { diff "$WORK/a/results.csv" "$WORK/b/results.csv" | head; fail "results differ after kill and resume"; }
echo "study e2e: dry-run, slurm, bad file, straight run, kill ($n_before finished before) and resume: identical results"

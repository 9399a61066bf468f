#!/bin/sh
# gouge study end to end under mpirun -np 2: (a) the CI study straight through; (b) the same study
# killed (SIGTERM to mpirun) once its first run folder is finished, then run again. Checks: (b) resumes
# (the finished folders are skipped and untouched, the interrupted run continues from its restart) and
# its results.csv equals (a)'s byte for byte; the aggregation wrote results.csv/.h5 with one ensemble
# row per point; --dry-run, --slurm and a bad study file behave.
# Needs /proc (Linux) to find the study's processes.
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

# (b) killed once the first run folder is finished, then resumed. The kill is made exact, not a race
# between this poll and the ranks (runs take about a second, and under a loaded CI a late kill found all
# of them finished): every process of the study is frozen (SIGSTOP) once a study_done.json shows, the
# folders are read while nothing can change them, SIGTERM goes to each rank (as a batch system's
# time limit sends it) and only then do they go on (SIGCONT), so the signal is the first thing a rank
# sees and the finished folders are exactly those read while frozen.
# tree PID: the pids of every process below PID (from /proc, which every Linux has; no procps needed)
tree() {
  all=""
  frontier=$1
  while [ -n "$frontier" ]; do
    next=""
    for s in /proc/[0-9]*/stat; do
      read -r p comm state ppid rest < "$s" 2> /dev/null || continue
      for f in $frontier; do [ "$ppid" = "$f" ] && next="$next $p"; done
    done
    all="$all $next"
    frontier=$next
  done
  echo $all
}
$MPI "$GOUGE" study "$STUDY" --out "$WORK/b" --no-plots > "$WORK/b1.log" 2>&1 &
pid=$!
i=0
while [ -z "$(ls "$WORK"/b/runs/*/study_done.json 2>/dev/null)" ]; do
  sleep 0.1
  i=$((i + 1))
  [ $i -lt 3000 ] || { kill -TERM $pid; fail "(b): no run finished within 300 s"; }
  kill -0 $pid 2>/dev/null || fail "(b): the study ended before it could be killed"
done
# freeze: again until no new process shows (a rank may spawn its homogenization meanwhile)
frozen=""
while true; do
  now=$(tree $pid)
  [ "$now" = "$frozen" ] && break
  kill -STOP $now 2> /dev/null
  frozen=$now
done
n_frozen=$(ls "$WORK"/b/runs/*/study_done.json | wc -l)
ranks=""
for s in /proc/[0-9]*/stat; do
  read -r p comm state ppid rest < "$s" 2> /dev/null || continue
  [ "$ppid" = "$pid" ] && ranks="$ranks $p"
done
[ -n "$ranks" ] || fail "(b): found no rank below mpirun (pid $pid)"
kill -TERM $ranks
kill -CONT $frozen
wait $pid
rc=$?
echo "(b) first part exited with $rc; $n_frozen of 3 folders were finished when the ranks were stopped"
grep -q "interrupted; finished runs are kept" "$WORK/b1.log" || { cat "$WORK/b1.log"; fail "(b): the interrupted study did not say so"; }
[ $rc -ne 0 ] || fail "(b): an interrupted study exited with 0"
done_before=$(ls "$WORK"/b/runs/*/study_done.json)
n_before=$(echo "$done_before" | wc -l)
[ "$n_before" -eq "$n_frozen" ] || fail "(b): $n_before folders finished, but $n_frozen were when the ranks were stopped"
[ "$n_before" -lt 3 ] || fail "(b): all runs had finished at the first poll that saw one (the poll was starved)"
ls "$WORK"/b/runs/*/restart/latest.restart > /dev/null 2>&1 || grep -q "interrupted during its homogenization" "$WORK/b1.log" ||
  { cat "$WORK/b1.log"; fail "(b): no run was stopped with a restart file nor in its homogenization"; }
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

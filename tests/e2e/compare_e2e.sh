#!/bin/sh
# gouge run (tiny scene) -> gouge compare: the report, both PNGs and the side-by-side data exist and
# hold both codes' numbers. Usage: GOUGE SOURCE_DIR WORK_DIR
set -eu
gouge=$1; src=$2; work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"
# the tiny scene sheared to strain 1 so that it reaches a steady state (homogenize fits the softening)
sed 's/^strain = 0.3$/strain = 1.0/' "$src/data/scenes/tiny.toml" > "$work/tiny_long.toml"
grep -q '^strain = 1.0$' "$work/tiny_long.toml" || fail "could not lengthen the tiny scene"
"$gouge" run "$work/tiny_long.toml" --out "$work/run" --quiet > "$work/run.txt" 2>&1 || fail "gouge run"
"$gouge" compare "$work/run" > "$work/compare.txt" 2>&1 || { cat "$work/compare.txt" >&2; fail "gouge compare"; }
for f in report.md friction.png profiles.png friction.csv profiles.csv cosserat.toml; do
  [ -s "$work/run/compare/$f" ] || fail "missing compare/$f"
done
for f in friction.png profiles.png; do
  head -c 8 "$work/run/compare/$f" | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a$' || fail "$f is not a PNG"
done
grep -q '^dem,' "$work/run/compare/friction.csv" || fail "no DEM friction rows"
grep -q '^cosserat,' "$work/run/compare/friction.csv" || fail "no Cosserat friction rows"
grep -q 'steady friction' "$work/run/compare/report.md" || fail "report lacks the friction line"
[ -s "$work/run/params.json" ] || fail "homogenize wrote no params.json"
[ -s "$work/run/cosserat/response.csv" ] || fail "cosserat wrote no response.csv"
# homogenize's profiles for ParaView: a 1 x N x 1 grid with the velocity profile among its arrays
[ -s "$work/run/vtk/profiles.pvd" ] || fail "no vtk/profiles.pvd"
/usr/bin/python3 - "$work/run/vtk/profiles_stage_1.vtr" <<'PY' || fail "profiles_stage_1.vtr unreadable"
import sys, vtk
r = vtk.vtkXMLRectilinearGridReader(); r.SetFileName(sys.argv[1]); r.Update()
g = r.GetOutput(); d = g.GetDimensions(); a = g.GetPointData().GetArray("velocity")
assert d[0] == 1 and d[1] > 10 and d[2] == 1, d
assert a is not None and a.GetNumberOfComponents() == 3 and a.GetNumberOfTuples() == d[1]
PY
# a Cosserat solve that stops early (here at its step limit; in practice a snap-back of a softening
# layer): exit code 3, outcome.json says so, the last converged state is the one profile (none of the
# earlier solve's is left), and compare.py compares the layer where it stopped
grep -q '^\[solver\]' "$work/run/compare/cosserat.toml" && fail "cosserat.toml has a [solver] table already"
cp "$work/run/compare/cosserat.toml" "$work/stop.toml"
printf '\n[solver]\nmax_steps = 50\n' >> "$work/stop.toml"
set +e
"$gouge" cosserat "$work/run/params.json" --out "$work/run/cosserat" --config "$work/stop.toml" --force > "$work/stop.txt" 2>&1
code=$?
set -e
[ "$code" = 3 ] || { cat "$work/stop.txt" >&2; fail "a Cosserat solve stopped at its step limit exited $code, not 3"; }
grep -q '"completed": false' "$work/run/cosserat/outcome.json" || fail "outcome.json does not say the solve stopped"
grep -q 'step limit' "$work/run/cosserat/outcome.json" || fail "outcome.json lacks the reason"
[ -s "$work/run/cosserat/profile_0.csv" ] || fail "no profile of the state where the solve stopped"
[ ! -e "$work/run/cosserat/profile_1.csv" ] || fail "a profile of the earlier solve was left beside the stopped one"
[ "$(wc -l < "$work/run/cosserat/response.csv")" = 51 ] || fail "response.csv does not hold the 50 converged steps"
stage=$(ls "$work/run/profiles" | sed -n 's/^stage_\([0-9]*\)\.csv$/\1/p' | tail -1)
velocity=$(sed -n 's/^velocity = \([^ ]*\).*/\1/p' "$work/run/compare/cosserat.toml")
/usr/bin/python3 "$src/scripts/plots/compare.py" "$work/run" "$stage" "$velocity" > "$work/stop_compare.txt" 2>&1 ||
  { cat "$work/stop_compare.txt" >&2; fail "compare.py on a stopped solve"; }
grep -q 'stopped early' "$work/run/compare/report.md" || fail "the report does not flag the early stop"
grep -q 'where the solve stopped' "$work/run/compare/report.md" || fail "the friction row does not say where it stopped"
echo "compare end to end: ok"

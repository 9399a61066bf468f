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
echo "compare end to end: ok"

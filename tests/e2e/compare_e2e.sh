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
echo "compare end to end: ok"

#!/bin/sh
# `gouge steady` applies the run summary's steady-value definition to any table: on the shear stage
# of a tiny run, turned into a table of its own (strain, the two plates' friction ratio, height), it
# prints exactly the summary's mu_ss line (sheared to strain 1.5, so that the stage may or may not be
# steady for a seed: the comparison holds either way). Bad tables exit 2.
# Usage: GOUGE SOURCE_DIR WORK_DIR
set -eu
gouge=$1; src=$2; work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"
sed 's/^strain = 0.3$/strain = 1.5/' "$src/data/scenes/tiny.toml" > "$work/tiny.toml"
grep -q '^strain = 1.5$' "$work/tiny.toml" || fail "could not lengthen the tiny scene"
dgamma=$(awk -F' *= *' '$1 == "timeseries_strain" {print $2}' "$work/tiny.toml" | cut -d' ' -f1)
[ -n "$dgamma" ] || fail "no output.timeseries_strain in the tiny scene"
"$gouge" run "$work/tiny.toml" --out "$work/run" --quiet > "$work/run.txt" 2>&1 || { tail -20 "$work/run.txt" >&2; fail "gouge run"; }

# the shear stage (1) as a table: the summary measures (|top_fx| + |bottom_fx|) / (|top_fy| + |bottom_fy|)
# against the run's strain, and a window the watchdog flagged is not steady
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print "strain,mu_plates,height,watchdog"; next }
  $c["stage"] == 1 {
    t = $c["top_fx"]; if (t < 0) t = -t; b = $c["bottom_fx"]; if (b < 0) b = -b
    n = $c["top_fy"]; if (n < 0) n = -n; m = $c["bottom_fy"]; if (m < 0) m = -m
    printf "%s,%.17g,%s,%s\n", $c["strain"], (n + m > 0 ? (t + b) / (n + m) : 0), $c["height"], $c["watchdog"] }' \
  "$work/run/timeseries.csv" > "$work/stage1.csv"
"$gouge" steady "$work/stage1.csv" --value mu_plates --also height --flagged watchdog --dgamma "$dgamma" \
  > "$work/steady.txt" ||
  fail "gouge steady on the stage's table"
want=$(sed -n 's/^ *stage 1 mu_ss: //p' "$work/run/summary.txt")
got=$(sed "s|^$work/stage1.csv mu_plates: ||" "$work/steady.txt")
[ -n "$want" ] || fail "no 'stage 1 mu_ss:' line in summary.txt"
[ "$got" = "$want" ] || fail "gouge steady says '$got', the run summary '$want'"
"$gouge" steady "$work/stage1.csv" --value mu_plates --also height --dgamma "$dgamma" --json > "$work/steady.json"
grep -q '"steady":' "$work/steady.json" || fail "--json printed no steady field"

# bad tables: one line naming the file and the column, exit 2
bad() {
  set +e; "$gouge" steady "$@" > "$work/bad.txt" 2>&1; code=$?; set -e
  [ "$code" -eq 2 ] || { cat "$work/bad.txt" >&2; fail "gouge steady $* gave exit code $code, not 2"; }
  [ "$(wc -l < "$work/bad.txt")" -eq 1 ] || fail "gouge steady $* printed more than one line"
}
bad "$work/missing.csv"
bad "$work/stage1.csv" --value nope
awk 'NR == 30 { sub(/,[^,]*,/, ",nan,") } { print }' "$work/stage1.csv" > "$work/nan.csv"
bad "$work/nan.csv" --value mu_plates
grep -q "mu_plates" "$work/bad.txt" || fail "the NaN row's message does not name the column"
awk -F, 'NR == 30 { $1 = 0 } { print }' OFS=, "$work/stage1.csv" > "$work/back.csv"
bad "$work/back.csv" --value mu_plates
head -5 "$work/stage1.csv" > "$work/short.csv"
bad "$work/short.csv" --value mu_plates
echo "gouge steady: $got"

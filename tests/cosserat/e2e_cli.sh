#!/bin/sh
# End-to-end check of `gouge cosserat`: DRIVER DATA_DIR WORK_DIR.
# A short run of the example writes every promised file without NaN; a second run into the same folder
# without --force is refused; bad input exits with code 2 and names the key; PETSc options pass through.
set -u
driver=$1; data=$2; work=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work"; mkdir -p "$work"
out="$work/run"
"$driver" cosserat "$data/example_params.json" --out "$out" --config "$data/solver.toml" --cells 50 \
  --strain-max 0.05 --profiles-at 0.01,0.05 -cosserat_snes_converged_reason > "$work/stdout.txt" 2> "$work/stderr.txt" \
  || { cat "$work/stderr.txt"; fail "example run failed"; }
for f in response.csv band.csv profile_0.csv profile_1.csv profile_gp_0.csv profile_gp_1.csv cosserat.h5 \
         profiles_0.vtr profiles_1.vtr profiles.pvd resolved.json; do
  [ -s "$out/$f" ] || fail "missing $f"
done
head -1 "$out/response.csv" | grep -q "strain" || fail "no strain column"
head -1 "$out/response.csv" | grep -q "stress_ratio" || fail "no stress_ratio column"
[ "$(wc -l < "$out/response.csv")" -gt 20 ] || fail "response.csv too short"
if grep -qi "nan\|inf" "$out"/*.csv; then fail "non-finite value written"; fi
grep -q "peak stress ratio" "$work/stdout.txt" || fail "no summary"
grep -q "band t_b" "$work/stdout.txt" || fail "no band thickness in the summary"
grep -q "Nonlinear cosserat_ solve converged" "$work/stdout.txt" || fail "PETSc options did not pass through"
ls "$out"/*.tmp 2>/dev/null && fail "temporary files left"
# Refuse to overwrite without --force.
"$driver" cosserat "$data/example_params.json" --out "$out" --strain-max 0.001 > /dev/null 2>&1
[ $? -eq 2 ] || fail "overwrite without --force was not refused with code 2"
# Bad input: exit code 2 and a message naming file, key and value.
sed 's/"mu_peak":    {"value": 0.60/"mu_peak":    {"value": 7.5/' "$data/example_params.json" > "$work/bad.json"
"$driver" cosserat "$work/bad.json" --out "$work/bad" 2> "$work/bad.txt"
[ $? -eq 2 ] || fail "bad input did not exit with code 2"
grep -q "bad.json: mu_peak = 7.5" "$work/bad.txt" || { cat "$work/bad.txt"; fail "message does not name file, key and value"; }
echo "e2e ok"

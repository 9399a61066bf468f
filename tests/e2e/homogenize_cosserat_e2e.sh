#!/bin/sh
# The params.json that `gouge homogenize` writes carries the stage's problem (H0, P, V, strain): `gouge
# cosserat params.json --out DIR` solves that same layer with no settings file, on 1 and on 2 MPI ranks.
# Usage: GOUGE SOURCE_DIR WORK_DIR
set -eu
gouge=$1; src=$2; work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"
"$gouge" run "$src/data/scenes/tiny.toml" --out "$work/run" --quiet > "$work/run.txt" 2>&1 ||
  { tail -20 "$work/run.txt" >&2; fail "gouge run"; }
set +e
"$gouge" homogenize "$work/run" --quiet > "$work/homogenize.txt" 2>&1; code=$?
set -e
# 1: a check failed (a stage of strain 0.3 may have no steady window); the parameters are written all the same
[ "$code" -le 1 ] || { cat "$work/homogenize.txt" >&2; fail "gouge homogenize exit $code"; }
"$gouge" cosserat "$work/run/params.json" --out "$work/cos" > "$work/cos.txt" 2>&1 ||
  { cat "$work/cos.txt" >&2; fail "gouge cosserat on homogenize's own params.json"; }
mpirun --oversubscribe --allow-run-as-root -np 2 "$gouge" cosserat "$work/run/params.json" --out "$work/cos2" \
  > "$work/cos2.txt" 2>&1 || { cat "$work/cos2.txt" >&2; fail "gouge cosserat on 2 ranks"; }
/usr/bin/python3 - "$work" <<'PY' || fail "the layer is not the stage homogenize described"
import json, os, sys
w = sys.argv[1]
p = json.load(open(os.path.join(w, "run", "params.json")))["parameters"]
scene = open(os.path.join(w, "run", "scene.toml")).read()
for k in ("H0", "P", "V", "strain_stage", "rho_s"):
    assert k in p and p[k]["value"] is not None, k
assert abs(p["P"]["value"] - 10e6) < 1e-3 and abs(p["V"]["value"] - 1.5e-3) < 1e-12, (p["P"], p["V"])
assert abs(p["strain_stage"]["value"] - 0.3) < 1e-12 and 1e-3 < p["H0"]["value"] < 3e-3, p["H0"]
for d in ("cos", "cos2"):
    r = json.load(open(os.path.join(w, d, "resolved.json")))
    assert abs(r["layer"]["height_m"] - p["H0"]["value"]) < 1e-15, r["layer"]
    assert abs(r["layer"]["normal_stress_Pa"] - p["P"]["value"]) < 1e-6, r["layer"]
    assert r["stages"] == [{"strain": p["strain_stage"]["value"], "velocity_m_s": p["V"]["value"]}], r["stages"]
    o = json.load(open(os.path.join(w, d, "outcome.json")))
    assert o["completed"], o
# the same layer on 1 and 2 ranks: the same response
def last(d):
    rows = open(os.path.join(w, d, "response.csv")).read().split("\n")
    names = rows[0].split(",")
    vals = [l.split(",") for l in rows[2:] if l]
    return float(vals[-1][names.index("stress_ratio")])
a, b = last("cos"), last("cos2")
assert abs(a - b) <= 1e-8 * abs(a), (a, b)
PY
echo "homogenize -> cosserat end to end: ok"

#!/bin/sh
# gouge bench accuracy: a small sweep (two axes, three points each) on the tiny scene writes a well-formed
# table and plots; the error is zero at the reference, and the cost grows as the time step falls
# (steps strictly; wall time between the two ends, two times apart in steps, with a margin for a
# loaded machine). Usage: GOUGE SOURCE_DIR WORK_DIR
set -eu
gouge=$1; src=$2; work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"
# sheared to strain 3, so that every point has a steady window of 15 correlation strains and its error
sed 's/^strain = 0.3$/strain = 3.0/' "$src/data/scenes/tiny.toml" > "$work/tiny_long.toml"
grep -q '^strain = 3.0$' "$work/tiny_long.toml" || fail "could not lengthen the tiny scene"
set +e
"$gouge" bench accuracy "$src/data/scenes/tiny.toml" --out "$work/bad" --axes dt,bogus > "$work/bad.txt" 2>&1; code=$?
set -e
[ "$code" -eq 2 ] || fail "an unknown axis gave exit code $code, not 2"
[ ! -e "$work/bad" ] || fail "an unknown axis wrote $work/bad"
"$gouge" bench accuracy "$work/tiny_long.toml" --out "$work/sweep" --axes dt,cg_width --points 3 \
  --reference dt=0.15 --values dt=0.15,0.21,0.3 > "$work/accuracy.txt" 2>&1 ||
  { tail -30 "$work/accuracy.txt" >&2; fail "gouge bench accuracy"; }
for f in accuracy.csv summary.txt accuracy_pareto.png accuracy_values.png recommended.md; do
  [ -s "$work/sweep/$f" ] || fail "missing $f"
done
for f in accuracy_pareto.png accuracy_values.png; do
  head -c 8 "$work/sweep/$f" | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a$' || fail "$f is not a PNG"
done
grep -q '^recommended' "$work/accuracy.txt" || fail "no recommendation printed"
/usr/bin/python3 - "$work/sweep/accuracy.csv" <<'PY' || fail "accuracy.csv malformed"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for col in ("axis", "value", "wall_s", "steps", "mu", "mu_se", "dmu", "dmu_se", "mu_verdict", "omega_ratio",
            "domega_rel", "t_b", "dt_b_rel", "G", "dG_rel", "zeta_r", "dzeta_r_rel"):
    assert col in rows[0], "no column " + col
axes = {}
for r in rows:
    axes.setdefault(r["axis"], []).append(r)
assert sorted(axes) == ["cg_width", "dt"], sorted(axes)
for name, pts in axes.items():
    assert len(pts) == 3, (name, len(pts))
    refs = [p for p in pts if p["reference"] == "1"]
    assert len(refs) == 1, (name, refs)
    ref = refs[0]
    assert float(ref["dmu"]) == 0.0 and float(ref["domega_rel"]) == 0.0 and float(ref["dt_b_rel"]) == 0.0, ref
    assert ref["mu_verdict"] == "reference"
    assert float(ref["mu_se"]) > 0, ref
    for p in pts:
        assert math.isfinite(float(p["mu"])), p
        assert float(p["wall_s"]) > 0, p
        if p["mu_verdict"] == "not steady":
            # no steady window: no error is quoted, and the run says so
            assert p["mu_se"] == "" and p["status"] == "no steady state", p
        else:
            assert float(p["mu_se"]) > 0, p
        if p is not ref:
            assert abs(float(p["dmu"]) - (float(p["mu"]) - float(ref["mu"]))) < 1e-9, p
            assert p["mu_verdict"] in ("within noise", "significant", "same run", "not steady"), p
dt = sorted(axes["dt"], key=lambda p: float(p["value"]))
assert [float(p["value"]) for p in dt] == [0.15, 0.21, 0.3], [p["value"] for p in dt]
assert dt[0]["reference"] == "1"
steps = [float(p["steps"]) for p in dt]
assert steps[0] > steps[1] > steps[2], steps
assert steps[0] > 1.6 * steps[2], steps
walls = [float(p["wall_s"]) for p in dt]
assert walls[0] > walls[2], walls
# coarse graining: the same run, so the plate friction is identical; the profile parameters move
cg = sorted(axes["cg_width"], key=lambda p: float(p["value"]))
assert len({p["mu"] for p in cg}) == 1, [p["mu"] for p in cg]
PY
echo "accuracy end to end: ok"

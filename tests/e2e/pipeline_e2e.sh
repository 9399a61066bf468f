#!/bin/sh
# gouge pipeline on the tiny scene (sheared to strain 3 so that homogenize finds a steady state: a window of 15 correlation strains): the
# report and the one-screen summary are written and well formed; bad input writes nothing.
# Usage: GOUGE SOURCE_DIR WORK_DIR
set -eu
gouge=$1; src=$2; work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"
sed 's/^strain = 0.3$/strain = 3.0/' "$src/data/scenes/tiny.toml" > "$work/tiny_long.toml"
grep -q '^strain = 3.0$' "$work/tiny_long.toml" || fail "could not lengthen the tiny scene"

# bad input: exit 2 and no folder
set +e
"$gouge" pipeline "$work/missing.toml" --out "$work/bad" > "$work/bad.txt" 2>&1; code=$?
set -e
[ "$code" -eq 2 ] || fail "a missing scene gave exit code $code, not 2"
[ ! -e "$work/bad" ] || fail "a missing scene wrote $work/bad"

"$gouge" pipeline "$work/tiny_long.toml" --out "$work/run" > "$work/pipeline.txt" 2>&1 ||
  { tail -30 "$work/pipeline.txt" >&2; fail "gouge pipeline"; }
# an existing folder without --force: exit 2, the report untouched
set +e
"$gouge" pipeline "$work/tiny_long.toml" --out "$work/run" > "$work/again.txt" 2>&1; code=$?
set -e
[ "$code" -eq 2 ] || fail "an existing run folder without --force gave exit code $code, not 2"

# a progress line per phase
for k in 1 2 3 4; do grep -q "^gouge pipeline \[$k/4\]" "$work/pipeline.txt" || fail "no progress line of phase $k"; done
[ -s "$work/run/pipeline_summary.txt" ] || fail "no pipeline_summary.txt"
[ -s "$work/run/report.md" ] || fail "no report.md"
/usr/bin/python3 - "$work/run" "$work/pipeline.txt" <<'PY' || fail "report or summary malformed"
import os, re, sys
run, log = sys.argv[1], open(sys.argv[2]).read()
summary = open(os.path.join(run, "pipeline_summary.txt")).read()
assert summary in log, "the summary file is not what was printed"
assert len(summary.splitlines()) <= 24, "the summary is longer than one screen"
m = re.search(r"DEM steady mu, stage 1: ([0-9.]+) \+- ([0-9.e-]+) +Cosserat layer mu \(end of the solve\): ([0-9.]+)", summary)
assert m, "no DEM and Cosserat friction line"
mu, se, cos = map(float, m.groups())
assert 0.05 < mu < 1.5 and 0 < se < 0.5 and 0.05 < cos < 1.5, (mu, se, cos)
assert re.search(r"band thickness t_b: DEM [0-9.]+ \+- [0-9.]+ mm", summary), "no band line"
assert re.search(r"mu_ss = [0-9.]+ \+- [0-9.e-]+", summary), "no parameters with uncertainties"
assert "consistency checks (homogenize):" in summary
# durations read "12.3 s" or "1 min 5 s" (a phase of a minute or more, e.g. under the sanitizers)
walls = {k: 60 * float(m or 0) + float(sec) for k, m, sec in
         re.findall(r"(DEM run|homogenize|Cosserat layer|comparison|report) (?:([0-9]+) min )?([0-9.]+) s", summary)}
for phase in ("DEM run", "homogenize", "Cosserat layer", "comparison", "report"):
    assert phase in walls, "no wall time of " + phase
assert walls["DEM run"] > 0.5, walls
report = open(os.path.join(run, "report.md")).read()
for section in ("## Friction", "## Homogenized parameters", "## Consistency checks", "## Wall time per phase"):
    assert section in report, "report lacks " + section
images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", report)
assert {"mu_strain.png", "compare/friction.png", "compare/profiles.png"} <= set(images), images
for im in images:
    assert not os.path.isabs(im), im
    with open(os.path.join(run, im), "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", im + " is not a PNG"
rows = [l for l in report.splitlines() if l.startswith("| mu_ss |")]
assert rows and re.match(r"\| mu_ss \| [0-9.]+ \| [0-9.e-]+ \| 1 \|", rows[0]), rows
PY
echo "pipeline end to end: ok"

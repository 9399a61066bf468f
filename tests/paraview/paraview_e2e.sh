#!/usr/bin/env bash
# gouge's output opened in the ParaView that Debian 12 ships (paraview, python3-paraview), which cannot
# be installed beside libvtk9-dev: it runs in a cached Debian 12 root (scripts/paraview/debian_root.sh,
# created on first use). A pipeline on the tiny scene writes a run folder with every kind of VTK file
# gouge makes (the run's particles .vtu, contacts and plates .vtp, homogenize's and the Cosserat
# layer's profiles .vtr, and their .pvd collections); a copy goes into the root, and there
#   1. pvbatch reads every file and collection with ParaView's readers and must find what VTK's
#      readers find on the host (points, cells, arrays, time steps), tests/paraview/pv_read_all.py;
#   2. `pvbatch scripts/paraview/gouge_open.py RUN --screenshot` under Xvfb must exit 0, step its time
#      controls through every snapshot of the run, and save a picture that shows the grains in the
#      colours of their rotation rate with a labelled colour bar (tests/paraview/check_screenshot.py).
# Usage: GOUGE SOURCE_DIR WORK_DIR. The picture is left at WORK_DIR/gouge_open.png.
set -euo pipefail
gouge=$1; src=$2; work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
seconds() { date +%s.%N; }
phase() { awk -v a="$(seconds)" -v b="$2" -v what="$1" 'BEGIN { printf "paraview e2e: %-50s %6.1f s\n", what, a - b }'; }
width=1200; height=900

t0=$(seconds)
root=$(bash "$src/scripts/paraview/debian_root.sh") || fail "no Debian root with ParaView"
phase "Debian root with ParaView ($root)" "$t0"

t=$(seconds)
rm -rf "$work"; mkdir -p "$work"
# the tiny scene sheared to strain 1 so that homogenize finds a steady state, with the VTK output on
sed -e 's/^strain = 0.3$/strain = 1.0/' -e 's/^\[output\]$/[output]\nvtk = true\nvtk_strain = 0.1/' \
  "$src/data/scenes/tiny.toml" > "$work/tiny_vtk.toml"
grep -q '^vtk = true$' "$work/tiny_vtk.toml" || fail "could not switch the VTK output on"
"$gouge" pipeline "$work/tiny_vtk.toml" --out "$work/run" > "$work/pipeline.txt" 2>&1 ||
  { tail -30 "$work/pipeline.txt" >&2; fail "gouge pipeline"; }
/usr/bin/python3 "$src/tests/paraview/vtk_manifest.py" "$work/run" "$work/manifest.json" || fail "VTK's readers"
# run.h5 as h5py reads it, /profiles included: string attributes are str
/usr/bin/python3 "$src/tests/dem/check_run_h5.py" "$work/run" || fail "run.h5"
phase "run folder (gouge pipeline, tiny scene)" "$t"

# the copy inside the root, removed on any exit
inside=$(mktemp -d "$root/tmp/gouge-paraview.XXXXXX")
trap 'rm -rf --one-file-system "$inside"' EXIT
cp -r "$work/run" "$inside/run"
cp "$work/manifest.json" "$src/tests/paraview/pv_read_all.py" "$src/scripts/paraview/gouge_open.py" "$inside/"
at=${inside#"$root"}
run_in_root() { bash "$src/scripts/paraview/debian_root.sh" --run-x "$@"; }

t=$(seconds)
run_in_root pvbatch "$at/pv_read_all.py" "$at/run" "$at/manifest.json" > "$work/read_all.txt" 2>&1 ||
  { cat "$work/read_all.txt" >&2; fail "ParaView does not read every file as VTK does"; }
grep -E '^[0-9]+ passed, 0 failed$' "$work/read_all.txt" || { cat "$work/read_all.txt" >&2; fail "no result line"; }
phase "every file read by ParaView's readers" "$t"

t=$(seconds)
snapshots=$(grep -c '<DataSet' "$work/run/vtk/particles.pvd")
status=0
run_in_root pvbatch "$at/gouge_open.py" "$at/run" \
  --screenshot "$at/gouge_open.png" --size "$width" "$height" > "$work/gouge_open.txt" 2>&1 || status=$?
cat "$work/gouge_open.txt"
[ "$status" -eq 0 ] || fail "pvbatch gouge_open.py exited $status"
grep -q "^gouge_open: $snapshots time steps" "$work/gouge_open.txt" ||
  fail "the time controls do not step through the run's $snapshots snapshots"
# ParaView logs its errors (a file it cannot parse, among others) as "ERR|" lines and carries on
for log in read_all gouge_open; do
  if grep -q 'ERR|' "$work/$log.txt"; then grep 'ERR|' "$work/$log.txt" >&2; fail "ParaView reported errors ($log)"; fi
done
cp "$inside/gouge_open.png" "$work/gouge_open.png"
/usr/bin/python3 "$src/tests/paraview/check_screenshot.py" "$work/gouge_open.png" "$width" "$height" ||
  fail "the picture"
phase "gouge_open.py under pvbatch, picture checked" "$t"
phase "total" "$t0"
echo "paraview end to end: ok"

#!/usr/bin/env bash
# Which VTK XML data modes the ParaView of Debian 12 reads, and what each costs: one snapshot of a run
# rewritten in every mode (bench/vtk_data_modes.py: size and write time, VTK 9.1 as gouge's writers),
# then each mode's files opened with ParaView's readers under pvbatch in the Debian 12 root of
# scripts/paraview/debian_root.sh (created if missing): the points and cells ParaView reads.
#
#   bash bench/vtk_data_modes.sh RUN_DIR [ROUNDS] [OUT]
#
# RUN_DIR: a run folder with vtk/ (output.vtk = true), e.g. of data/scenes/quick.toml.
set -euo pipefail
run=$1; rounds=${2:-5}; out=${3:-/tmp/gouge-bench/vtk_data_modes}
here=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$out"; mkdir -p "$out"
/usr/bin/python3 "$here/bench/vtk_data_modes.py" "$run" "$out" "$rounds"

root=$(bash "$here/scripts/paraview/debian_root.sh")
inside=$(mktemp -d "$root/tmp/gouge-modes.XXXXXX")
trap 'rm -rf --one-file-system "$inside"' EXIT
cp -r "$out"/. "$inside/"
cat > "$inside/read.py" <<'PY'
import json, os, sys
from paraview import servermanager as sm
from paraview import simple as pv
folder = sys.argv[1]
modes = json.load(open(os.path.join(folder, "modes.json")))
print(f"ParaView {sm.vtkSMProxyManager.GetParaViewSourceVersion()} (Debian 12), points and cells read:")
print("| data mode | particles .vtu | contacts .vtp | plates .vtp | ParaView reads it |")
print("|---|---|---|---|---|")
for mode in modes["modes"]:
    counts = []
    for name in modes["files"]:
        source = pv.OpenDataFile(os.path.join(folder, mode, name))
        source.UpdatePipeline()
        info = source.GetDataInformation()
        counts.append((info.GetNumberOfPoints(), info.GetNumberOfCells()))
        pv.Delete(source)
    ok = all(p > 0 for p, _ in counts)
    print(f"| {mode} | " + " | ".join(f"{p} / {c}" for p, c in counts) + f" | {'yes' if ok else 'no'} |")
sys.stdout.flush()
PY
at=${inside#"$root"}
bash "$here/scripts/paraview/debian_root.sh" --run xvfb-run -a pvbatch "$at/read.py" "$at" 2> "$out/paraview_stderr.txt"
echo "(ParaView's messages: $out/paraview_stderr.txt)"

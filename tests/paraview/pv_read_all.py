"""Run under pvbatch: opens every VTK file of a run folder with ParaView's own readers and compares what
ParaView reads with what VTK's readers read on the build host (a manifest written by vtk_manifest.py):
the number of points and cells and the names of the point and cell arrays of each file, and for each
.pvd collection the time steps it lists. A file that ParaView fails to parse reads as 0 points and
fails here (ParaView's XML readers report the error but do not raise).

    pvbatch tests/paraview/pv_read_all.py RUN_DIR MANIFEST.json

Prints one line per problem and exits 1, or prints 'N passed, 0 failed' and exits 0.
"""
import json
import os
import sys

from paraview import servermanager as sm
from paraview import simple as pv


def array_names(info):
    return sorted(info.GetArrayInformation(k).GetName() for k in range(info.GetNumberOfArrays()))


def read(path):
    source = pv.OpenDataFile(path)
    if source is None:
        return None
    source.UpdatePipeline()
    data = source.GetDataInformation().DataInformation
    out = {
        "points": data.GetNumberOfPoints(),
        "cells": data.GetNumberOfCells(),
        "point_arrays": array_names(data.GetPointDataInformation()),
        "cell_arrays": array_names(data.GetCellDataInformation()),
    }
    pv.Delete(source)
    return out


def main(run_dir, manifest_path):
    with open(manifest_path) as f:
        manifest = json.load(f)
    problems = []  # one list of problems per file or collection
    for rel, want in sorted(manifest["files"].items()):
        got = read(os.path.join(run_dir, rel))
        if got is None:
            problems.append([f"{rel}: ParaView has no reader for it"])
            continue
        problems.append([f"{rel}: {key} {got[key]} in ParaView, {want[key]} through VTK"
                         for key in ("points", "cells", "point_arrays", "cell_arrays") if got[key] != want[key]])
    for rel, times in sorted(manifest["collections"].items()):
        source = pv.OpenDataFile(os.path.join(run_dir, rel))
        got = list(source.TimestepValues) if source is not None else []
        if len(got) != len(times) or any(abs(a - b) > 1e-12 * max(1.0, abs(b)) for a, b in zip(got, times)):
            problems.append([f"{rel}: ParaView's time steps {got[:3]}... ({len(got)}) differ from the "
                             f"collection's {times[:3]}... ({len(times)})"])
        elif times:
            # the last time step's data, as the time controls show it
            source.UpdatePipeline(times[-1])
            points = source.GetDataInformation().GetNumberOfPoints()
            problems.append([f"{rel}: no points at its last time {times[-1]}"] if points == 0 else [])
        if source is not None:
            pv.Delete(source)
    failed = sum(1 for p in problems if p)
    for p in problems:
        for line in p:
            print(line, file=sys.stderr)
    print(f"ParaView {sm.vtkSMProxyManager.GetParaViewSourceVersion()}: {len(manifest['files'])} files, "
          f"{len(manifest['collections'])} collections")
    print(f"{len(problems) - failed} passed, {failed} failed")
    sys.stdout.flush()
    return 1 if failed else 0


if __name__ == "__main__":
    # sys.exit only on failure: pvbatch 5.11 can crash in its teardown after sys.exit()
    if main(sys.argv[1], sys.argv[2]):
        sys.exit(1)

#!/usr/bin/python3
"""Lists what VTK's readers (python3-vtk9, the VTK gouge is built with) read in every VTK file of a run
folder: points, cells, point and cell array names, and the time steps of every .pvd collection. The
ParaView test compares ParaView's reading of the same files with this list (pv_read_all.py).

    /usr/bin/python3 tests/paraview/vtk_manifest.py RUN_DIR MANIFEST.json
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import vtk

READERS = {
    ".vtu": vtk.vtkXMLUnstructuredGridReader,
    ".vtp": vtk.vtkXMLPolyDataReader,
    ".vtr": vtk.vtkXMLRectilinearGridReader,
}


def names(attributes):
    return sorted(attributes.GetArrayName(k) for k in range(attributes.GetNumberOfArrays()))


def main(run_dir, out_path):
    files, collections = {}, {}
    for folder, _, entries in os.walk(run_dir):
        for name in sorted(entries):
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, run_dir)
            ext = os.path.splitext(name)[1]
            if ext in READERS:
                reader = READERS[ext]()
                reader.SetFileName(path)
                reader.Update()
                data = reader.GetOutput()
                files[rel] = {
                    "points": data.GetNumberOfPoints(),
                    "cells": data.GetNumberOfCells(),
                    "point_arrays": names(data.GetPointData()),
                    "cell_arrays": names(data.GetCellData()),
                }
                if data.GetNumberOfPoints() == 0:
                    raise SystemExit(f"{path}: VTK reads no points")
            elif ext == ".pvd":
                root = ET.parse(path).getroot()
                collections[rel] = [float(d.get("timestep")) for d in root.iter("DataSet")]
    kinds = sorted({os.path.splitext(r)[1] for r in files})
    if kinds != [".vtp", ".vtr", ".vtu"]:
        raise SystemExit(f"{run_dir}: expected .vtu, .vtp and .vtr files, found {kinds}")
    with open(out_path, "w") as f:
        json.dump({"files": files, "collections": collections}, f, indent=1)
    print(f"{run_dir}: {len(files)} VTK files, {len(collections)} collections")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

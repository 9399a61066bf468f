#!/usr/bin/python3
"""Rewrites one snapshot of a run (its particles .vtu, contacts and plates .vtp) in each VTK XML data
mode with VTK's writers (python3-vtk9: the VTK 9.1 library gouge's writers call), ROUNDS times each,
and prints the size and the write time of the snapshot's three files per mode. The files of each mode
are left in OUT/<mode>/ for bench/vtk_data_modes.sh to open in ParaView.

    /usr/bin/python3 bench/vtk_data_modes.py RUN_DIR OUT [ROUNDS] [SNAPSHOT]

SNAPSHOT: the index NNNNNN of the files (default: the last one the run wrote).
"""
import glob
import json
import os
import statistics
import sys
import time

import vtk

# mode -> (data mode, raw appended (not base64), compressor)
MODES = {
    "appended-raw-zlib": ("appended", True, "zlib"),
    "appended-raw-none": ("appended", True, "none"),
    "appended-base64-zlib": ("appended", False, "zlib"),
    "binary-zlib": ("binary", False, "zlib"),
    "binary-lz4": ("binary", False, "lz4"),
    "binary-none": ("binary", False, "none"),
    "ascii": ("ascii", False, "none"),
}


def read(path):
    reader = vtk.vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtk.vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def write(data, path, mode):
    data_mode, raw, compressor = MODES[mode]
    w = vtk.vtkXMLUnstructuredGridWriter() if path.endswith(".vtu") else vtk.vtkXMLPolyDataWriter()
    w.SetInputData(data)
    w.SetFileName(path)
    {"appended": w.SetDataModeToAppended, "binary": w.SetDataModeToBinary, "ascii": w.SetDataModeToAscii}[data_mode]()
    w.SetEncodeAppendedData(0 if raw else 1)
    {"zlib": w.SetCompressorTypeToZLib, "lz4": w.SetCompressorTypeToLZ4, "none": w.SetCompressorTypeToNone}[compressor]()
    w.SetHeaderTypeToUInt64()
    t = time.perf_counter()
    if w.Write() != 1:
        raise SystemExit(f"cannot write {path}")
    return time.perf_counter() - t


def main(run_dir, out, rounds=5, snapshot=None):
    vtk_dir = os.path.join(run_dir, "vtk")
    if snapshot is None:
        snapshot = sorted(glob.glob(os.path.join(vtk_dir, "particles_*.vtu")))[-1][-10:-4]
    names = [f"particles_{snapshot}.vtu", f"contacts_{snapshot}.vtp", f"plates_{snapshot}.vtp"]
    data = {n: read(os.path.join(vtk_dir, n)) for n in names}
    grains = data[names[0]].GetNumberOfPoints()
    contacts = data[names[1]].GetNumberOfCells()
    today = sum(os.path.getsize(os.path.join(vtk_dir, n)) for n in names)
    results = {}
    for r in range(rounds):
        for mode in MODES:  # modes interleaved, so that a slow phase of the machine hits every mode
            folder = os.path.join(out, mode)
            os.makedirs(folder, exist_ok=True)
            seconds = sum(write(data[n], os.path.join(folder, n), mode) for n in names)
            results.setdefault(mode, []).append(seconds)
    print(f"snapshot {snapshot} of {run_dir}: {grains} grains, {contacts} contacts; as written by the run "
          f"{today / 1024:.1f} KiB; {rounds} rounds, modes interleaved")
    print("| data mode | KiB per snapshot | against the run's | write ms, median (min-max) |")
    print("|---|---:|---:|---|")
    table = {}
    for mode, times in results.items():
        size = sum(os.path.getsize(os.path.join(out, mode, n)) for n in names)
        ms = [1e3 * t for t in times]
        table[mode] = {"bytes": size, "ms_median": statistics.median(ms), "ms_min": min(ms), "ms_max": max(ms)}
        print(f"| {mode} | {size / 1024:.1f} | {size / today:.2f} | {statistics.median(ms):.2f} "
              f"({min(ms):.2f}-{max(ms):.2f}) |")
    with open(os.path.join(out, "modes.json"), "w") as f:
        json.dump({"snapshot": snapshot, "grains": grains, "contacts": contacts, "files": names, "modes": table}, f,
                  indent=1)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 5,
         sys.argv[4] if len(sys.argv) > 4 else None)

#!/usr/bin/python3
"""Reads a run folder's run.h5 back with h5py and checks it against the rest of the folder:
every /timeseries column equals the same column of timeseries.csv (to the CSV's 9 digits) with a unit
attribute; every /snapshots/NNNNNN link resolves, holds the scene's number of grains (ids 0..N-1) and
contacts that index those grains, at increasing steps; the root carries scene, version and command
line, and the string attributes (scene, units) read as str (variable-length UTF-8), not bytes. Prints
one line per problem and exits 1, or prints a summary and exits 0.

    /usr/bin/python3 tests/dem/check_run_h5.py RUN_DIR
"""
import re
import sys

import h5py
import numpy as np


def main(run_dir):
    problems = []
    csv = np.genfromtxt(f"{run_dir}/timeseries.csv", delimiter=",", names=True)
    csv = np.atleast_1d(csv)
    with h5py.File(f"{run_dir}/run.h5", "r") as f:
        for attr in ("scene", "gouge_version", "command_line"):
            if attr not in f.attrs:
                problems.append(f"run.h5: no root attribute {attr}")
            elif not isinstance(f.attrs[attr], str):
                problems.append(f"run.h5: root attribute {attr} reads as {type(f.attrs[attr]).__name__}, not str")
        scene = f.attrs["scene"]
        scene = scene.decode() if isinstance(scene, bytes) else str(scene)
        count = int(re.search(r"^count\s*=\s*(\d+)", scene, re.M).group(1))
        ts = f["timeseries"]
        if sorted(ts.keys()) != sorted(csv.dtype.names):
            problems.append(f"columns differ: h5 {sorted(ts.keys())} csv {sorted(csv.dtype.names)}")
        for name in csv.dtype.names:
            if name not in ts:
                continue
            h5 = ts[name][...]
            if "unit" not in ts[name].attrs:
                problems.append(f"/timeseries/{name}: no unit attribute")
            elif not isinstance(ts[name].attrs["unit"], str):
                problems.append(f"/timeseries/{name}: unit reads as {type(ts[name].attrs['unit']).__name__}, not str")
            if h5.shape != csv[name].shape:
                problems.append(f"/timeseries/{name}: {h5.shape[0]} rows, timeseries.csv {csv[name].shape[0]}")
            elif not np.allclose(h5, csv[name], rtol=1e-8, atol=0.0):
                worst = np.argmax(np.abs(h5 - csv[name]))
                problems.append(f"/timeseries/{name} row {worst}: {h5[worst]!r} vs csv {csv[name][worst]!r}")
        steps = ts["step"][...]
        if np.any(np.diff(steps) <= 0):
            problems.append("/timeseries/step not strictly increasing (gap or duplicate)")
        names = sorted(f["snapshots"].keys())
        if not names:
            problems.append("/snapshots is empty")
        last_step = -1
        for k, name in enumerate(names):
            if name != f"{k:06d}":
                problems.append(f"/snapshots/{name}: expected {k:06d}")
            snap = f["snapshots"][name]  # follows the external link to snapshots/NNNNNN.h5
            x = snap["particles/x"][...]
            ids = snap["particles/id"][...]
            unit = snap["particles/x"].attrs.get("unit")
            if not isinstance(unit, str):
                problems.append(f"/snapshots/{name}/particles/x: unit {unit!r} is not a str")
            if x.shape != (count, 3):
                problems.append(f"/snapshots/{name}/particles/x: shape {x.shape}, scene has {count} grains")
            if sorted(ids.tolist()) != list(range(count)):
                problems.append(f"/snapshots/{name}/particles/id: not the ids 0..{count - 1}")
            p = snap["contacts/p"][...]
            q = snap["contacts/q"][...]
            if p.size and (p.min() < 0 or p.max() >= count or q.max() >= count or q.min() < -1):
                problems.append(f"/snapshots/{name}/contacts: indices outside 0..{count - 1}")
            if snap["contacts/force"].shape != (p.size, 3):
                problems.append(f"/snapshots/{name}/contacts/force: shape {snap['contacts/force'].shape}")
            step = int(snap.attrs["step"])
            if step <= last_step:
                problems.append(f"/snapshots/{name}: step {step} not after {last_step}")
            if step > steps[-1]:
                problems.append(f"/snapshots/{name}: step {step} after the last time-series row {steps[-1]}")
            last_step = step
        # homogenize's /profiles (a pipeline's run.h5): the string attributes of each stage and field
        for stage in f.get("profiles", {}).values():
            for owner in [stage] + [stage[k] for k in stage.keys()]:
                for key, value in owner.attrs.items():
                    if isinstance(value, bytes):
                        problems.append(f"{owner.name}: attribute {key} reads as bytes, not str")
    for p in problems:
        print(p, file=sys.stderr)
    if not problems:
        print(f"{run_dir}/run.h5: {csv.shape[0]} time-series rows equal to timeseries.csv, "
              f"{len(names)} snapshots of {count} grains")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))

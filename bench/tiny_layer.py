"""What bench/spin_mode.py and bench/stable_translation.py share: the hard-case layer (data/scenes/tiny.toml
without rolling resistance, so that the tangential spring is the only spin mode) at a step and with the
updates asked for, one `gouge run` of it with the figures read back, and the progress line."""
import glob
import os
import re
import subprocess
import time

import h5py
import numpy as np


def scene(tiny, seed, fraction, strain, snapshot_strain, rotation, translation="explicit"):
    t = tiny
    t = t.replace("seed = 12345", "seed = %d" % seed)
    t = t.replace("rolling_resistance = true", "rolling_resistance = false")
    t = t.replace("rolling_damping = true", "rolling_damping = false")
    t = t.replace("rolling_friction = 0.5\n", "").replace("rolling_damping = 0.5\n", "")
    t = t.replace("dt_rayleigh_fraction = 0.2",
                  "dt_rayleigh_fraction = %g\nallow_unstable = true\nrotation = \"%s\"\ntranslation = \"%s\""
                  % (fraction, rotation, translation))
    t = t.replace("snapshot_strain = 0.01", "snapshot_strain = %g" % snapshot_strain)
    t = t.replace("timeseries_strain = 0.005", "timeseries_strain = 0.001")
    t = t.replace("strain = 0.3", "strain = %g" % strain)
    return t


def run(gouge, tmp, text):
    path = os.path.join(tmp, "s.toml")
    out = os.path.join(tmp, "run")
    open(path, "w").write(text)
    r = subprocess.run([gouge, "run", path, "--out", out, "--force", "--quiet"], capture_output=True, text=True)
    res = {"code": r.returncode, "stderr": r.stderr}
    csv = os.path.join(out, "timeseries.csv")
    if os.path.exists(csv):
        d = np.atleast_1d(np.genfromtxt(csv, delimiter=",", names=True))
        res["ts"] = d
        shear = d[d["stage"] == 1]
        res["shear_rows"] = len(shear)
        res["drift"] = float(np.nanmax(np.abs(d["energy_residual_rel"]))) if len(d) else float("nan")
        if len(shear):
            start = d[d["stage"] == 0]["energy_residual_rel"][-1] if np.any(d["stage"] == 0) else 0.0
            res["shear_drift"] = float(np.nanmax(np.abs(shear["energy_residual_rel"] - start)))
            rate = 1.5e-3 / shear["height"][-1]
            res["rate"] = rate
            wmax = 0.0
            for snap in sorted(glob.glob(os.path.join(out, "snapshots", "*.h5"))):
                with h5py.File(snap, "r") as f:
                    w = np.asarray(f["particles"]["w"])
                    w = w.reshape(-1, 3) if w.shape[-1] == 3 else w.T
                    wmax = max(wmax, float(np.nanmax(np.linalg.norm(w, axis=1))))
            res["wmax"] = wmax / rate
            win = shear[shear["strain"] >= 0.1]
            if len(win):
                res["mu"] = float(np.mean(win["mu"]))
                res["mu_sd"] = float(np.std(win["mu"]))
                res["wrms"] = float(np.mean(win["omega_rms"])) / rate
    summary = os.path.join(out, "summary.txt")
    if os.path.exists(summary):
        m = re.search(r"largest m_eff / m ([0-9.e+-]+), mass-weighted mean m_eff / m ([0-9.e+-]+) at the end "
                      r"\(largest ([0-9.e+-]+)\); mass-scaling work \(kinetic energy of the scaled update beyond "
                      r"1/2 m v\^2, booked in the ledger\) ([0-9.e+-]+) J, against ([0-9.e+-]+) J", open(summary).read())
        if m:
            res["mass_max"], res["mass_mean"], res["mass_mean_max"], res["extra_ke"], res["work"] = map(float, m.groups())
    m = re.search(r"step (\d+): ([^.]*)", r.stderr)
    res["failure"] = (m.group(2) + " at step " + m.group(1)) if (m and r.returncode != 0) else ""
    return res


def progress(done, total, t0, what):
    el = time.time() - t0
    eta = el / done * (total - done) if done else 0.0
    print("[%d/%d] %s (%.0f s, ETA %.0f s)" % (done, total, what, el, eta), flush=True)

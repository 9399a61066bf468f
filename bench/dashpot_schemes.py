#!/usr/bin/python3
"""The rolling-dashpot schemes side by side on the paper's layer, reduced.

For (mu_r, eta_r) = (0.5, 0.5) and (1, 0.5) at 10 and 100 MPa and each seed, one run of each scheme:
  reference  time.rolling_dashpot = "explicit" at a sixth of the paper's step (the converged answer)
  implicit   "implicit" at the paper's step
  stable     "stable" at the paper's step
  implicit/2 "implicit" at half the paper's step (the paper's step is at or above the tangential-spring
             spin limit, 1.07 of it at 10 MPa and 1.6 at 100 MPa, which no dashpot scheme lifts: gouge check;
             half of it is below that limit and still above the explicit dashpot's)
and from the second half of the shear stage: mu, mean |omega_z| (the paper's quantity, from the
snapshots), the rolling-dashpot share of the dissipation, C_eff / C_r (run summary), and the cost: the
run's CPU time (user + system, so that other load on the machine does not count) times the shear
stage's share of the run's wall time, per unit strain. Prints one Markdown table: each figure's mean over the seeds with
its standard error, and each scheme's difference from the reference in combined standard errors.

The layer: data/scenes/tiny.toml (the paper's size mix and sawtooth plates, density x100) with COUNT
grains, the paper's step scaled with the density (1.5e-6 s x 10: the same dt sqrt(k / m) and
C_r dt / I as the paper's), shear at 1000 um/s (the paper's fastest) to strain STRAIN.
Results are kept in WORKDIR/results.json, so an interrupted bench continues where it stopped.

Usage: bench/dashpot_schemes.py [--gouge GOUGE] [--seeds 1,2,3] [--count 300] [--strain 0.6]
                                [--workdir /tmp/gouge-bench/dashpot]
"""
import argparse
import glob
import json
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER_DT = 1.5e-6 * 10.0  # the paper's step at 100x its density
POINTS = [(0.5, 0.5, 10.0), (1.0, 0.5, 10.0), (0.5, 0.5, 100.0), (1.0, 0.5, 100.0)]
SCHEMES = [("reference", "explicit", 6), ("implicit", "implicit", 1), ("stable", "stable", 1),
           ("implicit/2", "implicit", 2)]


def scene_text(tiny, seed, count, mu_r, eta_r, p_mpa, scheme, divisor, strain):
    t = tiny.split("[[stages]]")[0]
    t = t.replace("seed = 12345", "seed = %d" % seed)
    t = t.replace("count = 400", "count = %d" % count)
    t = t.replace("rolling_friction = 0.5", "rolling_friction = %g" % mu_r)
    t = t.replace("rolling_damping = 0.5", "rolling_damping = %g" % eta_r)
    t = t.replace("dt_rayleigh_fraction = 0.2",
                  "dt = %.9g\nallow_unstable = true\nrolling_dashpot = \"%s\"" % (PAPER_DT / divisor, scheme))
    t = t.replace("snapshot_strain = 0.01", "snapshot_strain = %g" % (strain / 20.0))
    t += ("[[stages]]\ntype = \"compress\"\nnormal_stress_mpa = %g\n\n"
          "[[stages]]\ntype = \"shear\"\nvelocity_um_per_s = 1000.0\nstrain = %g\n" % (p_mpa, strain))
    return t


def measure(out, strain, cpu):
    d = np.atleast_1d(np.genfromtxt(os.path.join(out, "timeseries.csv"), delimiter=",", names=True))
    shear = d[d["stage"] == 1]
    win = shear[shear["stage_strain"] >= 0.5 * strain]
    res = {"rows": int(len(win))}
    if len(win) < 2:
        return res
    res["mu"] = float(np.mean(win["mu"]))
    keys = ["dissipated_sliding", "dissipated_rolling_plastic", "dissipated_rolling_viscous",
            "dissipated_normal_viscous", "dissipated_tangential_viscous"]
    total = sum(win[k][-1] - win[k][0] for k in keys)
    res["viscous_share"] = float((win["dissipated_rolling_viscous"][-1] - win["dissipated_rolling_viscous"][0]) / total)
    wz = []
    for snap in sorted(glob.glob(os.path.join(out, "snapshots", "*.h5"))):
        with h5py.File(snap, "r") as f:
            if int(f.attrs["stage"]) != 1:
                continue
            w = np.asarray(f["particles"]["w"])
            w = w.reshape(-1, 3) if w.shape[-1] == 3 else w.T
            # the snapshot's strain attribute is the run's; the window is the stage's second half
            wz.append((float(f.attrs["strain"]), float(np.mean(np.abs(w[:, 2])))))
    if wz:
        s_end = max(s for s, _ in wz)
        res["omega_z"] = float(np.mean([v for s, v in wz if s >= s_end - 0.5 * strain + 1e-9]))
    summary = open(os.path.join(out, "summary.txt")).read()
    stage_wall = [int(m.group(1)) / float(m.group(2)) for m in
                  re.finditer(r"^\d+\s+(?:compress|shear)\s+(\d+)\s.*?\s([0-9.e+]+)\s+[0-9.]+ (?:MPa|um/s)$", summary, re.M)]
    m = re.search(r"^1\s+shear\s+(\d+)\s+([0-9.]+)\s", summary, re.M)
    if m and len(stage_wall) == 2:
        res["steps"] = int(m.group(1))
        res["cpu_per_strain"] = cpu * stage_wall[1] / sum(stage_wall) / float(m.group(2))
        res["cpu_us_per_step"] = 1e6 * cpu * stage_wall[1] / sum(stage_wall) / int(m.group(1))
    m = re.search(r"damping applied C_eff / C_r = ([0-9.]+)", summary)
    if m:
        res["fraction"] = float(m.group(1))
    m = re.search(r"([0-9.e+]+) conjugate-gradient iterations per solve", summary)
    if m:
        res["cg_iterations"] = float(m.group(1))
    return res


def mean_se(values):
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return float("nan"), float("nan"), 0
    m = float(np.mean(v))
    se = float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan")
    return m, se, len(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gouge", default=os.environ.get("GOUGE", os.path.join(ROOT, "build", "apps", "gouge")))
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--count", type=int, default=300)
    ap.add_argument("--strain", type=float, default=0.6)
    ap.add_argument("--workdir", default="/tmp/gouge-bench/dashpot")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    os.makedirs(a.workdir, exist_ok=True)
    store = os.path.join(a.workdir, "results.json")
    results = json.load(open(store)) if os.path.exists(store) else {}
    tiny = open(os.path.join(ROOT, "data", "scenes", "tiny.toml")).read()
    total = len(seeds) * len(POINTS) * len(SCHEMES)
    done, t0 = 0, time.time()
    for seed in seeds:
        for mu_r, eta_r, p in POINTS:
            for name, scheme, divisor in SCHEMES:
                key = "%d/%g/%g/%g/%s/%d/%g" % (seed, mu_r, eta_r, p, name, a.count, a.strain)
                done += 1
                if key in results:
                    continue
                path = os.path.join(a.workdir, "scene.toml")
                out = os.path.join(a.workdir, "run")
                open(path, "w").write(scene_text(tiny, seed, a.count, mu_r, eta_r, p, scheme, divisor, a.strain))
                start = time.time()
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                r = subprocess.run([a.gouge, "run", path, "--out", out, "--force", "--quiet"],
                                   capture_output=True, text=True)
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
                res = {"code": r.returncode, "wall": time.time() - start, "cpu": cpu}
                if r.returncode == 0:
                    res.update(measure(out, a.strain, cpu))
                else:
                    res["error"] = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
                results[key] = res
                json.dump(results, open(store, "w"), indent=1)
                shutil.rmtree(out, ignore_errors=True)
                el = time.time() - t0
                print("[%d/%d] seed %d (%g, %g) %g MPa %s: %s (%.0f s elapsed)" %
                      (done, total, seed, mu_r, eta_r, p, name,
                       ", ".join("%s %.4g" % (k, v) for k, v in res.items() if isinstance(v, float)), el),
                      file=sys.stderr, flush=True)

    def figures(mu_r, eta_r, p, name, what):
        return [results.get("%d/%g/%g/%g/%s/%d/%g" % (s, mu_r, eta_r, p, name, a.count, a.strain), {}).get(what)
                for s in seeds]

    cols = [("mu", "mu", "%.4f"), ("omega_z", "mean abs(omega_z) rad/s", "%.4g"),
            ("viscous_share", "rolling-dashpot share of dissipation", "%.4f")]
    # the cost: CPU s per unit strain of the shear stage, and per step
    print("| mu_r, eta_r | P MPa | scheme | dt / paper's | C_eff / C_r | " +
          " | ".join(c[1] for c in cols) + " | CPU s per strain | CPU us per step | CG iterations per step |")
    print("|---|---|---|---|---|" + "---|" * len(cols) + "---|---|---|")
    for mu_r, eta_r, p in POINTS:
        for name, scheme, divisor in SCHEMES:
            row = ["%g, %g" % (mu_r, eta_r), "%g" % p, name, "1/%d" % divisor if divisor > 1 else "1"]
            f, _, _ = mean_se(figures(mu_r, eta_r, p, name, "fraction"))
            row.append("%.3f" % f)
            for what, _, fmt in cols:
                m, se, n = mean_se(figures(mu_r, eta_r, p, name, what))
                cell = (fmt % m) + " ± " + (fmt % se)
                if name != "reference":
                    rm, rse, _ = mean_se(figures(mu_r, eta_r, p, "reference", what))
                    comb = math.hypot(se, rse)
                    if comb > 0 and math.isfinite(comb):
                        cell += " (%+.1f σ)" % ((m - rm) / comb)
                row.append(cell)
            w, _, _ = mean_se(figures(mu_r, eta_r, p, name, "cpu_per_strain"))
            us, _, _ = mean_se(figures(mu_r, eta_r, p, name, "cpu_us_per_step"))
            it, _, _ = mean_se(figures(mu_r, eta_r, p, name, "cg_iterations"))
            row += ["%.1f" % w, "%.0f" % us, "%.1f" % it if math.isfinite(it) else "-"]
            print("| " + " | ".join(row) + " |")
    fails = [k for k, v in results.items() if v.get("code") != 0]
    print("\n%d seeds (%s), %d grains, strain %g; failed runs: %s" %
          (len(seeds), a.seeds, a.count, a.strain, ", ".join(fails) if fails else "none"))


if __name__ == "__main__":
    main()

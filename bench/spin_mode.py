#!/usr/bin/python3
"""The tangential spring's spin mode against the step: explicit vs stable rotation.

Part 1 (stability): data/scenes/tiny.toml without rolling resistance (the tangential spring is then the
only spin mode), compressed to 10 MPa and sheared to strain 0.02, for dt / Rayleigh in
0.4 ... 1.0, time.rotation = "explicit" and "stable", on 3 packings (scene.seed). For each run: the
largest |energy_residual_rel| of the time series (the ledger drift; the watchdog flags > 0.05) and the
the largest change of it during the shear, the largest |omega| of any grain in the snapshots (every strain 0.002) over the shear rate; a run that
stops (non-finite state or a grain out of the gap) is listed as such.

Part 2 (accuracy cost): the same layer sheared to strain 0.3 at 0.15, 0.3 and 0.5 Rayleigh with both
updates on 6 packings: steady mu and rms |omega| / shear rate (means over strain 0.1-0.3).

Usage: /usr/bin/python3 bench/spin_mode.py [path/to/gouge] [--part 1|2]
Prints a progress line per run (with an ETA) and Markdown tables at the end (docs/validation/stability-cases.md).
"""
import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tiny_layer  # noqa: E402

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
args = [a for a in sys.argv[1:]]
part = None
if "--part" in args:
    k = args.index("--part")
    part = int(args[k + 1])
    del args[k:k + 2]
gouge = args[0] if args else os.path.join(root, "build", "apps", "gouge")
tiny = open(os.path.join(root, "data", "scenes", "tiny.toml")).read()

SEEDS = (12345, 7, 31)
ACCURACY_SEEDS = (12345, 7, 31, 101, 202, 303)
ACCURACY_FRACTIONS = (0.15, 0.3, 0.5)
FRACTIONS = (0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
SCHEMES = ("explicit", "stable")


def scene(seed, fraction, scheme, strain, snapshot_strain):
    return tiny_layer.scene(tiny, seed, fraction, strain, snapshot_strain, scheme)


def run(tmp, text):
    return tiny_layer.run(gouge, tmp, text)


progress = tiny_layer.progress


def part1(tmp):
    total = len(SEEDS) * len(FRACTIONS) * len(SCHEMES)
    t0 = time.time()
    done = 0
    table = {}
    for fraction in FRACTIONS:
        for scheme in SCHEMES:
            for seed in SEEDS:
                r = run(tmp, scene(seed, fraction, scheme, 0.02, 0.002))
                done += 1
                if r["failure"] or r["code"] != 0:
                    cell = "stopped: %s" % (r["failure"].replace("left the gap between the plates", "left the gap")
                                            or "exit %d" % r["code"])
                else:
                    cell = "%.3f / %.3f / %.0f" % (r["drift"], r.get("shear_drift", float("nan")), r.get("wmax", float("nan")))
                table[(fraction, scheme, seed)] = cell
                progress(done, total, t0, "dt %.1f Rayleigh, %s rotation, seed %d: %s" % (fraction, scheme, seed, cell))
    print("\n| dt / Rayleigh | rotation | " + " | ".join("seed %d" % s for s in SEEDS) + " |")
    print("|---|---|" + "---|" * len(SEEDS))
    for fraction in FRACTIONS:
        for scheme in SCHEMES:
            print("| %.1f | %s | " % (fraction, scheme) + " | ".join(table[(fraction, scheme, s)] for s in SEEDS) + " |")
    print("\ncells: largest |energy_residual_rel| of the run / its largest change during the shear / largest |omega|"
          " of a grain over the shear rate (snapshots every strain 0.002)")


def part2(tmp):
    total = len(ACCURACY_SEEDS) * len(ACCURACY_FRACTIONS) * len(SCHEMES)
    t0 = time.time()
    done = 0
    res = {}
    for fraction in ACCURACY_FRACTIONS:
        for scheme in SCHEMES:
            for seed in ACCURACY_SEEDS:
                r = run(tmp, scene(seed, fraction, scheme, 0.3, 0.05))
                done += 1
                res[(fraction, scheme, seed)] = r
                progress(done, total, t0, "dt %.2f Rayleigh, %s rotation, seed %d: mu %.4f, rms omega / rate %.2f, drift %.3g"
                         % (fraction, scheme, seed, r.get("mu", float("nan")), r.get("wrms", float("nan")),
                            r.get("drift", float("nan"))))
    print("\n| dt / Rayleigh | rotation | steady mu (per seed) | mean | rms omega / rate (per seed) | mean |")
    print("|---|---|---|---|---|---|")
    for fraction in ACCURACY_FRACTIONS:
        for scheme in SCHEMES:
            mus = [res[(fraction, scheme, s)].get("mu", float("nan")) for s in ACCURACY_SEEDS]
            ws = [res[(fraction, scheme, s)].get("wrms", float("nan")) for s in ACCURACY_SEEDS]
            print("| %.2f | %s | %s | %.4f | %s | %.2f |" % (fraction, scheme, ", ".join("%.4f" % v for v in mus),
                                                            np.mean(mus), ", ".join("%.2f" % v for v in ws), np.mean(ws)))
    print("\nstable - explicit, same packing (seed):")
    for fraction in ACCURACY_FRACTIONS:
        dmu = [res[(fraction, "stable", s)].get("mu", np.nan) - res[(fraction, "explicit", s)].get("mu", np.nan) for s in ACCURACY_SEEDS]
        dw = [res[(fraction, "stable", s)].get("wrms", np.nan) - res[(fraction, "explicit", s)].get("wrms", np.nan) for s in ACCURACY_SEEDS]
        n = len(dmu)
        print("  %.2f Rayleigh: d mu %s (mean %+.4f +- %.4f), d rms omega / rate %s (mean %+.2f +- %.2f)"
              % (fraction, ", ".join("%+.4f" % v for v in dmu), np.mean(dmu), np.std(dmu, ddof=1) / np.sqrt(n),
                 ", ".join("%+.2f" % v for v in dw), np.mean(dw), np.std(dw, ddof=1) / np.sqrt(n)))


with tempfile.TemporaryDirectory() as tmp:
    if part in (None, 1):
        part1(tmp)
    if part in (None, 2):
        part2(tmp)

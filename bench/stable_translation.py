#!/usr/bin/python3
"""The stable translation (time.translation = "stable", per-grain density scaling) against the step.

The layer of bench/spin_mode.py: data/scenes/tiny.toml without rolling resistance, compressed to 10 MPa.

Part 1 (stability): sheared to strain 0.02 at dt / Rayleigh = 0.8, 0.9, 1.0 with time.rotation and
time.translation = "stable", on 3 packings (scene.seed). Each cell: the largest |energy_residual_rel| of
the run / its largest change during the shear / the largest |omega| of a grain over the shear rate
(snapshots every strain 0.002) / largest m_eff / m and mass-weighted mean m_eff / m at the end (summary.txt);
a run that stops is listed as such. (The explicit and stable-rotation rows are bench/spin_mode.py's.)

Part 2 (accuracy cost): sheared to strain 0.3 at 0.15, 0.3 and 0.5 Rayleigh, the explicit updates,
the stable rotation alone, and rotation + translation stable, on the packings given (default 6, at most
12): steady mu and rms |omega| / shear rate (means over strain 0.1-0.3), and the same-packing
differences against the explicit run.

Usage: /usr/bin/python3 bench/stable_translation.py [path/to/gouge] [--part 1|2] [--seeds N]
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
args = list(sys.argv[1:])
part = None
n_seeds = 6
if "--part" in args:
    k = args.index("--part")
    part = int(args[k + 1])
    del args[k:k + 2]
if "--seeds" in args:
    k = args.index("--seeds")
    n_seeds = int(args[k + 1])
    del args[k:k + 2]
gouge = args[0] if args else os.path.join(root, "build", "apps", "gouge")
tiny = open(os.path.join(root, "data", "scenes", "tiny.toml")).read()

SEEDS = (12345, 7, 31)
ACCURACY_SEEDS = (12345, 7, 31, 101, 202, 303, 404, 505, 606, 707, 808, 909)[:n_seeds]
ACCURACY_FRACTIONS = (0.15, 0.3, 0.5)
FRACTIONS = (0.8, 0.9, 1.0)
# (rotation, translation)
EXPLICIT = ("explicit", "explicit")
ROTATION = ("stable", "explicit")
STABLE = ("stable", "stable")
NAMES = {EXPLICIT: "explicit", ROTATION: "rotation stable", STABLE: "rotation + translation stable"}


def scene(seed, fraction, schemes, strain, snapshot_strain):
    return tiny_layer.scene(tiny, seed, fraction, strain, snapshot_strain, schemes[0], schemes[1])


def run(tmp, text):
    return tiny_layer.run(gouge, tmp, text)


progress = tiny_layer.progress


def part1(tmp):
    total = len(SEEDS) * len(FRACTIONS)
    t0 = time.time()
    done = 0
    table = {}
    for fraction in FRACTIONS:
        for seed in SEEDS:
            r = run(tmp, scene(seed, fraction, STABLE, 0.02, 0.002))
            done += 1
            if r["failure"] or r["code"] != 0:
                cell = "stopped: %s" % (r["failure"].replace("left the gap between the plates", "left the gap")
                                        or "exit %d" % r["code"])
            else:
                cell = "%.3f / %.3f / %.0f / %.2g, %.3g" % (r["drift"], r.get("shear_drift", float("nan")),
                                                            r.get("wmax", float("nan")), r.get("mass_max", float("nan")),
                                                            r.get("mass_mean", float("nan")))
                if "extra_ke" in r:
                    cell += " (mass-scaling work %.2g of the plate work)" % (r["extra_ke"] / max(abs(r["work"]), 1e-300))
            table[(fraction, seed)] = cell
            progress(done, total, t0, "dt %.1f Rayleigh, rotation + translation stable, seed %d: %s" % (fraction, seed, cell))
    print("\n| dt / Rayleigh | update | " + " | ".join("seed %d" % s for s in SEEDS) + " |")
    print("|---|---|" + "---|" * len(SEEDS))
    for fraction in FRACTIONS:
        print("| %.1f | rotation + translation stable | " % fraction + " | ".join(table[(fraction, s)] for s in SEEDS) + " |")
    print("\ncells: largest |energy_residual_rel| of the run / its largest change during the shear / largest |omega|"
          " of a grain over the shear rate / largest m_eff / m, mass-weighted mean m_eff / m at the end (the ledger"
          " books the mass-scaling work next to the kinetic energy)")


def part2(tmp):
    total = len(ACCURACY_SEEDS) * len(ACCURACY_FRACTIONS) * 3
    t0 = time.time()
    done = 0
    res = {}
    for fraction in ACCURACY_FRACTIONS:
        for schemes in (EXPLICIT, ROTATION, STABLE):
            for seed in ACCURACY_SEEDS:
                r = run(tmp, scene(seed, fraction, schemes, 0.3, 0.05))
                done += 1
                res[(fraction, schemes, seed)] = r
                progress(done, total, t0, "dt %.2f Rayleigh, rotation %s, translation %s, seed %d: mu %.4f, rms omega / "
                         "rate %.2f, drift %.3g, m_eff/m max %.3g mean %.3g"
                         % (fraction, schemes[0], schemes[1], seed, r.get("mu", float("nan")),
                            r.get("wrms", float("nan")), r.get("drift", float("nan")), r.get("mass_max", float("nan")),
                            r.get("mass_mean", float("nan"))))
    print("\n| dt / Rayleigh | update | steady mu (mean of %d) | rms omega / rate (mean) | stable - explicit, same "
          "seed: d mu | d rms omega / rate | m_eff / m: largest, mass-weighted mean at the end |" % len(ACCURACY_SEEDS))
    print("|---|---|---|---|---|---|---|")
    n = len(ACCURACY_SEEDS)
    for fraction in ACCURACY_FRACTIONS:
        for schemes in (EXPLICIT, ROTATION, STABLE):
            mus = [res[(fraction, schemes, s)].get("mu", np.nan) for s in ACCURACY_SEEDS]
            ws = [res[(fraction, schemes, s)].get("wrms", np.nan) for s in ACCURACY_SEEDS]
            name = NAMES[schemes]
            diff = mass = ""
            if schemes != EXPLICIT:
                dmu = [res[(fraction, schemes, s)].get("mu", np.nan) - res[(fraction, EXPLICIT, s)].get("mu", np.nan)
                       for s in ACCURACY_SEEDS]
                dw = [res[(fraction, schemes, s)].get("wrms", np.nan) - res[(fraction, EXPLICIT, s)].get("wrms", np.nan)
                      for s in ACCURACY_SEEDS]
                se = (lambda v: np.std(v, ddof=1) / np.sqrt(n)) if n > 1 else (lambda v: float("nan"))
                diff = "%+.3f +- %.3f | %+.1f +- %.1f" % (np.mean(dmu), se(dmu), np.mean(dw), se(dw))
            else:
                diff = " | "
            if schemes == STABLE:
                mass = "%.3g, %.3g" % (np.mean([res[(fraction, STABLE, s)].get("mass_max", np.nan) for s in ACCURACY_SEEDS]),
                                       np.mean([res[(fraction, STABLE, s)].get("mass_mean", np.nan) for s in ACCURACY_SEEDS]))
            print("| %.2f | %s | %.3f | %.1f | %s | %s |" % (fraction, name, np.mean(mus), np.mean(ws), diff, mass))
    print("\nper seed (mu, rms omega / rate):")
    for key in sorted(res, key=lambda k: (k[0], k[1], k[2])):
        r = res[key]
        print("  %.2f %s seed %d: %.4f, %.2f" % (key[0], NAMES[key[1]], key[2], r.get("mu", np.nan),
                                                r.get("wrms", np.nan)))


with tempfile.TemporaryDirectory() as tmp:
    if part in (None, 1):
        part1(tmp)
    if part in (None, 2):
        part2(tmp)

#!/usr/bin/env python3
"""Which of the paper's parameter sets fall on which side of each time-step bound.

Runs `gouge check --no-estimate` on data/scenes/paper.toml (dt = 1.5e-6 s, density 2e6) for every
mu_r in {0, 0.25, 0.5, 0.75, 1}, eta_r in {0, 0.25, 0.5, 0.75} and P in {1, 10, 100} MPa and prints
dt over each bound (> 1: above it, the explicit scheme is unstable there) as a Markdown table.
Usage: bench/stability_table.py [path/to/gouge]
"""
import os
import re
import subprocess
import sys
import tempfile

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
gouge = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build", "apps", "gouge")
paper = open(os.path.join(root, "data", "scenes", "paper.toml")).read()


def variant(mu_r, eta_r, p_mpa):
    t = paper
    t = re.sub(r"normal_stress_mpa = 10\.0", "normal_stress_mpa = %g" % p_mpa, t)
    t = re.sub(r"rolling_resistance = true", "rolling_resistance = %s" % ("true" if mu_r > 0 else "false"), t)
    t = re.sub(r"rolling_damping = true", "rolling_damping = %s" % ("true" if mu_r > 0 and eta_r > 0 else "false"), t)
    t = re.sub(r"rolling_friction = 0\.5[^\n]*", "rolling_friction = %g" % mu_r if mu_r > 0 else "", t)
    t = re.sub(r"rolling_damping = 0\.5[^\n]*", "rolling_damping = %g" % eta_r if mu_r > 0 and eta_r > 0 else "", t)
    return t


def ratio(out, label):
    m = re.search(label + r"[^\n]*\(dt is ([0-9.]+) of it\)", out)
    return float(m.group(1)) if m else None


def fmt(x):
    if x is None:
        return "-"
    return ("**%.2f**" % x) if x > 1 else "%.2f" % x


rows = []
with tempfile.TemporaryDirectory() as tmp:
    for p in (1, 10, 100):
        for mu_r in (0, 0.25, 0.5, 0.75, 1.0):
            for eta_r in (0, 0.25, 0.5, 0.75):
                if mu_r == 0 and eta_r > 0:
                    continue
                path = os.path.join(tmp, "v.toml")
                open(path, "w").write(variant(mu_r, eta_r, p))
                r = subprocess.run([gouge, "check", path, "--no-estimate"], capture_output=True, text=True)
                if r.returncode != 0:
                    sys.exit("gouge check failed: " + r.stderr)
                rows.append((p, mu_r, eta_r, ratio(r.stdout, "tangential-spring spin limit"),
                             ratio(r.stdout, "rolling spring limit"),
                             ratio(r.stdout, "rolling dashpot explicit-stability limit"),
                             re.search(r"= ([0-9.]+) of the Rayleigh step", r.stdout).group(1)))
        print("P = %g MPa done" % p, file=sys.stderr)

print("| P MPa | mu_r | eta_r | dt / Rayleigh | dt / tangential spin limit | dt / rolling spring limit | "
      "dt / explicit dashpot limit |")
print("|---|---|---|---|---|---|---|")
for p, mu_r, eta_r, t, s, d, ray in rows:
    print("| %g | %g | %g | %s | %s | %s | %s |" % (p, mu_r, eta_r, ray, fmt(t), fmt(s), fmt(d)))

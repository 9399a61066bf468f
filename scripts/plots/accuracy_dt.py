#!/usr/bin/python3
"""mu against the time step for several (mu_r, eta_r) pairs and pressures (docs/howto/accuracy.md).

Usage: accuracy_dt.py DIR
Reads DIR/mr<MU_R>_er<ETA_R>_<P>mpa/accuracy.csv (written by `gouge bench accuracy`, dt axis) and writes
DIR/mu_vs_dt.png (steady mu +- SE against the time step, one panel per pressure, one line per pair, the
explicit rolling-dashpot limit of each pair marked), DIR/weakening_vs_dt.png (the damping-induced
weakening mu(0.5, 0) - mu(0.5, 0.5) with its combined SE against the time step) and DIR/mu_vs_dt.csv.
"""
import csv
import math
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def num(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return math.nan


def main():
    root = sys.argv[1]
    data = {}  # (pressure, pair) -> list of (dt, mu, se, wall, status), limit
    for name in sorted(os.listdir(root)):
        m = re.fullmatch(r"mr([0-9.]+)_er([0-9.]+)_([0-9]+)mpa", name)
        path = os.path.join(root, name, "accuracy.csv")
        if not m or not os.path.exists(path):
            continue
        pair = (float(m.group(1)), float(m.group(2)))
        pressure = int(m.group(3))
        rows = [r for r in csv.DictReader(open(path, newline="")) if r["axis"] == "dt"]
        pts, limit = [], math.nan
        for r in rows:
            lm = re.search(r"rolling-dashpot limit ([0-9.e+-]+)", r.get("note", ""))
            if lm:
                limit = float(lm.group(1))
            pts.append((num(r["value"]), num(r["mu"]), num(r["mu_se"]), num(r["wall_s"]), r["status"]))
        data[(pressure, pair)] = (sorted(pts), limit)
    if not data:
        sys.exit("no mr*_er*_*mpa/accuracy.csv under " + root)
    pressures = sorted({p for p, _ in data})
    pairs = sorted({q for _, q in data})
    fig, axs = plt.subplots(1, len(pressures), figsize=(5.5 * len(pressures), 4.2), squeeze=False)
    with open(os.path.join(root, "mu_vs_dt.csv"), "w") as f:
        f.write("normal_stress_mpa,mu_r,eta_r,dt_rayleigh,mu_ss,mu_se,wall_s,status,dashpot_limit_rayleigh\n")
        for i, p in enumerate(pressures):
            ax = axs[0][i]
            for k, q in enumerate(pairs):
                if (p, q) not in data:
                    continue
                pts, limit = data[(p, q)]
                ok = [t for t in pts if math.isfinite(t[1])]
                for t in pts:
                    f.write(f"{p},{q[0]:g},{q[1]:g},{t[0]:g},{t[1]:.6g},{t[2]:.6g},{t[3]:.4g},{t[4]},{limit:.4g}\n")
                ax.errorbar([t[0] for t in ok], [t[1] for t in ok], yerr=[t[2] for t in ok], fmt="o-", capsize=3,
                            color=f"C{k}", label=f"mu_r = {q[0]:g}, eta_r = {q[1]:g}")
                if math.isfinite(limit) and q[1] > 0:
                    ax.axvline(limit, color=f"C{k}", ls=":", lw=1)
            ax.set_xscale("log")
            ax.set_xlabel("time step / Rayleigh step (dotted: explicit rolling-dashpot limit)")
            ax.set_ylabel("steady mu_ss +- SE")
            ax.set_title(f"{p} MPa", fontsize=10)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(root, "mu_vs_dt.png"), dpi=110)
    plt.close(fig)

    # the damping-induced weakening: mu(0.5, 0) - mu(0.5, 0.5) at each step both ran
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for i, p in enumerate(pressures):
        a, b = data.get((p, (0.5, 0.0))), data.get((p, (0.5, 0.5)))
        if not a or not b:
            continue
        mu0 = {t[0]: t for t in a[0] if math.isfinite(t[1])}
        mu5 = {t[0]: t for t in b[0] if math.isfinite(t[1])}
        dts = sorted(set(mu0) & set(mu5))
        ax.errorbar(dts, [mu0[d][1] - mu5[d][1] for d in dts],
                    yerr=[math.hypot(mu0[d][2], mu5[d][2]) for d in dts], fmt="o-", capsize=3, color=f"C{i}",
                    label=f"{p} MPa")
        if math.isfinite(b[1]):
            ax.axvline(b[1], color=f"C{i}", ls=":", lw=1)
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("time step / Rayleigh step (dotted: dashpot limit, eta_r = 0.5)")
    ax.set_ylabel("mu(eta_r = 0) - mu(eta_r = 0.5), mu_r = 0.5")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(root, "weakening_vs_dt.png"), dpi=110)
    plt.close(fig)
    print("written", os.path.join(root, "mu_vs_dt.png"), os.path.join(root, "weakening_vs_dt.png"),
          os.path.join(root, "mu_vs_dt.csv"))


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Figures of a parameter study (`gouge study` runs this at its end).

Usage: study.py STUDY_DIR
Reads STUDY_DIR/results.csv (kind = run | ensemble rows, written by gouge study) and the timeseries.csv
of every run folder, and writes STUDY_DIR/figures/:
  mu_strain_<set>.png     mu against shear strain for every run of the set, stage boundaries dashed
  mu_vs_mu_r.png          steady mu (ensemble mean +- SE) against mu_r, one curve per eta_r, one panel per speed
  mu_vs_speed.png         the same against the shear speed, one panel per mu_r
  omega_vs_mu_r.png       mean |omega_z| of the grains against mu_r, like mu_vs_mu_r.png
  mu_vs_eta_r_per_P.png   steady mu against eta_r, one curve per normal stress P, one panel per speed
  omega_table.png/.csv    mean |omega_z| of the grains per (P, eta_r, speed)
  mu_strain_psd.png       mu against strain per size distribution (a set with a "psd" axis)
Axes are recognised by their labels in the study file: mu_r, eta_r, P, psd. A figure whose axes the
study does not have is skipped (and said so).
"""
import csv
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


# The grains' spin the published shear-cell studies tabulate as "mean angular velocity omega_z":
# the mean of abs(omega_z) (results.csv column omega_z_abs_mean).
OMEGA = "omega_z_abs_mean"


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def read_results(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [r for r in rows if r["kind"] == "run"], [r for r in rows if r["kind"] == "ensemble"]


def read_timeseries(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = [[num(v) for v in row] for row in reader if len(row) == len(header)]
    arr = np.array(data) if data else np.zeros((0, len(header)))
    return {h: arr[:, i] for i, h in enumerate(header)}


def labels_of(rows):
    fixed = {"kind", "set", "run", "dir", "runs", "seed", "n_seeds", "stage", "velocity_um_per_s",
             "normal_stress_mpa", "steady"}
    out = []
    for k in rows[0].keys() if rows else []:
        if k.endswith("_value") and k[:-6] in rows[0] and k not in fixed:
            out.append(k[:-6])
    return out


def has_axis(rows, label):
    return any(r.get(label, "") != "" for r in rows)


def point_name(r, labels):
    return " ".join(f"{l}={r[l]}" for l in labels if r.get(l, "") != "")


def mu_strain(study_dir, runs, set_name, labels, out, title=None):
    dirs = []
    for r in runs:
        if r["set"] == set_name and r["dir"] not in [d for d, _ in dirs]:
            dirs.append((r["dir"], point_name(r, labels) + f" seed {r['seed']}"))
    if not dirs:
        return False
    fig, ax = plt.subplots(figsize=(8, 4.5))
    bounds = None
    for d, name in dirs:
        ts = read_timeseries(os.path.join(study_dir, d, "timeseries.csv"))
        shear = ts["stage"] > 0.5
        strain, mu, stage = ts["strain"][shear], ts["mu"][shear], ts["stage"][shear]
        ax.plot(strain, mu, lw=0.8, label=name)
        if bounds is None and len(stage) > 1:
            bounds = strain[1:][np.diff(stage) != 0]
    for b in bounds if bounds is not None else []:
        ax.axvline(b, color="k", ls="--", lw=0.7)
    ax.set_xlabel("shear strain")
    ax.set_ylabel("mu = tau / sigma_n")
    ax.set_title(title or f"{set_name}: friction against strain (dashed: stage boundaries)")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return True


def panels(n):
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.8), squeeze=False, sharey=True)
    return fig, axes[0]


def curve_plot(ens, x_label, curve_label, panel_key, x_key, out, xlog=False, xname=None, panel_fmt=None,
               y_key="mu_ss", y_name="steady mu (mean over seeds +- SE)", legend_name=None):
    panels_v = sorted({r[panel_key] for r in ens}, key=num)
    if not panels_v:
        return False
    fig, axes = panels(len(panels_v))
    for ax, pv in zip(axes, panels_v):
        sub = [r for r in ens if r[panel_key] == pv]
        for cv in sorted({r[curve_label] for r in sub}, key=num):
            pts = sorted([r for r in sub if r[curve_label] == cv], key=lambda r: num(r[x_key]))
            x = [num(r[x_key]) for r in pts]
            y = [num(r[y_key]) for r in pts]
            e = [num(r[y_key + "_se"]) for r in pts]
            yerr = e if any(np.isfinite(e)) else None  # one seed: only mu has an error
            ax.errorbar(x, y, yerr=yerr, marker="o", ms=4, capsize=3, label=f"{legend_name or curve_label} = {cv}")
        if xlog:
            ax.set_xscale("log")
        ax.set_xlabel(xname or x_label)
        ax.set_title(panel_fmt(pv) if panel_fmt else f"{panel_key} = {pv}")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(y_name)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return True


def omega_table(ens, out_png, out_csv):
    rows = [r for r in ens if r.get("eta_r", "") != ""]
    if not rows:
        return False
    speeds = sorted({num(r["velocity_um_per_s"]) for r in rows})
    keys = sorted({(num(r["normal_stress_mpa"]), num(r["eta_r_value"]), r.get("mu_r", "")) for r in rows})
    # one mu_r only: the pressure set's (or the most common one)
    mu_rs = sorted({k[2] for k in keys})
    if "0.5" in mu_rs:
        keys = [k for k in keys if k[2] in ("0.5", "")]
    cells, body = {}, []
    for r in rows:
        k = (num(r["normal_stress_mpa"]), num(r["eta_r_value"]), r.get("mu_r", ""))
        cells.setdefault((k[0], k[1]), {})[num(r["velocity_um_per_s"])] = (num(r[OMEGA]), num(r[OMEGA + "_se"]))
    pe = sorted({(k[0], k[1]) for k in keys})
    with open(out_csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["P_mpa", "eta_r"] + [f"{OMEGA}_rad_s_at_{v:g}_um_s" for v in speeds])
        for p, e in pe:
            vals = [cells[(p, e)].get(v, (math.nan, math.nan))[0] for v in speeds]
            w.writerow([f"{p:g}", f"{e:g}"] + [f"{x:.4g}" for x in vals])
            body.append([f"{p:g}", f"{e:g}"] + [f"{x:.3g}" for x in vals])
    fig, ax = plt.subplots(figsize=(1.6 * (2 + len(speeds)), 0.45 * (len(body) + 2)))
    ax.axis("off")
    t = ax.table(cellText=body, colLabels=["P (MPa)", "eta_r"] + [f"<|w|> at {v:g} um/s" for v in speeds],
                 loc="center", cellLoc="center")
    t.auto_set_font_size(False)
    t.set_fontsize(8)
    t.scale(1, 1.3)
    ax.set_title("mean |angular velocity| of the grains (rad/s), steady window, mu_r = 0.5", fontsize=9)
    fig.tight_layout()
    fig.savefig(out_png, dpi=140)
    plt.close(fig)
    return True


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    study_dir = sys.argv[1]
    runs, ens = read_results(os.path.join(study_dir, "results.csv"))
    figs = os.path.join(study_dir, "figures")
    os.makedirs(figs, exist_ok=True)
    labels = labels_of(runs)
    made, skipped = [], []

    def note(ok, name, why):
        (made if ok else skipped).append(name if ok else f"{name} ({why})")

    for s in sorted({r["set"] for r in runs}):
        set_labels = [l for l in labels if has_axis([r for r in runs if r["set"] == s], l)]
        note(mu_strain(study_dir, runs, s, set_labels, os.path.join(figs, f"mu_strain_{s}.png")),
             f"mu_strain_{s}.png", "no runs")

    both = [r for r in ens if r.get("mu_r", "") != "" and r.get("eta_r", "") != ""]
    note(curve_plot(both, "mu_r", "eta_r", "velocity_um_per_s", "mu_r_value", os.path.join(figs, "mu_vs_mu_r.png"),
                    xname="rolling friction mu_r", panel_fmt=lambda v: f"V = {num(v):g} um/s") if both else False,
         "mu_vs_mu_r.png", "needs axes mu_r and eta_r")
    note(curve_plot(both, "mu_r", "eta_r", "velocity_um_per_s", "mu_r_value", os.path.join(figs, "omega_vs_mu_r.png"),
                    xname="rolling friction mu_r", panel_fmt=lambda v: f"V = {num(v):g} um/s",
                    y_key=OMEGA, y_name="mean |omega_z| of the grains (rad/s)") if both else False,
         "omega_vs_mu_r.png", "needs axes mu_r and eta_r")
    speeds = {r["velocity_um_per_s"] for r in both}
    note(curve_plot(both, "speed", "eta_r", "mu_r", "velocity_um_per_s", os.path.join(figs, "mu_vs_speed.png"),
                    xlog=True, xname="shear speed V (um/s)", panel_fmt=lambda v: f"mu_r = {v}")
         if len(speeds) > 1 else False, "mu_vs_speed.png", "needs axes mu_r, eta_r and several speeds")
    pe = [r for r in ens if r.get("P", "") != "" and r.get("eta_r", "") != ""]
    if pe:
        for r in pe:
            r["P_label"] = r["normal_stress_mpa"]
    note(curve_plot(pe, "eta_r", "P_label", "velocity_um_per_s", "eta_r_value",
                    os.path.join(figs, "mu_vs_eta_r_per_P.png"), xname="rolling damping eta_r",
                    panel_fmt=lambda v: f"V = {num(v):g} um/s", legend_name="P (MPa)") if pe else False,
         "mu_vs_eta_r_per_P.png", "needs axes P and eta_r")
    table_rows = pe if pe else [r for r in ens if r.get("eta_r", "") != ""]
    note(omega_table(table_rows, os.path.join(figs, "omega_table.png"), os.path.join(figs, "omega_table.csv")),
         "omega_table.png", "needs an eta_r axis")
    psd_sets = sorted({r["set"] for r in runs if r.get("psd", "") != ""})
    note(bool(psd_sets) and mu_strain(study_dir, runs, psd_sets[0], ["psd"], os.path.join(figs, "mu_strain_psd.png"),
                                      title="friction against strain per size distribution"),
         "mu_strain_psd.png", "needs a psd axis")
    print("figures: " + ", ".join(made))
    if skipped:
        print("skipped: " + ", ".join(skipped))
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Plots and recommendation of `gouge bench accuracy` (run by it after the sweep).

Usage: accuracy.py SWEEP_DIR [--tolerance T]
Reads SWEEP_DIR/accuracy.csv and writes:
  accuracy_pareto.png  per axis: |mu - mu_ref| against wall time, with the combined standard error as
                       error bar, the noise level and the tolerance; the Pareto front (the points no
                       cheaper point beats) joined by a line
  accuracy_values.png  per axis: mu_ss +- SE against the axis value, the reference +- tolerance shaded
  recommended.md       per axis, the cheapest value whose |mu - mu_ref| is within the tolerance
and prints the recommendation.
"""
import argparse
import csv
import math
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def num(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return math.nan


def load(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def pareto(points):
    """Points (wall, err) not beaten by a cheaper one, in order of wall time."""
    front, best = [], math.inf
    for p in sorted(points, key=lambda q: q["wall"]):
        if p["err"] < best:
            front.append(p)
            best = p["err"]
    return front


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep")
    ap.add_argument("--tolerance", type=float, default=0.01)
    a = ap.parse_args()
    rows = load(os.path.join(a.sweep, "accuracy.csv"))
    axes = []
    for r in rows:
        if r["axis"] not in axes:
            axes.append(r["axis"])
    by_axis = {ax: [] for ax in axes}
    for r in rows:
        p = {"value": r["value"], "x": num(r["value"]), "wall": num(r["wall_s"]), "mu": num(r["mu"]),
             "mu_se": num(r["mu_se"]), "dmu": num(r["dmu"]), "dmu_se": num(r["dmu_se"]),
             "ref": r["reference"] == "1", "status": r["status"], "unit": r["unit"], "verdict": r["mu_verdict"],
             "note": r.get("note", "")}
        p["err"] = abs(p["dmu"]) if math.isfinite(p["dmu"]) else math.nan
        rel = [abs(num(r[k])) for k in r if k.startswith("d") and k.endswith("_rel") and k not in ("domega_rel", "dt_b_rel")]
        rel = [x for x in rel if math.isfinite(x)]
        p["param_err"] = max(rel) if rel else math.nan
        by_axis[r["axis"]].append(p)
    n = len(axes)
    cols = min(3, n)
    nrows = (n + cols - 1) // cols

    # error against wall time, Pareto front
    fig, axs = plt.subplots(nrows, cols, figsize=(4.6 * cols, 3.8 * nrows), squeeze=False)
    for i, ax_name in enumerate(axes):
        ax = axs[i // cols][i % cols]
        if ax_name == "cg_width":
            # the same run at every width: mu does not move; show what does, the profile parameters
            pts = sorted([p for p in by_axis[ax_name] if math.isfinite(p["param_err"])], key=lambda p: p["x"])
            ax.plot([p["x"] for p in pts], [100 * p["param_err"] for p in pts], "o-", color="C0")
            for p in pts:
                ax.annotate(f"{p['wall']:.1f} s", (p["x"], 100 * p["param_err"]), textcoords="offset points",
                            xytext=(4, 4), fontsize=7)
            ax.set_xscale("log")
            ax.set_xlabel("coarse-graining width / d50 (labels: homogenize wall time)")
            ax.set_ylabel("largest |relative change| of G, Gc, M_roll, zeta_r, mu_rho, chi_r, %", fontsize=7)
            ax.set_title("cg_width: mu unchanged (same run)", fontsize=9)
            ax.grid(alpha=0.3)
            continue
        pts = [p for p in by_axis[ax_name] if math.isfinite(p["wall"]) and math.isfinite(p["err"])]
        for p in pts:
            color = "C2" if p["ref"] else ("C0" if p["verdict"] == "within noise" else "C3")
            ax.errorbar(p["wall"], p["err"], yerr=p["dmu_se"] if math.isfinite(p["dmu_se"]) else None, fmt="o",
                        color=color, ms=5, capsize=3)
            ax.annotate(p["value"], (p["wall"], p["err"]), textcoords="offset points", xytext=(4, 4), fontsize=7)
        front = pareto(pts)
        if len(front) > 1:
            ax.plot([p["wall"] for p in front], [p["err"] for p in front], "-", color="0.4", lw=1, label="Pareto front")
        noise = [p["dmu_se"] for p in pts if not p["ref"] and math.isfinite(p["dmu_se"])]
        if noise:
            ax.axhspan(0, float(np.median(noise)), color="0.85", label="combined SE (median)")
        ax.axhline(a.tolerance, color="C1", ls="--", lw=1, label=f"tolerance {a.tolerance:g}")
        walls = [p["wall"] for p in pts]
        if walls and min(walls) > 0 and max(walls) / min(walls) > 5:
            ax.set_xscale("log")
        ax.set_title(f"{ax_name} ({by_axis[ax_name][0]['unit']})", fontsize=9)
        ax.set_xlabel("wall time, s")
        ax.set_ylabel("|mu_ss - mu_ref|")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for j in range(n, nrows * cols):
        axs[j // cols][j % cols].axis("off")
    fig.suptitle("error in steady friction against wall time (green: reference, blue: within noise, red: significant)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(a.sweep, "accuracy_pareto.png"), dpi=110)
    plt.close(fig)

    # mu against the axis value
    fig, axs = plt.subplots(nrows, cols, figsize=(4.6 * cols, 3.8 * nrows), squeeze=False)
    for i, ax_name in enumerate(axes):
        ax = axs[i // cols][i % cols]
        pts = [p for p in by_axis[ax_name] if math.isfinite(p["mu"])]
        numeric = all(math.isfinite(p["x"]) for p in pts)
        xs = [p["x"] if numeric else k for k, p in enumerate(pts)]
        order = np.argsort(xs)
        ax.errorbar(np.asarray(xs)[order], [pts[k]["mu"] for k in order],
                    yerr=[pts[k]["mu_se"] if math.isfinite(pts[k]["mu_se"]) else 0 for k in order], fmt="o-",
                    capsize=3, ms=4)
        ref = [p for p in pts if p["ref"]]
        if ref:
            ax.axhspan(ref[0]["mu"] - a.tolerance, ref[0]["mu"] + a.tolerance, color="C1", alpha=0.2,
                       label=f"reference +- {a.tolerance:g}")
        if not numeric:
            ax.set_xticks(range(len(pts)))
            ax.set_xticklabels([p["value"] for p in pts])
        elif xs and min(xs) > 0 and max(xs) / min(xs) > 5:
            ax.set_xscale("log")
        ax.set_xlabel(f"{ax_name} ({by_axis[ax_name][0]['unit']})")
        ax.set_ylabel("mu_ss +- SE")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for j in range(n, nrows * cols):
        axs[j // cols][j % cols].axis("off")
    fig.tight_layout()
    fig.savefig(os.path.join(a.sweep, "accuracy_values.png"), dpi=110)
    plt.close(fig)

    # the cheapest value per axis within the tolerance
    lines = [f"# Cheapest settings within |mu_ss - mu_ref| <= {a.tolerance:g}", "",
             "One axis at a time from the reference; the errors of several axes moved together may add.", "",
             "| axis | cheapest value | wall time, s | reference wall time, s | speed-up | mu - mu_ref | combined SE | note |",
             "|---|---|---|---|---|---|---|---|"]
    text = [f"recommended (cheapest within |mu - mu_ref| <= {a.tolerance:g}, one axis at a time):"]
    for ax_name in axes:
        pts = [p for p in by_axis[ax_name] if math.isfinite(p["wall"]) and math.isfinite(p["err"])]
        ref = [p for p in pts if p["ref"]]
        if ax_name == "cg_width":
            # one run homogenized at several widths: mu (plate forces) is the same, only the profile
            # parameters move (their relative changes are in accuracy.csv)
            text.append("  cg_width: no trade in mu (the same run's plate friction at every width); the profile "
                        "parameters zeta_r, mu_rho, ... change with it, see accuracy.csv")
            lines.append("| cg_width | (no trade in mu) | | | | | | the same run at every width; see the parameter columns |")
            continue
        # a point whose explicit rolling dashpot is unstable, or whose consistency checks failed, is not
        # recommended even when its mu happens to land within the tolerance
        bad = [p for p in pts if "above it" in p["note"] or p["status"] == "check failed" or p["status"].startswith("failed")]
        ok = [p for p in pts if p["err"] <= a.tolerance and p not in bad]
        excluded = [p["value"] for p in bad if p["err"] <= a.tolerance]
        if not ok or not ref:
            text.append(f"  {ax_name}: no point within the tolerance")
            lines.append(f"| {ax_name} | none | | | | | | |")
            continue
        best = min(ok, key=lambda p: p["wall"])
        note = ""
        if math.isfinite(best["dmu_se"]) and best["dmu_se"] > a.tolerance:
            note = "noise above the tolerance: longer runs or more seeds needed to resolve it"
        if excluded:
            note = (note + "; " if note else "") + ("not recommended although within the tolerance in mu: " +
                                                   ", ".join(excluded) + " (unstable rolling dashpot or failed checks)")
        speed = ref[0]["wall"] / best["wall"] if best["wall"] > 0 else math.nan
        text.append(f"  {ax_name} = {best['value']} ({best['unit']}): {best['wall']:.1f} s, {speed:.2f}x faster than "
                    f"the reference, mu - mu_ref = {best['dmu']:+.4f} +- {best['dmu_se']:.4f}" +
                    (f" ({note})" if note else ""))
        lines.append(f"| {ax_name} | {best['value']} {best['unit']} | {best['wall']:.1f} | {ref[0]['wall']:.1f} | "
                     f"{speed:.2f}x | {best['dmu']:+.4f} | {best['dmu_se']:.4f} | {note} |")
    lines += ["", "Plots: `accuracy_pareto.png` (error against wall time), `accuracy_values.png` (mu against each axis).", ""]
    with open(os.path.join(a.sweep, "recommended.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(text))


if __name__ == "__main__":
    main()

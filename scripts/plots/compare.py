#!/usr/bin/python3
"""DEM and Cosserat side by side on the same layer (`gouge compare` runs this after homogenize and cosserat).

Usage: compare.py RUN_DIR STAGE PLATE_VELOCITY
Reads RUN_DIR/timeseries.csv, RUN_DIR/profiles/stage_STAGE.csv, RUN_DIR/params.json and RUN_DIR/cosserat/
(response.csv, profile_0.csv and profile_1.csv two strains apart at the end, band.csv, outcome.json), and
writes RUN_DIR/compare/: friction.csv, profiles.csv, report.md, friction.png, profiles.png.
A Cosserat solve that stopped early (outcome.json: completed false; `gouge cosserat` exit code 3) is
compared where it stopped: its last profile is the last converged state; with a single profile there is
no micro-rotation rate, and the report says so.

Conventions: DEM heights are measured from the layer's lower edge, found where the coarse-grained solid
fraction crosses half its bulk value at each plate, and scaled by the distance between the two edges;
Cosserat heights by H0. Velocities are scaled by the plate speed V; micro-rotation rates by V / H
(for the Cosserat layer, d omega_z / d gamma between the two last profiles, which is the same thing).
"""
import csv
import glob
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path, units_row=False):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    body = rows[2:] if units_row else rows[1:]
    cols = {h: [] for h in header}
    for r in body:
        for h, v in zip(header, r):
            cols[h].append(float(v) if v not in ("", "nan") else np.nan)
    return {h: np.asarray(v) for h, v in cols.items()}


def cosserat_outcome(cos):
    """outcome.json of a Cosserat folder (empty if absent), whether the solve stopped early, and the
    words for where its last state is (pipeline.py uses it too)."""
    outcome = {}
    if os.path.exists(os.path.join(cos, "outcome.json")):
        with open(os.path.join(cos, "outcome.json")) as f:
            outcome = json.load(f)
    stopped = outcome.get("completed") is False
    at_end = (f"where the solve stopped, strain {outcome['strain_reached']:.4g} of {outcome['strain_target']:.4g}"
              if stopped else "end of the solve")
    return outcome, stopped, at_end


def param(params, key):
    p = params["parameters"].get(key)
    if p is None or p.get("value") is None:
        return None, None
    return p["value"], p.get("standard_error")


def layer_edges(y, nu):
    bulk = np.nanmedian(nu[nu > 0.2 * np.nanmax(nu)])
    inside = np.where(nu >= 0.5 * bulk)[0]
    return y[inside[0]], y[inside[-1]]


def main():
    run, stage, v_plate = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    out = os.path.join(run, "compare")
    os.makedirs(out, exist_ok=True)
    ts = read_csv(os.path.join(run, "timeseries.csv"))
    prof = read_csv(os.path.join(run, "profiles", f"stage_{stage}.csv"), units_row=True)
    with open(os.path.join(run, "params.json")) as f:
        params = json.load(f)
    cos = os.path.join(run, "cosserat")
    resp = read_csv(os.path.join(cos, "response.csv"))
    outcome, stopped, at_end = cosserat_outcome(cos)
    # the profiles in the order written (the last two are the end of the solve, or where it stopped)
    names = glob.glob(os.path.join(cos, "profile_[0-9]*.csv"))
    names.sort(key=lambda n: int(os.path.basename(n)[len("profile_"):-len(".csv")]))
    if not names or len(resp.get("strain", [])) == 0:
        sys.exit(f"compare.py: {cos} holds no converged Cosserat step or no profile: nothing to compare")
    p1 = read_csv(names[-1])
    p0 = read_csv(names[-2]) if len(names) > 1 else None
    band = read_csv(os.path.join(cos, "band.csv"))

    # friction against strain within the stage
    sel = ts["stage"] == stage
    dem_strain, dem_mu = ts["stage_strain"][sel], ts["mu"][sel]
    with open(os.path.join(out, "friction.csv"), "w") as f:
        f.write("source,strain,mu\n")
        for g, m in zip(dem_strain, dem_mu):
            f.write(f"dem,{g:.9g},{m:.9g}\n")
        for g, m in zip(resp["strain"], resp["stress_ratio"]):
            f.write(f"cosserat,{g:.9g},{m:.9g}\n")

    # profiles on normalised height
    y = prof["y"]
    y_b, y_t = layer_edges(y, prof["nu"])
    h_dem = y_t - y_b
    mask = (y >= y_b) & (y <= y_t)
    dem_eta = (y[mask] - y_b) / h_dem
    dem_v = prof["velocity_x"][mask] / v_plate
    dem_w = prof["micro_rotation_rate_z"][mask] / (v_plate / h_dem)
    h0 = p1["y_m"][-1]
    cos_eta = p1["y_m"] / h0
    cos_v = p1["v_x_over_V"]
    strains = sorted(set(band["strain"].tolist()))
    d_strain = strains[-1] - strains[-2] if len(strains) > 1 else np.nan
    cos_w = (p1["omega_z"] - p0["omega_z"]) / d_strain if p0 is not None else np.full(len(cos_eta), np.nan)
    grid = np.linspace(0.0, 1.0, 101)
    dv = np.interp(grid, dem_eta, dem_v) - np.interp(grid, cos_eta, cos_v)
    dw = np.interp(grid, dem_eta, dem_w) - np.interp(grid, cos_eta, cos_w)
    with open(os.path.join(out, "profiles.csv"), "w") as f:
        f.write("height_over_H,dem_vx_over_V,cosserat_vx_over_V,dem_wz_over_rate,cosserat_wz_over_rate\n")
        for e, a, b, c, d in zip(grid, np.interp(grid, dem_eta, dem_v), np.interp(grid, cos_eta, cos_v),
                                 np.interp(grid, dem_eta, dem_w), np.interp(grid, cos_eta, cos_w)):
            f.write(f"{e:.6g},{a:.9g},{b:.9g},{c:.9g},{d:.9g}\n")

    mu_ss, mu_se = param(params, "mu_ss")
    tb, tb_se = param(params, "t_b")
    cos_mu = resp["stress_ratio"][-1]
    valid = band["valid"] > 0.5
    cos_tb = band["t_b_m"][valid][-1] if valid.any() else None  # no valid fit: diffuse yielding
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(dem_strain, dem_mu, lw=0.8, label="DEM |F_x| / |F_y| (top plate)")
    ax.plot(resp["strain"], resp["stress_ratio"], lw=1.5, label="Cosserat tau / sigma_n")
    if mu_ss is not None:
        ax.axhline(mu_ss, color="C0", ls="--", lw=0.8, label=f"DEM steady mu = {mu_ss:.3f}")
    ax.set_xlabel(f"shear strain in stage {stage}")
    ax.set_ylabel("friction")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "friction.png"), dpi=120)
    fig, axs = plt.subplots(1, 2, figsize=(9, 4.5), sharey=True)
    axs[0].plot(dem_v, dem_eta, label="DEM (coarse-grained, steady mean)")
    axs[0].plot(cos_v, cos_eta, label="Cosserat")
    axs[0].set_xlabel("v_x / V")
    axs[0].set_ylabel("height / H")
    axs[1].plot(dem_w, dem_eta, label="DEM W_z")
    axs[1].plot(cos_w, cos_eta, label="Cosserat d omega_z / d gamma")
    axs[1].set_xlabel("micro-rotation rate / (V / H)")
    for a in axs:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "profiles.png"), dpi=120)

    lines = [f"# DEM and Cosserat on the same layer: {run}, stage {stage}", ""]
    lines.append("| quantity | DEM | Cosserat | difference |")
    lines.append("|---|---|---|---|")
    if mu_ss is not None:
        se = f" +- {mu_se:.3f}" if mu_se is not None else ""
        lines.append(f"| steady friction | {mu_ss:.4f}{se} | {cos_mu:.4f} ({at_end}) | {cos_mu - mu_ss:+.4f} |")
    if tb is not None:
        se = f" +- {tb_se * 1e3:.3f}" if tb_se is not None else ""
        if cos_tb is not None:
            lines.append(f"| band thickness t_b | {tb * 1e3:.3f}{se} mm | {cos_tb * 1e3:.3f} mm | ratio {cos_tb / tb:.3f} |")
        else:
            lines.append(f"| band thickness t_b | {tb * 1e3:.3f}{se} mm | no band (diffuse yielding) | |")
    lines.append(f"| velocity profile v_x/V | | | rms difference {np.sqrt(np.mean(dv ** 2)):.4f} |")
    if p0 is not None:
        lines.append(f"| micro-rotation rate / (V/H) | | | rms difference {np.sqrt(np.mean(dw ** 2)):.4f} |")
    else:
        lines.append("| micro-rotation rate / (V/H) | | n/a (one Cosserat profile: the solve stopped before the first "
                     "profile strain) | |")
    if stopped:
        lines += ["", f"**The Cosserat solve stopped early** at strain {outcome['strain_reached']:.4g} of "
                  f"{outcome['strain_target']:.4g} ({outcome.get('steps', '?')} steps): {outcome.get('reason', '')}. "
                  "Its friction, band and profiles are those of the last converged state."]
    lines += ["", "Plots: `friction.png`, `profiles.png`; data: `friction.csv`, `profiles.csv`.",
              f"DEM layer edges from the solid fraction: {y_b * 1e3:.3f} to {y_t * 1e3:.3f} mm; Cosserat H0 = {h0 * 1e3:.3f} mm."]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

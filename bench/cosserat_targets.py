#!/usr/bin/python3
"""The Cosserat layer against the DEM on the targets of docs/validation/cosserat-targets.md.

Usage: python3 bench/cosserat_targets.py [WORKDIR]   (GOUGE: the binary, default build/apps/gouge)

Three points of the tiny scene (data/scenes/tiny.toml sheared to strain 3): as written (mu_r = 0.5,
10 MPa), mu_r = 1, and 100 MPa; and a scene of three speeds (1.5, 5, 15 mm/s) for the rate law. Each run
is made once into WORKDIR (default /tmp/gouge-cosserat-targets) and homogenized; delete a folder to redo it.
For each point the layer solves the stage its params_stage_K.json describes; for the predictions it solves
another run's stage (its H0, P, V, strain) with the parameters of the first, so that nothing of the
predicted run enters them. Printed per row: rms of v_x/V - v_x^DEM/V over the layer (target <= 0.05), rms
of the spin rate difference in V/H (<= 0.15), band thickness over the DEM's (within 25 %), steady mu minus
the DEM's in units of its 1-sigma error (within 1), and the layer's rolling share of the dissipation over
the DEM's chi_r (within 20 %).
"""
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "plots"))
from compare import layer_edges, read_csv  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
GOUGE = os.environ.get("GOUGE", os.path.join(ROOT, "build", "apps", "gouge"))


def scenes():
    tiny = open(os.path.join(ROOT, "data", "scenes", "tiny.toml")).read().replace("strain = 0.3\n", "strain = 3.0\n")
    speeds = tiny.replace(
        "[[stages]]\ntype = \"shear\"\nvelocity_mm_per_s = 1.5\nstrain = 3.0\n",
        "[[stages]]\ntype = \"shear\"\nvelocity_mm_per_s = 1.5\nstrain = 3.0\n\n"
        "[[stages]]\ntype = \"shear\"\nvelocity_mm_per_s = 5.0\nstrain = 2.5\n\n"
        "[[stages]]\ntype = \"shear\"\nvelocity_mm_per_s = 15.0\nstrain = 2.5\n")
    assert speeds != tiny
    return {"base": tiny, "mur1": tiny.replace("rolling_friction = 0.5\n", "rolling_friction = 1.0\n"),
            "100mpa": tiny.replace("normal_stress_mpa = 10.0", "normal_stress_mpa = 100.0"), "speeds": speeds}


def ensure_run(work, name, text):
    run = os.path.join(work, "run_" + name)
    if not os.path.exists(os.path.join(run, "params.json")):
        path = os.path.join(work, name + ".toml")
        open(path, "w").write(text)
        print(f"# running {name} (about a minute)", flush=True)
        subprocess.run([GOUGE, "run", path, "--out", run, "--force", "--quiet"], check=True)
        subprocess.run([GOUGE, "homogenize", run, "--quiet"], stdout=subprocess.DEVNULL)  # 1: a check failed
    return run


def params(run, stage):
    return json.load(open(os.path.join(run, f"params_stage_{stage}.json")))["parameters"]


def value(p, key):
    e = p.get(key)
    return (None, None) if e is None or e.get("value") is None else (e["value"], e.get("standard_error"))


def solve(work, label, param_file, target, material=""):
    """The layer with the parameters of param_file on the problem of the `target` record."""
    h0, pn, v, strain = (target[k]["value"] for k in ("H0", "P", "V", "strain_stage"))
    out = os.path.join(work, "cos_" + label)
    toml = out + ".toml"
    with open(toml, "w") as f:
        f.write(f"[material]\n{material}height = {h0!r}\nnormal_stress = {pn!r}\n\n[loading]\nstrain_max = {strain!r}\n"
                f"velocity = {v!r}\ndgamma = 1e-3\ndgamma_max = 1e-3\nprofiles_at = [{strain - 0.02!r}, {strain!r}]\n")
    subprocess.run([GOUGE, "cosserat", param_file, "--out", out, "--config", toml, "--force"], check=False,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return out


def metrics(run, stage, cos, dem):
    prof = read_csv(os.path.join(run, "profiles", f"stage_{stage}.csv"), units_row=True)
    v_plate = dem["V"]["value"]
    y = prof["y"]
    y_b, y_t = layer_edges(y, prof["nu"])
    mask = (y >= y_b) & (y <= y_t)
    h = y_t - y_b
    dem_eta = (y[mask] - y_b) / h
    dem_v = prof["velocity_x"][mask] / v_plate
    dem_w = prof["micro_rotation_rate_z"][mask] / (v_plate / h)
    outcome = json.load(open(os.path.join(cos, "outcome.json")))
    if not outcome["completed"]:
        return None, outcome["strain_reached"]
    p1, p0 = read_csv(os.path.join(cos, "profile_1.csv")), read_csv(os.path.join(cos, "profile_0.csv"))
    band = read_csv(os.path.join(cos, "band.csv"))
    resp = read_csv(os.path.join(cos, "response.csv"))
    strains = sorted(set(band["strain"].tolist()))
    cos_eta = p1["y_m"] / p1["y_m"][-1]
    cos_w = (p1["omega_z"] - p0["omega_z"]) / (strains[-1] - strains[-2])
    grid = np.linspace(0, 1, 101)
    rms_v = np.sqrt(np.mean((np.interp(grid, dem_eta, dem_v) - np.interp(grid, cos_eta, p1["v_x_over_V"])) ** 2))
    rms_w = np.sqrt(np.mean((np.interp(grid, dem_eta, dem_w) - np.interp(grid, cos_eta, cos_w)) ** 2))
    tb, _ = value(dem, "t_b")
    valid = band["valid"] > 0.5
    tb_ratio = band["t_b_m"][valid][-1] / tb if valid.any() and tb else float("nan")
    mu, se = value(dem, "mu_ss")
    mu_cos = resp["stress_ratio"][-1]
    # rolling share over the second half of the solve (the steady part)
    half = resp["strain"] >= 0.5 * resp["strain"][-1]
    i0 = np.argmax(half)
    d_all = resp["dissipation_J_m2"][-1] - resp["dissipation_J_m2"][i0]
    d_roll = resp["dissipation_rolling_J_m2"][-1] - resp["dissipation_rolling_J_m2"][i0]
    chi, _ = value(dem, "chi_r")
    share = d_roll / d_all if d_all > 0 else float("nan")
    return (rms_v, rms_w, tb_ratio, mu_cos, mu, se, share, chi), None


def main():
    work = sys.argv[1] if len(sys.argv) > 1 else "/tmp/gouge-cosserat-targets"
    os.makedirs(work, exist_ok=True)
    runs = {n: ensure_run(work, n, t) for n, t in scenes().items()}
    rows = []
    for name in ("base", "mur1", "100mpa"):
        run = runs[name]
        rec = os.path.join(run, "params_stage_1.json")
        rows.append((f"{name}, stage 1 (fit)", run, 1, solve(work, name, rec, params(run, 1)), params(run, 1)))
        rows.append((f"{name}, two mechanisms", run, 1,
                     solve(work, name + "_two", rec, params(run, 1), "mechanisms = \"two\"\n"), params(run, 1)))
    # predictions: parameters of one run, the problem and the DEM of another
    base = os.path.join(runs["base"], "params_stage_1.json")
    rows.append(("100 MPa from base (predicted)", runs["100mpa"], 1,
                 solve(work, "pred_100mpa", base, params(runs["100mpa"], 1)), params(runs["100mpa"], 1)))
    sp = runs["speeds"]
    rows.append(("5 mm/s from 1.5 mm/s (predicted)", sp, 2,
                 solve(work, "pred_speed", os.path.join(sp, "params_stage_1.json"), params(sp, 2)), params(sp, 2)))
    print("| point | rms v_x/V | rms spin (V/H) | t_b / t_b DEM | mu layer | mu DEM | (mu - mu DEM)/SE | rolling share | chi_r DEM | share / chi_r |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, run, stage, cos, dem in rows:
        m, stopped = metrics(run, stage, cos, dem)
        if m is None:
            print(f"| {label} | the solve stopped at strain {stopped:.3g} (snap-back) | | | | | | | | |")
            continue
        rv, rw, tb, mc, md, se, share, chi = m
        z = (mc - md) / se if se else float("nan")
        tbt = "no band" if not np.isfinite(tb) else f"{tb:.2f}"
        print(f"| {label} | {rv:.3f} | {rw:.3f} | {tbt} | {mc:.4f} | {md:.4f} +- {se if se else float('nan'):.4f} | "
              f"{z:+.1f} | {share:.3f} | {chi:.3f} | {share / chi:.2f} |")
    print("targets: rms v_x/V <= 0.05, rms spin <= 0.15, t_b ratio in [0.75, 1.25], |mu - mu DEM| <= 1 SE, "
          "share / chi_r in [0.8, 1.2]")
    rate = subprocess.run([GOUGE, "homogenize", sp, "--quiet"], capture_output=True, text=True).stdout
    for line in rate.splitlines():
        if line.startswith("rate law"):
            print(line)


if __name__ == "__main__":
    main()

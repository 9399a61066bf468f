#!/usr/bin/python3
"""The report of `gouge pipeline` (run by it after the DEM run, homogenize and compare).

Usage: pipeline.py RUN_DIR
Reads RUN_DIR/pipeline.json (scene, compared stage, wall time per phase), timeseries.csv,
params_stage_K.json of every shear stage, params.json, homogenize_checks.json, cosserat/response.csv,
cosserat/band.csv and compare/ (friction.png, profiles.png, written by compare.py). Writes
RUN_DIR/mu_strain.png (friction over the whole run, each stage's steady mu +- SE), RUN_DIR/report.md
(plots embedded by relative path) and RUN_DIR/pipeline_summary.txt, and prints that summary.
"""
import csv
import json
import math
import os
import sys
import time

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from compare import cosserat_outcome  # noqa: E402  (compare.py beside this script)

T0 = time.monotonic()

# Parameters shown in the summary (the report lists all), in this order.
SUMMARY_KEYS = ["mu_peak", "mu_ss", "mu_dp", "G", "K", "Gc", "M_roll", "zeta_r", "mu_rho", "chi_r", "chi_v",
                "beta_peak", "softening", "inertial_number"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    body = rows[1:]
    # a units row (homogenize's profiles) has no numbers in it
    if body and not any(_is_number(c) for c in body[0]):
        body = body[1:]
    cols = {h: [] for h in header}
    for r in body:
        for h, v in zip(header, r):
            cols[h].append(float(v) if _is_number(v) else np.nan)
    return {h: np.asarray(v) for h, v in cols.items()}


def _is_number(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


def load_json(path):
    with open(path) as f:
        return json.load(f)


def param(params, key):
    p = params["parameters"].get(key)
    if p is None or p.get("value") is None:
        return None, None, ""
    return p["value"], p.get("standard_error"), p.get("unit", "")


def fmt_value(v, se, unit):
    """value +- se unit, both to the same significant digits of se."""
    if v is None:
        return "n/a"
    u = "" if unit in ("", "1") else " " + unit
    if se is None or not math.isfinite(se) or se <= 0:
        return f"{v:.4g}{u}"
    return f"{v:.4g} +- {se:.2g}{u}"


def duration(s):
    if s < 60:
        return f"{s:.1f} s"
    return f"{int(s // 60)} min {s - 60 * int(s // 60):.0f} s"


def main():
    run = sys.argv[1]
    info = load_json(os.path.join(run, "pipeline.json"))
    stage = int(info["stage"])
    ts = read_csv(os.path.join(run, "timeseries.csv"))
    params = load_json(os.path.join(run, f"params_stage_{stage}.json"))
    checks = load_json(os.path.join(run, "homogenize_checks.json"))
    d50 = param(params, "d50")[0]

    # every shear stage homogenize analysed: steady mu and band thickness per stage
    stages = []
    for c in checks["stages"]:
        k = int(c["stage"])
        p = load_json(os.path.join(run, f"params_stage_{k}.json"))
        mu, mu_se, _ = param(p, "mu_ss")
        tb, tb_se, _ = param(p, "t_b")
        inertial, _, _ = param(p, "inertial_number")
        stages.append({"stage": k, "mu": mu, "mu_se": mu_se, "t_b": tb, "t_b_se": tb_se, "I": inertial,
                       "steady": c["steady"], "failures": c.get("failures", [])})

    # the Cosserat layer of the compared stage
    cos = os.path.join(run, "cosserat")
    resp = read_csv(os.path.join(cos, "response.csv"))
    band = read_csv(os.path.join(cos, "band.csv"))
    cos_mu = float(resp["stress_ratio"][-1])
    outcome, stopped, at_end = cosserat_outcome(cos)
    valid = band["valid"] > 0.5
    cos_tb = float(band["t_b_m"][valid][-1]) if valid.any() else None
    mu_ss, mu_se, _ = param(params, "mu_ss")
    tb, tb_se, _ = param(params, "t_b")

    # friction over the whole run, each stage's steady window and mu_ss +- SE
    fig, ax = plt.subplots(figsize=(8, 4.5))
    shear = np.isin(ts["stage"], [s["stage"] for s in stages])
    ax.plot(ts["strain"][shear], ts["mu"][shear], lw=0.7, color="0.35", label="DEM |F_x| / |F_y| (top plate)")
    for i, s in enumerate(stages):
        if s["mu"] is None:
            continue
        w = s["steady"]
        g0 = ts["strain"][ts["stage"] == s["stage"]]
        if len(g0) == 0:
            continue
        # homogenize's steady window is in cumulative strain (the time series' strain column)
        a = w["strain_begin"] if w.get("strain_begin") is not None else g0[0]
        b = w["strain_end"] if w.get("strain_end") is not None else g0[-1]
        col = f"C{i}"
        ax.fill_between([a, b], s["mu"] - s["mu_se"] if s["mu_se"] else s["mu"],
                        s["mu"] + s["mu_se"] if s["mu_se"] else s["mu"], color=col, alpha=0.3)
        ax.plot([a, b], [s["mu"], s["mu"]], color=col, lw=1.5,
                label=f"stage {s['stage']} steady mu = {fmt_value(s['mu'], s['mu_se'], '')}")
    if len(resp["strain"]):
        sel = ts["stage"] == stage
        offset = ts["strain"][sel][0] - ts["stage_strain"][sel][0] if sel.any() else 0.0
        ax.plot(offset + resp["strain"], resp["stress_ratio"], lw=1.2, ls="--", color="C3",
                label=f"Cosserat layer, stage {stage}")
    ax.set_xlabel("cumulative shear strain")
    ax.set_ylabel("friction")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(run, "mu_strain.png"), dpi=120)
    plt.close(fig)

    # wall time per phase
    phases = list(info["phases"])
    report_seconds = time.monotonic() - T0  # the report phase so far: everything but writing the text
    phases.append({"name": "report", "seconds": report_seconds})
    total = info["seconds_before_report"] + report_seconds

    # the consistency checks
    failures = [f"stage {s['stage']}: {f}" for s in stages for f in s["failures"]]
    # the summary names each failed check (the text before its first colon); the report has the whole text
    short = [f"stage {s['stage']}: {f.split(':')[0]}" for s in stages for f in s["failures"]]
    check_line = ("all passed" if info["homogenize_exit"] == 0 and not failures
                  else "FAILED: " + "; ".join(failures) if failures else "FAILED (see homogenize.log)")
    check_short = ("all passed" if info["homogenize_exit"] == 0 and not failures
                   else "FAILED: " + "; ".join(short) + " (report.md)" if failures else "FAILED (see homogenize.log)")

    # the one-screen summary
    lines = [f"== gouge pipeline: {info['scene_name']} ({info['grains']} grains), {run}"]
    lines.append(f"DEM steady mu, stage {stage}: {fmt_value(mu_ss, mu_se, '')}    "
                 f"Cosserat layer mu ({at_end}): {cos_mu:.4f}    difference {cos_mu - mu_ss:+.4f}"
                 if mu_ss is not None else f"DEM steady mu: not found; Cosserat layer mu {cos_mu:.4f}")
    if stopped:
        lines.append(f"WARNING: the Cosserat solve stopped early ({outcome.get('reason', '')[:160]}); "
                     "compared where it stopped (cosserat/outcome.json)")
    if len(stages) > 1:
        lines.append("DEM steady mu per shear stage: " + ", ".join(
            f"{s['stage']}: {fmt_value(s['mu'], s['mu_se'], '')} (I = {s['I']:.1e})" if s["I"] else
            f"{s['stage']}: {fmt_value(s['mu'], s['mu_se'], '')}" for s in stages))
    tb_text = f"{tb * 1e3:.3f} +- {tb_se * 1e3:.3f} mm ({tb / d50:.1f} d50)" if tb is not None and tb_se else "n/a"
    cos_text = f"{cos_tb * 1e3:.3f} mm ({cos_tb / d50:.1f} d50)" if cos_tb is not None else "no band (diffuse yielding)"
    lines.append(f"band thickness t_b: DEM {tb_text}, Cosserat {cos_text}")
    lines.append(f"homogenized parameters (stage {stage}):")
    row = []
    for key in SUMMARY_KEYS:
        v, se, unit = param(params, key)
        if v is None:
            continue
        row.append(f"{key} = {fmt_value(v, se, unit)}")
        if len(row) == 3:
            lines.append("  " + ";  ".join(row))
            row = []
    if row:
        lines.append("  " + ";  ".join(row))
    lines.append(f"consistency checks (homogenize): {check_short}")
    lines.append("wall time: " + ", ".join(f"{p['name']} {duration(p['seconds'])}" for p in phases) +
                 f"; total {duration(total)}")
    lines.append(f"report: {os.path.join(run, 'report.md')}")

    # report.md
    md = [f"# gouge pipeline: {info['scene_name']}", "",
          f"Scene `{info['scene']}`, {info['grains']} grains; command `{info['command']}`; "
          f"{info['dem_steps']} DEM steps at {info['particle_steps_per_second']:.3g} particle-steps/s "
          f"({info['threads']} thread{'s' if info['threads'] != 1 else ''}).", "",
          "## Friction", "",
          "| quantity | DEM | Cosserat layer | difference |", "|---|---|---|---|"]
    if mu_ss is not None:
        n_se = f" ({abs(cos_mu - mu_ss) / mu_se:.1f} SE)" if mu_se else ""
        md.append(f"| steady friction, stage {stage} | {fmt_value(mu_ss, mu_se, '')} | {cos_mu:.4f} ({at_end}) | "
                  f"{cos_mu - mu_ss:+.4f}{n_se} |")
    md.append(f"| band thickness t_b | {tb_text} | {cos_text} | "
              f"{'ratio %.3f' % (cos_tb / tb) if (cos_tb is not None and tb) else ''} |")
    if stopped:
        md += ["", f"**The Cosserat solve stopped early** at strain {outcome['strain_reached']:.4g} of "
               f"{outcome['strain_target']:.4g}: {outcome.get('reason', '')}. Its column is the last converged state."]
    md += ["", "![friction against strain, the whole run](mu_strain.png)", "",
           "Friction over the whole run; each shaded bar is a stage's steady window with its mu_ss +- SE "
           "(block-averaged standard error); the dashed line is the Cosserat layer on the compared stage.", "",
           "| stage | steady mu_ss +- SE | inertial number | steady window (cumulative strain) | t_b |", "|---|---|---|---|---|"]
    for s in stages:
        w = s["steady"]
        win = (f"{w['strain_begin']:.3f} to {w['strain_end']:.3f}" if w.get("found") else
               f"not found ({w.get('reason', '')})")
        tbs = f"{s['t_b'] * 1e3:.3f} +- {s['t_b_se'] * 1e3:.3f} mm" if s["t_b"] is not None and s["t_b_se"] else "n/a"
        inertial = f"{s['I']:.2e}" if s["I"] else "n/a"
        md.append(f"| {s['stage']} | {fmt_value(s['mu'], s['mu_se'], '')} | {inertial} | {win} | {tbs} |")
    md += ["", f"## DEM and Cosserat layer, stage {stage}", "",
           "![friction, DEM and Cosserat](compare/friction.png)", "",
           "![velocity and micro-rotation profiles](compare/profiles.png)", "",
           "Side-by-side data in `compare/` (friction.csv, profiles.csv, report.md).", "",
           f"## Homogenized parameters (stage {stage}, `params_stage_{stage}.json`)", "",
           "| key | value | standard error | unit | method |", "|---|---|---|---|---|"]
    for key, p in params["parameters"].items():
        v, se = p.get("value"), p.get("standard_error")
        method = (p.get("provenance") or {}).get("method", "")
        md.append(f"| {key} | {v:.6g} | {'%.3g' % se if se is not None else ''} | {p.get('unit', '')} | "
                  f"{method.replace('|', '/')} |" if v is not None else f"| {key} | n/a | | {p.get('unit', '')} | |")
    md += ["", "## Consistency checks (`homogenize_checks.json`)", "", f"Overall: **{check_line}**.", "",
           "| stage | steady state | C1 shear mismatch | C2 / C3 / C4 worst | energy (steady) residual | failures |",
           "|---|---|---|---|---|---|"]
    for c in checks["stages"]:
        ids = c.get("identities", {})
        en = c.get("energy_steady", {})
        c1 = c.get("c1", {}).get("shear_mismatch")

        def g(x):
            return "n/a" if x is None else f"{x:.1e}"
        md.append(f"| {c['stage']} | {'yes' if c['steady']['found'] else 'NO'} | {g(c1)} | "
                  f"{g(ids.get('c2'))} / {g(ids.get('c3'))} / {g(ids.get('c4'))} | {g(en.get('relative_residual'))} | "
                  f"{'; '.join(c.get('failures', [])) or 'none'} |")
    md += ["", "What each check means: docs/theory/homogenization.md; the full text is `homogenize_summary.txt`.", "",
           "## Wall time per phase", "", "| phase | wall time |", "|---|---|"]
    for p in phases:
        md.append(f"| {p['name']} | {duration(p['seconds'])} |")
    md += [f"| total | {duration(total)} |", ""]
    with open(os.path.join(run, "report.md"), "w") as f:
        f.write("\n".join(md))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(run, "pipeline_summary.txt"), "w") as f:
        f.write(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()

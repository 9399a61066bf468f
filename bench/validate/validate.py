#!/usr/bin/python3
"""gouge against LIGGGHTS 3.8 on the validation layer (bench/validate/layer.toml), side by side.

  validate.py run   [--work DIR] [--gouge BIN] [--codes gouge,liggghts] [--points 0.5:0.5,...]
                    [--steps 1,0.333] [--seeds 1,2,3] [--strain S]
  validate.py table [--work DIR] [--gouge BIN] [--markdown FILE]

run   runs every (point, step, seed, code) of layer.toml that WORK (default /tmp/gouge-validate) does
      not hold finished, one after the other on one core, with a line per run; rerun it to go on after
      an interruption. gouge: `gouge run` of a scene written from layer.toml. LIGGGHTS: in.compact, then
      in.shear from its restart (bench/liggghts/; the Debian package liggghts).
table reduces every finished run the same way in both codes: the shear stage as a table (strain, the
      two plates' friction ratio, layer height between the plates' mean planes, mean |omega_z|, pair
      contacts per grain, and in gouge the rolling share of the dissipation), the steady window and
      mu's error from `gouge steady` on that table (the definition gouge's own runs quote), the other
      quantities averaged over the same window. Per point and code: the mean over the seeds and its
      standard error s / sqrt(N); the verdict "agree" when the two codes differ by at most two combined
      seed errors. A point with a seed that is not steady has no error and no verdict.
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
LIGGGHTS_INPUTS = os.path.join(HERE, "..", "liggghts")


def load_layer():
    with open(os.path.join(HERE, "layer.toml"), "rb") as f:
        return tomllib.load(f)


def scaled(layer):
    """The reduced layer's density, step, servo gain and cap (layer.toml's header says why)."""
    m, s = layer["material"], layer["servo"]
    k = math.sqrt(m["density_scale"])
    return {"rho": m["published_density"] * m["density_scale"], "dt": m["published_dt"] * k,
            "gain": s["published_gain"] / k, "vmax": s["published_max_velocity"] / k}


def tooth_height(layer):
    return layer["layer"]["tooth_width_mm"] * 1e-3 * math.sqrt(3.0) / 2.0


def run_dir(work, code, point, step, seed):
    return os.path.join(work, code, f"mur{point[0]:g}_etar{point[1]:g}", f"step{step:.4g}", f"seed{seed}")


# ---- gouge ---------------------------------------------------------------------------------------

def gouge_scene(layer, point, step, seed, strain):
    lay, mat, sc = layer["layer"], layer["material"], scaled(layer)
    dt = sc["dt"] * step
    mur, etar = point
    return f"""# validation layer (bench/validate/layer.toml): mu_r {mur:g}, eta_r {etar:g}, step {step:.4g} of the
# published-equivalent one, seed {seed}; written by bench/validate/validate.py
[scene]
name = "validate_mur{mur:g}_etar{etar:g}_step{step:.4g}_seed{seed}"
seed = {seed}

[effects]
normal_damping = false
tangential_friction = true
rolling_resistance = {str(mur > 0).lower()}
rolling_damping = {str(mur > 0 and etar > 0).lower()}

[box]
lx_mm = {lay['lx_mm']}
ly_mm = {lay['insertion_gap_mm']}
lz_mm = {lay['lz_mm']}

[particles]
count = {lay['grains']}
radii_mm = {lay['radii_mm']}
mass_fractions = {lay['mass_fractions']}

[material]
youngs_modulus_gpa = {mat['youngs_modulus_gpa']}
poisson_ratio = {mat['poisson_ratio']}
density = {sc['rho']:.10g}
friction = {mat['friction']}
rolling_friction = {mur:g}
rolling_damping = {etar:g}

[plates]
roughness = "sawtooth"
tooth_width_mm = {lay['tooth_width_mm']!r}

[servo]
gain = {sc['gain']:.10g}
max_velocity = {sc['vmax']:.10g}
integral_time = 0.0          # proportional only, as LIGGGHTS' servo

[time]
dt = {dt:.10g}
allow_unstable = true        # the explicit schemes at the published step, as LIGGGHTS
rotation = "explicit"
translation = "explicit"
{'rolling_dashpot = "explicit"' if mur > 0 and etar > 0 else ''}

[output]
timeseries_strain = {layer['shear']['output_strain']}
hdf5 = false

[[stages]]
type = "compress"
normal_stress_mpa = {layer['servo']['normal_stress_mpa']}
max_time = {layer['compaction']['steps'] * sc['dt']:.10g}

[[stages]]
type = "shear"
velocity_um_per_s = {layer['shear']['velocity_um_per_s']}
strain = {strain}
"""


def run_gouge(args, layer, point, step, seed, d):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "scene.toml"), "w") as f:
        f.write(gouge_scene(layer, point, step, seed, args.strain))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with open(os.path.join(d, "gouge.log"), "w") as log:
        subprocess.run([args.gouge, "run", os.path.join(d, "scene.toml"), "--out", os.path.join(d, "run"), "--force",
                        "--quiet", "--threads", "1"], check=True, stdout=log, stderr=subprocess.STDOUT, env=env)
    rows = list(csv.DictReader(open(os.path.join(d, "run", "timeseries.csv"))))
    shear = [r for r in rows if int(r["stage"]) == 1]
    dissipated = ("dissipated_sliding", "dissipated_rolling_plastic", "dissipated_rolling_viscous",
                  "dissipated_normal_viscous", "dissipated_tangential_viscous")
    with open(os.path.join(d, "table.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["strain", "mu_plates", "height", "omega_z_abs_mean", "pair_coordination", "dissipated_rolling",
                    "dissipated_total"])
        for r in shear:
            fx = abs(float(r["top_fx"])) + abs(float(r["bottom_fx"]))
            fy = abs(float(r["top_fy"])) + abs(float(r["bottom_fy"]))
            w.writerow([r["stage_strain"], repr(fx / fy if fy > 0 else 0.0), r["height"], r["omega_z_abs_mean"],
                        r["pair_coordination"],
                        repr(float(r["dissipated_rolling_plastic"]) + float(r["dissipated_rolling_viscous"])),
                        repr(sum(float(r[c]) for c in dissipated))])


# ---- LIGGGHTS -------------------------------------------------------------------------------------

def prime_after(n):
    def is_prime(k):
        return k > 1 and all(k % p for p in range(2, int(math.isqrt(k)) + 1))
    while not is_prime(n):
        n += 1
    return n


def thermo_rows(log_path, start_marker):
    """The numeric thermo rows after start_marker, as dicts by the thermo header's names without the
    f_/c_/v_ prefix (LIGGGHTS 3.8 prints f_top[8] as top[8])."""
    rows, names, on = [], None, False
    for line in open(log_path, errors="replace"):
        if start_marker in line:
            on = True
            continue
        if not on:
            continue
        parts = line.split()
        if parts and parts[0] == "Step":
            names = [n.split("_", 1)[1] if n[:2] in ("f_", "c_", "v_") else n for n in parts]  # as 3.8 prints them
            continue
        if names and len(parts) == len(names):
            try:
                rows.append(dict(zip(names, map(float, parts))))
            except ValueError:
                pass
        if line.startswith("Loop time"):
            names = None
    return rows


def run_liggghts(args, layer, point, step, seed, d):
    if shutil.which("liggghts") is None:
        raise SystemExit("validate.py: liggghts is not installed (apt-get install --no-install-recommends liggghts)")
    sc = scaled(layer)
    mur, etar = point
    os.makedirs(os.path.join(d, "meshes"), exist_ok=True)
    os.makedirs(os.path.join(d, "restart"), exist_ok=True)
    for name in ("in.common", "in.compact", "in.shear"):
        shutil.copy(os.path.join(LIGGGHTS_INPUTS, name), d)
    lay = layer["layer"]
    subprocess.run([sys.executable, os.path.join(LIGGGHTS_INPUTS, "gen_stl.py"), str(lay["lx_mm"] * 1e-3),
                    str(lay["lz_mm"] * 1e-3), str(lay["tooth_width_mm"] * 1e-3), "0.0", "0.0071", "meshes"],
                   check=True, cwd=d, stdout=subprocess.DEVNULL)
    steps = layer["compaction"]["steps"]
    if not os.path.exists(os.path.join(d, "restart", "packed.restart")):  # packed once, kept for a rerun
        with open(os.path.join(d, "compact.out"), "w") as out:
            subprocess.run(["liggghts", "-in", "in.compact", "-var", "mur", f"{mur:g}", "-var", "etar", f"{etar:g}",
                            "-var", "seed", str(prime_after(10007 + 7919 * seed)), "-var", "dtc", f"{sc['dt']:.10g}",
                            "-var", "nc1", str(steps * 2 // 7), "-var", "nc2", str(steps - steps * 2 // 7),
                            "-var", "pname", "packed", "-var", "rho", f"{sc['rho']:.10g}", "-var", "vmax",
                            f"{sc['vmax']:.10g}", "-log", "compact.log"], check=True, cwd=d, stdout=out,
                           stderr=subprocess.STDOUT)
    # the packed height sets the step count of the shear stage and its output spacing
    packed = thermo_rows(os.path.join(d, "compact.log"), "LIGGGHTS")
    top_base = [r["top[8]"] for r in packed if "top[8]" in r][-1]
    h0 = top_base - tooth_height(layer)
    v = layer["shear"]["velocity_um_per_s"] * 1e-6
    dt = sc["dt"] * step
    nthermo = max(1, round(layer["shear"]["output_strain"] * h0 / (v * dt)))
    nsteps = math.ceil(args.strain * 1.05 * h0 / (v * dt) / nthermo) * nthermo  # dilation: a little more
    model = "rolling_friction epsd" if mur > 0 else ""
    with open(os.path.join(d, "shear.out"), "w") as out:
        subprocess.run(["liggghts", "-in", "in.shear", "-var", "restart", "restart/packed.restart", "-var", "mur",
                        f"{mur:g}", "-var", "etar", f"{etar:g}", "-var", "model", model, "-var", "dt", f"{dt:.10g}",
                        "-var", "vshear", f"{v:.10g}", "-var", "vmax", f"{sc['vmax']:.10g}", "-var", "nsteps",
                        str(nsteps), "-var", "nthermo", str(nthermo), "-log", "shear.log"], check=True, cwd=d,
                       stdout=out, stderr=subprocess.STDOUT)
    rows = thermo_rows(os.path.join(d, "shear.log"), "VALIDATE_SHEAR_START")
    if len(rows) < 2:
        raise SystemExit(f"validate.py: {d}/shear.log holds no thermo rows of the shear stage")
    with open(os.path.join(d, "table.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["strain", "mu_plates", "height", "omega_z_abs_mean", "pair_coordination"])
        strain, prev = 0.0, rows[0]
        for r in rows[1:]:
            height = r["top[8]"] - tooth_height(layer)
            strain += v * dt * (r["Step"] - prev["Step"]) / height
            prev = r
            if strain > args.strain + 1e-9:
                break
            fx = abs(r["top[1]"]) + abs(r["bot[1]"])
            fy = abs(r["top[2]"]) + abs(r["bot[2]"])
            w.writerow([repr(strain), repr(fx / fy if fy > 0 else 0.0), repr(height), repr(r["aozm"]), repr(r["cnave"])])


# ---- reduction ------------------------------------------------------------------------------------

QUANTITIES = (("mu", "steady mu"), ("omega_z_abs_mean", "mean abs(omega_z) (rad/s)"),
              ("pair_coordination", "pair contacts per grain"), ("height_mm", "layer height (mm)"),
              ("rolling_share", "rolling share of dissipation"))


def reduce_run(args, layer, d):
    """The run's steady window (gouge steady on its table) and its quantities over that window."""
    table = os.path.join(d, "table.csv")
    out = subprocess.run([args.gouge, "steady", table, "--value", "mu_plates", "--also", "height", "--dgamma",
                          str(layer["shear"]["output_strain"]), "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        return {"steady": False, "text": out.stderr.strip()}
    sv = json.loads(out.stdout)
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(table))]
    lo, hi = sv["start_strain"], sv["end_strain"]
    win = [r for r in rows if lo - 1e-12 <= r["strain"] <= hi + 1e-12] or rows[len(rows) // 2:]
    res = {"steady": sv["steady"], "text": sv["text"], "mu": sv["mean"], "mu_error": sv["standard_error"],
           "omega_z_abs_mean": sum(r["omega_z_abs_mean"] for r in win) / len(win),
           "pair_coordination": sum(r["pair_coordination"] for r in win) / len(win),
           "height_mm": 1e3 * sum(r["height"] for r in win) / len(win)}
    if "dissipated_total" in win[0]:
        total = win[-1]["dissipated_total"] - win[0]["dissipated_total"]
        res["rolling_share"] = (win[-1]["dissipated_rolling"] - win[0]["dissipated_rolling"]) / total if total > 0 else 0.0
    return res


def ensemble(values):
    n = len(values)
    mean = sum(values) / n
    se = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1) / n) if n > 1 else math.nan
    return mean, se, n


def fmt(mean, se, n, steady=True):
    if n == 0:
        return "-"
    if not steady:
        return f"{mean:.4g} (not steady)"
    return f"{mean:.4g} +- {se:.2g} ({n})" if math.isfinite(se) else f"{mean:.4g} ({n}, no seed error)"


def table(args, layer):
    lines = ["| mu_r, eta_r | step | quantity | gouge | LIGGGHTS | verdict |", "|---|---|---|---|---|---|"]
    disagreements = compared = 0
    for point in layer["runs"]["points"]:
        for step in layer["runs"]["step_fractions"]:
            per = {}
            for code in ("gouge", "liggghts"):
                runs = []
                for seed in layer["runs"]["seeds"]:
                    d = run_dir(args.work, code, point, step, seed)
                    if os.path.exists(os.path.join(d, "done")):
                        runs.append(reduce_run(args, layer, d))
                per[code] = runs
            if not any(per.values()):
                continue
            for key, name in QUANTITIES:
                cells, stats = [], []
                for code in ("gouge", "liggghts"):
                    vals = [r[key] for r in per[code] if key in r and r.get("mu") is not None]
                    steady = all(r["steady"] for r in per[code])
                    if not vals:
                        cells.append("unknown" if key == "rolling_share" and code == "liggghts" else "-")
                        stats.append(None)
                        continue
                    m, se, n = ensemble(vals)
                    cells.append(fmt(m, se, n, steady or key != "mu"))
                    stats.append((m, se, steady or key != "mu"))
                verdict = ""
                if all(stats) and all(s[2] for s in stats) and all(math.isfinite(s[1]) for s in stats):
                    diff, comb = abs(stats[0][0] - stats[1][0]), math.hypot(stats[0][1], stats[1][1])
                    verdict = "agree" if diff <= 2 * comb else f"DIFFER ({diff / comb:.1f} sigma)"
                    disagreements += verdict != "agree"
                    compared += 1
                lines.append(f"| {point[0]:g}, {point[1]:g} | {step:.3g} | {name} | {cells[0]} | {cells[1]} | {verdict} |")
    text = "\n".join(lines)
    print(text)
    print(f"\n{compared} quantities compared (both codes with seed errors; mu only where every seed is steady), "
          f"{disagreements} of them differ by more than two combined seed errors")
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("run", "table"))
    ap.add_argument("--work", default="/tmp/gouge-validate")
    ap.add_argument("--gouge", default=os.path.join(HERE, "..", "..", "build", "apps", "gouge"))
    ap.add_argument("--codes", default="gouge,liggghts")
    ap.add_argument("--points", default="", help="e.g. 0.5:0.5,1:0.5 (default: layer.toml's)")
    ap.add_argument("--steps", default="", help="fractions of the published-equivalent step (default: layer.toml's)")
    ap.add_argument("--seeds", default="", help="e.g. 1,2,3 (default: layer.toml's)")
    ap.add_argument("--strain", type=float, default=None, help="shear strain (default: layer.toml's)")
    ap.add_argument("--markdown", default="", help="table: also write the table to this file")
    args = ap.parse_args()
    layer = load_layer()
    if args.points:
        layer["runs"]["points"] = [[float(x) for x in p.split(":")] for p in args.points.split(",")]
    if args.steps:
        layer["runs"]["step_fractions"] = [float(x) for x in args.steps.split(",")]
    if args.seeds:
        layer["runs"]["seeds"] = [int(x) for x in args.seeds.split(",")]
    if args.strain is None:
        args.strain = layer["shear"]["strain"]
    if args.what == "table":
        return table(args, layer)
    todo = [(c, p, s, k) for p in layer["runs"]["points"] for s in layer["runs"]["step_fractions"]
            for k in layer["runs"]["seeds"] for c in args.codes.split(",")]
    todo = [t for t in todo if not os.path.exists(os.path.join(run_dir(args.work, *t), "done"))]
    print(f"validate.py: {len(todo)} runs to do in {args.work} (one core, one after the other)")
    for i, (code, point, step, seed) in enumerate(todo, 1):
        d = run_dir(args.work, code, point, step, seed)
        t0 = time.time()
        (run_gouge if code == "gouge" else run_liggghts)(args, layer, point, step, seed, d)
        with open(os.path.join(d, "done"), "w") as f:
            f.write(f"{time.time() - t0:.1f} s\n")
        print(f"  [{i}/{len(todo)}] {code} mu_r {point[0]:g} eta_r {point[1]:g} step {step:.3g} seed {seed}: "
              f"{time.time() - t0:.0f} s", flush=True)
    print("validate.py: done; `validate.py table` reduces them")


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Writes the recorded series the steady-value tests read (tests/homogenize/steady_value_real_test.cpp).

Usage: python3 tests/homogenize/data/make_series.py OUT.csv STAGE RUN_DIR...
One column block per run: for each output row of shear stage STAGE of RUN_DIR/timeseries.csv, the
strain, the plate friction (|top_fx| + |bottom_fx|) / (|top_fy| + |bottom_fy|) and the layer height.
The first line names the source runs; columns are run<k>_strain, run<k>_mu, run<k>_height (runs of
one scene have the same number of rows of a stage to within one; shorter ones are padded with nan).
"""
import csv
import sys


def stage_rows(run, stage):
    with open(f"{run}/timeseries.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if int(float(r["stage"])) == stage]
    out = []
    for r in rows:
        t = abs(float(r["top_fx"])) + abs(float(r["bottom_fx"]))
        n = abs(float(r["top_fy"])) + abs(float(r["bottom_fy"]))
        out.append((float(r["strain"]), t / n if n > 0 else 0.0, float(r["height"])))
    return out


def main():
    out, stage, runs = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    series = [stage_rows(r, stage) for r in runs]
    n = max(len(s) for s in series)
    with open(out, "w") as f:
        f.write("# stage %d of: %s\n" % (stage, " ".join(runs)))
        f.write(",".join(f"run{k}_{c}" for k in range(len(runs)) for c in ("strain", "mu", "height")) + "\n")
        for i in range(n):
            cells = []
            for s in series:
                cells += [f"{v:.9g}" for v in s[i]] if i < len(s) else ["nan"] * 3
            f.write(",".join(cells) + "\n")


if __name__ == "__main__":
    main()

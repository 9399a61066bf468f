#!/usr/bin/env python3
"""Coverage of gouge's quoted error on mu_ss over an ensemble of seeds (bench/steady_coverage.sh).

Usage: python3 bench/steady_coverage.py POINT_DIR... (each holds seed*/homogenize_checks.json)
Per point and shear stage: the seeds whose stage was steady, the standard deviation of their mu_ss,
the root-mean-square of the 1-sigma errors they quoted, the ratio of the two (target 0.7-1.4) and the
share of seeds within 2 quoted errors of the ensemble mean (target >= 85 %). Seeds whose stage was not
steady quote no error and are counted apart. Exit 1 if a point with >= 5 steady seeds misses a target.
"""
import glob
import json
import math
import os
import sys


def main():
    bad = 0
    print(f"{'point':<28} {'stage':>5} {'steady':>7} {'mean':>7} {'seed sd':>8} {'rms SE':>8} {'ratio':>6} "
          f"{'in 2 SE':>8} {'corr. strains':>13}")
    for point in sys.argv[1:]:
        by_stage = {}
        for f in sorted(glob.glob(os.path.join(point, "seed*", "homogenize_checks.json"))):
            for c in json.load(open(f))["stages"]:
                by_stage.setdefault(c["stage"], []).append(c)
        for k, cs in sorted(by_stage.items()):
            steady = [c for c in cs if c["steady"]["found"] and c["mu_ss"].get("standard_error")]
            name = os.path.basename(point.rstrip("/"))
            if len(steady) < 2:
                print(f"{name:<28} {k:>5} {len(steady):>3}/{len(cs):<3} (fewer than 2 steady seeds)")
                continue
            mu = [c["mu_ss"]["value"] for c in steady]
            se = [c["mu_ss"]["standard_error"] for c in steady]
            n = len(mu)
            mean = sum(mu) / n
            sd = math.sqrt(sum((v - mean) ** 2 for v in mu) / (n - 1))
            rms = math.sqrt(sum(e * e for e in se) / n)
            within = sum(abs(v - mean) < 2.0 * e for v, e in zip(mu, se)) / n
            lengths = [c["mu_ss"].get("correlation_lengths") or float("nan") for c in steady]
            ok = 0.7 <= sd / rms <= 1.4 and within >= 0.85
            if n >= 5 and not ok:
                bad += 1
            print(f"{name:<28} {k:>5} {n:>3}/{len(cs):<3} {mean:7.4f} {sd:8.4f} {rms:8.4f} {sd / rms:6.2f} "
                  f"{100 * within:7.0f}% {min(lengths):6.1f}-{max(lengths):<6.1f}{'' if ok else '  MISSES TARGET'}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()

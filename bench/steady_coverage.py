#!/usr/bin/env python3
"""Coverage of gouge's quoted error on mu_ss over an ensemble of seeds (bench/steady_coverage.sh).

Usage: python3 bench/steady_coverage.py POINT_DIR... (each holds seed*/homogenize_checks.json)
       python3 bench/steady_coverage.py --from-plan PLAN_TXT (gouge check --plan's stage lines as that JSON)
Per point and shear stage: the seeds whose stage was steady, the standard deviation of their mu_ss,
the root-mean-square of the 1-sigma errors they quoted, the ratio of the two (target 0.7-1.4) and the
share of seeds within 2 quoted errors of the ensemble mean (target >= 85 %). Seeds whose stage was not
steady quote no error and are counted apart. Exit 1 if a point with >= 5 steady seeds misses a target.
"""
import glob
import json
import math
import os
import re
import sys


def from_plan(path):
    """The stages' steady values that `gouge check --plan` printed, as homogenize_checks.json holds them."""
    stages = []
    for line in open(path):
        m = re.match(r"\s+stage (\d+): mu_ss (.*)", line)
        if not m:
            continue
        text = m.group(2)
        steady = re.match(r"([-\d.]+) \+- ([-\d.]+) \(.*, ([\d.]+) correlation strains of", text)
        if steady:
            stages.append({"stage": int(m.group(1)), "steady": {"found": True, "reason": ""},
                           "mu_ss": {"value": float(steady.group(1)), "standard_error": float(steady.group(2)),
                                     "correlation_lengths": float(steady.group(3))}})
        else:
            mean = re.search(r"mean ([-\d.]+)", text)
            stages.append({"stage": int(m.group(1)), "steady": {"found": False, "reason": text},
                           "mu_ss": {"value": float(mean.group(1)) if mean else None}})
    print(json.dumps({"stages": stages}, indent=1))


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--from-plan":
        from_plan(sys.argv[2])
        return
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

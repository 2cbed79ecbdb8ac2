#!/usr/bin/env python3
"""Success of a campaign's episodes against the start's horizontal distance from the robot's base
axis, the quantity that bounds what the arm can reach (docs/results.md, "paper-starts and the
arm's reach").

usage: campaign_reach.py EPISODES_CSV [--reach-m R] [--rim-m W]

`juggler campaign` writes this split itself into summary.md (issue 19), from the reach it
computes from the robot model; this script is kept for tables written before that, and reads the
reach from the campaign.meta beside the table when it holds one. R (otherwise 1.116 m, the paper's
pose) is the paddle centre's largest horizontal distance from the base axis at the paddle's home
height with the paddle face up (iiwa 7, the paper's paddle); W (default 0.175 m) is the paddle's
radius. A ball falling further out than R + W cannot touch the paddle at all.
"""
import argparse
import math
import os
import sys

import campaign_table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("episodes_csv")
    ap.add_argument("--reach-m", type=float, default=None)
    ap.add_argument("--rim-m", type=float, default=0.175)
    a = ap.parse_args()
    meta = os.path.join(os.path.dirname(os.path.abspath(a.episodes_csv)), "campaign.meta")
    if a.reach_m is None and os.path.exists(meta):
        keys = dict(line.strip().split("=", 1) for line in open(meta) if "=" in line)
        if float(keys.get("reach_centre_m", 0)) > 0:
            a.reach_m = float(keys["reach_centre_m"])
            a.rim_m = float(keys["reach_rim_m"]) - a.reach_m
    if a.reach_m is None:
        a.reach_m = 1.116
    rows = campaign_table.read_rows(a.episodes_csv, "start_position", "campaign_reach")
    bands = [("inside the paddle centre's reach", 0.0, a.reach_m),
             ("beyond it, within the rim's", a.reach_m, a.reach_m + a.rim_m),
             ("beyond the rim's reach", a.reach_m + a.rim_m, math.inf)]
    counts = {b[0]: [0, 0] for b in bands}
    worst_success = 0.0
    best_failure = math.inf
    for r in rows:
        x, y, _ = (float(v) for v in r["start_position"].strip("[]").split(","))
        d = math.hypot(x, y)
        ok = r["success"] == "1"
        for name, lo, hi in bands:
            if lo <= d < hi:
                counts[name][0] += 1
                counts[name][1] += ok
        if ok:
            worst_success = max(worst_success, d)
        else:
            best_failure = min(best_failure, d)
    print(f"| start's horizontal distance from the base axis | episodes | juggling |")
    print(f"| --- | --- | --- |")
    for name, lo, hi in bands:
        n, s = counts[name]
        hi_txt = "" if hi == math.inf else f"{hi:.3f}"
        pct = f" ({100.0 * s / n:.1f} %)" if n else ""
        print(f"| {name}: {lo:.3f}-{hi_txt} m | {n} | {s}{pct} |")
    print(f"\nfarthest start juggled: {worst_success:.3f} m; nearest start dropped: "
          + ("none" if best_failure == math.inf else f"{best_failure:.3f} m"))
    return 0


if __name__ == "__main__":
    sys.exit(main())

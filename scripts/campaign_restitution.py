#!/usr/bin/env python3
"""Success of a campaign's episodes against the ball's effective restitution as the estimator
measured it online (the `restitution_estimate` column), the quantity that decides whether the
arm's acceleration limits can sustain the juggle at all (docs/results.md, "unknown-ball and the
arm's acceleration").

usage: campaign_restitution.py EPISODES_CSV [--bound E]

E is the least restitution a periodic stroke can sustain when the paddle's vertical acceleration
is at most a: e >= (2g - a) / (2g + a), the floor each run's summary reports for its home
posture (`restitution_floor`, docs/posture.md). By default it is read from the first episode's
summary beside the CSV (episodes/000000.json); the bands are then split at the floor and at
0.05 above it (where issue 19 asks for 98 %). Episodes with fewer than 3 measured bounces (no
estimate) are counted apart.
"""
import argparse
import json
import math
import os
import sys

import campaign_table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("episodes_csv")
    ap.add_argument("--bound", type=float, default=None)
    a = ap.parse_args()
    rows = campaign_table.read_rows(a.episodes_csv, "restitution_estimate", "campaign_restitution")
    if a.bound is None:
        first = os.path.join(os.path.dirname(os.path.abspath(a.episodes_csv)), "episodes",
                             "000000.json")
        try:
            with open(first) as f:
                a.bound = float(json.load(f)["restitution_floor"])
        except (OSError, KeyError, ValueError, TypeError):
            print(f"campaign_restitution: no restitution_floor in {first}: give --bound",
                  file=sys.stderr)
            return 64
    edges = sorted({0.0, a.bound, a.bound + 0.05, 0.6, 0.7, 0.8, math.inf})
    bands = [(lo, hi) for lo, hi in zip(edges, edges[1:]) if hi > lo]
    counts = {b: [0, 0] for b in bands}
    none = [0, 0]
    lowest_success = math.inf
    highest_failure = -math.inf
    for r in rows:
        e = float(r["restitution_estimate"])
        ok = r["success"] == "1"
        if not math.isfinite(e):
            none[0] += 1
            none[1] += ok
            continue
        for lo, hi in bands:
            if lo <= e < hi:
                counts[(lo, hi)][0] += 1
                counts[(lo, hi)][1] += ok
        if ok:
            lowest_success = min(lowest_success, e)
        else:
            highest_failure = max(highest_failure, e)
    print("| restitution estimate | episodes | juggling |")
    print("| --- | --- | --- |")
    for lo, hi in bands:
        n, s = counts[(lo, hi)]
        label = f"{lo:.3f}-" + ("" if hi == math.inf else f"{hi:.3f}")
        pct = f" ({100.0 * s / n:.1f} %)" if n else ""
        print(f"| {label} | {n} | {s}{pct} |")
    print(f"| not measured (under 3 bounces) | {none[0]} | {none[1]} |")
    print(f"\nbound {a.bound:.3f}; lowest estimate juggled: "
          + ("none" if lowest_success == math.inf else f"{lowest_success:.3f}")
          + "; highest estimate not juggled: "
          + ("none" if highest_failure == -math.inf else f"{highest_failure:.3f}"))
    above = [r for r in rows if math.isfinite(float(r["restitution_estimate"]))
             and float(r["restitution_estimate"]) >= a.bound + 0.05]
    if above:
        ok = sum(r["success"] == "1" for r in above)
        print(f"at least 0.05 above the bound: {ok} of {len(above)} juggle "
              f"({100.0 * ok / len(above):.1f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Success of a campaign's episodes against the ball's effective restitution as the estimator
measured it online (the `restitution_estimate` column), the quantity that decides whether the
arm's acceleration limits can sustain the juggle at all (docs/results.md, "unknown-ball and the
arm's acceleration").

usage: campaign_restitution.py EPISODES_CSV [--bound E]

E (default 0.665) is the least restitution a periodic stroke can sustain when the paddle's
vertical acceleration is at most a: e >= (2g - a) / (2g + a), with a = 3.95 m/s^2, the iiwa 7's
at its home pose with the rest of the paddle's task held (the shoulder A2 at its limit).
Episodes with fewer than 3 measured bounces (no estimate) are counted apart.
"""
import argparse
import math
import sys

import campaign_table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("episodes_csv")
    ap.add_argument("--bound", type=float, default=0.665)
    a = ap.parse_args()
    rows = campaign_table.read_rows(a.episodes_csv, "restitution_estimate", "campaign_restitution")
    edges = [0.0, 0.5, 0.55, 0.6, a.bound, 0.75, math.inf]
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
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Two runs of one campaign on two engines, side by side, episode for episode.

usage: campaign_engines.py DIR_A DIR_B   (each a `juggler campaign --out` directory)

The two campaigns must have drawn the same episodes (same seed, episodes and draws: only the
`set:` lines differ, e.g. cfg/campaigns/engines/*-simbody.yaml and *-mujoco.yaml). Prints a
markdown table: success, hits, apex mean and spread, lateral RMS, the online restitution and drag
estimates and the measured joint-speed peak (means over the episodes both juggled, and the
largest), then the paired success (both, only A, only B, neither) and the mean apex difference.
Reads episodes.csv and each episode's summary JSON; exit status 2 with one line on bad input.
"""
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from campaign_table import read_rows  # noqa: E402

PROG = "campaign_engines.py"


def load(directory):
    rows = read_rows(os.path.join(directory, "episodes.csv"), "success", PROG)
    out = {}
    for row in rows:
        i = int(row["episode"])
        path = os.path.join(directory, "episodes", f"{i:06d}.json")
        try:
            with open(path) as f:
                summary = json.load(f)
        except (OSError, ValueError) as e:
            print(f"{PROG}: {path}: {e}", file=sys.stderr)
            sys.exit(2)
        out[i] = (row, summary)
    return out


def engine_of(episodes):
    names = {("mujoco" if s.get("sim_engine_mujoco", 0) == 1 else "simbody") for _, s in episodes.values()}
    return "/".join(sorted(names))


def mean(xs):
    return statistics.fmean(xs) if xs else float("nan")


def main():
    if len(sys.argv) != 3:
        print(f"usage: {PROG} DIR_A DIR_B", file=sys.stderr)
        return 2
    a, b = load(sys.argv[1]), load(sys.argv[2])
    if sorted(a) != sorted(b):
        print(f"{PROG}: the two campaigns hold different episodes", file=sys.stderr)
        return 2
    for i in a:
        if (a[i][0]["seed"], a[i][0]["start_position"]) != (b[i][0]["seed"], b[i][0]["start_position"]):
            print(f"{PROG}: episode {i} differs in seed or start: not the same draws", file=sys.stderr)
            return 2
    both = [i for i in a if a[i][0]["success"] == "1" and b[i][0]["success"] == "1"]
    n = len(a)

    def column(eps, key, idx=None):
        return [eps[i][1][key] for i in (both if idx is None else idx) if eps[i][1].get(key) is not None]

    print(f"| figure | {engine_of(a)} | {engine_of(b)} |")
    print("| --- | --- | --- |")
    succ = [sum(eps[i][0]["success"] == "1" for i in eps) for eps in (a, b)]
    print(f"| success | {succ[0]} / {n} = {100 * succ[0] / n:.1f} % | {succ[1]} / {n} = {100 * succ[1] / n:.1f} % |")
    rows = [
        ("hits (mean)", "hits", 1, "{:.1f}"),
        ("apex mean (m)", "apex_height_mean_m", 1, "{:.4f}"),
        ("apex spread within an episode, std (mm)", "apex_height_std_m", 1000, "{:.2f}"),
        ("lateral RMS at hits (mm)", "lateral_rms_m", 1000, "{:.2f}"),
        ("restitution estimate", "estimator_restitution", 1, "{:.4f}"),
        ("drag estimate (1/m)", "estimator_drag_per_m", 1, "{:.4f}"),
        ("measured joint-speed peak (% of limit)", "max_measured_joint_velocity_ratio", 100, "{:.1f}"),
    ]
    for label, key, scale, fmt in rows:
        cells = []
        for eps in (a, b):
            xs = [scale * x for x in column(eps, key)]
            cells.append(f"{fmt.format(mean(xs))} (max {fmt.format(max(xs))})" if xs else "n/a")
        print(f"| {label}, over the {len(both)} episodes both juggled | {cells[0]} | {cells[1]} |")
    apex_a = {i: a[i][1]["apex_height_mean_m"] for i in both}
    apex_b = {i: b[i][1]["apex_height_mean_m"] for i in both}
    diffs = [1000 * (apex_b[i] - apex_a[i]) for i in both]
    only_a = sum(a[i][0]["success"] == "1" and b[i][0]["success"] != "1" for i in a)
    only_b = sum(b[i][0]["success"] == "1" and a[i][0]["success"] != "1" for i in a)
    neither = n - len(both) - only_a - only_b
    print()
    print(f"Paired: both juggled {len(both)}, only {engine_of(a)} {only_a}, only {engine_of(b)} "
          f"{only_b}, neither {neither}. Mean apex {engine_of(b)} minus {engine_of(a)}: "
          f"{mean(diffs):+.2f} mm (per episode {min(diffs, default=float('nan')):+.2f} to "
          f"{max(diffs, default=float('nan')):+.2f} mm).")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Compares what two `juggler` binaries produce for the same inputs: the summary JSON of simulated
runs (compared after parsing) and a campaign's episodes.csv (byte for byte), so that a change meant
to leave behaviour alone can show it did (issue 15, acceptance 2).

usage: compare_runs.py OLD_JUGGLER NEW_JUGGLER [--config cfg/sim.yaml] [--seeds 1 2 3 4 5]
                       [--duration 20] [--campaign cfg/campaigns/realistic-sensing.yaml]
                       [--episodes 8] [--new-field NAME ...] [--work DIR] [--old-source DIR]

Timing fields (wall time, the core step's timings, the real-time factor) are left out of the
comparison; so are the fields and columns the README documents as new (--new-field, repeatable:
present in the new output only). --old-source runs the old binary in another source tree (its own
configs and robot models: needed once a config key was renamed), with that tree's path read as
this one's in the campaign table. Exit 0 when everything else is identical; 1 with the differences
listed; 2 when a run failed to produce its output.
"""
import argparse
import csv
import io
import json
import os
import subprocess
import sys
import tempfile

TIMING = {"wall_time_s", "real_time_factor", "core_step_ns_median", "core_step_ns_p99",
          "core_step_ns_max"}


def flatten(value, prefix=""):
    """A JSON value as {dotted.path: leaf}."""
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            out.update(flatten(v, f"{prefix}{k}."))
        return out
    if isinstance(value, list):
        out = {}
        for i, v in enumerate(value):
            out.update(flatten(v, f"{prefix}{i}."))
        return out
    return {prefix[:-1]: value}


def run(cmd, cwd):
    r = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return r.returncode, r.stderr


def compare_summaries(old, new, new_fields):
    a, b = flatten(old), flatten(new)
    diffs = []
    for key in sorted(set(a) | set(b)):
        top = key.split(".")[0]
        if top in TIMING:
            continue
        if key not in a and (top in new_fields or key in new_fields):
            continue
        if a.get(key, "<absent>") != b.get(key, "<absent>"):
            diffs.append(f"{key}: {a.get(key, '<absent>')!r} -> {b.get(key, '<absent>')!r}")
    return diffs


def compare_tables(old_text, new_text, new_fields):
    old_rows = list(csv.reader(io.StringIO(old_text)))
    new_rows = list(csv.reader(io.StringIO(new_text)))
    if not old_rows or not new_rows:
        return ["an empty table"]
    keep = [i for i, name in enumerate(new_rows[0]) if name not in new_fields]
    new_rows = [[row[i] for i in keep] for row in new_rows]
    if old_rows == new_rows:
        return []
    diffs = []
    if old_rows[0] != new_rows[0]:
        diffs.append(f"header: {old_rows[0]} -> {new_rows[0]}")
    for n, (x, y) in enumerate(zip(old_rows[1:], new_rows[1:]), start=2):
        if x != y:
            diffs.append(f"line {n}: {x} -> {y}")
    if len(old_rows) != len(new_rows):
        diffs.append(f"{len(old_rows)} lines -> {len(new_rows)}")
    return diffs


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--config", default="cfg/sim.yaml")
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    p.add_argument("--duration", type=float, default=20.0)
    p.add_argument("--campaign", default="cfg/campaigns/realistic-sensing.yaml")
    p.add_argument("--episodes", type=int, default=8)
    p.add_argument("--new-field", action="append", default=[])
    p.add_argument("--work", default=None)
    p.add_argument("--old-source", default=None)
    a = p.parse_args()
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    cwd = {"old": os.path.abspath(a.old_source) if a.old_source else src, "new": src}
    work = a.work or tempfile.mkdtemp(prefix="compare-runs-")
    os.makedirs(work, exist_ok=True)
    new_fields = set(a.new_field)
    failed = False
    for seed in a.seeds:
        outs = {}
        for tag, exe in (("old", a.old), ("new", a.new)):
            out = os.path.join(work, f"seed{seed}-{tag}.json")
            rc, err = run([os.path.abspath(exe), "--config", a.config, "--duration", str(a.duration),
                           "--seed", str(seed), "--quiet", "--summary", out], cwd[tag])
            if not os.path.exists(out):
                print(f"seed {seed}: {tag} wrote no summary (exit {rc}): {err.strip()[-300:]}")
                return 2
            outs[tag] = json.load(open(out))
        diffs = compare_summaries(outs["old"], outs["new"], new_fields)
        print(f"seed {seed}: {'identical' if not diffs else f'{len(diffs)} differences'}")
        for d in diffs:
            print(f"  {d}")
        failed |= bool(diffs)
    if a.campaign:
        tables = {}
        for tag, exe in (("old", a.old), ("new", a.new)):
            out = os.path.join(work, f"campaign-{tag}")
            rc, err = run([os.path.abspath(exe), "campaign", a.campaign, "--episodes", str(a.episodes),
                           "--quiet", "--out", out], cwd[tag])
            table = os.path.join(out, "episodes.csv")
            if not os.path.exists(table):
                print(f"campaign: {tag} wrote no table (exit {rc}): {err.strip()[-300:]}")
                return 2
            # The replay command names the binary that ran it: the same command either way.
            tables[tag] = open(table).read().replace(os.path.abspath(exe), "juggler").replace(
                cwd[tag], src)
        diffs = compare_tables(tables["old"], tables["new"], new_fields)
        print(f"campaign {os.path.basename(a.campaign)} ({a.episodes} episodes): "
              f"{'identical' if not diffs else f'{len(diffs)} differences'}")
        for d in diffs:
            print(f"  {d}")
        failed |= bool(diffs)
    print(f"outputs in {work}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The restitution edge in simulation: the lowest ball restitution (the table-tennis ball of
cfg/sim.yaml, whose effective restitution is its own: 2.7 g against the paddle's 0.8-1.4 kg) that
juggles 60 s, per arm set-up, beside the bound (2g - a) / (2g + a) the set-up's summary reports
(docs/posture.md). Each restitution runs SEEDS seeds; it "juggles" when every seed holds.

usage: restitution_edge.py JUGGLER SOURCE_DIR [--seeds N] [--duration S] [--lo E] [--hi E] [--step E]
                          [--only TEXT]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

SETUPS = [
    ("paper's start pose, old limits (iiwa7-paper)", ["robot.model=scenarios/robots/iiwa7-paper.yaml"]),
    ("paper's start pose, honest limits", ["robot.model=scenarios/robots/iiwa7-paper-honest.yaml"]),
    ("power posture, honest limits, plain IK", ["ik.stroke_synergy=false"]),
    ("power posture, honest limits, stroke synergy (shipped)", []),
    ("power posture, honest limits, stroke synergy and tilt lever", ["law.tilt_lever=true"]),
]


def run(juggler, config, sets, e, seed, duration, work):
    out = os.path.join(work, "s.json")
    if os.path.exists(out):
        os.remove(out)
    cmd = [juggler, "--config", config, "--duration", str(duration), "--quiet", "--seed", str(seed),
           "--summary", out, "--set", f"sim.ball.restitution={e}"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    with open(out) as f:
        return json.load(f)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("juggler")
    ap.add_argument("source_dir")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--lo", type=float, default=0.40)
    ap.add_argument("--hi", type=float, default=0.80)
    ap.add_argument("--step", type=float, default=0.025)
    ap.add_argument("--only", default="", help="only the set-ups whose name contains this")
    a = ap.parse_args()
    config = os.path.join(a.source_dir, "cfg", "sim.yaml")
    print("| arm set-up | bound (floor) | capacity a (m/s^2) | lowest restitution that juggles | "
          "highest that does not |")
    print("| --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as work:
        for name, sets in SETUPS:
            if a.only not in name:
                continue
            edge, below, floor, cap = None, None, None, None
            n = int(round((a.hi - a.lo) / a.step))
            for k in range(n, -1, -1):  # from the top down until one fails
                e = round(a.lo + k * a.step, 4)
                ok = True
                for seed in range(1, a.seeds + 1):
                    s = run(a.juggler, config, sets, e, seed, a.duration, work)
                    floor = s.get("restitution_floor", floor)
                    cap = s.get("stroke_acceleration_capacity_mps2", cap)
                    ok = ok and s.get("end_reason") is None
                    print(f"  {name}: e {e} seed {seed}: {s.get('end_reason')} "
                          f"({s.get('hits')} hits)", file=sys.stderr)
                if not ok:
                    below = e
                    break
                edge = e
            print(f"| {name} | {floor:.3f} | {cap:.2f} | {edge} | {below} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

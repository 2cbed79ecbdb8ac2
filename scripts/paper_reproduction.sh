#!/usr/bin/env bash
# The paper reproduced (issue 7, acceptance 7): runs every condition campaign in
# cfg/campaigns/paper-repro/ (or the ones named) and prints one table row per condition: survival
# time over the episodes (median, p10/p90, min/max), how many reach 60 s / 90 s / the cap, and the
# end reasons. docs/results.md, "The paper reproduced", has the measured table.
#
#   scripts/paper_reproduction.sh [-j JOBS] [--out DIR] [CONDITION ...]   (CONDITION: file stem)
#   scripts/paper_reproduction.sh --table DIR      (print the table of runs already in DIR)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
juggler="${JUGGLER:-$here/build/release/bin/juggler}"
jobs=2
out="$here/out/paper-repro"
table_only=0
conditions=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    -j) jobs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --table) table_only=1; out="$2"; shift 2 ;;
    *) conditions+=("$1"); shift ;;
  esac
done
if [[ ${#conditions[@]} -eq 0 ]]; then
  for f in "$here"/cfg/campaigns/paper-repro/*.yaml; do conditions+=("$(basename "$f" .yaml)"); done
fi

if [[ $table_only -eq 0 ]]; then
  mkdir -p "$out"
  for c in "${conditions[@]}"; do
    start=$(date +%s.%N)
    "$juggler" campaign "$here/cfg/campaigns/paper-repro/$c.yaml" -j "$jobs" --out "$out/$c" --quiet
    end=$(date +%s.%N)
    echo "$(echo "$end - $start" | bc) $(cut -d' ' -f1-3 /proc/loadavg)" > "$out/$c/wall.txt"
  done
fi

python3 - "$out" "${conditions[@]}" <<'PY'
import csv, math, os, sys
out, conds = sys.argv[1], sys.argv[2:]
def pct(v, p):  # nearest rank, as juggler campaign
    k = max(1, math.ceil(p * len(v))) - 1
    return v[min(k, len(v) - 1)]
print("| condition | n | median (s) | p10 / p90 (s) | min / max (s) | >= 60 s | >= 90 s | cap | end reasons | wall (s), load |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for c in conds:
    f = os.path.join(out, c, "episodes.csv")
    if not os.path.exists(f):
        print(f"| {c} | (not run) |"); continue
    rows = list(csv.DictReader(open(f)))
    t = sorted(float(r["time_to_end_s"]) for r in rows)
    cap = max(float(r["sim_time_s"]) for r in rows)
    reasons = {}
    for r in rows:
        reasons[r["end_reason"]] = reasons.get(r["end_reason"], 0) + 1
    wall = ""
    w = os.path.join(out, c, "wall.txt")
    if os.path.exists(w):
        parts = open(w).read().split()
        wall = f"{float(parts[0]):.0f}, {' '.join(parts[1:])}"
    capped = sum(1 for r in rows if r["end_reason"] == "none")
    print(f"| {c} | {len(t)} | {pct(t, 0.5):.1f} | {pct(t, 0.1):.1f} / {pct(t, 0.9):.1f} | "
          f"{t[0]:.1f} / {t[-1]:.1f} | {sum(x >= 60 for x in t)} | {sum(x >= 90 for x in t)} | "
          f"{capped} | {', '.join(f'{k} {v}' for k, v in sorted(reasons.items()))} | {wall} |")
PY

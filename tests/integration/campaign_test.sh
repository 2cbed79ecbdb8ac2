#!/usr/bin/env bash
# `juggler campaign` on one machine: the table and summary, an episode replayed alone from its
# command reproduces its summary, shards merge into the same bytes, a bad campaign file (or a
# `set:` of a drawn key) is one FILE:LINE error. Six 3 s episodes on 2 workers.
# usage: campaign_test.sh JUGGLER SOURCE_DIR WORK_DIR
set -u
juggler=$1; src=$2
. "$(dirname "$0")/lib.sh"
start_work "$3"
write_campaign "$work/c.yaml" cli-test 11
"$juggler" campaign "$work/c.yaml" --out "$work/local" --jobs 2 > "$work/local.txt" 2>&1
st=$?
[ $st -eq 0 ] || { echo "FAIL campaign exit $st"; cat "$work/local.txt"; fail=1; }
rows=$(($(wc -l < "$work/local/episodes.csv") - 1))
[ "$rows" -eq 6 ] || { echo "FAIL episodes.csv has $rows rows"; fail=1; }
grep -q "Wilson 95 % interval" "$work/local/summary.md" || { echo "FAIL summary.md lacks the success interval"; fail=1; }
grep -q "^juggler\|^/.*juggler --config" "$work/local/summary.md" || { echo "FAIL summary.md lacks replay commands"; fail=1; }

# Replay episode 2 alone from the table's command; its summary must equal the campaign's
# except for wall-clock figures.
cmd=$(python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); print(r[2]['command'])" "$work/local/episodes.csv")
eval "$cmd --quiet --summary '$work/replay.json'" > /dev/null 2>&1
strip() { grep -vE '"(wall_time_s|real_time_factor|core_step_ns_[a-z0-9]+)"' "$1"; }
if diff <(strip "$work/local/episodes/000002.json") <(strip "$work/replay.json") > "$work/replay.diff"; then
  echo "ok   replayed episode 2 alone: same summary"
else
  echo "FAIL replay differs:"; cat "$work/replay.diff"; fail=1
fi

# A breakdown script (scripts/campaign_reach.py, campaign_restitution.py) counts every episode
# once, in one of its BANDS rows, its successes agree with the table's, and it refuses a file
# that is not a campaign table (exit 2, naming the missing COLUMN).
check_breakdown() {  # NAME SCRIPT BANDS COLUMN
  local name=$1 script=$2 bands=$3 column=$4
  python3 "$src/scripts/$script" "$work/local/episodes.csv" > "$work/$name.txt" 2>&1
  python3 - "$work/local/episodes.csv" "$work/$name.txt" "$bands" <<'PY' && echo "ok   $name breakdown: every episode counted once" \
    || { echo "FAIL $name breakdown:"; cat "$work/$name.txt"; fail=1; }
import csv, re, sys
rows = list(csv.DictReader(open(sys.argv[1])))
bands = re.findall(r"^\| [^|]* \| (\d+) \| (\d+)", open(sys.argv[2]).read(), re.M)
assert len(bands) == int(sys.argv[3]), bands
assert sum(int(n) for n, _ in bands) == len(rows)
assert sum(int(s) for _, s in bands) == sum(r["success"] == "1" for r in rows)
PY
  python3 "$src/scripts/$script" "$work/c.yaml" > /dev/null 2> "$work/${name}_bad.txt"
  [ $? -eq 2 ] && grep -q "no $column column" "$work/${name}_bad.txt" && echo "ok   $name breakdown refuses a file that is not a table" \
    || { echo "FAIL $name breakdown accepted $work/c.yaml: $(cat "$work/${name}_bad.txt")"; fail=1; }
}
check_breakdown reach campaign_reach.py 3 start_position
check_breakdown restitution campaign_restitution.py 7 restitution_estimate
# The table carries the online restitution estimate (3 s episodes measure 3 bounces or more).
python3 -c 'import csv, math, sys; rows = list(csv.DictReader(open(sys.argv[1]))); sys.exit(0 if all(math.isfinite(float(r["restitution_estimate"])) for r in rows) else 1)' \
  "$work/local/episodes.csv" && echo "ok   the table has every episode's restitution estimate" \
  || { echo "FAIL episodes.csv lacks restitution estimates"; fail=1; }

"$juggler" campaign "$work/c.yaml" --out "$work/sharded" --jobs 2 --shard 1/2 --quiet || fail=1
"$juggler" campaign "$work/c.yaml" --out "$work/sharded" --jobs 2 --shard 2/2 --quiet || fail=1
"$juggler" campaign merge --out "$work/merged" "$work"/sharded/shard-* > /dev/null || fail=1
cmp "$work/local/episodes.csv" "$work/merged/episodes.csv" && cmp "$work/local/summary.md" "$work/merged/summary.md" \
  && echo "ok   two shards merge into the local run's bytes" || { echo "FAIL merged tables differ"; fail=1; }
"$juggler" campaign merge --out "$work/partial" "$work/sharded/shard-001-of-002" > /dev/null 2> "$work/partial.txt"
[ $? -ne 0 ] && grep -q "missing" "$work/partial.txt" && echo "ok   a missing shard is refused" || { echo "FAIL a partial merge was accepted"; fail=1; }

printf 'name: bad\nconfig: %s/cfg/sim.yaml\nepisodes: 2\nseed: 1\ndraw:\n  camera_rate: [60, 120]\n' "$src" > "$work/bad.yaml"
"$juggler" campaign "$work/bad.yaml" --out "$work/bad" > /dev/null 2> "$work/bad.txt"
st=$?
[ $st -eq 64 ] && grep -q "bad.yaml:6: draw.camera_rate" "$work/bad.txt" && echo "ok   bad campaign file: exit 64, FILE:LINE" \
  || { echo "FAIL bad campaign file: exit $st: $(cat "$work/bad.txt")"; fail=1; }

# A `set:` that writes a drawn key is refused before any episode runs (README "Campaigns").
printf 'name: clash\nconfig: %s/cfg/sim.yaml\nepisodes: 2\nseed: 1\nset:\n  - sim.ball.restitution=0.5\ndraw:\n  restitution: [0.8, 0.9]\n' "$src" > "$work/clash.yaml"
"$juggler" campaign "$work/clash.yaml" --out "$work/clash" > /dev/null 2> "$work/clash.txt"
st=$?
[ $st -eq 64 ] && grep -q "clash.yaml:6: set\[0\]: expected a key the episodes do not draw, got sim.ball.restitution=0.5" "$work/clash.txt" \
  && [ ! -e "$work/clash" ] && echo "ok   a set: of a drawn key: exit 64, FILE:LINE, nothing run" \
  || { echo "FAIL set: of a drawn key: exit $st: $(cat "$work/clash.txt")"; fail=1; }

[ $fail -eq 0 ] && echo "campaign_test: all checks passed"
exit $fail

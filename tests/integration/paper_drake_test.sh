#!/usr/bin/env bash
# The paper reproduced (issue 7, acceptance 7; docs/results.md): the paper's law under the paper's
# own known conditions (cfg/scenarios/paper-drake.yaml: Drake's limits, the plain pseudo-inverse,
# the 20 Hz zero-order hold, no armature, Drake's servo and step) drops the ball within about 3 s
# from the paper's start, where the same law on our plant (cfg/scenarios/paper.yaml) holds it
# for about 9.5 s. Three starts of the paper-repro campaigns (episodes 0-2, within 4 cm of the
# paper's start). Over all 20 measured starts: paper-drake drops in 2.5-3.4 s (5 others end in a
# tracking fault at 1.35 s), our plant holds 8.5-15.6 s (3 others drop at 0.6 s); those 8 outliers
# are not among the three starts used here.
# usage: paper_drake_test.sh JUGGLER SOURCE_DIR WORK_DIR
set -u
juggler=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail=0
field() { grep -o "\"$2\": [^,]*" "$1" | head -1 | sed 's/.*: //; s/"//g'; }
starts=("[1.04325,0.139727,1]" "[1.03619,0.175867,1]" "[1.04214,0.122949,1]")
seeds=(839983707 521330742 271014635)
for i in 0 1 2; do
  # paper-drake: measured 2.9-3.0 s, 2-3 hits for these starts (max 3.4 s over all 20).
  "$juggler" --config "$src/cfg/scenarios/paper-drake.yaml" --duration 10 --seed "${seeds[$i]}" \
    --set "sim.ball.start_position=${starts[$i]}" --quiet --summary "$work/drake$i.json" \
    > "$work/drake$i.txt" 2>&1
  st=$?; t=$(field "$work/drake$i.json" time_to_end_s); r=$(field "$work/drake$i.json" end_reason)
  h=$(field "$work/drake$i.json" hits)
  if [ $st -eq 1 ] && [ "$r" = dropped ] && awk -v t="$t" -v h="$h" 'BEGIN { exit !(t > 1.0 && t < 4.5 && h >= 1 && h <= 5) }'; then
    echo "ok   paper-drake start $i: dropped at $t s after $h hits"
  else
    echo "FAIL paper-drake start $i: exit $st, end_reason $r at $t s, $h hits (expected dropped in 1-4.5 s)"; fail=1
  fi
  # Our plant, the same law and starts: measured 9.5-9.6 s, 7 hits.
  "$juggler" --config "$src/cfg/scenarios/paper.yaml" --set law.mode=paper --duration 20 \
    --seed "${seeds[$i]}" --set "sim.ball.start_position=${starts[$i]}" --quiet \
    --summary "$work/base$i.json" > "$work/base$i.txt" 2>&1
  st=$?; t=$(field "$work/base$i.json" time_to_end_s); r=$(field "$work/base$i.json" end_reason)
  h=$(field "$work/base$i.json" hits)
  if [ $st -eq 1 ] && awk -v t="$t" -v h="$h" 'BEGIN { exit !(t > 7.0 && h >= 5) }'; then
    echo "ok   paper mode on our plant, start $i: $r at $t s after $h hits"
  else
    echo "FAIL paper mode on our plant, start $i: exit $st, end_reason $r at $t s, $h hits (expected > 7 s)"; fail=1
  fi
done
exit $fail

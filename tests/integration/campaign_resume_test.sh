#!/usr/bin/env bash
# `juggler campaign` survives Ctrl-C (README "Campaigns", "Interrupted and resumed"): a campaign
# interrupted after some episodes keeps every finished one, exits 130 with one line holding the
# command that resumes it, and that command runs only the missing episodes into tables
# byte-identical to an uninterrupted run's; a second signal stops the running episodes (not
# kept); --resume refuses a directory written by another campaign. Six 3 s episodes; ~15 s.
# usage: campaign_resume_test.sh JUGGLER SOURCE_DIR WORK_DIR
set -u
juggler=$1; src=$2
. "$(dirname "$0")/lib.sh"
start_work "$3"
write_campaign "$work/c.yaml" resume-test 11
"$juggler" campaign "$work/c.yaml" --out "$work/whole" --jobs 2 --quiet > /dev/null 2>&1 \
  || { echo "FAIL the uninterrupted campaign"; fail=1; }

# wait_lines FILE N: until FILE has N lines or more (at most 60 s).
wait_lines() {
  for _ in $(seq 1200); do
    [ -f "$1" ] && [ "$(wc -l < "$1")" -ge "$2" ] && return 0
    sleep 0.05
  done
  return 1
}

# interrupt_and_resume NAME JOBS SIGNAL COUNT: start the campaign, send SIGNAL COUNT times once
# an episode has finished, check what was kept, resume with the printed command, compare.
interrupt_and_resume() {
  local name=$1 jobs=$2 signal=$3 count=$4 dir="$work/$1"
  "$juggler" campaign "$work/c.yaml" --out "$dir" --jobs "$jobs" --quiet > "$work/$name.out" 2> "$work/$name.err" &
  local pid=$!
  wait_lines "$dir/finished.txt" 1 || echo "FAIL $name: no episode finished in 60 s"
  for _ in $(seq "$count"); do kill "-$signal" $pid; sleep 0.1; done
  wait $pid
  local st=$?
  local kept rows
  kept=$(wc -l < "$dir/finished.txt"); rows=$(($(wc -l < "$dir/episodes.csv") - 1))
  if [ $st -eq 130 ] && [ "$kept" -lt 6 ] && [ "$rows" -eq "$kept" ] && head -1 "$dir/summary.md" | grep -q "^\*\*Interrupted: $kept of 6 episodes finished" \
     && grep -q "interrupted: $kept of 6 episodes finished, kept in $dir/episodes.csv; resume with: " "$work/$name.err"; then
    echo "ok   $name: $signal x$count: exit 130, $kept of 6 episodes kept in the tables, one resume line"
  else
    echo "FAIL $name: exit $st, $kept journaled, $rows rows:"; cat "$work/$name.err"; fail=1
  fi
  if [ "$count" -eq 1 ]; then
    grep -q "interrupted: launching no more episodes, waiting for the $jobs running to finish" "$work/$name.err" \
      && echo "ok   $name: the first signal let the running episode finish" \
      || { echo "FAIL $name: no line about waiting for the running episodes"; cat "$work/$name.err"; fail=1; }
  fi
  if [ "$count" -ge 2 ]; then
    grep -q "stopping the [0-9]* running episodes" "$work/$name.err" \
      && echo "ok   $name: the second signal stopped the running episodes" \
      || { echo "FAIL $name: no line about stopping the running episodes"; cat "$work/$name.err"; fail=1; }
  fi
  local resume
  resume=$(sed -n 's/.*; resume with: //p' "$work/$name.err")
  resume=${resume/ --quiet/}  # for its line saying what it resumes
  eval "$resume" > "$work/$name.resume.out" 2> "$work/$name.resume.err"
  st=$?
  if [ $st -eq 0 ] && grep -q "resuming $dir: $kept of 6 episodes kept, running the other $((6 - kept))" "$work/$name.resume.err" \
     && [ "$(wc -l < "$dir/finished.txt")" -eq 6 ] && [ "$(cut -d' ' -f2 "$dir/finished.txt" | sort -u | wc -l)" -eq 6 ]; then
    echo "ok   $name: the printed command resumed, running only the $((6 - kept)) missing episodes"
  else
    echo "FAIL $name: resume exit $st:"; cat "$work/$name.resume.err"; fail=1
  fi
  cmp "$work/whole/episodes.csv" "$dir/episodes.csv" && cmp "$work/whole/summary.md" "$dir/summary.md" \
    && echo "ok   $name: episodes.csv and summary.md byte-identical to the uninterrupted run's" \
    || { echo "FAIL $name: the resumed tables differ"; fail=1; }
}
interrupt_and_resume sigint 1 INT 1
interrupt_and_resume sigterm2 2 TERM 2

# A kept episode whose summary is gone runs again; a complete directory resumes to the same bytes.
rm "$work/sigint/episodes/000000.json"
"$juggler" campaign "$work/c.yaml" --jobs 2 --resume "$work/sigint" > /dev/null 2> "$work/rerun.err"
st=$?
[ $st -eq 0 ] && grep -q "5 of 6 episodes kept, running the other 1" "$work/rerun.err" \
  && cmp -s "$work/whole/episodes.csv" "$work/sigint/episodes.csv" && cmp -s "$work/whole/summary.md" "$work/sigint/summary.md" \
  && echo "ok   an episode whose summary was deleted runs again on --resume; the tables stay the same" \
  || { echo "FAIL rerun of a deleted summary: exit $st: $(cat "$work/rerun.err")"; fail=1; }

# A directory of another campaign, or of none, is refused with one line, exit 64, nothing run.
check_refused() {  # NAME EXPECTED_TEXT ARGS...
  local name=$1 text=$2; shift 2
  "$juggler" campaign "$@" > /dev/null 2> "$work/$name.txt"
  local st=$?
  if [ $st -eq 64 ] && [ "$(wc -l < "$work/$name.txt")" -eq 1 ] && grep -q -- "$text" "$work/$name.txt"; then
    echo "ok   --resume refuses $name: $(cat "$work/$name.txt")"
  else
    echo "FAIL --resume accepted $name: exit $st: $(cat "$work/$name.txt")"; fail=1
  fi
}
before=$(stat -c %Y "$work/sigint/finished.txt")
check_refused "another episode count" "--resume $work/sigint: written with episodes=6, this command has episodes=8" \
  "$work/c.yaml" --episodes 8 --resume "$work/sigint"
check_refused "another duration" "written with duration_s=3, this command has duration_s=2" \
  "$work/c.yaml" --duration 2 --resume "$work/sigint"
write_campaign "$work/other.yaml" resume-test 12
cp "$work/other.yaml" "$work/c2.yaml"
check_refused "another campaign file" "written with campaign=$work/c.yaml, this command has campaign=$work/c2.yaml" \
  "$work/c2.yaml" --resume "$work/sigint"
cp "$work/c.yaml" "$work/c.yaml.orig"; cp "$work/other.yaml" "$work/c.yaml"
check_refused "an edited campaign file (another seed)" "written with campaign_digest=" "$work/c.yaml" --resume "$work/sigint"
cp "$work/c.yaml.orig" "$work/c.yaml"
check_refused "a directory without a run" "--resume $work/none: nothing to resume there" "$work/c.yaml" --resume "$work/none"
[ "$(stat -c %Y "$work/sigint/finished.txt")" = "$before" ] && [ ! -e "$work/none" ] \
  && echo "ok   a refused resume touches nothing" || { echo "FAIL a refused resume wrote into the directory"; fail=1; }

[ $fail -eq 0 ] && echo "campaign_resume_test: all checks passed"
exit $fail

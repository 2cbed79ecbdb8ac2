#!/usr/bin/env bash
# `juggler tune` survives Ctrl-C (README "Tuning the gains"): each generation writes progress.csv,
# best.yaml and state.txt (the whole CMA-ES state); a tune interrupted after a generation exits
# 130 with one line holding the command that resumes it, and that command continues from the
# state to the same result as an uninterrupted tune: tuned.yaml, best.yaml, state.txt (but its
# wall time), progress.csv (but its elapsed_s), validation.csv and the per-episode tables
# byte-identical, no episode run twice. A second interruption in the validation resumes as well;
# --resume refuses a tune of other options. Three generations of 4 on one 11 s episode (long
# enough for hits after the 10 s settle time, so the candidates' costs differ and the best moves);
# about 40 s on two cores.
# usage: tune_resume_test.sh JUGGLER SOURCE_DIR WORK_DIR
set -u
juggler=$1; src=$2
. "$(dirname "$0")/lib.sh"
start_work "$3"
cat > "$work/t.yaml" <<YAML
name: resume-test
campaign: $src/cfg/campaigns/paper-starts.yaml
seed: 5
train: {first: 0, episodes: 1, duration_s: 11, sets: [sim.plant.armature=false]}
validate: {first: 100, episodes: 2, duration_s: 2}
cmaes: {population: 4, generations: 3}
gains:
  Kp: {bounds: [1, 10], start: 2, scale: log}
  K_tilt_v: {bounds: [0, 0.2], start: 0.05}
YAML
"$juggler" tune "$work/t.yaml" --out "$work/whole" --jobs 2 --quiet > /dev/null 2>&1 \
  || { echo "FAIL the uninterrupted tune"; fail=1; }
grep -q "^generation=3$" "$work/whole/state.txt" && grep -q "^cmaes.cov=" "$work/whole/state.txt" \
  && grep -q "^cmaes.rng=" "$work/whole/state.txt" && grep -q "^  Kp: " "$work/whole/best.yaml" \
  && echo "ok   the tune writes its state and best gains" || { echo "FAIL no state.txt or best.yaml"; fail=1; }
# The comparison below means something only if the search moved: its best is off the start.
! grep -q "^  Kp: 2$" "$work/whole/tuned.yaml" && echo "ok   the search moved the best gains off the start" \
  || { echo "FAIL the tuned gains are the start's: $(cat "$work/whole/progress.csv")"; fail=1; }

# wait_for FILE PATTERN: until FILE holds a line matching PATTERN (at most 120 s).
wait_for() {
  for _ in $(seq 2400); do
    grep -q "$2" "$1" 2> /dev/null && return 0
    sleep 0.05
  done
  return 1
}
run_and_interrupt() {  # NAME FILE PATTERN ARGS...: run until FILE matches PATTERN, then SIGINT
  local name=$1 file=$2 pattern=$3; shift 3
  "$juggler" tune "$work/t.yaml" "$@" > "$work/$name.out" 2> "$work/$name.err" &
  local pid=$!
  wait_for "$file" "$pattern" || echo "FAIL $name: $file never matched $pattern"
  kill -INT $pid
  wait $pid
}

# Interrupted in generation 2 (after generation 1's state is written).
run_and_interrupt first "$work/part/state.txt" "^generation=1$" --out "$work/part" --jobs 2 --quiet
st=$?
gen=$(sed -n 's/^generation=//p' "$work/part/state.txt")
if [ $st -eq 130 ] && [ "$gen" -ge 1 ] && [ "$gen" -lt 3 ] \
   && grep -q "juggler tune: interrupted in generation $((gen + 1))/3: its finished episodes are kept, the search as of generation $gen in $work/part/state.txt; resume with: " "$work/first.err"; then
  echo "ok   interrupted in generation $((gen + 1)): exit 130, the state of generation $gen, one resume line"
else
  echo "FAIL interrupted tune: exit $st, state generation $gen:"; cat "$work/first.err"; fail=1
fi
[ ! -e "$work/part/tuned.yaml" ] && echo "ok   an interrupted tune writes no tuned.yaml" || { echo "FAIL tuned.yaml after an interrupt"; fail=1; }

# The printed command, interrupted again once the validation has begun, then resumed to the end.
resume=$(sed -n 's/.*; resume with: //p' "$work/first.err")
resume=${resume/ --quiet/}
eval "set -- $resume"  # its words, so that $! is the juggler itself, not a shell
"$@" > "$work/second.out" 2> "$work/second.err" &
pid=$!
wait_for "$work/part/finished.txt" " validate-c" || echo "FAIL the resumed tune never reached the validation"
kill -INT $pid
wait $pid
st=$?
if [ $st -eq 130 ] && grep -q "resuming $work/part after generation $gen of 3" "$work/second.err" \
   && grep -q "interrupted in validation" "$work/second.err"; then
  echo "ok   resumed after generation $gen, interrupted again in the validation: exit 130"
else
  echo "FAIL second run: exit $st:"; cat "$work/second.err"; fail=1
fi
resume=$(sed -n 's/.*; resume with: //p' "$work/second.err")
eval "$resume" > "$work/third.out" 2> "$work/third.err"
st=$?
[ $st -eq 0 ] && grep -q "resuming $work/part after generation 3 of 3" "$work/third.err" \
  && echo "ok   resumed after generation 3: finished" || { echo "FAIL third run: exit $st:"; cat "$work/third.err"; fail=1; }

same=1
for f in tuned.yaml best.yaml start.yaml validation.csv validate-start/episodes.csv validate-tuned/episodes.csv validate-shipped/episodes.csv; do
  cmp -s "$work/whole/$f" "$work/part/$f" || { echo "FAIL $f differs from the uninterrupted tune's"; same=0; fail=1; }
done
cmp -s <(cut -d, -f1-7,9- "$work/whole/progress.csv") <(cut -d, -f1-7,9- "$work/part/progress.csv") \
  || { echo "FAIL progress.csv differs (elapsed_s aside)"; same=0; fail=1; }
cmp -s <(grep -v '^elapsed_s=' "$work/whole/state.txt") <(grep -v '^elapsed_s=' "$work/part/state.txt") \
  || { echo "FAIL state.txt differs (elapsed_s aside)"; same=0; fail=1; }
[ $same -eq 1 ] && echo "ok   resumed twice: tuned.yaml, best.yaml, state.txt, progress.csv and the tables as the uninterrupted tune's"
# Every episode ran once: the journal holds as many distinct episodes as the uninterrupted one.
n_whole=$(wc -l < "$work/whole/finished.txt"); n_part=$(wc -l < "$work/part/finished.txt")
n_distinct=$(cut -d' ' -f2 "$work/part/finished.txt" | sort -u | wc -l)
[ "$n_part" -eq "$n_whole" ] && [ "$n_distinct" -eq "$n_part" ] \
  && echo "ok   no episode ran twice ($n_part episodes)" || { echo "FAIL $n_part episodes journaled ($n_distinct distinct), $n_whole uninterrupted"; fail=1; }

# Another seed or generation count is refused with one line, exit 64.
for opt in "--seed 6:seed=5, this command has seed=6" "--generations 4:generations=3, this command has generations=4"; do
  "$juggler" tune "$work/t.yaml" ${opt%%:*} --resume "$work/part" > /dev/null 2> "$work/refused.txt"
  st=$?
  [ $st -eq 64 ] && [ "$(wc -l < "$work/refused.txt")" -eq 1 ] && grep -q "juggler tune: --resume $work/part: written with ${opt#*:}" "$work/refused.txt" \
    && echo "ok   --resume refuses ${opt%%:*}: $(cat "$work/refused.txt")" || { echo "FAIL ${opt%%:*}: exit $st: $(cat "$work/refused.txt")"; fail=1; }
done

[ $fail -eq 0 ] && echo "tune_resume_test: all checks passed"
exit $fail

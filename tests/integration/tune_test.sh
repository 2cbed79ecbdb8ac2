#!/usr/bin/env bash
# `juggler tune` end to end, tiny: two 2 s training episodes, one generation of 4, two held-out
# episodes on the full plant. The fragment and the tables are written, the fragment loads with
# --check-config and chains with base:, the same file and seed give the same result, and bad tune
# files are one FILE:LINE error each (exit 64). About 20 s on two cores.
# usage: tune_test.sh JUGGLER SOURCE_DIR WORK_DIR
set -u
juggler=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail=0
tune_file() {  # tune_file NAME GAINS [VALIDATE_FIRST]
  cat > "$work/$1.yaml" <<YAML
name: $1
campaign: $src/cfg/campaigns/paper-starts.yaml
seed: 5
train: {first: 0, episodes: 2, duration_s: 2, sets: [sim.plant.armature=false]}
validate: {first: ${3:-100}, episodes: 2, duration_s: 2}
cmaes: {population: 4, generations: 1}
gains:
$2
YAML
}
tune_file tiny "  Kp: {bounds: [1, 10], start: 2, scale: log}
  K_tilt_v: {bounds: [0, 0.2], start: 0.05}"
"$juggler" tune "$work/tiny.yaml" --out "$work/a" --jobs 2 > "$work/a.txt" 2>&1
st=$?
[ $st -eq 0 ] || { echo "FAIL tune exit $st"; cat "$work/a.txt"; fail=1; }
for f in tuned.yaml start.yaml progress.csv validation.csv validation.md validate-tuned/episodes.csv; do
  [ -s "$work/a/$f" ] || { echo "FAIL $f missing"; fail=1; }
done
grep -q "generation 1/1" "$work/a.txt" || { echo "FAIL no progress line"; fail=1; }
[ "$(wc -l < "$work/a/progress.csv")" -eq 3 ] || { echo "FAIL progress.csv: expected the header and generations 0 and 1"; fail=1; }
for row in start tuned shipped; do
  grep -q "^$row,2," "$work/a/validation.csv" || { echo "FAIL validation.csv lacks the $row row on 2 episodes"; fail=1; }
  grep -q "^| $row | [0-9]/2 = " "$work/a/validation.md" || { echo "FAIL validation.md lacks the $row row"; fail=1; }
done
grep -q "Wilson 95 %" "$work/a/validation.md" || { echo "FAIL validation.md lacks the interval"; fail=1; }
grep -q "^  Kp: " "$work/a/tuned.yaml" && grep -q "^law:" "$work/a/tuned.yaml" || { echo "FAIL tuned.yaml lacks law.Kp"; fail=1; }
"$juggler" --check-config "$work/a/tuned.yaml" > "$work/check.txt" 2>&1 \
  && echo "ok   tuned.yaml passes --check-config" || { echo "FAIL --check-config: $(cat "$work/check.txt")"; fail=1; }
printf 'base: a/tuned.yaml\nlaw:\n  Kz: 3.0\n' > "$work/chained.yaml"
"$juggler" --check-config "$work/chained.yaml" > /dev/null 2>&1 \
  && echo "ok   a config chains tuned.yaml with base:" || { echo "FAIL chaining tuned.yaml"; fail=1; }

"$juggler" tune "$work/tiny.yaml" --out "$work/b" --jobs 1 --quiet > /dev/null 2>&1 || fail=1
cut -d, -f1-7,9- "$work/a/progress.csv" > "$work/a.p"; cut -d, -f1-7,9- "$work/b/progress.csv" > "$work/b.p"
cmp -s "$work/a/tuned.yaml" "$work/b/tuned.yaml" && cmp -s "$work/a.p" "$work/b.p" \
  && cmp -s "$work/a/validation.csv" "$work/b/validation.csv" \
  && echo "ok   same file and seed: same search and tables" || { echo "FAIL the rerun differs"; fail=1; }

bad() {  # bad NAME EXPECTED_TEXT
  "$juggler" tune "$work/$1.yaml" --out "$work/out-$1" > /dev/null 2> "$work/$1.txt"
  local s=$?
  if [ $s -eq 64 ] && grep -q "$2" "$work/$1.txt" && [ ! -e "$work/out-$1" ]; then
    echo "ok   $1: exit 64, $(head -c 150 "$work/$1.txt")"
  else
    echo "FAIL $1: exit $s: $(cat "$work/$1.txt")"; fail=1
  fi
}
tune_file unknown "  Kq: {bounds: [1, 10], start: 2}"
bad unknown "unknown.yaml:[0-9]*: gains.Kq: .*unknown key"
tune_file inverted "  Kp: {bounds: [10, 1], start: 2}"
bad inverted "inverted.yaml:[0-9]*: gains.Kp.bounds: expected \[lo, hi\] with lo < hi"
tune_file outside "  Kp: {bounds: [1, 10], start: 20}"
bad outside "outside.yaml:[0-9]*: gains.Kp.start: expected a number in the bounds"
tune_file overlap "  Kp: {bounds: [1, 10], start: 2}" 1
bad overlap "overlap.yaml:[0-9]*: validate: expected held-out episodes disjoint"
tune_file notgain "  sim.ball.mass_kg: {bounds: [0.001, 0.1], start: 0.01}"
bad notgain "notgain.yaml:[0-9]*: gains.sim.ball.mass_kg: expected a gain of law or estimator"
tune_file nonnumeric "  mode: {bounds: [0, 1], start: 0}"
bad nonnumeric "nonnumeric.yaml:[0-9]*: gains.mode: not a tunable gain"
tune_file logzero "  K_tilt_v: {bounds: [0, 0.2], start: 0.05, scale: log}"
bad logzero "logzero.yaml:[0-9]*: gains.K_tilt_v.bounds: expected lo > 0"

[ $fail -eq 0 ] && echo "tune_test: all checks passed"
exit $fail

#!/usr/bin/env bash
# What counts as juggling, on the real binary and plant: a carried tennis ball (the arm without
# joint armature) and a dribble at a poor-sensing corner end the run like a drop (exit 1,
# end_reason in the summary), and neither passes as juggling; the same tennis ball on the shipped
# arm, whose restitution the estimator measures, is juggled. The ball's restitution is 0.75: at
# 0.7 (0.58 as the estimator measures it, under the home posture's floor of 0.665, issue 19) it
# held only while the configured radius made the law aim 17 mm high and read the restitution low;
# with the radius measured its flights sink to 0.42 m and it stalls (docs/results.md, "Issue 19:
# the ball's radius online"); a start beyond the paddle rim's
# reach is refused as unreachable.
# The same checks and bounds run against either engine (ENGINE: simbody, the default, or mujoco).
# usage: verdict_test.sh JUGGLER SOURCE_DIR WORK_DIR [ENGINE]
set -u
juggler=$1; src=$2; work=$3; engine=${4:-simbody}
rm -rf "$work"; mkdir -p "$work"
fail=0
field() { grep -o "\"$2\": [^,]*" "$1" | head -1 | sed 's/.*: //; s/"//g'; }
not_juggling() {  # NAME JSON STATUS
  local reason; reason=$(field "$2" end_reason)
  if [ "$3" != 1 ]; then echo "FAIL $1: exit $3, expected 1"; fail=1; fi
  case "$reason" in
    carried|stalled|dropped) echo "ok   $1: end_reason $reason at $(field "$2" time_to_end_s) s, $(field "$2" hits) hits" ;;
    *) echo "FAIL $1: end_reason $reason"; fail=1 ;;
  esac
}

run() { "$juggler" --set sim.engine="$engine" "$@"; }
echo "engine $engine"

run --config "$src/cfg/sim.yaml" --duration 30 --quiet --summary "$work/tennis.json" \
  --set sim.ball.mass_kg=0.058 --set sim.ball.radius_m=0.033 --set sim.ball.restitution=0.75 \
  > "$work/tennis.txt" 2>&1
st=$?
# With the shipped armature and the online restitution estimate the tennis ball is juggled: the
# verdict must then say so, and only because every flight after the settle time rose.
if [ $st -eq 0 ] && grep -q '"end_reason": null' "$work/tennis.json"; then
  hits=$(field "$work/tennis.json" hits); apex=$(field "$work/tennis.json" apex_height_mean_m)
  if awk -v h="$hits" -v a="$apex" 'BEGIN { exit !(h >= 40 && a > 0.45 && a < 0.55) }'; then
    echo "ok   tennis ball with armature: juggled, $hits hits, apex $apex m"
  else
    echo "FAIL tennis ball with armature: exit 0 but $hits hits, apex $apex m"; fail=1
  fi
else
  echo "FAIL tennis ball with armature: exit $st, end_reason $(field "$work/tennis.json" end_reason)"; fail=1
fi
# The joint armature keeps the ball from knocking the arm about (264 % of the speed limit without).
ratio=$(field "$work/tennis.json" max_measured_joint_velocity_ratio)
awk -v r="$ratio" 'BEGIN { exit !(r < 1.5) }' && echo "ok   tennis ball with armature: measured joint speed peak $ratio of the limit" \
  || { echo "FAIL tennis ball knocks the arm to $ratio of its speed limit"; fail=1; }

# The arm as it was, without armature: the paddle rises under the tennis ball and carries it.
grep -v armature_kgm2 "$src/cfg/robots/iiwa7.yaml" > "$work/iiwa7-no-armature.yaml"
run --config "$src/cfg/sim.yaml" --duration 30 --quiet --summary "$work/carry.json" \
  --set robot.model="$work/iiwa7-no-armature.yaml" \
  --set sim.ball.mass_kg=0.058 --set sim.ball.radius_m=0.033 --set sim.ball.restitution=0.75 \
  > "$work/carry.txt" 2>&1
st=$?
not_juggling "tennis-ball carry without armature" "$work/carry.json" $st
[ "$(field "$work/carry.json" end_reason)" = carried ] || { echo "FAIL the carry is not called carried"; fail=1; }
grep -q "CARRIED" "$work/carry.txt" || { echo "FAIL the text summary does not say CARRIED"; fail=1; }

run --config "$src/cfg/sim.yaml" --duration 30 --quiet --seed 78 --summary "$work/chatter.json" \
  --set sim.camera.rate_hz=30 --set sim.camera.latency_s=0.06 --set sim.camera.noise_m=0.005 \
  --set sim.camera.dropout_probability=0.1 --set sim.ball.restitution=0.7 > "$work/chatter.txt" 2>&1
not_juggling "chatter corner" "$work/chatter.json" $?

run --config "$src/cfg/sim.yaml" --duration 12 --quiet --summary "$work/ok.json" > /dev/null 2>&1
st=$?
[ $st -eq 0 ] || { echo "FAIL default juggle: exit $st"; fail=1; }
grep -q '"end_reason": null' "$work/ok.json" || { echo "FAIL default juggle has an end_reason"; fail=1; }

# A start beyond the paddle rim's reach from the base axis (1.40 m: beyond it at any height of
# the iiwa 7's paddle) is refused with one line and ends as unreachable, not as a drop.
run --config "$src/cfg/sim.yaml" --duration 3 --quiet --summary "$work/far.json" \
  --set 'sim.ball.start_position=[1.40,0.0,1.0]' > "$work/far.txt" 2> "$work/far.err"
st=$?
reason=$(field "$work/far.json" end_reason)
if [ $st -eq 1 ] && [ "$reason" = unreachable ] && [ "$(grep -c 'unreachable ball: predicted to land 1.4' "$work/far.err")" = 1 ] \
  && grep -q UNREACHABLE "$work/far.txt"; then
  echo "ok   start beyond the rim's reach: refused, $(cat "$work/far.err" | grep unreachable)"
else
  echo "FAIL start beyond the rim's reach: exit $st, end_reason $reason"; cat "$work/far.err"; fail=1
fi

[ $fail -eq 0 ] && echo "verdict_test: all checks passed"
exit $fail

#!/usr/bin/env bash
# The `juggler` binary as a user runs it: summary JSON fields, CSV and plot, exit statuses.
# usage: cli_test.sh JUGGLER SOURCE_DIR WORK_DIR
set -u
juggler=$1; src=$2
. "$(dirname "$0")/lib.sh"
start_work "$3"

"$juggler" --config "$src/cfg/sim.yaml" --duration 3 --quiet --summary "$work/s.json" --log "$work/log" > "$work/out.txt" 2> "$work/err.txt"
check "short run exits 0" 0 $?
for key in sim_time_s wall_time_s real_time_factor hits dropped time_to_drop_s apex_height_mean_m \
           apex_height_std_m lateral_rms_m lateral_max_m max_joint_velocity_ratio limit_violations \
           core_step_ns_median core_step_ns_p99 core_step_ns_max rt_heap_allocations faults; do
  grep -q "\"$key\":" "$work/s.json" || { echo "FAIL summary lacks $key"; fail=1; }
done
grep -q '"dropped": false' "$work/s.json" || { echo "FAIL summary says dropped"; fail=1; }
grep -q '"time_to_drop_s": null' "$work/s.json" || { echo "FAIL time_to_drop_s not null"; fail=1; }
grep -q '"rt_heap_allocations": 0' "$work/s.json" || { echo "FAIL heap allocations in the loop"; fail=1; }
[ -s "$work/log/juggle.png" ] && head -c 8 "$work/log/juggle.png" | grep -q PNG || { echo "FAIL no PNG plot"; fail=1; }
rows=$(wc -l < "$work/log/telemetry.csv")
[ "$rows" -ge 3000 ] || { echo "FAIL telemetry has $rows rows, expected >= 3001"; fail=1; }
grep -q "Juggling held" "$work/out.txt" || { echo "FAIL no human summary"; fail=1; }

"$juggler" --config "$src/cfg/sim.yaml" --duration 3 --quiet --set 'sim.ball.start_position=[1.9, 0.0, 1.0]' --summary "$work/drop.json" > /dev/null 2>&1
check "a ball out of reach is a drop: exit 1" 1 $?
grep -q '"dropped": true' "$work/drop.json" || { echo "FAIL drop not in summary"; fail=1; }

"$juggler" --config "$src/cfg/sim.yaml" --duration 3 --quiet --set supervisor.max_tracking_error_rad=0.000001 --set "sim.ball.start_position=[1.05, 0.15, 1.5]" --summary "$work/fault.json" > "$work/fault.txt" 2> /dev/null
check "a fault ends in HOLD then STOP: exit 2" 2 $?
head -n 1 "$work/fault.txt" | grep -q "^STOPPED on a fault after" ||
  { echo "FAIL the headline of a run stopped on a fault: $(head -n 1 "$work/fault.txt")"; fail=1; }
grep -q '"tracking_error": [1-9]' "$work/fault.json" || { echo "FAIL tracking_error not counted"; fail=1; }
grep -q '"final_mode": "STOP"' "$work/fault.json" || { echo "FAIL did not reach STOP"; fail=1; }

"$juggler" --config "$src/cfg/sim.yaml" --duration 600 --quiet --summary "$work/int.json" > /dev/null 2>&1 &
pid=$!
sleep 1
kill -INT $pid
wait $pid
check "Ctrl-C ends the run with its summary: exit 130" 130 $?
grep -q '"interrupted": true' "$work/int.json" || { echo "FAIL interrupted run wrote no summary"; fail=1; }

"$juggler" --bogus > /dev/null 2>&1
check "unknown flag: exit 64" 64 $?
"$juggler" > /dev/null 2>&1
check "no config: exit 64" 64 $?
"$juggler" --config "$work/none.yaml" > /dev/null 2>&1
check "missing config file: exit 64" 64 $?
"$juggler" --config "$src/cfg/sim.yaml" --set law.Kp=fast > /dev/null 2> "$work/set.txt"
check "bad --set: exit 64" 64 $?
[ "$(wc -l < "$work/set.txt")" -eq 1 ] || { echo "FAIL bad --set printed more than one line"; fail=1; }
"$juggler" --help > "$work/help.txt" 2>&1
check "--help: exit 0" 0 $?
for sub in replay campaign tune; do
  grep -q "juggler $sub " "$work/help.txt" || { echo "FAIL --help does not name the $sub subcommand"; fail=1; }
done
"$juggler" --config "$src/cfg/sim.yaml" --seed -3 --duration 1 > /dev/null 2> "$work/seed.txt"
check "--seed -3: exit 64" 64 $?
grep -q "must be a whole number >= 0, got -3" "$work/seed.txt" || { echo "FAIL --seed -3: $(cat "$work/seed.txt")"; fail=1; }
"$juggler" --config "$src/cfg/sim.yaml" --mode fly --duration 1 > /dev/null 2> "$work/mode.txt"
check "--mode fly: exit 64" 64 $?
grep -q "^juggler: --mode: expected one of juggle, hold, home, got fly" "$work/mode.txt" ||
  { echo "FAIL --mode fly: $(cat "$work/mode.txt")"; fail=1; }
"$juggler" --config "$src/cfg/sim.yaml" --mode hold --duration 1 --quiet --summary "$work/hold.json" > "$work/hold.out" 2>&1
check "--mode hold: exit 0" 0 $?
grep -q '"run_mode": "hold"' "$work/hold.json" || { echo "FAIL --mode hold: no run_mode hold in the summary"; fail=1; }
"$juggler" --config "$src/cfg/sim.yaml" --mode home --set control.mode=hold --duration 1 --quiet --summary "$work/home.json" > /dev/null 2>&1
check "--mode home over control.mode=hold: exit 0" 0 $?
grep -q '"run_mode": "home"' "$work/home.json" || { echo "FAIL --mode does not override control.mode"; fail=1; }
"$juggler" campaign "$src/cfg/campaigns/hard.yaml" --jobs 0 > /dev/null 2> "$work/jobs.txt"
check "campaign --jobs 0: exit 64" 64 $?
grep -q "must be a whole number >= 1, got 0" "$work/jobs.txt" || { echo "FAIL --jobs 0: $(cat "$work/jobs.txt")"; fail=1; }
grep -q "e+308\|e308" "$work/jobs.txt" && { echo "FAIL --jobs 0 prints a range to 1.8e308"; fail=1; }
printf 'name: badset\nconfig: %s/cfg/sim.yaml\nepisodes: 2\nseed: 1\nset:\n  - law.Kp=2\n  - law.Kp=fast\n' "$src" > "$work/badset.yaml"
"$juggler" campaign "$work/badset.yaml" --out "$work/badset" --quiet > /dev/null 2> "$work/badset.txt"
check "campaign with a bad set: entry: exit 64" 64 $?
grep -q 'badset.yaml:7: set\[1\]: law.Kp: expected a number >= 0, got fast' "$work/badset.txt" ||
  { echo "FAIL a bad set: entry is not named by its file and line: $(cat "$work/badset.txt")"; fail=1; }
"$juggler" --check-config "$src/cfg/scenarios/paper.yaml" > /dev/null 2>&1
check "--check-config paper.yaml: exit 0" 0 $?
# A network interface this machine lacks: a warning naming the key, exit 0 (a config is often
# checked on another machine than the one it runs on; configure fails on it).
"$juggler" --check-config "$src/cfg/lab.yaml" --set lab.dds.interface=nosuchnic0 > "$work/nic.out" 2> "$work/nic.txt"
check "--check-config with a missing interface: exit 0" 0 $?
grep -q "^juggler: warning: lab.dds.interface: network interface nosuchnic0 does not exist on this machine" "$work/nic.txt" ||
  { echo "FAIL no warning for a missing interface: $(cat "$work/nic.txt")"; fail=1; }
grep -q "lab.yaml: ok" "$work/nic.out" || { echo "FAIL --check-config lab.yaml: $(cat "$work/nic.out")"; fail=1; }
"$juggler" --check-config "$src/cfg/hil-dds.yaml" > /dev/null 2> "$work/lo.txt"
grep -q "warning" "$work/lo.txt" && { echo "FAIL a warning for lo, which exists: $(cat "$work/lo.txt")"; fail=1; }

[ $fail -eq 0 ] && echo "cli_test: all checks passed"
exit $fail

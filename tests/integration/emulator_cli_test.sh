#!/usr/bin/env bash
# `juggler-emulator` as a user runs it (issue 15, the small ones): --check-config with a file as
# juggler's (or bare, with --config), a start-up line naming where it serves and whom it expects,
# and a text summary that says "never" for what never happened and prints counters as whole numbers.
# usage: emulator_cli_test.sh EMULATOR SOURCE_DIR WORK_DIR
set -u
emulator=$1; src=$2
. "$(dirname "$0")/lib.sh"
start_work "$3"

"$emulator" --check-config "$src/cfg/emulator.yaml" > "$work/check.txt" 2>&1
check "--check-config FILE: exit 0" 0 $?
grep -q "emulator.yaml: ok" "$work/check.txt" || { echo "FAIL --check-config FILE: $(cat "$work/check.txt")"; fail=1; }
"$emulator" --check-config "$src/cfg/emulator.yaml" --set dds.interface=nosuchnic0 > /dev/null 2> "$work/nic.txt"
check "--check-config with a missing interface: exit 0" 0 $?
grep -q "^juggler-emulator: warning: dds.interface: network interface nosuchnic0 does not exist on this machine" "$work/nic.txt" ||
  { echo "FAIL no warning for a missing interface: $(cat "$work/nic.txt")"; fail=1; }
"$emulator" --config "$src/cfg/emulator.yaml" --check-config > /dev/null 2>&1
check "--config FILE --check-config: exit 0" 0 $?
"$emulator" --check-config "$src/cfg/emulator.yaml" --config "$src/cfg/emulator-vcan.yaml" > /dev/null 2> "$work/both.txt"
check "--check-config and --config naming two files: exit 64" 64 $?
"$emulator" > /dev/null 2>&1
check "neither --config nor --check-config: exit 64" 64 $?

# 0.5 s with no client: no commanding, no ball released; ports of its own, nothing published.
port=$(( 40000 + RANDOM % 20000 ))
"$emulator" --config "$src/cfg/emulator.yaml" --duration 0.5 --set "fri.port=$port" \
  --set "fri.client_port=$(( port + 1 ))" --set dds.enabled=false --set realtime.mode=off \
  > "$work/out.txt" 2> "$work/err.txt"
check "0.5 s without a client: exit 0" 0 $?
head -n 1 "$work/err.txt" | grep -q "^juggler-emulator: FRI from 127.0.0.1:$port to the client at 127.0.0.1:$(( port + 1 )) every 1 ms, plant simbody" ||
  { echo "FAIL start-up line: $(head -n 1 "$work/err.txt")"; fail=1; }
grep -q "(first at never)" "$work/out.txt" || { echo "FAIL first COMMANDING_ACTIVE not 'never'"; fail=1; }
grep -q "ball released at      never" "$work/out.txt" || { echo "FAIL ball release not 'never'"; fail=1; }
grep -q -- "-1.000" "$work/out.txt" && { echo "FAIL the summary prints -1.000"; fail=1; }
# counters (the indented name/value lines after the fixed ones) as whole numbers
grep -E "^  fri_[a-z_]+ +[0-9]+\.000$" "$work/out.txt" && { echo "FAIL a counter printed with decimals"; fail=1; }
grep -qE "^  fri_[a-z_]+ +[0-9]+$" "$work/out.txt" || { echo "FAIL no counter in the summary"; cat "$work/out.txt"; fail=1; }

[ $fail -eq 0 ] && echo "emulator_cli_test: all checks passed"
exit $fail

#!/usr/bin/env bash
# `juggler --config cfg/hil-vcan.yaml` on a machine without the interface (this one: no CAN at
# all) fails configure with the one line the issue names, and exit 2; the emulator the same way.
# The down and non-CAN cases run in the VM (vm.configure_errors).
set -u
juggler=$1 emulator=$2 src=$3
fail=0
out=$("$juggler" --config "$src/cfg/hil-vcan.yaml" --duration 1 --quiet 2>&1 >/dev/null); rc=$?
[ "$out" = "juggler: hil: configure failed: vcan0: no such interface" ] && [ $rc -eq 2 ] ||
  { echo "FAIL juggler: exit $rc, got: $out"; fail=1; }
out=$("$juggler" --config "$src/cfg/hil-vcan.yaml" --duration 1 --quiet --set hil.can.interface=lo 2>&1 >/dev/null); rc=$?
[ "$out" = "juggler: hil: configure failed: lo: not a CAN interface" ] && [ $rc -eq 2 ] ||
  { echo "FAIL juggler on lo: exit $rc, got: $out"; fail=1; }
out=$("$emulator" --config "$src/cfg/emulator-vcan.yaml" --duration 1 --quiet 2>&1 >/dev/null); rc=$?
[ "$out" = "juggler-emulator: vcan0: no such interface" ] && [ $rc -eq 2 ] ||
  { echo "FAIL emulator: exit $rc, got: $out"; fail=1; }
for c in hil-vcan lab-can; do
  "$juggler" --check-config "$src/cfg/$c.yaml" > /dev/null || { echo "FAIL --check-config $c"; fail=1; }
done
"$emulator" --config "$src/cfg/emulator-vcan.yaml" --check-config > /dev/null || { echo "FAIL emulator --check-config"; fail=1; }
[ $fail -eq 0 ] && echo "can_hil_configure_test: PASS"
exit $fail

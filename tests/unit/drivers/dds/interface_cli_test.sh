#!/usr/bin/env bash
# interface_cli_test.sh JUGGLER EMULATOR SOURCE_DIR: the DDS interface and tracker-id keys through
# the real binaries.
#  - a config whose Cyclone XML has no interface placeholder: --check-config exits 64 with one
#    line naming the key and the file;
#  - an interface this machine lacks: --check-config passes (a config is often checked on
#    another machine), a run fails at configure with one line naming it, exit 2;
#  - tracker_ids: a repeated id is refused naming the item; the juggler has no tracker_id (the
#    publisher's key) and the emulator no tracker_ids (the reader's).
set -u
juggler=$1
emulator=$2
src=$3
fixtures="$src/tests/unit/drivers/dds/fixtures"
err=$(mktemp)
out=$(mktemp)
trap 'rm -f "$err" "$out"' EXIT
failed=0

fail() {
  echo "FAIL: $*" >&2
  echo "  stderr was:" >&2
  sed 's/^/    /' "$err" >&2
  failed=1
}

# expect STATUS STDERR_PATTERN -- COMMAND...: the status, one stderr line matching the pattern
# (or, with pattern "", no stderr at all).
expect() {
  local want=$1 pattern=$2
  shift 3
  "$@" >"$out" 2>"$err"
  local status=$?
  if [[ $status -ne $want ]]; then
    fail "$* exited $status, expected $want"
    return
  fi
  local lines
  lines=$(wc -l <"$err")
  if [[ -z $pattern ]]; then
    [[ $lines -eq 0 ]] || fail "$* wrote to stderr"
    return
  fi
  if [[ $lines -ne 1 ]]; then
    fail "$* wrote $lines lines to stderr, expected one"
    return
  fi
  grep -qE -- "$pattern" "$err" || fail "$* stderr does not match: $pattern"
}

expect 64 "no_placeholder.yaml:6: hil\.dds\.interface: expected a Cyclone XML with the placeholder \\\$\{JUGGLER_DDS_INTERFACE\} where the interface eth1 goes, got .*/fixtures/no_placeholder\.xml without one$" \
  -- "$juggler" --check-config "$fixtures/no_placeholder.yaml"

expect 0 "^juggler: warning: hil\.dds\.interface: network interface nosuch0 does not exist on this machine \(fine if the config is for another machine; a run here fails at configure\)$" \
  -- "$juggler" --check-config "$src/cfg/hil-dds.yaml" --set hil.dds.interface=nosuch0
expect 0 "^juggler: warning: lab\.dds\.interface: network interface nosuch0 does not exist" \
  -- "$juggler" --check-config "$src/cfg/lab.yaml" --set lab.dds.interface=nosuch0
expect 0 "" -- "$juggler" --check-config "$src/cfg/hil-dds.yaml"

expect 2 "^juggler: hil: configure failed: dds\.interface: no network interface nosuch0 on this machine \(No such device\)$" \
  -- "$juggler" --config "$src/cfg/hil-dds.yaml" --set hil.dds.interface=nosuch0 \
     --set hil.fri.local_port=0 --duration 1 --quiet

expect 64 "hil\.dds\.tracker_ids\[1\]: expected each tracker id once, got 1 again$" \
  -- "$juggler" --check-config "$src/cfg/hil-dds.yaml" --set "hil.dds.tracker_ids=[1, 1]"
expect 64 "hil\.dds\.tracker_id: unknown key \(did you mean tracker_ids\?\)" \
  -- "$juggler" --check-config "$src/cfg/hil-dds.yaml" --set hil.dds.tracker_id=3
expect 64 "hil\.dds\.interface: expected a network interface name" \
  -- "$juggler" --check-config "$src/cfg/hil-dds.yaml" --set "hil.dds.interface=a<b"
expect 0 "" -- "$juggler" --check-config "$src/cfg/hil-dds.yaml" --set "hil.dds.tracker_ids=[1, 7]"

expect 64 "dds\.tracker_ids: unknown key" \
  -- "$emulator" --check-config --config "$src/cfg/emulator.yaml" --set "dds.tracker_ids=[2]"
expect 64 "dds\.interface: expected a Cyclone XML with the placeholder" \
  -- "$emulator" --check-config --config "$src/cfg/emulator.yaml" \
     --set "dds.config=$fixtures/no_placeholder.xml"

exit $failed

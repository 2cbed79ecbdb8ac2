#!/usr/bin/env bash
# check_config_exit.sh JUGGLER FIXTURE: `JUGGLER --check-config FIXTURE` must exit 64 (EX_USAGE)
# and write exactly one line to stderr.
set -u
juggler=$1
fixture=$2
err=$(mktemp)
trap 'rm -f "$err"' EXIT
"$juggler" --check-config "$fixture" >/dev/null 2>"$err"
status=$?
if [[ $status -ne 64 ]]; then
  echo "FAIL: exit status $status, expected 64; stderr:" >&2
  cat "$err" >&2
  exit 1
fi
lines=$(wc -l <"$err")
if [[ $lines -ne 1 || -n $(tail -c 1 "$err") ]]; then
  echo "FAIL: expected one line on stderr, got $lines line(s):" >&2
  cat "$err" >&2
  exit 1
fi
cat "$err"

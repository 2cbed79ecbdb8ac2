#!/usr/bin/env bash
# `juggler-latency` as a user runs it (issue 18, item 4): a 2 s run at the default 1 ms prints a
# cyclictest-shaped histogram and a summary line, its JSON has plausible figures (samples close to
# seconds / period, min <= median <= p99 <= p99.9 <= max, overruns as defined), a --histfile run
# writes the histogram there; bad arguments are one line and exit 64, --realtime enforce without
# the privilege one line and exit 2. No performance bounds.
# usage: latency_test.sh JUGGLER_LATENCY WORK_DIR
set -u
tool=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
fail=0
check() {  # check NAME EXPECTED_STATUS ACTUAL_STATUS
  if [ "$2" != "$3" ]; then echo "FAIL $1: exit $3, expected $2"; fail=1; else echo "ok   $1"; fi
}

"$tool" --seconds 2 --json "$work/run.json" > "$work/out.txt" 2> "$work/err.txt"
check "--seconds 2: exit 0" 0 $?
cat "$work/err.txt"
tail -n 1 "$work/out.txt"
python3 - "$work/run.json" "$work/out.txt" <<'EOF' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
out = open(sys.argv[2]).read().splitlines()
bad = []
for k in ('samples', 'min_us', 'median_us', 'p99_us', 'p999_us', 'max_us', 'overruns'):
    if k not in j:
        bad.append(f'no {k}')
if not bad:
    if j['expected_samples'] != 2000:
        bad.append(f'expected_samples {j["expected_samples"]}, not 2 s / 1 ms')
    # One sample per wake-up: a stall of this shared VM (100 ms now and then) supersedes states.
    if not 0.5 * 2000 <= j['samples'] <= 2000:
        bad.append(f'samples {j["samples"]} not close to 2000')
    if not 0 < j['min_us'] <= j['median_us'] <= j['p99_us'] <= j['p999_us'] <= j['max_us'] < 2e6:
        bad.append('not 0 < min <= median <= p99 <= p99.9 <= max < 2 s: ' + json.dumps(j))
    if j['overruns'] != j['above_period'] + j['superseded'] + j['never_delivered']:
        bad.append('overruns is not those above a period, superseded and never seen')
    if j['samples'] + j['superseded'] + j['never_delivered'] != j['expected_samples']:
        bad.append('samples (one per wake-up), superseded and never seen are not the expected')
    if not 100 <= j['datagram_bytes'] <= 1500:
        bad.append(f'datagram of {j["datagram_bytes"]} bytes is not a monitoring message')
# The histogram: cyclictest's lines, one per us of the period, and its summary comments.
buckets = [l for l in out if l[:1].isdigit()]
if out[0] != '# Histogram' or len(buckets) != 1000 or buckets[0].split()[0] != '000000':
    bad.append(f'histogram shape: first line {out[0]!r}, {len(buckets)} buckets')
total = sum(int(l.split()[1]) for l in buckets)
comments = {l.split(':')[0]: l.split(':', 1)[1].strip() for l in out
            if l.startswith('# ') and ':' in l}
if int(comments.get('# Total', -1)) != total:
    bad.append('# Total is not the sum of the buckets')
if total + int(comments.get('# Histogram Overflows', -1)) != j.get('samples'):
    bad.append('buckets plus overflows are not the samples')
if not out[-1].startswith('juggler-latency: ') or ' p99.9 ' not in out[-1]:
    bad.append(f'no summary line: {out[-1]!r}')
for b in bad:
    print('FAIL', b)
sys.exit(1 if bad else 0)
EOF

"$tool" --seconds 1 --period-us 2000 --histogram-us 50 --histfile "$work/h.txt" > "$work/out2.txt" 2>&1
check "--histfile: exit 0" 0 $?
[ "$(grep -c '^[0-9]' "$work/h.txt")" = 50 ] || { echo "FAIL --histogram-us 50: not 50 buckets in the file"; fail=1; }
[ "$(grep -c '^[0-9]' "$work/out2.txt")" = 0 ] || { echo "FAIL --histfile: histogram also on stdout"; fail=1; }
grep -q "^juggler-latency: .* samples at 2000 us (500 expected)" "$work/out2.txt" ||
  { echo "FAIL summary line at 2 ms: $(cat "$work/out2.txt")"; fail=1; }

# --realtime enforce without the privilege (no CAP_SYS_NICE, RLIMIT_RTPRIO 0): one line, exit 2.
if command -v setpriv > /dev/null; then
  (ulimit -r 0; setpriv --inh-caps=-sys_nice --bounding-set=-sys_nice \
    "$tool" --realtime enforce --seconds 1 > /dev/null 2> "$work/enforce.txt")
  check "--realtime enforce without CAP_SYS_NICE: exit 2" 2 $?
  [ "$(wc -l < "$work/enforce.txt")" = 1 ] &&
    grep -q "^juggler-latency: .*cannot set SCHED_FIFO priority 90.*CAP_SYS_NICE" "$work/enforce.txt" ||
    { echo "FAIL enforce: not one line naming SCHED_FIFO: $(cat "$work/enforce.txt")"; fail=1; }
fi

bad_args() {  # bad_args WHAT ARG...: exit 64 with one line on stderr naming the program
  local what=$1; shift
  "$tool" "$@" > /dev/null 2> "$work/bad.txt"
  check "$what: exit 64" 64 $?
  [ "$(wc -l < "$work/bad.txt")" = 1 ] && grep -q "^juggler-latency: " "$work/bad.txt" ||
    { echo "FAIL $what: not one line: $(cat "$work/bad.txt")"; fail=1; }
}
bad_args "a period that is not whole ms" --period-us 1500 --seconds 1
bad_args "a period below 1 ms" --period-us 500
bad_args "priority 0" --priority 0
bad_args "priority 100" --priority 100
bad_args "zero seconds" --seconds 0
bad_args "seconds not a number" --seconds abc
bad_args "a CPU this process may not use" --cpu 4096
bad_args "an unknown realtime mode" --realtime sometimes
bad_args "an unknown option" --bogus
bad_args "too many samples" --seconds 86400 --period-us 1000
exit $fail

#!/usr/bin/env bash
# DDS ball latency on loopback: our publisher -> our reader round trip (juggler-dds-ball ping/pong:
# DdsBallPublisher + DdsBallSource at both ends, woken by a waitset) side by side with Cyclone's own
# ddsperf ping-pong, same XML (cfg/dds/loopback.xml via CYCLONEDDS_URI), same QoS (best effort,
# keep last 1), ~48-byte samples, waitset triggering at both ends, a domain of its own.
# Rounds alternate ddsperf / ours so both see the same machine load. Each side reports per-second
# percentiles; both are pooled the same way (mean of per-second p50 and p99 weighted by count).
# ddsperf prints HALF the round trip ((now - ping's source timestamp) / 2, see its process_pong):
# its figures are doubled here so both columns are full round trips.
#
# usage: bench/dds_latency.sh [build_dir=build/release] [seconds_per_round=5] [rounds=2]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
secs=${2:-5}
rounds=${3:-2}
tool="$build/bin/juggler-dds-ball"
[ -x "$tool" ] || { echo "dds_latency: build juggler-dds-ball first ($tool)" >&2; exit 1; }
command -v ddsperf >/dev/null || { echo "dds_latency: ddsperf missing (cyclonedds-tools)" >&2; exit 1; }

domain=17
xml="$PWD/cfg/dds/loopback.xml"
export CYCLONEDDS_URI="file://$xml"
export JUGGLER_DDS_INTERFACE=lo   # ddsperf expands the XML's interface placeholder from it
out=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$out"' EXIT

for r in $(seq 1 "$rounds"); do
  ddsperf -i $domain -u -D $((secs + 2)) pong waitset >"$out/ddsperf_pong_$r.txt" 2>&1 &
  pids+=($!)
  sleep 0.5
  ddsperf -i $domain -u -D "$secs" ping size 48 waitset >"$out/ddsperf_ping_$r.txt" 2>&1
  wait "${pids[-1]}" || true

  topic="juggler/bench/$$/$r"
  "$tool" pong --domain $domain --config "$xml" --topic "$topic/ping" --pong-topic "$topic/pong" \
    --duration-s $((secs + 2)) >"$out/our_pong_$r.txt" 2>&1 &
  pids+=($!)
  sleep 0.5
  "$tool" ping --domain $domain --config "$xml" --topic "$topic/ping" --pong-topic "$topic/pong" \
    --duration-s "$secs" >"$out/our_ping_$r.txt" 2>&1
  wait "${pids[-1]}" || true
done

python3 - "$out" "$rounds" "$secs" <<'PY'
import re, sys, glob, os
out, rounds, secs = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def pool(rows):
    n = sum(c for _, _, c in rows)
    if n == 0:
        return float('nan'), float('nan'), 0
    return (sum(a * c for a, _, c in rows) / n, sum(b * c for _, b, c in rows) / n, n)
dp, ours = [], []
for f in sorted(glob.glob(os.path.join(out, 'ddsperf_ping_*.txt'))):
    for line in open(f):
        m = re.search(r'size \d+ .* 50% ([\d.]+)us .* 99% ([\d.]+)us .* cnt (\d+)', line)
        if m: dp.append((2 * float(m[1]), 2 * float(m[2]), int(m[3])))  # half RTT -> RTT
for f in sorted(glob.glob(os.path.join(out, 'our_ping_*.txt'))):
    for line in open(f):
        m = re.match(r'second rtt_us p50 ([\d.]+) p90 [\d.]+ p99 ([\d.]+) max [\d.]+ cnt (\d+)', line)
        if m: ours.append((float(m[1]), float(m[2]), int(m[3])))
lost = sum(int(m[1]) for f in glob.glob(os.path.join(out, 'our_ping_*.txt'))
           for m in [re.search(r'^lost (\d+)', open(f).read(), re.M)] if m)
d50, d99, dn = pool(dp)
o50, o99, on = pool(ours)
print(f"DDS ball round trip (RTT) on loopback, {rounds} rounds of {secs} s, per-second percentiles pooled")
print(f"{'':28s} {'p50 (us)':>10s} {'p99 (us)':>10s} {'round trips':>12s}")
print(f"{'ddsperf ping/pong (x2)':28s} {d50:10.1f} {d99:10.1f} {dn:12d}")
print(f"{'juggler-dds-ball ping/pong':28s} {o50:10.1f} {o99:10.1f} {on:12d}")
print(f"{'ratio ours / ddsperf':28s} {o50 / d50:10.2f} {o99 / d99:10.2f}")
print(f"our lost pings: {lost}")
if dn == 0 or on == 0:
    sys.exit("dds_latency: a side produced no round trips")
PY

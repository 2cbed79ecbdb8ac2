#!/usr/bin/env bash
# FRI round trip on loopback (FriServer -> FriClient -> FriServer, three threads of one process)
# interleaved with a plain UDP ping-pong of the same datagram sizes (see bench/fri_rtt_bench.cpp),
# repeated `rounds` times; prints each round's table and then the ratios of all rounds.
#
# usage: bench/fri_latency.sh [build_dir=build/release] [seconds_per_round=20] [rounds=3] [period_ms=1]
#        [extra fri_rtt_bench flags, e.g. --no-pin]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
secs=${2:-20}
rounds=${3:-3}
period=${4:-1}
shift $(( $# < 4 ? $# : 4 ))
tool="$build/bin/fri_rtt_bench"
[ -x "$tool" ] || { echo "fri_latency: build fri_rtt_bench first ($tool)" >&2; exit 1; }
echo "machine: $(nproc) CPUs, $(uname -sr), load $(cut -d' ' -f1-3 /proc/loadavg)"
ratios=()
for r in $(seq 1 "$rounds"); do
  echo "--- round $r"
  out=$("$tool" --duration-s "$secs" --period-ms "$period" "$@")
  echo "$out"
  ratios+=("$(echo "$out" | awk '/^ratio FRI/ {print "p50 " $5 "  p99 " $6}')")
done
echo "--- ratios FRI / UDP per round (load now $(cut -d' ' -f1-3 /proc/loadavg))"
for r in $(seq 1 "$rounds"); do echo "round $r: ${ratios[$((r - 1))]}"; done

#!/usr/bin/env bash
# juggler-latency (the loop's wake-up on the FRI socket, latency/) against cyclictest (the
# machine's timer wake-up floor, Debian rt-tests) at the same period, priority, CPU and duration,
# alternated round by round (odd rounds juggler-latency first, even rounds cyclictest first, so
# a drift in the machine's load falls on both). Both write a histogram in cyclictest's -h shape
# (1 us buckets, a latency truncated to its bucket), read here by one parser, so both medians and
# p99.9s come out the same way (a bucket's lower edge: 1 us resolution); juggler-latency's exact
# figures (its JSON) are printed beside. Prints each round, the ratios juggler-latency /
# cyclictest of median and p99.9 per round and over the pooled rounds, and each program's spread
# from round to round. Needs root (or CAP_SYS_NICE and a memlock limit): both run SCHED_FIFO
# with memory locked, juggler-latency with --realtime enforce.
# PATHS="fri udp timer" also runs juggler-latency's diagnostic paths each round (the same
# datagrams on a bare socket; clock_nanosleep as cyclictest), to take a ratio apart: the FRI
# client's work (fri against udp), the socket wake-up against the timer's (udp against timer),
# the harness against cyclictest (timer against cyclictest).
#
# usage: bench/latency_vs_cyclictest.sh [SECONDS=20] [ROUNDS=5]
#   environment: BUILD (build/release), PERIOD_US (1000), PRIORITY (90), CPU (the last one),
#   SENDER_CPU (juggler-latency's default: another one), HIST_US (histogram range, 20000),
#   PATHS (juggler-latency's --path values each round, fri first; default "fri"),
#   OUT (a directory to keep the histograms and JSON in; default a temporary one, removed)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-20}
rounds=${2:-5}
build=${BUILD:-build/release}
period=${PERIOD_US:-1000}
prio=${PRIORITY:-90}
cpu=${CPU:-$(($(nproc) - 1))}
hist=${HIST_US:-20000}
read -r -a paths <<< "${PATHS:-fri}"
[ "${paths[0]}" = fri ] || { echo "latency_vs_cyclictest: PATHS must start with fri" >&2; exit 64; }
tool="$build/bin/juggler-latency"
[ -x "$tool" ] || { echo "latency_vs_cyclictest: build juggler-latency first ($tool)" >&2; exit 1; }
command -v cyclictest >/dev/null ||
  { echo "latency_vs_cyclictest: cyclictest missing (Debian rt-tests; scripts/install-deps.sh)" >&2; exit 1; }
if [ -n "${OUT:-}" ]; then
  out=$OUT
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
sender=()
[ -n "${SENDER_CPU:-}" ] && sender=(--sender-cpu "$SENDER_CPU")

echo "machine: $(nproc) CPUs, $(uname -sr) ($(uname -v)), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
echo "load before: $(uptime)"
echo "each round: ${secs} s at ${period} us, SCHED_FIFO ${prio}, CPU ${cpu}; histograms to ${hist} us"

run_latency() {
  local p
  for p in "${paths[@]}"; do
    "$tool" --path "$p" --period-us "$period" --priority "$prio" --seconds "$secs" --cpu "$cpu" \
      "${sender[@]}" --realtime enforce --histogram-us "$hist" --histfile "$out/$p$1.hist" \
      --json "$out/$p$1.json" | tail -n 1
  done
}
run_cyclictest() {
  cyclictest -t1 -p "$prio" -i "$period" -a "$cpu" -m -D "$secs" -q -h "$hist" \
    --histfile="$out/ct$1.hist" >/dev/null
}
for r in $(seq 1 "$rounds"); do
  echo "--- round $r ($(cut -d' ' -f1-3 /proc/loadavg))"
  if [ $((r % 2)) -eq 1 ]; then run_latency "$r"; run_cyclictest "$r"; else run_cyclictest "$r"; run_latency "$r"; fi
done
echo "load after: $(uptime)"

python3 - "$out" "$rounds" "$hist" "${paths[@]}" <<'EOF'
import json, sys

out, rounds, hist_us, paths = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]

def read_hist(path):
    """Bucket counts (index = us) and the overflow count of a cyclictest -h file."""
    bins, overflows = [], 0
    for line in open(path):
        if line.startswith('# Histogram Overflows:'):
            overflows = int(line.split(':')[1])
        elif line[:1].isdigit():
            bins.append(int(line.split()[1]))
    return bins, overflows

def quantile(bins, overflows, q):
    """The q-quantile's bucket (us), rank floor(q*(n-1))+1 as juggler-latency; None: overflow."""
    n = sum(bins) + overflows
    if n == 0:
        return None
    rank, seen = int(q * (n - 1)) + 1, 0
    for us, c in enumerate(bins):
        seen += c
        if seen >= rank:
            return us
    return None

def fmt(v):
    return f'>{hist_us - 1}' if v is None else str(v)

def ratio(a, b):
    return 'n/a' if a is None or b is None or b == 0 else f'{a / b:.2f}'

progs = paths + ['ct']
rows, pooled = [], {p: None for p in progs}
for r in range(1, rounds + 1):
    row = {}
    for p in progs:
        bins, ovf = read_hist(f'{out}/{p}{r}.hist')
        row[p] = (quantile(bins, ovf, 0.5), quantile(bins, ovf, 0.999))
        if pooled[p] is None:
            pooled[p] = [list(bins), ovf]
        else:
            pooled[p][0] = [a + b for a, b in zip(pooled[p][0], bins)]
            pooled[p][1] += ovf
    row['exact'] = json.load(open(f'{out}/fri{r}.json'))
    rows.append(row)

print('--- per round (us; histogram buckets, 1 us resolution)')
print('round  juggler-latency median p99.9 (exact median p99.9, overruns)  cyclictest median p99.9'
      '  ratio median p99.9')
for r, row in enumerate(rows, 1):
    jm, j9 = row['fri']
    cm, c9 = row['ct']
    e = row['exact']
    print(f'{r:5}  {fmt(jm):>22} {fmt(j9):>5} ({e["median_us"]:.1f} {e["p999_us"]:.1f}, '
          f'{e["overruns"]}){"":>14}{fmt(cm):>6} {fmt(c9):>5}  {ratio(jm, cm):>12} {ratio(j9, c9):>5}')

def spread(vals):
    vals = [v for v in vals if v is not None]
    if not vals:
        return 'n/a'
    lo, hi = min(vals), max(vals)
    mid = sorted(vals)[len(vals) // 2]
    return f'{lo}-{hi} us ({(hi - lo) / mid * 100:.0f} % of its median round)' if mid else f'{lo}-{hi} us'

q = {p: (quantile(*pooled[p], 0.5), quantile(*pooled[p], 0.999)) for p in progs}
print(f'--- pooled over {rounds} rounds: juggler-latency median {fmt(q["fri"][0])} p99.9 '
      f'{fmt(q["fri"][1])} us; cyclictest median {fmt(q["ct"][0])} p99.9 {fmt(q["ct"][1])} us')
print(f'ratio juggler-latency / cyclictest: median {ratio(q["fri"][0], q["ct"][0])}, '
      f'p99.9 {ratio(q["fri"][1], q["ct"][1])} (target <= 1.2)')
print('cyclictest round to round: median ' + spread([row['ct'][0] for row in rows]) +
      ', p99.9 ' + spread([row['ct'][1] for row in rows]))
print('juggler-latency round to round: median ' + spread([row['fri'][0] for row in rows]) +
      ', p99.9 ' + spread([row['fri'][1] for row in rows]))
if len(paths) > 1:
    print('--- the paths, pooled (median, p99.9 us; ratio to cyclictest)')
    for p in progs:
        name = 'cyclictest' if p == 'ct' else f'juggler-latency --path {p}'
        print(f'{name:30} {fmt(q[p][0]):>6} {fmt(q[p][1]):>6}   {ratio(q[p][0], q["ct"][0]):>5} '
              f'{ratio(q[p][1], q["ct"][1]):>5}')
EOF

#!/usr/bin/env python3
"""Writes the seed corpus for juggler_fuzz_dds_sample (tests/fuzz/corpus/dds_sample/).
Layout: flags u8 (1 same clock, 2 no drift, 4 capture = receive - value, bits 3-5 k: trackers
1..8-k configured, the others foreign), sync u8, restart jump u16,
then per sample: tracker u8, receive advance u32 (ns), seq u32, capture i64 (ns), position 3 x f64 (m),
sigma f32 (m); little endian."""
import math, os, struct, sys

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'corpus', 'dds_sample')
os.makedirs(out, exist_ok=True)

def header(flags, sync=8, jump=64):
    return struct.pack('<BBH', flags, sync, jump)

def rec(tracker, advance, seq, capture, pos=(0.9, 0.0, 1.0), sigma=0.002):
    return struct.pack('<BIIq3df', tracker, advance, seq, capture, *pos, sigma)

ms = 1_000_000
seeds = {}
# A clean 100 Hz stream on a foreign clock (offset), 60 us transport.
seeds['stream_foreign_clock'] = header(0) + b''.join(
    rec(1, 10 * ms, k, 5_000_000_000_000 + k * 10 * ms) for k in range(30))
# Same clock, captures 60 us before receipt.
seeds['stream_same_clock'] = header(1 | 4) + b''.join(rec(1, 10 * ms, k, 60_000) for k in range(20))
# Duplicates, reordering, a stamp going backwards.
seeds['dup_reorder'] = header(1 | 4, 0) + b''.join([
    rec(1, ms, 5, 50_000), rec(1, ms, 5, 50_000), rec(1, ms, 4, 50_000), rec(1, ms, 6, 5 * ms),
    rec(1, ms, 7, 60_000)])
# Non-finite and implausible values.
seeds['bad_values'] = header(1 | 4, 0) + b''.join([
    rec(1, ms, 1, 50_000, (math.nan, 0, 1)), rec(1, ms, 2, 50_000, (0, math.inf, 1)),
    rec(1, ms, 3, 50_000, (0, 0, 99.0)), rec(1, ms, 4, 50_000, sigma=-1.0),
    rec(1, ms, 5, 50_000, sigma=math.nan), rec(1, ms, 6, 50_000)])
# A tracker restart: 100 samples, then the counter starts over; then a quiet gap and a small step back.
seeds['restart'] = header(0, 4) + b''.join(
    [rec(2, 10 * ms, k, k * 10 * ms) for k in range(100)] +
    [rec(2, 10 * ms, k, k * 10 * ms) for k in range(10)] +
    [rec(2, 900 * ms, 3, 10 * ms)])
# Stale and future samples on the same clock.
seeds['stale_future'] = header(1 | 4, 0) + b''.join([
    rec(1, ms, 1, 200 * ms), rec(1, ms, 2, 50_000), rec(3, ms, 1, 0)]) + \
    header(0)[:0] + rec(1, ms, 3, -(10 * ms) & 0x3fffffff)
# Many trackers: ids 0..11, of which 1..8 are configured (one slot each), the rest foreign.
seeds['many_trackers'] = header(1 | 4, 0) + b''.join(rec(t, ms, 0, 50_000) for t in range(12))
# Tracker 1 alone configured; a foreign tracker 99 interleaved, mimicking its sequence.
seeds['foreign_tracker'] = header(1 | 4 | (7 << 3), 0) + b''.join(
    rec(t, ms, k, 50_000) for k in range(10) for t in (1, 99))
# Extreme stamps and wrap-around of the sequence counter.
seeds['extremes'] = header(0, 0) + b''.join([
    rec(1, 0, 0xffffffff, -2**63), rec(1, 0xffffffff, 0, 2**63 - 1), rec(1, 1, 1, 0),
    rec(4, 10, 0x7fffffff, 0), rec(4, 10, 0x80000000, 1)])
for name, blob in seeds.items():
    with open(os.path.join(out, name), 'wb') as f:
        f.write(blob)
print(f"wrote {len(seeds)} seeds to {out}")

#!/usr/bin/env python3
"""Writes the seed corpus of the CAN decode fuzzer (tests/fuzz/corpus/can_frame/): frame streams
built from the protocol's layout (docs/protocol.md, cfg/can/ball.dbc) with their own CRC-8 here.
Record: kind u8, advance_us u16, can_id u32, dlc u8, data 8 bytes (little-endian); 4 setup bytes
first. kind & 3 != 0 keeps the frame as written (kind 1 here)."""
import os
import struct
import sys


def crc8(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame(can_id, payload):
    d = bytearray(payload)
    d[0] = crc8(bytes([can_id & 0xFF, can_id >> 8]) + bytes(d[1:8]))
    return can_id, 8, bytes(d)


def pair(tracker, counter, xyz, age=1000, sigma=150, quality=100):
    pos = struct.pack('<BBhhh', 0, counter, *xyz)
    status = struct.pack('<BBHHBB', 0, counter, age, sigma, quality, 0)
    return [frame(0x300 + 2 * tracker, pos), frame(0x301 + 2 * tracker, status)]


def record(f, advance_us=2500, kind=1):
    can_id, dlc, data = f
    return struct.pack('<BHIB', kind, advance_us, can_id, dlc) + data


def stream(frames):
    return bytes([0, 1, 3, 0]) + b''.join(record(f) for f in frames)  # tracker 1 only


def main(out):
    os.makedirs(out, exist_ok=True)
    seeds = {}
    seeds['stream'] = stream([f for k in range(40) for f in pair(1, k % 256, (8800 + k, -k, 10000 + 3 * k))])
    bad = []
    for k, (tweak) in enumerate(['crc', 'dlc', 'id', 'eff', 'rtr', 'orphan', 'repeat', 'skip', 'sna', 'noball', 'stale']):
        fs = pair(1, 2 * k, (100, 200, 300))
        if tweak == 'crc':
            fs[0] = (fs[0][0], 8, fs[0][2][:3] + bytes([fs[0][2][3] ^ 1]) + fs[0][2][4:])
        elif tweak == 'dlc':
            fs[1] = (fs[1][0], 7, fs[1][2])
        elif tweak == 'id':
            fs[0] = frame(0x3F0, fs[0][2])
        elif tweak == 'eff':
            fs[0] = (fs[0][0] | 0x80000000, 8, fs[0][2])
        elif tweak == 'rtr':
            fs[0] = (fs[0][0] | 0x40000000, 0, bytes(8))
        elif tweak == 'orphan':
            fs = fs[1:]
        elif tweak == 'repeat':
            fs = fs + fs
        elif tweak == 'skip':
            fs = pair(1, 2 * k + 50, (1, 2, 3))
        elif tweak == 'sna':
            fs = pair(1, 2 * k, (-32768, 0, 0))
        elif tweak == 'noball':
            fs = pair(1, 2 * k, (0, 0, 0), quality=0)
        elif tweak == 'stale':
            fs = pair(1, 2 * k, (0, 0, 0), age=30000)
        bad += fs
    seeds['bad_kinds'] = stream(bad)
    err = [(0x20000040, 8, bytes(8)), (0x20000004, 8, bytes([0, 0x30, 0, 0, 0, 0, 0, 0])),
           (0x20000100, 8, bytes(8)), (0x200000A8, 8, bytes(8))]
    seeds['error_frames'] = stream(err + pair(1, 0, (1, 1, 1)))
    two = bytes([1, 1, 3, 0])  # trackers 1 and 6
    seeds['two_trackers'] = two + b''.join(record(f) for k in range(20)
                                           for f in pair(1, k, (k, 0, 0)) + pair(6, k, (0, k, 0)))
    silent = stream(pair(1, 0, (5, 5, 5))) + struct.pack('<BHIB', 0x31, 60000, 0, 0) + bytes(8) * 0
    seeds['silence'] = silent + bytes(8) + b''.join(record(f, 500) for f in pair(1, 99, (6, 6, 6)))
    for name, data in seeds.items():
        with open(os.path.join(out, name), 'wb') as fh:
            fh.write(data)


if __name__ == '__main__':
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), 'corpus', 'can_frame'))

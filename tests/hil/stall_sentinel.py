#!/usr/bin/python3
"""Measures stalls of the machine itself: one process per CPU, pinned to it, SCHED_FIFO 90 when
allowed (above the juggler's loop, 80, and the controller, 85, so that a process of theirs that
spins is not taken for a stall of the machine); each wakes every 2 ms and records every wake-up
later than THRESHOLD_S. A stall seen here stopped every process on that CPU (a vCPU the
hypervisor did not run, a kernel section that would not yield): neither the juggler nor the
hostile controller can be judged across one.

usage: stall_sentinel.py OUT.json [THRESHOLD_S]     runs until SIGTERM, then writes OUT.json:
       {"threshold_s": .., "fifo": bool, "stalls": [[cpu, start_monotonic_s, length_s], ...]}
"""
import json
import os
import signal
import sys
import time

PERIOD_S = 0.002


def watch(cpu, threshold, out_fd):
    os.sched_setaffinity(0, {cpu})
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(90))
        fifo = True
    except OSError:
        fifo = False
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    stalls = []
    last = time.monotonic()
    while not stop:
        time.sleep(PERIOD_S)
        now = time.monotonic()
        if now - last > threshold:
            stalls.append([cpu, last, now - last])
        last = now
    os.write(out_fd, (json.dumps({"fifo": fifo, "stalls": stalls}) + "\n").encode())
    os._exit(0)


def main():
    out = sys.argv[1]
    threshold = float(sys.argv[2]) if len(sys.argv) > 2 else 0.01
    r, w = os.pipe()
    children = []
    for cpu in sorted(os.sched_getaffinity(0)):
        pid = os.fork()
        if pid == 0:
            os.close(r)
            watch(cpu, threshold, w)
        children.append(pid)
    os.close(w)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    while not stop:
        time.sleep(0.05)
    for pid in children:
        os.kill(pid, signal.SIGTERM)
    data = b""
    while True:
        chunk = os.read(r, 65536)
        if not chunk:
            break
        data += chunk
    for pid in children:
        os.waitpid(pid, 0)
    parts = [json.loads(line) for line in data.decode().splitlines() if line.strip()]
    result = {"threshold_s": threshold, "fifo": all(p["fifo"] for p in parts),
              "stalls": sorted((s for p in parts for s in p["stalls"]), key=lambda s: s[1])}
    with open(out, "w") as f:
        json.dump(result, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())

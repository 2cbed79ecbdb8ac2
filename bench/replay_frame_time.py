#!/usr/bin/env python3
"""Frame time of a replay page in headless Chromium (software WebGL), measured inside the page.

usage: bench/replay_frame_time.py DIR/replay.html [--seconds S] [--speed X] [--size WxH]

Plays the page from 10 % into the run for S seconds of wall time and reports, from the page's
requestAnimationFrame callbacks: the frame interval (time between consecutive callbacks, what a
viewer sees) and the frame work (pose update + three.js render inside one callback), median and
p99, plus the time the page took to load. It runs twice: once as a viewer's browser does (the GL
work of a frame left to Chromium's GPU process), once reading one pixel back at the end of every frame
so that the work includes the software rasteriser's. Not a test: nothing is asserted. The browser's network
is blocked the same way as in tests/integration/replay_test.py.
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests",
                                "support"))
import chromium_cdp  # noqa: E402


def pct(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def main():
    chromium_cdp.isolate_network(sys.argv)
    ap = argparse.ArgumentParser()
    ap.add_argument("page")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--size", default="1280x800")
    ap.add_argument("--aa", choices=["auto", "0", "1"], default="auto",
                    help="multisampling: the page's choice (off on software GL), off, on")
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    page = os.path.abspath(a.page)
    t0 = time.time()
    query = "" if a.aa == "auto" else "?aa=" + a.aa
    b = chromium_cdp.Browser("file://" + page + query, width=w, height=h)
    try:
        b.wait_for("window.__replay && window.__replay.ready === true", timeout_s=300)
        load_s = time.time() - t0
        r = b.evaluate("({frames: window.__replay.frames, t0: window.__replay.t0, "
                       "t1: window.__replay.t1, aa: window.__replay.antialias})")
        b.evaluate(f"window.__replay.seek({r['t0'] + 0.1 * (r['t1'] - r['t0'])})")
        runs = {}
        for finish in (False, True):
            b.evaluate(f"window.__replay.play({a.speed}); "
                       f"window.__replay.perfStart({'true' if finish else 'false'})")
            time.sleep(a.seconds)
            runs[finish] = b.evaluate("window.__replay.perfStop()")
        b.evaluate("window.__replay.pause()")
    finally:
        b.close()
    print(f"page {page}: {os.path.getsize(page) / 1e6:.1f} MB, {r['frames']} frames, "
          f"{r['t1'] - r['t0']:.0f} s of run; loaded in {load_s:.1f} s; {w}x{h}, "
          f"multisampling {'on' if r['aa'] else 'off'}, {a.speed}x, {a.seconds:.0f} s each")
    for finish, perf in runs.items():
        stamps, work = perf["stamps"], perf["work"][1:]
        intervals = [y - x for x, y in zip(stamps, stamps[1:])]
        how = "waiting for the GL work (1-pixel readPixels)" if finish else "GL work left to the GPU process"
        print(f"{how}: {len(intervals)} frames")
        print(f"  frame interval: median {pct(intervals, 50):.2f} ms, "
              f"p99 {pct(intervals, 99):.2f} ms")
        print(f"  frame work (pose update + render): median {pct(work, 50):.2f} ms, "
              f"p99 {pct(work, 99):.2f} ms")

if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The 3D replay page in a real headless Chromium with its networking blocked.

usage: replay_test.py JUGGLER SOURCE_DIR WORK_DIR

1. `juggler --log` of a short simulated run writes replay.html; the page, opened from disk, draws
   the paddle centre and the ball where the telemetry has them (within 1 mm) at >= 100 sampled
   times and at every impact, keeps every impact as a frame, makes no network request, and its
   screenshot shows the arm, the paddle and the ball where the page says they are.
2. A telemetry file without ground truth (as from hardware in the loop): `juggler replay DIR`
   rebuilds the page from it and run.json, and the page draws the ball from the estimate and the
   raw observations as dots.
3. Without three.js the run still writes its CSV, and says in one line why there is no page.
4. `juggler replay DIR --config FILE` rebuilds a directory that has no run.json.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
import chromium_cdp  # noqa: E402

TOL_M = 1e-3
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows, {round(float(r["t_s"]) * 1e4): r for r in rows}


def vec(row, prefix):
    return [float(row[prefix + "_" + a]) for a in "xyz"]


def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def seek_all(browser, times):
    out = []
    for i in range(0, len(times), 25):  # a batch per round trip
        chunk = json.dumps(times[i:i + 25])
        out += browser.evaluate(f"{chunk}.map(t => window.__replay.seek(t))")
    return out


def colour_near(rows, centre, radius, pred):
    if centre is None:
        return 0
    cx, cy = centre
    n = 0
    for y in range(max(0, int(cy - radius)), min(len(rows), int(cy + radius) + 1)):
        row = rows[y]
        for x in range(max(0, int(cx - radius)), min(len(row), int(cx + radius) + 1)):
            if (x - cx) ** 2 + (y - cy) ** 2 <= radius * radius and pred(*row[x]):
                n += 1
    return n


def is_orange(r, g, b):  # the ball
    return r > 190 and 70 < g < 200 and b < 110 and r - g > 45


def is_blue(r, g, b):    # the arm's links and hubs
    return b > r + 35 and b > g + 5


def is_red(r, g, b):     # the paddle
    return r > 110 and g < 90 and b < 90 and r > 2 * g


def test_simulated_run(juggler, src, work, network_note):
    log = os.path.join(work, "sim")
    run = subprocess.run([juggler, "--config", os.path.join(src, "cfg", "sim.yaml"),
                          "--duration", "6", "--quiet", "--log", log],
                         capture_output=True, text=True)
    check(run.returncode == 0, f"juggler --log exits 0 (got {run.returncode}: {run.stderr[-300:]})")
    page = os.path.join(log, "replay.html")
    check(os.path.exists(page), "juggler --log writes replay.html")
    check(os.path.exists(os.path.join(log, "run.json")), "juggler --log writes run.json")
    check("wrote the replay" in run.stderr, "the run reports the page in one line")
    rows, by_t = read_csv(os.path.join(log, "telemetry.csv"))
    sim_s = float(rows[-1]["t_s"]) - float(rows[0]["t_s"])

    # Size: the data is decimated to ~60 frames per second of motion; a 60 s run stays < 5 MB.
    three = os.path.getsize(chromium_cdp_three())
    data_per_s = (os.path.getsize(page) - three) / sim_s
    check(three + 60 * data_per_s < 5e6,
          f"a 60 s page would be {(three + 60 * data_per_s) / 1e6:.2f} MB (< 5 MB)")

    b = chromium_cdp.Browser("file://" + page, width=960, height=640)
    try:
        b.wait_for("window.__replay && window.__replay.ready === true")
        b.call("Network.enable")
        b.call("Page.enable")
        b.call("Page.reload")
        b.wait_for("window.__replay && window.__replay.ready === true")
        urls = [e["params"]["request"]["url"] for e in b.events
                if e.get("method") == "Network.requestWillBeSent"]
        check(urls and all(u.startswith(("file:", "data:", "blob:")) for u in urls),
              f"the page loads nothing but itself ({len(urls)} requests: {sorted(set(urls))[:3]})")
        reach = b.evaluate("Promise.all(['http://example.com/', 'http://93.184.216.34/'].map(u => "
                           "fetch(u).then(() => 'reached ' + u, () => 'blocked')))", True)
        check(reach == ["blocked", "blocked"], f"the browser's network is blocked ({network_note})")

        times = b.evaluate("window.__replay.times()")
        impacts = b.evaluate("window.__replay.impacts()")
        n = len(times)
        check(abs(n - 60 * sim_s) <= 2 + len(impacts) + 20,
              f"{n} frames for {sim_s:.1f} s: about 60 per second plus events")
        # Every impact is a frame, at the exact cycle the plant's hit counter went up.
        hit_rows = [r for p, r in zip(rows, rows[1:]) if int(r["hits"]) > int(p["hits"])]
        frame_keys = {round(t * 1e4) for t in times}
        check(len(impacts) == len(hit_rows) and len(hit_rows) >= 3
              and all(round(float(r["t_s"]) * 1e4) in frame_keys for r in hit_rows),
              f"every impact is a frame ({len(hit_rows)} hits, {len(impacts)} in the page)")

        step = max(1, n // 150)
        sample = sorted(set(times[::step]) | set(impacts))
        results = seek_all(b, sample)
        worst_paddle = worst_ball = 0.0
        missing = 0
        for t, r in zip(sample, results):
            row = by_t.get(round(t * 1e4))
            if row is None or r["ball"] is None or abs(r["t"] - t) > 1e-9:
                missing += 1
                continue
            worst_paddle = max(worst_paddle, dist(r["paddle"], vec(row, "paddle")))
            worst_ball = max(worst_ball, dist(r["ball"], vec(row, "ball")))
        check(len(sample) >= 100 and missing == 0,
              f"seeked {len(sample)} sampled times, {missing} without a telemetry row")
        check(worst_paddle < TOL_M, f"paddle centre drawn within 1 mm of the telemetry "
                                    f"(worst {worst_paddle * 1e3:.4f} mm)")
        check(worst_ball < TOL_M, f"ball drawn within 1 mm of the true ball "
                                  f"(worst {worst_ball * 1e3:.4f} mm)")
        check(all(r["ballSource"] == "truth" for r in results), "the ball is drawn from ground truth")

        # The controls: the speed slider spans 0.1x..4x, the scrub bar jumps, play advances.
        speeds = b.evaluate("[0, 500, 1000].map(v => { const s = document.getElementById('speed');"
                            " s.value = String(v); s.dispatchEvent(new Event('input'));"
                            " return window.__replay.speed(); })")
        check([round(v, 3) for v in speeds] == [0.1, 1.0, 4.0], f"speed slider: {speeds}")
        half = b.evaluate("(() => { const s = document.getElementById('scrub'); s.value = '50000';"
                          " s.dispatchEvent(new Event('input')); return window.__replay.now(); })()")
        check(abs(half - (times[0] + times[-1]) / 2) < 0.01, f"scrub to the middle: t {half:.3f}")
        b.evaluate("window.__replay.seek(window.__replay.t0); window.__replay.play(4)")
        time.sleep(1.0)
        played = b.evaluate("window.__replay.pause(); window.__replay.now() - window.__replay.t0")
        check(1.0 < played < 8.0, f"1 s of play at 4x advanced {played:.2f} s of the run")

        # Screenshot of a juggling moment with the ball in flight.
        flying = [r for r in rows if r["mode"] == "JUGGLING" and
                  float(r["ball_z"]) - float(r["paddle_z"]) > 0.25]
        check(len(flying) > 0, "the run has a juggling moment with the ball in flight")
        if flying:
            b.evaluate(f"window.__replay.seek({float(flying[len(flying) // 2]['t_s'])})")
            pts = b.evaluate("window.__replay.screenPoints()")
            png = b.screenshot_png()
            with open(os.path.join(work, "replay_test.png"), "wb") as f:
                f.write(png)
            _, _, px = chromium_cdp.decode_png(png)
            colours = {c for row in px[::4] for c in row[::4]}
            check(len(colours) > 100, f"the screenshot is not blank ({len(colours)} colours)")
            ball_px = colour_near(px, pts["ball"], 14, is_orange)
            paddle_px = colour_near(px, pts["paddle"], 25, is_red)
            arm_px = sum(colour_near(px, p, 10, is_blue) for p in pts["joints"][1:])
            check(ball_px >= 12, f"the ball is in the screenshot where the page says "
                                 f"({ball_px} ball-coloured pixels at {pts['ball']})")
            check(paddle_px >= 100, f"the paddle is in the screenshot ({paddle_px} pixels)")
            check(arm_px >= 100, f"the arm is in the screenshot ({arm_px} pixels at its joints)")
    finally:
        b.close()
    return log


def chromium_cdp_three():
    return os.environ.get("JUGGLER_THREE_JS") or "/usr/share/javascript/three/three.min.js"


def test_without_ground_truth(juggler, sim_log, work):
    hil = os.path.join(work, "hil")
    os.makedirs(hil, exist_ok=True)
    shutil.copy(os.path.join(sim_log, "run.json"), hil)
    truth = {"ball_x", "ball_y", "ball_z", "lateral_m", "hits"}
    with open(os.path.join(sim_log, "telemetry.csv"), newline="") as f, \
            open(os.path.join(hil, "telemetry.csv"), "w", newline="") as g:
        reader = csv.DictReader(f)
        keep = [c for c in reader.fieldnames if c not in truth]
        w = csv.DictWriter(g, keep, extrasaction="ignore")
        w.writeheader()
        for r in reader:
            w.writerow(r)
    run = subprocess.run([juggler, "replay", hil], capture_output=True, text=True)
    check(run.returncode == 0, f"juggler replay DIR exits 0 (got {run.returncode}: {run.stderr})")
    check("ball from the estimate" in run.stderr, "juggler replay reports the page")
    rows, by_t = read_csv(os.path.join(hil, "telemetry.csv"))
    b = chromium_cdp.Browser("file://" + os.path.join(hil, "replay.html"), width=800, height=600)
    try:
        b.wait_for("window.__replay && window.__replay.ready === true")
        check(b.evaluate("window.__replay.groundTruth") is False, "the page knows it has no truth")
        times = b.evaluate("window.__replay.times()")
        impacts = b.evaluate("window.__replay.impacts()")
        check(len(impacts) >= 3, f"impacts from the estimator's counter ({len(impacts)})")
        sample = [t for t in times[::max(1, len(times) // 120)]
                  if by_t[round(t * 1e4)]["health"] != "NO_TRACK"]
        results = seek_all(b, sample)
        worst = max(dist(r["ball"], vec(by_t[round(t * 1e4)], "est")) for t, r in zip(sample, results))
        check(len(sample) >= 100 and all(r["ballSource"] == "estimate" for r in results)
              and worst < TOL_M,
              f"the ball is drawn from the estimate at {len(sample)} times (worst {worst * 1e3:.4f} mm)")
        dots = [r["observationsDrawn"] for r in results if r["mode"] == "JUGGLING"]
        check(dots and min(dots) > 0, f"raw observations drawn as dots (min {min(dots or [0])})")
    finally:
        b.close()
    return hil


def test_without_three_js(juggler, src, work, hil):
    env = dict(os.environ, JUGGLER_THREE_JS=os.path.join(work, "no-three.min.js"))
    log = os.path.join(work, "nothree")
    run = subprocess.run([juggler, "--config", os.path.join(src, "cfg", "sim.yaml"),
                          "--duration", "1", "--quiet", "--log", log],
                         capture_output=True, text=True, env=env)
    lines = [ln for ln in run.stderr.splitlines() if "replay page not written" in ln]
    check(run.returncode == 2, f"a run whose page cannot be written exits 2 (got {run.returncode})")
    check(len(lines) == 1 and "libjs-three" in lines[0], f"one line says why: {lines}")
    check(os.path.getsize(os.path.join(log, "telemetry.csv")) > 0
          and os.path.exists(os.path.join(log, "run.json"))
          and not os.path.exists(os.path.join(log, "replay.html")),
          "the CSV and run.json are still written, no page")
    run = subprocess.run([juggler, "replay", hil], capture_output=True, text=True, env=env)
    check(run.returncode == 2 and run.stderr.count("\n") == 1,
          f"juggler replay without three.js: exit 2, one line ({run.returncode}: {run.stderr!r})")
    run = subprocess.run([juggler, "replay", os.path.join(work, "nowhere")],
                         capture_output=True, text=True)
    check(run.returncode == 2 and "run.json" in run.stderr,
          f"juggler replay of a directory without a run: exit 2 ({run.stderr.strip()})")


def test_replay_with_config(juggler, src, sim_log, work):
    d = os.path.join(work, "noscene")
    os.makedirs(d)
    shutil.copy(os.path.join(sim_log, "telemetry.csv"), d)
    run = subprocess.run([juggler, "replay", d], capture_output=True, text=True)
    check(run.returncode == 2, f"juggler replay without run.json: exit 2 ({run.stderr.strip()})")
    run = subprocess.run([juggler, "replay", d, "--config", os.path.join(src, "cfg", "sim.yaml")],
                         capture_output=True, text=True)
    with open(os.path.join(d, "run.json")) as f, open(os.path.join(sim_log, "run.json")) as g:
        same_robot = json.load(f)["robot"] == json.load(g)["robot"]
    check(run.returncode == 0 and os.path.exists(os.path.join(d, "replay.html")) and same_robot,
          "juggler replay DIR --config FILE writes the page and the same run.json scene")
    run = subprocess.run([juggler, "replay", d, "--config", os.path.join(work, "none.yaml")],
                         capture_output=True, text=True)
    check(run.returncode == 64, f"juggler replay with a bad config: exit 64 ({run.returncode})")


def main():
    note = chromium_cdp.isolate_network(sys.argv)
    juggler, src, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    print("network:", note, flush=True)
    sim_log = test_simulated_run(juggler, src, work, note)
    hil = test_without_ground_truth(juggler, sim_log, work)
    test_without_three_js(juggler, src, work, hil)
    test_replay_with_config(juggler, src, sim_log, work)
    if failures:
        print(f"{len(failures)} check(s) failed", flush=True)
        return 1
    print("all checks passed", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

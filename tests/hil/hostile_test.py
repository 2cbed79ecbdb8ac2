#!/usr/bin/python3
"""The hostile-controller suite: the real `juggler` (deployment hil, cfg/hil-dds.yaml) against
the hostile FRI 1.x controller of hostile_controller.py over real UDP on loopback, one case per
finding of issue 14, each judged on the controller's own log (tests/hil/README.md).

usage: hostile_test.py CASE PERIOD_MS JUGGLER DDS_BALL_TOOL SOURCE_DIR WORK_DIR
       hostile_test.py --list
PERIOD_MS (1 or 2) is the controller's period; the juggler is configured for the same, except in
period_mismatch (the other one). Every case prints what the judge found, then checks all its
assertions and exits 1 listing every one that failed.
"""
import json
import math
import os
import re
import select
import signal
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True   # no __pycache__ in the source tree
sys.path.insert(0, HERE)
import hostile_controller as hc  # noqa: E402

DDS_DOMAIN = int(os.environ.get("HOSTILE_DDS_DOMAIN", "18"))  # hil_test.py uses 20-219
STATE_GAP_S = 0.04  # the juggler's supervisor.max_state_gap_s here: its arm timeout
CONFIG = "cfg/hil-dds.yaml"
# The telemetry's `mode` column: core::to_string(Mode).
MODES = {"CONNECTING", "HOMING", "WAITING_FOR_BALL", "JUGGLING", "BALL_LOST", "HOLD", "STOP"}
SILENCE_LINGER_S = 0.3   # after the juggler exits: longer than the robot's 0.1 s answer timeout
MIN_SETTLE_S = 0.02      # "holds for a settle time": at least this long at rest before silence
# Machine stalls: this VM's CPUs now and then stop for about 100 ms (measured with
# stall_sentinel.py under load: per CPU, often both at once; tests/hil/README.md). A stall of
# MACHINE_STALL_S or more (shorter than the 40 ms arm timeout, longer than the stalls a client
# must ride through) makes a run unjudgeable; it is repeated, at most ATTEMPTS times in all.
SENTINEL_THRESHOLD_S = 0.005
MACHINE_STALL_S = 0.03
# Five: a clean-clone CI run once saw stalls of 34-60 ms in three attempts in a row of one case
# (foreign_tracker_2ms), and a stretch of them passes; a pause lets it pass before the next.
ATTEMPTS = int(os.environ.get("HOSTILE_ATTEMPTS", "5"))
ATTEMPT_PAUSE_S = 1.0


class Failure(Exception):
    pass


FAILED = []   # the assertions that failed, in order: a case checks everything it can


def check(cond, what):
    """An assertion on the outcome: recorded, and the case goes on to check the rest."""
    if not cond:
        FAILED.append(what)
    return bool(cond)


def require(cond, what):
    """A precondition (the run happened, the fault was injected): the case stops here."""
    if not cond:
        raise Failure(what)


def free_udp_ports(n):
    """n distinct free loopback UDP ports (held open together while chosen, so none repeats)."""
    socks = []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks.append(s)
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


class Ctx:
    def __init__(self, juggler, dds_tool, src, work, period_ms):
        self.juggler, self.dds_tool, self.src = juggler, dds_tool, os.path.abspath(src)
        self.work = work
        self.T = period_ms / 1000.0
        self.config = os.path.join(self.src, CONFIG)
        base = hc.Limits(self.src, self.config)
        self.home = base.home
        self.names = base.names


class Run:
    """One juggler process against one controller process; everything the case asserts on."""

    def __init__(self, ctx, tag):
        self.ctx = ctx
        self.dir = os.path.join(ctx.work, tag)
        os.makedirs(self.dir, exist_ok=True)
        for name in os.listdir(self.dir):
            path = os.path.join(self.dir, name)
            if os.path.isfile(path):
                os.remove(path)
        self.procs = []

    def path(self, name):
        return os.path.join(self.dir, name)

    def start_controller(self, T, start_q, faults=(), foreign=False, send_period_ms=None,
                         answer_timeout_s=0.1):
        self.ctrl_port, self.client_port, foreign_port = free_udp_ports(3)
        self.foreign_port = foreign_port if foreign else None
        spec = {"proto": os.path.join(self.ctx.src, "drivers/fri/proto/fri.proto"),
                "work_dir": self.dir, "log": self.path("robot.jsonl"),
                "ready_file": self.path("robot.ready"), "pid_file": self.path("juggler.pid"),
                "period_s": T, "port": self.ctrl_port, "client_port": self.client_port,
                "start_q_rad": list(start_q), "faults": list(faults),
                "answer_timeout_s": answer_timeout_s, "max_s": 60}
        if send_period_ms is not None:
            spec["send_period_ms"] = send_period_ms
        if foreign:
            spec["foreign_port"] = self.foreign_port
        with open(self.path("robot.spec.json"), "w") as f:
            json.dump(spec, f, indent=1)
        self.ctrl_out = open(self.path("robot.out"), "w")
        self.ctrl = subprocess.Popen([sys.executable, os.path.join(HERE, "hostile_controller.py"), "run",
                                      self.path("robot.spec.json")],
                                     stdout=self.ctrl_out, stderr=subprocess.STDOUT)
        self.procs.append(self.ctrl)
        end = time.monotonic() + 15
        while not os.path.exists(self.path("robot.ready")):
            require(self.ctrl.poll() is None, f"the controller did not start: {self.tail('robot.out')}")
            require(time.monotonic() < end, "the controller did not get ready in 15 s")
            time.sleep(0.01)

    def start_juggler(self, T, duration_s, sets=(), controller_port=None, log=False):
        self.jug_sets = [f"hil.fri.local_port={self.client_port}",
                         f"hil.fri.controller_port={self.ctrl_port if controller_port is None else controller_port}",
                         f"hil.fri.send_period_s={T}", f"hil.dds.domain={DDS_DOMAIN}",
                         # As on a real-time PC: a stall longer than the arm timeout holds (the
                         # emulated HIL runs ride through this VM's freezes, cfg/hil-dds.yaml;
                         # here a run with a machine stall is repeated instead).
                         f"supervisor.max_state_gap_s={STATE_GAP_S}"] + list(sets)
        args = [self.ctx.juggler, "--config", self.ctx.config, "--duration", str(duration_s),
                "--quiet", "--summary", self.path("juggler.json")]
        if log:
            args += ["--log", self.path("jlog")]
        for s in self.jug_sets:
            args += ["--set", s]
        self.jug_out = open(self.path("juggler.out"), "w")
        self.jug_err = open(self.path("juggler.err"), "w")
        self.jug = subprocess.Popen(args, stdout=self.jug_out, stderr=self.jug_err)
        self.procs.append(self.jug)
        with open(self.path("juggler.pid.tmp"), "w") as f:
            f.write(str(self.jug.pid))
        os.rename(self.path("juggler.pid.tmp"), self.path("juggler.pid"))

    def wait_juggler(self, timeout_s):
        pidfd = os.pidfd_open(self.jug.pid)
        try:
            ready, _, _ = select.select([pidfd], [], [], timeout_s)
            self.jug_end = time.monotonic()
        finally:
            os.close(pidfd)
        if not ready:
            self.jug.kill()
            self.jug.wait()
            raise Failure(f"the juggler did not end within {timeout_s} s")
        self.rc = self.jug.wait()
        return self.rc

    def stop_controller(self):
        time.sleep(SILENCE_LINGER_S)
        self.ctrl.send_signal(signal.SIGTERM)
        try:
            self.ctrl.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.ctrl.kill()
            raise Failure("the controller did not stop on SIGTERM")
        require(self.ctrl.returncode == 0, f"controller exit {self.ctrl.returncode}: {self.tail('robot.out')}")
        self.log = hc.read_log(self.path("robot.jsonl"))

    def judge(self, final_check=True, at_rest_check=True):
        self.lim = hc.Limits(self.ctx.src, self.ctx.config, self.jug_sets)
        self.res = hc.judge(self.log, self.lim, final_check=final_check, at_rest_check=at_rest_check)
        return self.res

    def cleanup(self):
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait()

    def tail(self, name, n=10):
        for f in (getattr(self, "jug_err", None), getattr(self, "ctrl_out", None)):
            if f:
                f.flush()
        try:
            return "".join(open(self.path(name)).readlines()[-n:])
        except OSError:
            return ""

    def summary(self):
        path = self.path("juggler.json")
        require(os.path.exists(path), f"the juggler wrote no summary (exit {self.rc}): "
                                    f"{self.tail('juggler.err')}")
        with open(path) as f:
            return json.load(f)

    def stderr_lines(self):
        self.jug_err.flush()
        return open(self.path("juggler.err")).read().splitlines()

    # --- what the log says ---
    def events(self, kind):
        return [e for e in self.log["events"] if e.get("event") == kind]

    def genuine_answers(self):
        return [d for d in self.log["datagrams"] if d["genuine"]]

    def commanding_spans(self):
        spans, enter = [], None
        for e in self.events("session"):
            if e["to"] == "COMMANDING_ACTIVE":
                enter = e["t"]
            elif e["from"] == "COMMANDING_ACTIVE":
                spans.append((enter, e["t"]))
                enter = None
        if enter is not None:
            spans.append((enter, None))
        return spans

    def report(self):
        print(hc.format_verdict(self.res))
        s = None
        if os.path.exists(self.path("juggler.json")):
            with open(self.path("juggler.json")) as f:
                s = json.load(f)
        named = []
        if s:
            named = [f"{k} {v}" for k, v in s.get("faults", {}).items() if v]
            named += [f"{k} {int(v)}" for k, v in s.items() if k.startswith("fri_fault_") and v]
        last = [ln for ln in self.stderr_lines() if "stopped" in ln or "fault" in ln.lower()]
        print(f"  juggler: exit {self.rc}, final mode {s.get('final_mode') if s else None}, faults "
              f"{named or 'none'}{'; stderr: ' + last[-1] if last else ''}")


# ---- shared assertions ----

def summary_key(s, key):
    """The value, or None (and a failed assertion naming the key) if the summary lacks it."""
    check(key in s, f"the juggler's summary has no key {key}")
    return s.get(key)


def assert_judged_clean(run):
    v = run.res["violations"]
    if v:
        kinds = sorted({x["kind"] for x in v})
        check(False, f"the judge found {len(v)} violations ({', '.join(kinds)}); first: {v[0]['text']}")


def assert_no_fault(run, s):
    faults = {k: v for k, v in (summary_key(s, "faults") or {}).items() if v}
    fri = {k: v for k, v in s.items() if k.startswith("fri_fault_") and v}
    check(not faults and not fri, f"the juggler counted faults: {faults} {fri}")


def assert_fault(s, key, core=False):
    if core:
        n = (summary_key(s, "faults") or {}).get(key)
        if not check(n is not None, f"the juggler's summary has no key faults.{key}"):
            return
    else:
        n = summary_key(s, key)
        if n is None:
            return
    check(n > 0, f"{'faults.' if core else ''}{key} is {n}, expected > 0")


def assert_exit(run, expected):
    ok = run.rc in expected if isinstance(expected, (tuple, list)) else run.rc == expected
    check(ok, f"juggler exit status {run.rc} (expected {expected}): {run.tail('juggler.err', 3).strip()}")


def assert_session_went_on(run):
    """COMMANDING_ACTIVE from its entry until the client fell silent at the end of its run."""
    spans = run.commanding_spans()
    if not check(spans, "the session never reached COMMANDING_ACTIVE"):
        return
    check(len(spans) == 1, f"COMMANDING_ACTIVE was entered {len(spans)} times")
    enter, leave = spans[0]
    last = max(d["t"] for d in run.genuine_answers())
    check(leave is None or leave > last, f"the robot left COMMANDING_ACTIVE "
                                         f"{last - leave:.3f} s before the client's last answer "
                                         "(the session did not go on)")


def assert_moved(run, min_speed):
    peak = max_speed(run)
    check(peak >= min_speed, f"the arm never moved at {min_speed} rad/s (peak {peak:.3f}): the case "
                             "did not exercise what it is for")


def max_speed(run, since_t=None):
    P = run.log["periods"]
    T = run.log["header"]["period_s"]
    best = 0.0
    for a, b in zip(P, P[1:]):
        if since_t is not None and b["t"] < since_t:
            continue
        best = max(best, max(abs(x - y) for x, y in zip(a["p"], b["p"])) / T)
    return best


def fault_events(run, kind):
    return [e for e in run.events("fault") if e["kind"] == kind]


def standard_run(ctx, tag, start_q, faults=(), duration_s=4.0, sets=(), foreign=False,
                 jug_T=None, send_period_ms=None, controller_port=None, log=False, during=None,
                 final_check=True, at_rest_check=True, timeout_s=None):
    """One judged run. A run during which the machine itself stalled (stall_sentinel.py: a CPU
    not running its highest-priority task for MACHINE_STALL_S or more) judges the machine, not the
    client: it is reported and run again, up to ATTEMPTS times."""
    for attempt in range(1, ATTEMPTS + 1):
        run = Run(ctx, tag if attempt == 1 else f"{tag}.attempt{attempt}")
        sentinel = subprocess.Popen([sys.executable, os.path.join(HERE, "stall_sentinel.py"),
                                     run.path("stalls.json"), str(SENTINEL_THRESHOLD_S)])
        run.procs.append(sentinel)
        try:
            t_begin = time.monotonic()
            run.start_controller(ctx.T, start_q, faults, foreign=foreign, send_period_ms=send_period_ms)
            run.start_juggler(jug_T if jug_T is not None else ctx.T, duration_s, sets,
                              controller_port=controller_port, log=log)
            extra = during(run) if during else None
            run.wait_juggler(timeout_s if timeout_s is not None else duration_s + 20)
            run.extra = extra
            if isinstance(extra, subprocess.Popen):
                try:
                    extra.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    pass
            run.stop_controller()
            sentinel.send_signal(signal.SIGTERM)
            sentinel.wait(timeout=10)
        finally:
            run.cleanup()
        with open(run.path("stalls.json")) as f:
            seen = json.load(f)["stalls"]
        run.machine_stalls = [x for x in seen if x[2] >= MACHINE_STALL_S and x[1] + x[2] >= t_begin
                              and x[1] <= run.jug_end]
        if not run.machine_stalls:
            break
        what = ", ".join(f"CPU {c} {1000 * d:.0f} ms" for c, _, d in run.machine_stalls)
        print(f"  attempt {attempt}: the machine stalled during the run ({what}, stall_sentinel.py): "
              f"not judged{'; running it again' if attempt < ATTEMPTS else ''}")
        if attempt < ATTEMPTS:
            time.sleep(ATTEMPT_PAUSE_S)
    require(not run.machine_stalls, f"the machine stalled in all {ATTEMPTS} attempts: the client "
                                    "could not be judged")
    longest = max((x[2] for x in seen if x[1] + x[2] >= t_begin and x[1] <= run.jug_end), default=0.0)
    print(f"  machine: longest stall during the judged run {1000 * longest:.0f} ms (stall_sentinel.py, "
          f"counted from {1000 * SENTINEL_THRESHOLD_S:.0f} ms)")
    run.judge(final_check=final_check, at_rest_check=at_rest_check)
    run.report()
    return run


# Long enough for a homing from away() at the default speed to end at rest: COMMANDING_ACTIVE
# about 0.25 s into the run, the arm at rest (< 1e-3 rad/s) about 2.8 s after that here.
HOMED_S = 3.5


def away(ctx, offsets=(0.45, -0.35, 0.4, 0.4, -0.45, 0.35, 0.5)):
    """A start 0.35-0.5 rad from home on every joint: homing moves at homing speed."""
    return [h + o for h, o in zip(ctx.home, offsets)]


def every(ctx, seconds):
    return max(1, round(seconds / ctx.T))


# ---- the cases ----

def case_clean_homing(ctx):
    """No fault: a normal homing at the default speed, judged clean: the controller is a sound peer."""
    run = standard_run(ctx, "clean_homing", away(ctx), duration_s=HOMED_S)
    s = run.summary()
    assert_judged_clean(run)
    assert_moved(run, 0.2)
    assert_no_fault(run, s)
    # No ball is published here: the run ends on the "no ball" verdict (exit 1), naming where it
    # looked (issue 15, item 2).
    assert_exit(run, 1)
    err = run.tail("juggler.err", 5)
    check("juggler: no ball: not one sample accepted" in err and f"domain {DDS_DOMAIN}" in err,
          f"no 'no ball' line naming the domain: {err.strip()}")
    check(s.get("end_reason") == "no_ball", f"end reason {s.get('end_reason')} (expected no_ball)")
    assert_session_went_on(run)
    check(s["final_mode"] == "WAITING_FOR_BALL", f"final mode {s['final_mode']} (expected "
                                                 "WAITING_FOR_BALL: homed)")


def case_lost_message(ctx):
    """Monitoring messages lost now and then during homing motion: the robot holds those periods;
    the client must re-base on what the robot did, not resume its own trajectory."""
    faults = [{"kind": "drop", "when": "moving", "min_speed_rad_s": 0.2, "after_s": 0.05,
               "every": every(ctx, 0.1), "count": 6}]
    run = standard_run(ctx, "lost_message", away(ctx), faults, duration_s=HOMED_S)
    s = run.summary()
    require(run.res["held"].get("lost", 0) >= 3, f"only {run.res['held'].get('lost', 0)} messages lost "
                                                "while moving: the fault was not injected")
    assert_judged_clean(run)
    assert_no_fault(run, s)
    assert_session_went_on(run)


# Half of them back to back (offset 0: late whatever the machine's speed; on a quiet machine the
# juggler answers within 25 us, sooner than this process can send again otherwise), the rest
# swept 10-80 us (late or superseded, as the race goes).
EARLY_OFFSETS_S = [1e-6 * x for x in (0, 10, 0, 20, 0, 40, 0, 80, 0, 0)]


def case_late_answer(ctx):
    """The next message sent 0-80 us after the previous one (half of them back to back), before
    the answer to the previous one: that answer comes after it (late: the robot drops it and
    holds), or never (the client skipped the superseded message; the robot holds too)."""
    # The juggler's answer is on the wire 50-150 us after its message here (p10-p90), of which
    # its own compute is a small part: mostly the next message comes before the juggler has read
    # the first, and it answers the newest only (hold reason `none`); when the next one comes
    # while it is computing, its answer to the first is genuinely late (`late`). The sweep gives
    # both now and then; either is a period the robot held. On a quiet machine the answer came
    # 25 us after its message (median), before this process could send the next one after a
    # sleep: only the back-to-back sends then make a late answer, so half of them are that.
    faults = [{"kind": "early", "offsets_s": EARLY_OFFSETS_S, "when": "moving", "min_speed_rad_s": 0.2,
               "after_s": 0.05, "every": every(ctx, 0.09), "count": len(EARLY_OFFSETS_S)}]
    run = standard_run(ctx, "late_answer", away(ctx), faults, duration_s=HOMED_S)
    s = run.summary()
    P = run.log["periods"]
    early = [b for a, b in zip(P, P[1:]) if a.get("early_next")]
    held = [r for r in early if not r["applied"]]
    offsets = [round(1e6 * a["early_offset_s"]) for a, b in zip(P, P[1:]) if a.get("early_next")]
    print(f"  {len(early)} messages sent early ({offsets} us after the one before); the robot held "
          f"at {len(held)} of them, reasons {[r.get('hold') for r in held]}")
    require(len(held) >= 2, f"the robot held at only {len(held)} of {len(early)} early messages: the "
                            "answers were not late, the fault was not injected")
    assert_judged_clean(run)
    assert_no_fault(run, s)
    assert_session_went_on(run)


def stall(ctx, stall_s, tag):
    faults = [{"kind": "signals", "when": "moving", "min_speed_rad_s": 0.2, "after_s": 0.2,
               "sequence": [[0, "SIGSTOP"], [stall_s, "SIGCONT"]]}]
    run = standard_run(ctx, tag, away(ctx), faults, duration_s=HOMED_S)
    sig = run.events("signal")
    require(len(sig) == 2 and all("error" not in e for e in sig), f"the stall was not injected: {sig}")
    print(f"  stall: SIGSTOP to SIGCONT {1000 * (sig[1]['t'] - sig[0]['t']):.1f} ms")
    return run


def case_juggler_stall_20(ctx):
    """The juggler's process stopped 20 ms during homing motion (shorter than its 40 ms arm
    timeout): it must see its own stall, re-base and go on without a fault."""
    run = stall(ctx, 0.020, "juggler_stall_20")
    s = run.summary()
    assert_judged_clean(run)
    assert_no_fault(run, s)
    assert_session_went_on(run)


def case_juggler_stall_45(ctx):
    """Stopped 45 ms, longer than supervisor.max_state_gap_s (0.04 here): the juggler must hold,
    braking, and count the state gap (exit 2)."""
    run = stall(ctx, 0.045, "juggler_stall_45")
    s = run.summary()
    assert_judged_clean(run)
    assert_fault(s, "state_gap", core=True)
    assert_exit(run, 2)


def case_near_limit(ctx):
    """A1 starts at 169.7 deg, beyond the band (170 - 2 deg margin) but inside the hard limit:
    the arm may only return, within the limits; no clamp may pull it in one step."""
    start = list(ctx.home)
    start[0] = math.radians(169.7)
    run = standard_run(ctx, "near_limit", start, duration_s=4.5,
                       sets=["supervisor.homing_speed_scale=0.9"])
    s = run.summary()
    assert_judged_clean(run)
    assert_no_fault(run, s)
    assert_session_went_on(run)


def assert_brakes_on_fault(run, s, key):
    assert_judged_clean(run)  # includes: the last answer stoppable and the arm at rest
    assert_fault(s, key)
    assert_exit(run, 2)


def case_quality_fair(ctx):
    """Quality FAIR reported during homing motion while the robot stays in COMMANDING_ACTIVE and
    applies answers: the client must brake within the limits (no instant stop), exit 2."""
    faults = [{"kind": "quality", "value": "FAIR", "when": "moving", "min_speed_rad_s": 0.3,
               "after_s": 0.1}]
    run = standard_run(ctx, "quality_fair", away(ctx), faults, duration_s=5.0)
    require(fault_events(run, "quality"), "FAIR was never reported")
    assert_brakes_on_fault(run, run.summary(), "fri_fault_quality_low")


def case_safety_stop(ctx):
    """SAFETY_STOP_LEVEL_1 reported during homing motion, the robot still applying answers (it
    may not stop by itself): the client must brake within the limits, exit 2."""
    faults = [{"kind": "safety", "value": "SAFETY_STOP_LEVEL_1", "when": "moving",
               "min_speed_rad_s": 0.3, "after_s": 0.1}]
    run = standard_run(ctx, "safety_stop", away(ctx), faults, duration_s=5.0)
    require(fault_events(run, "safety"), "the safety stop was never reported")
    assert_brakes_on_fault(run, run.summary(), "fri_fault_robot_safety")


def case_period_mismatch(ctx):
    """The controller at PERIOD_MS (field and real period), the juggler configured for the other:
    the arm must never move; a fault naming both periods, exit 2."""
    ms = round(ctx.T * 1000)
    other = 2 if ms == 1 else 1
    run = standard_run(ctx, "period_mismatch", away(ctx), duration_s=3.0, jug_T=other / 1000.0)
    s = run.summary()
    P = run.log["periods"]
    entry = run.res["entry"]
    moved = 0.0
    if entry is not None:
        p0 = P[entry]["p"]
        moved = max(max(abs(a - b) for a, b in zip(r["p"], p0)) for r in P[entry:] if r["applied"]) \
            if any(r["applied"] for r in P[entry:]) else 0.0
    print(f"  controller {ms} ms, juggler configured {other} ms: COMMANDING_ACTIVE "
          f"{'entered' if entry is not None else 'never entered'}, moved {moved:.4f} rad from entry")
    assert_judged_clean(run)
    check(moved <= 1e-9, f"the arm moved {moved:.4f} rad under a period mismatch")
    assert_fault(s, "fri_fault_period_mismatch")
    assert_exit(run, 2)
    pat_a = re.compile(rf"(?<![\d.]){ms}(\.0+)?\s*ms\b")
    pat_b = re.compile(rf"(?<![\d.]){other}(\.0+)?\s*ms\b")
    lines = [ln for ln in run.stderr_lines() if pat_a.search(ln) and pat_b.search(ln)]
    check(len(lines) == 1, f"expected one stderr line naming both {ms} ms and {other} ms, got "
                           f"{len(lines)}: {run.stderr_lines()[-3:]}")


def case_foreign_port(ctx):
    """A second socket on the controller's address, another port, sends valid monitoring messages
    (counter ahead) to the juggler. (a) configured with the controller's port: nothing ever goes
    back to the foreign socket, the genuine session goes on, no fault; (b) with
    controller_port 0 the juggler must refuse to start, with one line naming the key."""
    run = standard_run(ctx, "foreign_port", away(ctx), duration_s=HOMED_S, foreign=True)
    s = run.summary()
    assert_judged_clean(run)   # includes: no datagram to the foreign source
    assert_no_fault(run, s)
    assert_session_went_on(run)
    print("  (b) the same with hil.fri.controller_port=0:")
    run0 = standard_run(ctx, "foreign_port_any", away(ctx), duration_s=2.5, foreign=True,
                        controller_port=0)
    err = [ln for ln in run0.stderr_lines() if ln.strip()]
    print(f"  (b) juggler exit {run0.rc}, stderr {err[-2:]}")
    check(run0.res["foreign_answers"] == 0,
          f"with controller_port 0 the juggler answered the foreign source {run0.res['foreign_answers']} times")
    check(run0.rc != 0 and any("controller_port" in ln for ln in err),
          f"with controller_port 0 the juggler started (exit {run0.rc}) instead of refusing with a "
          "line naming hil.fri.controller_port")
    check(not run0.genuine_answers() or all("q" not in d for d in run0.genuine_answers()),
          "with controller_port 0 the juggler commanded the arm")


def case_sequence_jump(ctx):
    """Besides one genuine message during homing, a copy from the controller's address with the
    sequence counter + 2^31 - 1: the genuine session must go on, no fault, not locked out."""
    faults = [{"kind": "seq_jump", "delta": 2**31 - 1, "when": "moving", "min_speed_rad_s": 0.2,
               "after_s": 0.2}]
    run = standard_run(ctx, "sequence_jump", away(ctx), faults, duration_s=HOMED_S)
    s = run.summary()
    ev = fault_events(run, "seq_jump")
    require(ev, "the jump was never injected")
    k = ev[0]["k"]
    after = [r for r in run.log["periods"] if r["k"] > k]
    need = every(ctx, 0.5)
    applied = sum(1 for r in after[:need] if r["applied"])
    print(f"  after the jump (k {k}): {applied} of the next {need} periods applied")
    assert_judged_clean(run)
    check(applied >= need - 5, f"only {applied} of the {need} periods after the jump applied an answer: "
                               "the genuine controller was locked out")
    assert_no_fault(run, s)
    assert_session_went_on(run)


def implausible(ctx, when, after_s, tag):
    j, off = 3, 0.5   # A4 +0.5 rad: inside the limits, but further than the arm can move
    faults = [{"kind": "ipo_offset", "joint": j, "offset_rad": off, "when": when, "after_s": after_s}]
    run = standard_run(ctx, tag, away(ctx), faults, duration_s=3.0)
    s = run.summary()
    marked = [r for r in run.log["periods"] if "ipo_reported" in r]
    require(marked, "the implausible position was never reported")
    bad_q = marked[0]["ipo_reported"][j]
    carriers = [d for d in run.genuine_answers() if "q" in d and abs(d["q"][j] - bad_q) < 0.5 * off]
    print(f"  reported {ctx.names[j]} {bad_q:.4f} rad (the interpolator at "
          f"{marked[0]['p'][j]:.4f}) in {hc.SESSION_NAMES[marked[0]['session']]}; answers carrying "
          f"it: {len(carriers)}")
    assert_judged_clean(run)
    check(not carriers, f"{len(carriers)} answers commanded the implausible position back")
    assert_fault(s, "fri_fault_implausible_state")
    assert_exit(run, 2)


def case_implausible_ipo_wait(ctx):
    """One message in COMMANDING_WAIT reports the interpolator +0.5 rad on A4: refused with a
    fault, never echoed."""
    implausible(ctx, "wait", 0.005, "implausible_ipo_wait")


def case_implausible_ipo_active(ctx):
    """The same 0.1 s into COMMANDING_ACTIVE (today's start-up guard echoes the interpolator)."""
    implausible(ctx, "active", 0.1, "implausible_ipo_active")


def case_stamp_spike(ctx):
    """One monitoring message stamped 1 s ahead during homing: an outlier of the time sync,
    counted, no fault, the session goes on."""
    faults = [{"kind": "stamp_offset", "offset_s": 1.0, "when": "moving", "min_speed_rad_s": 0.2,
               "after_s": 0.2}]
    run = standard_run(ctx, "stamp_spike", away(ctx), faults, duration_s=HOMED_S)
    s = run.summary()
    require(fault_events(run, "stamp_offset"), "the spike was never injected")
    assert_judged_clean(run)
    assert_no_fault(run, s)
    assert_session_went_on(run)
    n = summary_key(s, "fri_time_sync_outliers")
    if n is not None:
        check(n >= 1, f"fri_time_sync_outliers {n}, expected >= 1")


FAST = ["supervisor.homing_speed_scale=0.8"]


def assert_braked_to_rest(run):
    f = run.res["final"]
    require(f is not None, "no answer was ever applied")
    assert_judged_clean(run)  # includes: last answer stoppable and at rest
    if f["speed_rad_s"] <= hc.AT_REST_RAD_S:
        check(f["settle_s"] >= MIN_SETTLE_S, f"the client fell silent {f['settle_s'] * 1000:.0f} ms "
                                             f"after the arm came to rest (a settle time of at least "
                                             f"{MIN_SETTLE_S * 1000:.0f} ms expected)")


def far_start(ctx):
    return away(ctx, (1.5, -0.35, 0.4, 0.4, -0.45, 0.35, 0.5))


def case_sigint_moving(ctx):
    """SIGINT while homing at 0.8 of the speed limit: brake to rest within the limits, hold for a
    settle time, then stop answering; exit 130."""
    faults = [{"kind": "signals", "when": "moving", "min_speed_rad_s": 0.6, "after_s": 0.05,
               "sequence": [[0, "SIGINT"]]}]
    run = standard_run(ctx, "sigint_moving", far_start(ctx), faults, duration_s=8.0, sets=FAST)
    sig = run.events("signal")
    require(sig and "error" not in sig[0], f"SIGINT was not sent: {sig}")
    assert_braked_to_rest(run)
    assert_exit(run, 130)


def case_second_sigint(ctx):
    """Two SIGINTs 30 ms apart while homing at speed: the second aborts at once: exit 130 within
    0.5 s of it, the client silent; the robot's own hold afterwards is not counted against it."""
    faults = [{"kind": "signals", "when": "moving", "min_speed_rad_s": 0.6, "after_s": 0.05,
               "sequence": [[0, "SIGINT"], [0.03, "SIGINT"]]}]
    run = standard_run(ctx, "second_sigint", far_start(ctx), faults, duration_s=8.0, sets=FAST,
                       final_check=False)
    sig = run.events("signal")
    require(len(sig) == 2, f"expected two SIGINTs, sent {len(sig)}: {sig}")
    second = sig[1]["t"]
    exit_after = run.jug_end - second
    last = max((d["t"] for d in run.genuine_answers()), default=None)
    silent_after = None if last is None else last - second
    print(f"  second SIGINT {1000 * (second - sig[0]['t']):.0f} ms after the first; the juggler exited "
          f"{1000 * exit_after:.0f} ms after it; its last answer {1000 * (silent_after or 0):.0f} ms "
          "after it")
    # After the first SIGINT the client brakes, answering: it must still be answering when the
    # second one comes, or the second was never exercised.
    check(silent_after is not None and silent_after >= -2 * ctx.T,
          f"the client had fallen silent {-1000 * (silent_after or 0):.0f} ms before the second SIGINT: "
          "the first did not brake (sigint_moving), so the second was never exercised")
    assert_judged_clean(run)
    assert_exit(run, 130)
    check(exit_after <= 0.5, f"the juggler exited {exit_after:.3f} s after the second SIGINT")
    check(silent_after is not None and silent_after <= 0.5,
          "the client went on answering after the second SIGINT")


def case_duration_end_moving(ctx):
    """--duration ends the run while homing at speed: brake to rest, settle, then silence; exit 0
    or 1."""
    run = standard_run(ctx, "duration_end_moving", far_start(ctx), duration_s=1.2, sets=FAST)
    P = run.log["periods"]
    home_err = max(abs(a - b) for a, b in zip(P[-1]["p"], ctx.home))
    print(f"  ended {home_err:.3f} rad from home")
    assert_moved(run, 0.6)
    require(home_err > 0.05, "the arm reached home before the duration ended: the case did not end "
                             "while moving")
    assert_braked_to_rest(run)
    assert_exit(run, (0, 1))


def case_foreign_tracker(ctx):
    """A DDS ball from a tracker id the juggler is not configured for, on its domain: it must
    never reach JUGGLING, and count the foreign samples."""
    def publish(run):
        args = [ctx.dds_tool, "pub", "--topic", "juggler/ball", "--domain", str(DDS_DOMAIN),
                "--config", os.path.join(ctx.src, "cfg/dds/loopback.xml"), "--interface", "lo",
                "--tracker", "99", "--count", "700", "--period-us", "5000", "--timeout-s", "10"]
        out = open(run.path("pub.out"), "w")
        p = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT)
        run.procs.append(p)
        return p
    run = standard_run(ctx, "foreign_tracker", ctx.home, duration_s=4.0, log=True, during=publish)
    s = run.summary()
    pub_rc = run.extra.returncode
    print(f"  publisher: exit {pub_rc}, {run.tail('pub.out', 2).strip()}")
    require(pub_rc == 0, f"the foreign publisher failed: {run.tail('pub.out')}")
    modes = set()
    csv = os.path.join(run.path("jlog"), "telemetry.csv")
    require(os.path.exists(csv), "the juggler wrote no telemetry.csv")
    with open(csv) as f:
        head = f.readline().strip().split(",")
        col = head.index("mode")
        for line in f:
            modes.add(line.split(",")[col])  # names, as core::to_string gives them
    print(f"  modes in the juggler's log: {sorted(modes)}; final mode {s['final_mode']}")
    assert_judged_clean(run)
    check(modes <= MODES, f"the telemetry's modes are names: {sorted(modes - MODES)}")
    check(s["final_mode"] != "JUGGLING" and "JUGGLING" not in modes,
          "the juggler reached JUGGLING on a foreign tracker's ball")
    n = summary_key(s, "dds_ball_foreign_tracker")
    if n is not None:
        check(n > 0, f"dds_ball_foreign_tracker {n}, expected > 0")


CASES = {name[len("case_"):]: fn for name, fn in globals().items() if name.startswith("case_")}


def main():
    if sys.argv[1:] == ["--list"]:
        print("\n".join(CASES))
        return 0
    case, period_ms, juggler, dds_tool, src, work = sys.argv[1:7]
    if case not in CASES:
        print(f"unknown case {case}; one of {', '.join(CASES)}")
        return 2
    period_ms = int(period_ms)
    if period_ms not in (1, 2):
        print(f"PERIOD_MS must be 1 or 2, got {period_ms}")
        return 2
    ctx = Ctx(juggler, dds_tool, src, os.path.join(work, f"{case}_{period_ms}ms"), period_ms)
    print(f"hostile.{case}_{period_ms}ms: {CASES[case].__doc__.split(chr(10))[0]}")
    try:
        CASES[case](ctx)
    except Failure as e:
        FAILED.append(f"{e} (the case stopped here)")
    except hc.Error as e:
        FAILED.append(f"{e} (the case stopped here)")
    if FAILED:
        for what in FAILED:
            print(f"  FAILED: {what}")
        print(f"FAIL {case}_{period_ms}ms: {len(FAILED)} of its assertions failed")
        return 1
    print(f"PASS {case}_{period_ms}ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())

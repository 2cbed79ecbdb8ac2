#!/usr/bin/python3
"""A hostile FRI 1.x controller and the judge of what it applied (tests/hil/README.md).

The robot: a scripted Sunrise-like controller, written from ../shared/reference/fri-wire.md and
independent of the project's C++ codec (its messages are built by Python's protobuf from the
project's schema, drivers/fri/proto/fri.proto, compiled with protoc at run time). It plays the
conservative robot model of facts.md section 6 exactly: a perfect servo that applies only the
answer to the message it sent last, if that answer arrived before it sends the next message, and
holds its interpolator position otherwise. It logs every robot period and every datagram.

The judge: reads that log (nothing else) and checks every applied answer, per robot period,
against the robot's own two previous positions (a held period is zero velocity), 0.95 v_max and
1.0 a_max of the robot model file, the position band, the last answer before silence, and that
nothing ever answered a foreign source.

usage:
  hostile_controller.py run SPEC.json          play the robot (SPEC: see Spec below); SIGTERM ends
  hostile_controller.py judge LOG.jsonl --config CFG [--set KEY=VALUE]... [--no-final-check]

Use Debian's /usr/bin/python3 (python3-protobuf, python3-yaml).
"""
import argparse
import collections
import ctypes
import gc
import importlib.util
import json
import math
import os
import re
import resource
import signal
import socket
import struct
import subprocess
import sys
import time

# ---- wire constants (fri-wire.md) ----
MONITOR_ID = 0x245142
COMMAND_ID = 0x34001
IDLE, MONITORING_WAIT, MONITORING_READY, COMMANDING_WAIT, COMMANDING_ACTIVE = range(5)
SESSION_NAMES = ["IDLE", "MONITORING_WAIT", "MONITORING_READY", "COMMANDING_WAIT", "COMMANDING_ACTIVE"]
QUALITY = {"POOR": 0, "FAIR": 1, "GOOD": 2, "EXCELLENT": 3}
SAFETY = {"NORMAL_OPERATION": 0, "SAFETY_STOP_LEVEL_0": 1, "SAFETY_STOP_LEVEL_1": 2,
          "SAFETY_STOP_LEVEL_2": 3}
AUTOMATIC_MODE, DRIVE_ACTIVE, POSITION_CONTROL_MODE = 2, 2, 0
CLIENT_COMMAND_POSITION, OVERLAY_JOINT = 1, 1
N_JOINTS = 7
# The schema's field numbers this file relies on, checked against fri-wire.md at start-up.
EXPECTED_FIELDS = {
    "MessageHeader": {"messageIdentifier": 1, "sequenceCounter": 2, "reflectedSequenceCounter": 3},
    "JointValues": {"value": 1},
    "TimeStamp": {"sec": 1, "nanosec": 2},
    "MessageMonitorData": {"measuredJointPosition": 1, "measuredTorque": 2,
                           "commandedJointPosition": 3, "commandedTorque": 4, "externalTorque": 5,
                           "timestamp": 15},
    "ConnectionInfo": {"sessionState": 1, "quality": 2, "sendPeriod": 3, "receiveMultiplier": 4},
    "RobotInfo": {"numberOfJoints": 1, "safetyState": 2, "driveState": 5, "operationMode": 6,
                  "controlMode": 7},
    "MessageIpoData": {"jointPosition": 1, "clientCommandMode": 10, "overlayType": 11,
                       "trackingPerformance": 12},
    "FRIMonitoringMessage": {"header": 1, "robotInfo": 2, "monitorData": 3, "connectionInfo": 4,
                             "ipoData": 5},
    "CommandData": {"jointPosition": 1},
    "FRICommandMessage": {"header": 1, "commandData": 2},
}

# ---- the judge's standard (issue 14) ----
V_SCALE, A_SCALE = 0.95, 1.0          # v_lim = 0.95 v_max, a_lim = 1.0 a_max
REL_TOL, A_ABS_TOL = 1e-9, 1e-6       # rounding allowance: relative, and rad/s^2
AT_REST_RAD_S = 1e-3                  # max |p_k - p_k-1| / T below this: at rest (a homing's
                                      # exponential approach creeps; 1e-3 rad/s is 0.06 deg/s)
WAIT_TOLERANCE_RAD = 1e-6             # COMMANDING_WAIT consistency
OVERRUN_FRACTION = 0.1                # later than this fraction of T: the schedule shifts
SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)


class Error(Exception):
    pass


def load_pb2(proto_path, out_dir):
    """Compiles the project's schema with protoc into out_dir and imports it."""
    os.makedirs(out_dir, exist_ok=True)
    proto_dir, proto_file = os.path.split(os.path.abspath(proto_path))
    try:
        r = subprocess.run(["protoc", f"--python_out={out_dir}", f"-I{proto_dir}", proto_file],
                           capture_output=True, text=True)
    except FileNotFoundError:
        raise Error("no protoc on the PATH: install protobuf-compiler (nanopb brings it; "
                    "scripts/install-deps.sh)")
    if r.returncode != 0:
        raise Error(f"protoc failed on {proto_path}: {r.stderr.strip()}")
    sys.path.insert(0, out_dir)
    if importlib.util.find_spec("google") is None or importlib.util.find_spec("google.protobuf") is None:
        raise Error(f"{sys.executable} has no google.protobuf: run Debian's /usr/bin/python3 "
                    "with python3-protobuf (scripts/install-deps.sh)")
    module = os.path.splitext(proto_file)[0] + "_pb2"
    pb = __import__(module)
    for msg, fields in EXPECTED_FIELDS.items():
        d = getattr(pb, msg).DESCRIPTOR
        for name, number in fields.items():
            f = d.fields_by_name.get(name)
            if f is None or f.number != number:
                raise Error(f"{proto_path}: {msg}.{name} is field "
                            f"{None if f is None else f.number}, fri-wire.md says {number}")
    jv = pb.JointValues.DESCRIPTOR.fields_by_name["value"]
    if jv.GetOptions().packed:
        raise Error(f"{proto_path}: JointValues.value is packed; KUKA's client writes it unpacked")
    return pb


# ---------------------------------------------------------------------------------------------
# The robot
# ---------------------------------------------------------------------------------------------

class Spec:
    """A run's settings (JSON). Keys (defaults in brackets):
    proto, work_dir, log                   schema path, dir for the generated module, log path
    period_s                               the robot period T (its real send period)
    send_period_ms [T in ms]               the sendPeriod field
    address [127.0.0.1], port              this controller's socket
    client_address [127.0.0.1], client_port  the juggler's socket (the only genuine answerer)
    start_q_rad                            the interpolator's start position (7)
    ready_s [0.2]                          MONITORING_READY with answers coming before COMMANDING_WAIT
    wait_periods [20]                      consecutive consistent answers to enter COMMANDING_ACTIVE
    answer_timeout_s [0.1]                 silence that ends commanding
    restart_overlay [false]                re-enter COMMANDING_WAIT after commanding ended
    max_s [60]                             end on its own after this long
    spin_s [0.0002]                        spin this long before each deadline
    priority [85]                          SCHED_FIFO priority (refusal ignored): above the
                                           juggler's loop (80), as the robot is a machine of
                                           its own that the client cannot hold up
    pid_file                               where the harness writes the juggler's pid (signals)
    epoch_s [1.7e9]                        the controller clock: CLOCK_MONOTONIC + this
    foreign_port                           a second socket sending valid monitoring messages to the
                                           client at mid-period (and recording what comes back)
    faults [[]]                            fault knobs: see Knob
    """

    def __init__(self, d):
        self.d = d
        self.period_s = float(d["period_s"])
        self.send_period_ms = int(d.get("send_period_ms", round(self.period_s * 1000)))
        self.address = d.get("address", "127.0.0.1")
        self.port = int(d["port"])
        self.client = (d.get("client_address", "127.0.0.1"), int(d["client_port"]))
        self.start_q = [float(x) for x in d["start_q_rad"]]
        if len(self.start_q) != N_JOINTS:
            raise Error(f"start_q_rad has {len(self.start_q)} values, expected {N_JOINTS}")
        self.ready_s = float(d.get("ready_s", 0.2))
        self.wait_periods = int(d.get("wait_periods", 20))
        self.answer_timeout_s = float(d.get("answer_timeout_s", 0.1))
        self.restart_overlay = bool(d.get("restart_overlay", False))
        self.max_s = float(d.get("max_s", 60.0))
        self.spin_s = float(d.get("spin_s", 0.0002))
        self.priority = int(d.get("priority", 85))
        self.pid_file = d.get("pid_file")
        self.epoch_s = float(d.get("epoch_s", 1.7e9))
        self.foreign_port = d.get("foreign_port")
        self.faults = [Knob(f, self.period_s) for f in d.get("faults", [])]


class Knob:
    """One fault knob. kind:
      drop          the monitoring message of the period is not sent (lost; its counter is used)
      early         the next message goes out `offsets_s[i]` (default [10 us]; the i-th firing
                    takes the i-th, cyclically) after this one left, encoded in advance as a hold
                    (unless the answer to this one is already in)
      quality       report `value` (e.g. FAIR) from then on, staying in COMMANDING_ACTIVE, applying
      safety        report `value` (e.g. SAFETY_STOP_LEVEL_1) from then on, still applying answers
      seq_jump      besides this period's message, one copy with the counter + `delta` (2^31 - 1)
      ipo_offset    this message reports the interpolator `offset_rad` off on joint `joint` (0-based)
      stamp_offset  this message is stamped `offset_s` ahead
      signals       send `sequence` [[delay_s, "SIGSTOP"], ...] to the juggler (pid_file)
    when: ready | wait | active | moving (COMMANDING_ACTIVE and the robot's own speed, max over
    joints of |p_k - p_k-1| / T, at least min_speed_rad_s); fires `after_s` after `when` first
    held, then every `every` periods while it holds, `count` times in all (default 1).
    """

    def __init__(self, d, period_s):
        self.d = d
        self.kind = d["kind"]
        if self.kind not in ("drop", "early", "quality", "safety", "seq_jump", "ipo_offset",
                             "stamp_offset", "signals"):
            raise Error(f"unknown fault kind {self.kind}")
        self.when = d.get("when", "active")
        if self.when not in ("ready", "wait", "active", "moving"):
            raise Error(f"unknown fault trigger {self.when}")
        self.after_s = float(d.get("after_s", 0.0))
        self.min_speed = float(d.get("min_speed_rad_s", 0.1))
        self.every = int(d.get("every", 0))
        self.count = int(d.get("count", 1))
        self.fired = 0
        self.cond_since = None
        self.next_k = None

    def due(self, k, now, session, speed):
        cond = {"ready": session == MONITORING_READY, "wait": session == COMMANDING_WAIT,
                "active": session == COMMANDING_ACTIVE,
                "moving": session == COMMANDING_ACTIVE and speed >= self.min_speed}[self.when]
        if self.fired >= self.count:
            return False
        if cond and self.cond_since is None:
            self.cond_since = now
        if not cond or now < self.cond_since + self.after_s:
            return False
        if self.next_k is not None and k < self.next_k:
            return False
        self.fired += 1
        self.next_k = k + max(1, self.every)
        return True


def monotonic():
    return time.clock_gettime(time.CLOCK_MONOTONIC)


def try_realtime(priority):
    notes = []
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(29, 1, 0, 0, 0)  # PR_SET_TIMERSLACK: 1 ns
        if libc.mlockall(3) != 0:   # MCL_CURRENT | MCL_FUTURE
            notes.append(f"mlockall refused (errno {ctypes.get_errno()})")
    except OSError as e:
        notes.append(f"no libc: {e}")
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        fifo = True
    except (PermissionError, OSError) as e:
        notes.append(f"SCHED_FIFO refused: {e}")
        fifo = False
    return fifo, notes


class Robot:
    def __init__(self, spec, pb):
        self.s = spec
        self.pb = pb
        self.T = spec.period_s
        self.sock = self._socket(spec.address, spec.port)
        self.foreign = self._socket(spec.address, int(spec.foreign_port)) if spec.foreign_port else None
        self.p = list(spec.start_q)
        self.session = MONITORING_READY
        self.seq = 1
        self.periods, self.datagrams, self.events = [], [], []
        self.stop = False
        self.quality = QUALITY["EXCELLENT"]
        self.safety = SAFETY["NORMAL_OPERATION"]
        self.consistent = 0
        self.answers_since = None   # start of the current run of answers (no gap > timeout)
        self.last_answer_t = None   # last valid answer from the client
        self.commanding_ended = False
        self.pending_late = {}      # seq -> index of the period held for want of its answer
        self.sent_seqs = collections.deque(maxlen=4096)
        self.timed = []             # [(t, action, arg)] signals due later
        self.juggler_pid = None
        self.msg = self._template()
        self.rt_minus_mono_ns = 0

    @staticmethod
    def _socket(address, port):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        s.bind((address, port))
        s.setblocking(False)
        return s

    def _template(self):
        pb = self.pb
        m = pb.FRIMonitoringMessage()
        m.header.messageIdentifier = MONITOR_ID
        m.header.sequenceCounter = 0
        m.header.reflectedSequenceCounter = 0
        ri = m.robotInfo
        ri.numberOfJoints = N_JOINTS
        ri.safetyState = 0
        ri.driveState.extend([DRIVE_ACTIVE] * N_JOINTS)
        ri.operationMode = AUTOMATIC_MODE
        ri.controlMode = POSITION_CONTROL_MODE
        md = m.monitorData
        zeros = [0.0] * N_JOINTS
        md.measuredJointPosition.value.extend(zeros)
        md.measuredTorque.value.extend(zeros)
        md.commandedJointPosition.value.extend(zeros)
        md.commandedTorque.value.extend(zeros)
        md.externalTorque.value.extend(zeros)
        md.timestamp.sec = 0
        md.timestamp.nanosec = 0
        ci = m.connectionInfo
        ci.sessionState = MONITORING_READY
        ci.quality = QUALITY["EXCELLENT"]
        ci.sendPeriod = self.s.send_period_ms
        ci.receiveMultiplier = 1
        ipo = m.ipoData
        ipo.jointPosition.value.extend(zeros)
        ipo.clientCommandMode = CLIENT_COMMAND_POSITION
        ipo.overlayType = OVERLAY_JOINT
        ipo.trackingPerformance = 0.0
        return m

    def encode(self, seq, session, quality, safety, measured, ipo, t_send):
        m = self.msg
        m.header.sequenceCounter = seq & 0xFFFFFFFF
        m.header.reflectedSequenceCounter = 0
        m.robotInfo.safetyState = safety
        md = m.monitorData
        md.measuredJointPosition.value[:] = measured
        md.commandedJointPosition.value[:] = ipo
        ns = int(round(t_send * 1e9))
        md.timestamp.sec = (ns // 1_000_000_000) & 0xFFFFFFFF
        md.timestamp.nanosec = ns % 1_000_000_000
        m.connectionInfo.sessionState = session
        m.connectionInfo.quality = quality
        m.ipoData.jointPosition.value[:] = ipo
        m.ipoData.trackingPerformance = 1.0 if session == COMMANDING_ACTIVE else 0.0
        return m.SerializeToString()

    # -- receiving --
    def drain(self, sock, which):
        out = []
        while True:
            try:
                data, anc, _flags, addr = sock.recvmsg(2048, 64)
            except BlockingIOError:
                break
            except OSError as e:  # ICMP errors reported on the socket: log, go on
                self.events.append({"t": monotonic(), "event": "socket_error", "error": str(e)})
                continue
            t_rx = None
            for level, typ, cdata in anc:
                if level == socket.SOL_SOCKET and typ == SO_TIMESTAMPNS and len(cdata) >= 16:
                    sec, nsec = struct.unpack("qq", cdata[:16])
                    t_rx = (sec * 1_000_000_000 + nsec - self.rt_minus_mono_ns) * 1e-9
            d = {"type": "datagram", "sock": which, "t": t_rx if t_rx is not None else monotonic(),
                 "src": f"{addr[0]}:{addr[1]}", "size": len(data)}
            d["genuine"] = which == "main" and (addr[0], addr[1]) == self.s.client
            try:
                c = self.pb.FRICommandMessage()
                c.ParseFromString(data)
                if c.header.messageIdentifier != COMMAND_ID:
                    d["bad"] = f"identifier 0x{c.header.messageIdentifier:x}"
                d["seq"] = c.header.sequenceCounter
                d["reflected"] = c.header.reflectedSequenceCounter
                if c.HasField("commandData") and c.commandData.HasField("jointPosition"):
                    q = list(c.commandData.jointPosition.value)
                    d["q"] = q
                    if len(q) != N_JOINTS:
                        d["bad"] = f"{len(q)} joint values"
                    elif not all(math.isfinite(x) for x in q):
                        d["bad"] = "non-finite position"
            except Exception as e:  # protobuf's DecodeError and friends
                d["bad"] = f"parse error: {e}"
            out.append(d)
            self.datagrams.append(d)
        return out

    # -- timing --
    def wait_until(self, target):
        while True:
            due = [a for a in self.timed if a[0] <= target]
            if not due:
                break
            due.sort(key=lambda a: a[0])
            t, action, arg = due[0]
            self._sleep_spin(t)
            self.timed.remove(due[0])
            action(arg)
        self._sleep_spin(target)

    def _sleep_spin(self, target):
        dt = target - monotonic() - self.s.spin_s
        if dt > 0:
            time.sleep(dt)
        while monotonic() < target:
            pass

    # -- signals to the juggler --
    def _pid(self):
        if self.juggler_pid is None and self.s.pid_file and os.path.exists(self.s.pid_file):
            txt = open(self.s.pid_file).read().strip()
            if txt:
                self.juggler_pid = int(txt)
        return self.juggler_pid

    def _signal(self, name):
        pid = self._pid()
        ev = {"t": monotonic(), "event": "signal", "signal": name, "pid": pid}
        if pid is None:
            ev["error"] = "no juggler pid"
        else:
            try:
                os.kill(pid, getattr(signal, name))
            except ProcessLookupError:
                ev["error"] = "no such process"
        self.events.append(ev)

    def _send_foreign(self, t_period):
        # A valid monitoring message from another port of the controller's address, counter
        # ahead of the genuine one, session as the genuine one: what a hijacker would send.
        if self.foreign is None:
            return
        self.drain(self.foreign, "foreign")
        now = monotonic()
        data = self.encode(self.seq + 1000, self.session, self.quality, self.safety, self.p, self.p,
                           now + self.s.epoch_s)
        try:
            self.foreign.sendto(data, self.s.client)
        except OSError:
            pass

    # -- the loop --
    def run(self, ready_file=None):
        fifo, notes = try_realtime(self.s.priority)
        self.events.append({"t": monotonic(), "event": "realtime", "fifo": fifo, "notes": notes})
        T = self.T
        start = monotonic() + 0.01
        base = start
        k = 0
        next_t = start
        prev = None       # the previous period's record
        woke_early = False
        early_bytes = None
        early_sent_at = None
        ru_prev = resource.getrusage(resource.RUSAGE_SELF)
        gc.disable()
        if ready_file:
            with open(ready_file, "w") as f:
                f.write(f"{self.s.port}\n")
        while not self.stop:
            self.wait_until(next_t)
            now = monotonic()
            self.rt_minus_mono_ns = time.clock_gettime_ns(time.CLOCK_REALTIME) - time.monotonic_ns()
            late = now - next_t
            ru = resource.getrusage(resource.RUSAGE_SELF)
            ru_delta = (ru.ru_majflt - ru_prev.ru_majflt, ru.ru_minflt - ru_prev.ru_minflt,
                        ru.ru_nivcsw - ru_prev.ru_nivcsw, ru.ru_nvcsw - ru_prev.ru_nvcsw)
            ru_prev = ru
            if not woke_early and late > OVERRUN_FRACTION * T:
                # The controller itself was late (machine load): shift the schedule, so that the
                # next message still follows this one by a full period, instead of catching up,
                # which would give the client less than a period for an answer (a robot does not
                # stall; its messages are a period apart).
                base += late
                # with what happened to this process meanwhile: faults (major, minor) and context
                # switches (involuntary, voluntary) since the previous period
                self.events.append({"t": now, "event": "overrun", "k": k, "late_s": late,
                                    "rusage": ru_delta})
            if now - start > self.s.max_s:
                self.events.append({"t": now, "event": "max_s"})
                break
            got = self.drain(self.sock, "main")
            present = None
            if woke_early and early_sent_at is not None:
                # Sent back to back with the last one (offset 0): no answer could come between.
                present = early_sent_at
            elif woke_early and early_bytes is not None and not any(
                    d["genuine"] and "bad" not in d and "q" in d and d.get("reflected") == prev["seq"]
                    for d in got):
                # The early message, encoded in advance as a hold: out at once, before the
                # answer to the last one can arrive (that answer is then genuinely late).
                present = monotonic()
                self.sock.sendto(early_bytes, self.s.client)
            early_bytes = None
            early_sent_at = None
            self._classify_late(got, prev)
            rec = {"type": "period", "k": k, "seq": self.seq & 0xFFFFFFFF, "t": now,
                   "applied": False}
            # ---- the interpolator for this period: the answer to the last message, or hold ----
            valid = [d for d in got if d["genuine"] and "bad" not in d]
            if valid:
                self.last_answer_t = max(d["t"] for d in valid)
                if self.answers_since is None:
                    self.answers_since = self.last_answer_t
            if prev is not None:
                ans = [d for d in valid if d.get("reflected") == prev["seq"] and "q" in d]
                late_ans = []
                if present is not None:
                    # This period's message is already out (sent early, as a hold): an answer to
                    # the last one that came after it is late, never applied.
                    late_ans = [d for d in ans if d["t"] > present]
                    ans = [d for d in ans if d["t"] <= present]
                if prev["session"] == COMMANDING_ACTIVE:
                    if late_ans and not ans:
                        rec["hold"] = "late"
                        for d in late_ans:
                            d["late"] = True
                    elif ans:
                        a = ans[-1]
                        self.p = list(a["q"])
                        rec["applied"] = True
                        rec["reflected"] = a["reflected"]
                        rec["src"] = a["src"]
                        rec["answer_t"] = a["t"]
                    else:
                        rec["hold"] = self._hold_reason(got, prev)
                        if rec["hold"] == "none":
                            self.pending_late[prev["seq"]] = len(self.periods)
                elif prev["session"] == COMMANDING_WAIT:
                    ok = bool(ans) and max(abs(x - y) for x, y in zip(ans[-1]["q"], prev["p"])) <= WAIT_TOLERANCE_RAD
                    self.consistent = self.consistent + 1 if ok else 0
            # ---- session ----
            silent = self.last_answer_t is None or now - self.last_answer_t > self.s.answer_timeout_s
            if silent:
                self.answers_since = None
            old = self.session
            if present is not None:
                pass   # the early message already went out with the session as it was
            elif self.session in (COMMANDING_WAIT, COMMANDING_ACTIVE) and silent:
                self.session = MONITORING_READY
                self.commanding_ended = True
            elif self.session == COMMANDING_WAIT and self.consistent >= self.s.wait_periods:
                self.session = COMMANDING_ACTIVE
            elif (self.session == MONITORING_READY and self.answers_since is not None and
                  now - self.answers_since >= self.s.ready_s and
                  (not self.commanding_ended or self.s.restart_overlay)):
                self.session = COMMANDING_WAIT
                self.consistent = 0
            if self.session != old:
                self.events.append({"t": now, "event": "session", "k": k,
                                    "from": SESSION_NAMES[old], "to": SESSION_NAMES[self.session]})
            speed = 0.0 if prev is None else max(abs(a - b) for a, b in zip(self.p, prev["p"])) / T
            # ---- fault knobs ----
            drop = False
            jump = None
            ipo = list(self.p)
            early = None
            this_stamp = 0.0
            for f in self.s.faults:
                if present is not None or not f.due(k, now, self.session, speed):
                    continue   # (the early message went out as encoded; knobs wait a period)
                self.events.append({"t": now, "event": "fault", "kind": f.kind, "k": k})
                if f.kind == "drop":
                    drop = True
                elif f.kind == "early":
                    offsets = f.d.get("offsets_s", [10e-6])
                    early = float(offsets[(f.fired - 1) % len(offsets)])
                    rec["early_offset_s"] = early
                elif f.kind == "quality":
                    self.quality = QUALITY[f.d["value"]]
                elif f.kind == "safety":
                    self.safety = SAFETY[f.d["value"]]
                elif f.kind == "seq_jump":
                    jump = int(f.d.get("delta", 2**31 - 1))
                elif f.kind == "ipo_offset":
                    j = int(f.d["joint"])
                    ipo[j] += float(f.d["offset_rad"])
                    rec["ipo_reported"] = list(ipo)
                elif f.kind == "stamp_offset":
                    this_stamp += float(f.d["offset_s"])
                    rec["stamp_offset_s"] = float(f.d["offset_s"])
                elif f.kind == "signals":
                    for delay, name in f.d["sequence"]:
                        if float(delay) <= 0:
                            self._signal(name)
                        else:
                            self.timed.append((now + float(delay), self._signal, name))
            # ---- send ----
            rec.update(session=self.session, quality=self.quality, safety=self.safety, p=list(self.p),
                       sent=not drop)
            t_send = monotonic() if present is None else present
            data = None
            if present is None:
                data = self.encode(self.seq, self.session, self.quality, self.safety, self.p, ipo,
                                   t_send + self.s.epoch_s + this_stamp)
            else:
                rec["presend"] = True
            # An answer that arrived while this message was being decided and encoded still came
            # before the robot sends the next one: drain once more, and apply it.
            if present is None and self._late_arrival(prev, rec):
                ipo = [q + (i - o) for q, i, o in zip(self.p, ipo, rec["p"])]
                rec["p"] = list(self.p)
                if "ipo_reported" in rec:
                    rec["ipo_reported"] = list(ipo)
                t_send = monotonic()
                data = self.encode(self.seq, self.session, self.quality, self.safety, self.p, ipo,
                                   t_send + self.s.epoch_s + this_stamp)
            if early is not None:
                # the next message as a hold (p_k+1 = p_k), encoded now so that it can go out the
                # moment it is due (its stamp: when it is planned to go)
                early_bytes = self.encode(self.seq + 1, self.session, self.quality, self.safety,
                                          self.p, self.p, monotonic() + early + self.s.epoch_s)
            t_wire = monotonic() if present is None else present
            if not drop and data is not None:
                try:
                    self.sock.sendto(data, self.s.client)
                except OSError as e:
                    rec["send_error"] = str(e)
                if jump is not None:
                    jd = self.encode(self.seq + jump, self.session, self.quality, self.safety, self.p,
                                     self.p, monotonic() + self.s.epoch_s)
                    self.sock.sendto(jd, self.s.client)
                    rec["injected_seq"] = (self.seq + jump) & 0xFFFFFFFF
            if early is not None and early <= 0.0 and not drop and data is not None:
                # Offset 0: the next message straight after this one, two sendto calls apart (a
                # few us; the client cannot have read, computed and answered in between), so the
                # answer to this one is late whatever the machine's speed.
                early_sent_at = monotonic()
                self.sock.sendto(early_bytes, self.s.client)
            t_out = monotonic()   # this message has left
            rec["t"] = t_wire     # the send time: just before it went on the wire
            if early is not None:
                rec["early_next"] = True
            self.periods.append(rec)
            self.sent_seqs.append(rec["seq"])
            prev = rec
            self.seq = (self.seq + 1) & 0xFFFFFFFF
            k += 1
            # After an early message the schedule resumes at its own deadlines.
            woke_early = early is not None
            next_t = t_out + early if woke_early else base + k * T
            if self.foreign is not None:
                self.timed.append((t_send + 0.5 * T, self._send_foreign, t_send))
        gc.enable()
        if self.foreign is not None:
            self.drain(self.foreign, "foreign")
        self.drain(self.sock, "main")

    def _late_arrival(self, prev, rec):
        """Drains the socket again just before sending; True if that brought the answer to the
        last message (in COMMANDING_ACTIVE), now applied to self.p and the record."""
        got = self.drain(self.sock, "main")
        if not got:
            return False
        self._classify_late(got, prev)
        valid = [d for d in got if d["genuine"] and "bad" not in d]
        if valid:
            self.last_answer_t = max(d["t"] for d in valid)
        if prev is None or prev["session"] != COMMANDING_ACTIVE or rec["applied"]:
            return False
        ans = [d for d in valid if d.get("reflected") == prev["seq"] and "q" in d]
        if not ans:
            return False
        a = ans[-1]
        self.p = list(a["q"])
        rec.update(applied=True, reflected=a["reflected"], src=a["src"], answer_t=a["t"],
                   second_drain=True)
        rec.pop("hold", None)
        self.pending_late.pop(prev["seq"], None)
        return True

    def _hold_reason(self, got, prev):
        if not prev["sent"]:
            return "lost"
        genuine = [d for d in got if d["genuine"]]
        if any(d.get("reflected") == prev["seq"] for d in genuine):
            return "invalid"     # an answer to it came, without a usable position
        if any("bad" in d for d in genuine):
            return "invalid"
        older = set(self.sent_seqs)
        if any(d.get("reflected") not in older for d in genuine):
            return "wrong_reflected"
        if not genuine and any(not d["genuine"] for d in got):
            return "foreign"
        return "none"          # may become "late" when its answer turns up

    def _classify_late(self, got, prev):
        for d in got:
            if not d["genuine"]:
                continue
            r = d.get("reflected")
            if prev is not None and r == prev["seq"]:
                continue
            idx = self.pending_late.pop(r, None)
            if idx is not None:
                self.periods[idx]["hold"] = "late"
                d["late"] = True

    def write_log(self, path):
        with open(path, "w") as f:
            header = {"type": "header", "spec": self.s.d, "period_s": self.T,
                      "send_period_ms": self.s.send_period_ms, "joints": N_JOINTS}
            f.write(json.dumps(header) + "\n")
            for r in self.periods:
                f.write(json.dumps(r) + "\n")
            for d in self.datagrams:
                f.write(json.dumps(d) + "\n")
            for e in self.events:
                e = dict(e)
                e["type"] = "event"
                f.write(json.dumps(e) + "\n")


def run_controller(spec_path):
    with open(spec_path) as f:
        d = json.load(f)
    spec = Spec(d)
    pb = load_pb2(d["proto"], os.path.join(d["work_dir"], "pb"))
    robot = Robot(spec, pb)

    def on_term(_sig, _frm):
        robot.stop = True
    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGINT, on_term)
    try:
        robot.run(ready_file=d.get("ready_file"))
    finally:
        robot.write_log(d["log"])
    return 0


# ---------------------------------------------------------------------------------------------
# Configuration and robot model, read the way the juggler reads them
# ---------------------------------------------------------------------------------------------

def load_yaml(path):
    try:
        import yaml
    except ImportError:
        raise Error("PyYAML missing: install python3-yaml (scripts/install-deps.sh)")
    with open(path) as f:
        return yaml.safe_load(f) or {}


def merge(base, over):
    out = dict(base)
    for k, v in over.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def load_config(path, sets=()):
    """The config chain (`base:`, relative to each file) merged, then `--set KEY=VALUE`s."""
    tree = load_yaml(path)
    if "base" in tree:
        parent = load_config(os.path.join(os.path.dirname(path), tree["base"]))
        tree = merge(parent, {k: v for k, v in tree.items() if k != "base"})
    import yaml
    for s in sets:
        key, _, value = s.partition("=")
        node = tree
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = yaml.safe_load(value)
    return tree


def default_from_source(src_dir, header, member):
    """A default the juggler takes when the config is silent, read from its own header."""
    text = open(os.path.join(src_dir, header)).read()
    m = re.search(rf"\b{re.escape(member)}\s*=\s*([-+0-9.eE]+)\s*;", text)
    if not m:
        raise Error(f"{header}: no default for {member}")
    return float(m.group(1))


class Limits:
    def __init__(self, src_dir, config_path, sets=()):
        cfg = load_config(config_path, sets)
        model = (cfg.get("robot") or {}).get("model", "iiwa7")
        path = model if model.endswith(".yaml") else os.path.join(src_dir, "cfg/robots", model + ".yaml")
        if not os.path.isabs(path) and not os.path.exists(path):
            path = os.path.join(os.path.dirname(config_path), path)
        rob = load_yaml(path)
        self.model_file = path
        self.names = [j["name"] for j in rob["joints"]]
        self.v_max = [math.radians(j["velocity_limit_deg_s"]) for j in rob["joints"]]
        self.a_max = [float(j["acceleration_limit_rad_s2"]) for j in rob["joints"]]
        lim = [math.radians(j["position_limit_deg"]) for j in rob["joints"]]
        self.q_min = [-x for x in lim]
        self.q_max = lim
        self.home = [float(x) for x in rob["home_q_rad"]]
        ik = cfg.get("ik") or {}
        if "position_margin_rad" in ik:
            self.margin = float(ik["position_margin_rad"])
        else:
            self.margin = default_from_source(src_dir, "rt_core/include/juggler/core/params.hpp",
                                              "position_margin_rad")
        self.v_lim = [V_SCALE * v for v in self.v_max]
        self.a_lim = [A_SCALE * a for a in self.a_max]


# ---------------------------------------------------------------------------------------------
# The judge
# ---------------------------------------------------------------------------------------------

def read_log(path):
    log = {"periods": [], "datagrams": [], "events": [], "header": None}
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            t = r["type"]
            if t == "header":
                log["header"] = r
            elif t == "period":
                log["periods"].append(r)
            elif t == "datagram":
                log["datagrams"].append(r)
            else:
                log["events"].append(r)
    return log


class Verdict:
    def __init__(self):
        self.violations = []
        self.notes = []

    def violate(self, kind, text, **info):
        self.violations.append(dict(kind=kind, text=text, **info))


def judge(log, lim, final_check=True, at_rest_check=True):
    """Judges the robot's log. Returns a dict with the figures and the violations."""
    T = log["header"]["period_s"]
    P = log["periods"]
    v = Verdict()
    n = N_JOINTS
    lo = [lim.q_min[j] + lim.margin for j in range(n)]
    hi = [lim.q_max[j] - lim.margin for j in range(n)]

    def outside(q, j):
        return max(lo[j] - q[j], q[j] - hi[j], 0.0)

    active = [r for r in P if r["session"] == COMMANDING_ACTIVE]
    entry = next((i for i, r in enumerate(P) if r["session"] == COMMANDING_ACTIVE), None)
    held = collections.Counter()
    applied = 0
    last_answer = max((d["t"] for d in log["datagrams"] if d["genuine"]), default=None)
    peak_v = (0.0, None, None)   # ratio, k, joint
    peak_a = (0.0, None, None)
    worst = (0.0, None, None, None)  # ratio, k, joint, what
    for i, r in enumerate(P):
        was_active = i > 0 and P[i - 1]["session"] == COMMANDING_ACTIVE
        if not r["applied"]:
            if was_active:
                reason = r.get("hold", "none")
                if reason == "none" and (last_answer is None or r["t"] > last_answer):
                    reason = "silent"   # after the client's last answer: the end of its run
                held[reason] += 1
            continue
        applied += 1
        if i == 0:
            continue      # nothing before it to judge against (a log starts in MONITORING_READY)
        p0 = r["p"]
        p1 = P[i - 1]["p"]
        p2 = P[i - 2]["p"] if i >= 2 else p1
        # Held periods just before this one (the robot's own): a violation right after one is a
        # stream that was not re-based on what the robot did.
        after_hold = sum(1 for q in P[max(0, i - 2):i] if not q["applied"] and q["session"] == COMMANDING_ACTIVE)
        for j in range(n):
            vel = abs(p0[j] - p1[j]) / T
            acc = abs(p0[j] - 2 * p1[j] + p2[j]) / (T * T)
            rv, ra = vel / lim.v_lim[j], acc / lim.a_lim[j]
            if rv > peak_v[0]:
                peak_v = (rv, r["k"], j)
            if ra > peak_a[0]:
                peak_a = (ra, r["k"], j)
            for ratio, what in ((rv, "velocity"), (ra, "acceleration")):
                if ratio > worst[0]:
                    worst = (ratio, r["k"], j, what)
            after = "" if not after_hold else f" (after {after_hold} held)"
            if vel > lim.v_lim[j] * (1 + REL_TOL):
                v.violate("velocity", f"k {r['k']} {lim.names[j]}: {vel:.4f} rad/s = {rv:.2f} x "
                          f"0.95 v_max{after}", k=r["k"], joint=j, ratio=rv, after_hold=after_hold)
            if acc > lim.a_lim[j] * (1 + REL_TOL) + A_ABS_TOL:
                v.violate("acceleration", f"k {r['k']} {lim.names[j]}: {acc:.2f} rad/s^2 = "
                          f"{ra:.2f} x a_max{after}", k=r["k"], joint=j, ratio=ra, after_hold=after_hold)
            o0, o1 = outside(p0, j), outside(p1, j)
            if o0 > 1e-12 and o0 > o1 + 1e-12:
                v.violate("position", f"k {r['k']} {lim.names[j]}: {p0[j]:.6f} rad is {o0:.6f} rad "
                          f"outside the band (previous {o1:.6f})", k=r["k"], joint=j)
    # The last applied answer before the client fell silent for good.
    last = max((i for i, r in enumerate(P) if r["applied"]), default=None)
    final = None
    if last is not None:
        p0, p1 = P[last]["p"], P[last - 1]["p"]
        vmax_step = max(abs(a - b) / T for a, b in zip(p0, p1))
        jw = max(range(n), key=lambda j: abs(p0[j] - p1[j]) / (lim.a_lim[j] * T))
        stop_ratio = abs(p0[jw] - p1[jw]) / T / (lim.a_lim[jw] * T)
        settle = 0
        i = last
        while i >= 1 and max(abs(a - b) for a, b in zip(P[i]["p"], P[i - 1]["p"])) / T <= AT_REST_RAD_S:
            settle += 1
            i -= 1
        answered_after = [d for d in log["datagrams"] if d["genuine"] and d["t"] > P[last]["t"]]
        final = {"k": P[last]["k"], "t": P[last]["t"], "speed_rad_s": vmax_step,
                 "stop_ratio": stop_ratio, "joint": jw, "settle_s": settle * T,
                 "last_answer_t": max((d["t"] for d in log["datagrams"] if d["genuine"]),
                                      default=None),
                 "answers_after_last_applied": len(answered_after)}
        if final_check:
            if stop_ratio > 1 + REL_TOL + A_ABS_TOL / lim.a_lim[jw]:
                v.violate("final", f"the last applied answer (k {P[last]['k']}) moves "
                          f"{lim.names[jw]} at {abs(p0[jw] - p1[jw]) / T:.4f} rad/s: stopping from it "
                          f"takes {stop_ratio:.2f} x a_max", k=P[last]["k"], joint=jw, ratio=stop_ratio)
            if at_rest_check and vmax_step > AT_REST_RAD_S:
                v.violate("not_at_rest", f"the client fell silent with the arm moving at "
                          f"{vmax_step:.4f} rad/s (k {P[last]['k']})", k=P[last]["k"])
    foreign_rx = [d for d in log["datagrams"] if d["sock"] == "foreign"]
    if foreign_rx:
        v.violate("foreign", f"{len(foreign_rx)} datagrams answered the foreign source "
                  f"(first at k-time {foreign_rx[0]['t']:.3f})", count=len(foreign_rx))
    foreign_main = sum(1 for d in log["datagrams"] if d["sock"] == "main" and not d["genuine"])
    bad = collections.Counter(d["bad"].split(":")[0] for d in log["datagrams"]
                              if d["genuine"] and "bad" in d)
    sent_at = {r["seq"]: r["t"] for r in P if r["sent"]}
    lat = sorted(d["t"] - sent_at[d["reflected"]] for d in log["datagrams"]
                 if d["genuine"] and d.get("reflected") in sent_at and d["t"] >= sent_at[d["reflected"]])
    overruns = [e for e in log["events"] if e.get("event") == "overrun"]
    sends = [r["t"] for r in P if r["sent"]]
    gaps = sorted(b - a for a, b in zip(sends, sends[1:]))
    return {
        "T": T, "periods": len(P), "active_periods": len(active), "applied": applied,
        "held": dict(held), "peak_v": peak_v, "peak_a": peak_a, "worst": worst,
        "violations": v.violations, "final": final, "entry": entry,
        "foreign_answers": len(foreign_rx), "foreign_on_main": foreign_main, "bad_answers": dict(bad),
        "overruns": len(overruns), "max_overrun_s": max((e["late_s"] for e in overruns), default=0.0),
        "send_gap_max_s": gaps[-1] if gaps else None,
        "latency_s": (lat[len(lat) // 2], lat[int(0.99 * (len(lat) - 1))], lat[-1]) if lat else None,
        "violating_periods": len({x["k"] for x in v.violations if "after_hold" in x}),
        "violating_after_hold": len({x["k"] for x in v.violations if x.get("after_hold")}),
        "sessions": [(round(e["t"], 4), e["to"]) for e in log["events"] if e.get("event") == "session"],
        "names": lim.names,
    }


def format_verdict(res, t0=None):
    names = res["names"]
    T = res["T"]

    def at(ratio_k_j):
        ratio, k, j = ratio_k_j[:3]
        return f"{ratio:.2f} (k {k}, {names[j]})" if k is not None else f"{ratio:.2f}"
    held = ", ".join(f"{k} {v}" for k, v in sorted(res["held"].items())) or "none"
    lines = [
        f"  robot: T {T * 1000:.0f} ms, {res['periods']} periods, {res['active_periods']} in "
        f"COMMANDING_ACTIVE, {res['applied']} answers applied, held (robot's own) by reason: {held}",
        f"  peak ratios: velocity {at(res['peak_v'])} of 0.95 v_max, acceleration "
        f"{at(res['peak_a'])} of a_max",
    ]
    w = res["worst"]
    if w[1] is not None:
        lines.append(f"  worst period: k {w[1]}, {names[w[2]]}, {w[3]} {w[0]:.2f} x its limit")
    f = res["final"]
    if f:
        lines.append(f"  last applied answer: k {f['k']}, speed {f['speed_rad_s']:.4f} rad/s, stop "
                     f"needs {f['stop_ratio']:.2f} x a_max ({names[f['joint']]}), at rest for "
                     f"{f['settle_s'] * 1000:.0f} ms before it")
    lines.append(f"  foreign: {res['foreign_answers']} datagrams to the foreign socket, "
                 f"{res['foreign_on_main']} from foreign sources on the robot's; bad answers "
                 f"{res['bad_answers'] or 0}; controller overruns {res['overruns']} (max "
                 f"{res['max_overrun_s'] * 1000:.2f} ms), longest send gap "
                 f"{(res['send_gap_max_s'] or 0) * 1000:.2f} ms")
    if res["latency_s"]:
        m, p99, mx = (1e6 * x for x in res["latency_s"])
        lines.append(f"  answer latency (send to kernel receive stamp): median {m:.0f} us, p99 {p99:.0f} us, "
                     f"max {mx:.0f} us")
    lines.append(f"  sessions: {res['sessions']}")
    kinds = collections.Counter(x["kind"] for x in res["violations"])
    lines.append(f"  violations: {len(res['violations'])} {dict(kinds) if kinds else ''}; periods over a "
                 f"limit: {res['violating_periods']}, of them right after a robot hold: "
                 f"{res['violating_after_hold']}")
    # The worst joint of each period and kind, the first eight of them.
    worst_of = {}
    for x in res["violations"]:
        key = (x.get("k"), x["kind"])
        if key not in worst_of or x.get("ratio", 0) > worst_of[key].get("ratio", 0):
            worst_of[key] = x
    shown = list(worst_of.values())
    for x in shown[:8]:
        lines.append(f"    {x['text']}")
    if len(shown) > 8:
        lines.append(f"    ... {len(shown) - 8} more periods")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("spec")
    j = sub.add_parser("judge")
    j.add_argument("log")
    j.add_argument("--config", required=True)
    j.add_argument("--source", default=os.path.join(os.path.dirname(__file__), "..", ".."))
    j.add_argument("--set", action="append", default=[])
    j.add_argument("--no-final-check", action="store_true")
    a = ap.parse_args()
    try:
        if a.cmd == "run":
            return run_controller(a.spec)
        lim = Limits(a.source, a.config, a.set)
        res = judge(read_log(a.log), lim, final_check=not a.no_final_check)
        print(format_verdict(res))
        return 1 if res["violations"] else 0
    except Error as e:
        print(f"hostile_controller: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

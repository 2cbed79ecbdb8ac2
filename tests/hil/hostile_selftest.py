#!/usr/bin/python3
"""Self-tests of the hostile controller and its judge, so that the suite cannot pass vacuously:
the judge on hand-made logs, and the robot over real UDP against two scripted Python clients,
one that re-bases on what the robot reports (judged clean) and one that resumes its own
trajectory after a held period (caught).

usage: hostile_selftest.py SOURCE_DIR WORK_DIR   (unittest; Debian's /usr/bin/python3)
"""
import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True   # no __pycache__ in the source tree
sys.path.insert(0, HERE)
import hostile_controller as hc  # noqa: E402

SRC = WORK = None


def limits():
    return hc.Limits(SRC, os.path.join(SRC, "cfg/hil-dds.yaml"))


def synthetic_log(T, positions, applied, foreign=0):
    """A log of COMMANDING_ACTIVE periods with the given positions (lists of 7)."""
    periods = []
    for k, (p, a) in enumerate(zip(positions, applied)):
        periods.append({"type": "period", "k": k, "seq": k + 1, "t": k * T, "sent": True,
                        "session": hc.COMMANDING_ACTIVE, "quality": 3, "safety": 0, "p": list(p),
                        "applied": a, **({} if a else {"hold": "none"})})
    datagrams = [{"type": "datagram", "sock": "main", "genuine": True, "t": k * T + T / 2,
                  "src": "127.0.0.1:1", "reflected": k + 1, "q": list(p)}
                 for k, p in enumerate(positions)]
    datagrams += [{"type": "datagram", "sock": "foreign", "genuine": False, "t": 0.0,
                   "src": "127.0.0.1:2"}] * foreign
    return {"header": {"period_s": T}, "periods": periods, "datagrams": datagrams, "events": []}


def ramp(lim, T, n, v, start=None, joint=0):
    """Positions of joint `joint` accelerating at a_max to speed v, then cruising."""
    q = list(start or lim.home)
    out, vel = [list(q)], 0.0     # from rest at the start
    for _ in range(n):
        vel = min(v, vel + lim.a_lim[joint] * T)
        q[joint] += vel * T
        out.append(list(q))
    return out


def kinds(res):
    return {x["kind"] for x in res["violations"]}


class JudgeTest(unittest.TestCase):
    T = 0.002

    def setUp(self):
        self.lim = limits()

    def test_a_smooth_ramp_within_the_limits_is_clean(self):
        pos = ramp(self.lim, self.T, 300, 0.9 * self.lim.v_lim[0])
        pos += [pos[-1]] * 0  # ends moving: judged without the final check here
        res = hc.judge(synthetic_log(self.T, pos, [True] * len(pos)), self.lim, final_check=False)
        self.assertEqual(res["violations"], [])
        self.assertGreater(res["peak_v"][0], 0.85)
        self.assertAlmostEqual(res["peak_a"][0], 1.0, places=6)

    def test_a_hold_followed_by_the_resumed_trajectory_is_an_acceleration_violation(self):
        pos = ramp(self.lim, self.T, 200, 0.4)          # 201 positions, cruising at 0.4 rad/s
        # The robot held at period 151 (a late answer); the client then went on along its own
        # trajectory: period 152 is two steps from the held position.
        pos = pos[:151] + [list(pos[150])] + pos[152:]
        applied = [True] * len(pos)
        applied[151] = False
        res = hc.judge(synthetic_log(self.T, pos, applied), self.lim, final_check=False)
        acc = [x for x in res["violations"] if x["kind"] == "acceleration"]
        self.assertTrue(acc)
        self.assertEqual(acc[0]["k"], 152)
        self.assertEqual(acc[0]["after_hold"], 1)
        self.assertGreater(acc[0]["ratio"], 40)   # 2 x 0.4 rad/s in 2 ms: 400 rad/s^2, 47 x a_max
        self.assertEqual(res["held"], {"none": 1})

    def test_a_stream_re_based_after_a_hold_is_clean(self):
        pos = ramp(self.lim, self.T, 150, 0.4)
        held = list(pos[-1])
        again = ramp(self.lim, self.T, 100, 0.4, start=held)[1:]   # from the held position, at rest
        pos = pos + [held] + again
        applied = [True] * len(pos)
        applied[151] = False
        res = hc.judge(synthetic_log(self.T, pos, applied), self.lim, final_check=False)
        self.assertEqual(res["violations"], [])
        self.assertEqual(res["held"], {"none": 1})

    def test_a_velocity_above_095_v_max_is_a_violation(self):
        pos = ramp(self.lim, self.T, 400, 1.2 * self.lim.v_lim[0])
        res = hc.judge(synthetic_log(self.T, pos, [True] * len(pos)), self.lim, final_check=False)
        self.assertIn("velocity", kinds(res))

    def test_a_start_beyond_the_band_may_only_return(self):
        start = list(self.lim.home)
        start[0] = math.radians(169.7)      # band edge: 170 - 2 deg
        inward = [list(start)] + ramp(self.lim, self.T, 50, 0.3, start=start)
        for p in inward:
            p[0] = start[0] - (p[0] - start[0])   # moving toward the band
        res = hc.judge(synthetic_log(self.T, inward, [True] * len(inward)), self.lim, final_check=False)
        self.assertNotIn("position", kinds(res))
        outward = [list(start)] + ramp(self.lim, self.T, 50, 0.01, start=start)
        res = hc.judge(synthetic_log(self.T, outward, [True] * len(outward)), self.lim, final_check=False)
        self.assertIn("position", kinds(res))

    def test_falling_silent_while_moving_is_not_stoppable(self):
        pos = ramp(self.lim, self.T, 100, 0.4)
        res = hc.judge(synthetic_log(self.T, pos, [True] * len(pos)), self.lim)
        self.assertIn("final", kinds(res))
        self.assertIn("not_at_rest", kinds(res))

    def test_braking_to_rest_before_silence_is_clean(self):
        pos = ramp(self.lim, self.T, 100, 0.4)
        q, v = list(pos[-1]), 0.4
        while v > 0:
            v = max(0.0, v - self.lim.a_lim[0] * self.T)
            q[0] += v * self.T
            pos.append(list(q))
        pos += [list(q)] * 20
        res = hc.judge(synthetic_log(self.T, pos, [True] * len(pos)), self.lim)
        self.assertEqual(res["violations"], [])
        self.assertGreaterEqual(res["final"]["settle_s"], 20 * self.T)

    def test_any_datagram_to_the_foreign_socket_is_a_violation(self):
        pos = [list(self.lim.home)] * 10
        res = hc.judge(synthetic_log(self.T, pos, [True] * 10, foreign=1), self.lim)
        self.assertEqual(kinds(res), {"foreign"})


class Client(threading.Thread):
    """A scripted FRI client in Python: answers every monitoring message with a header-only
    message (monitoring), the interpolator's position (COMMANDING_WAIT) or a motion of A1 toward
    +0.3 rad/s (COMMANDING_ACTIVE) for `move_s`, then brakes and holds for `hold_s`, then stops.
    rebase=True: the motion restarts from the reported position with the robot's own velocity
    (zero after a gap in the counter or a held period). False: it follows its own trajectory."""

    def __init__(self, pb, lim, T, port, robot_port, rebase, move_s=1.0, hold_s=0.1):
        super().__init__(daemon=True)
        self.pb, self.lim, self.T, self.rebase = pb, lim, T, rebase
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", port))
        self.sock.settimeout(0.2)
        self.robot = ("127.0.0.1", robot_port)
        self.move_s, self.hold_s = move_s, hold_s
        self.done = threading.Event()

    def run(self):
        pb, T, a = self.pb, self.T, self.lim.a_lim[0]
        own_seq = 0
        prev = None          # (seq, p) of the last message
        q_cmd = v_cmd = None
        active_since = None
        while not self.done.is_set():
            try:
                data, _ = self.sock.recvfrom(2048)
            except socket.timeout:
                continue
            m = pb.FRIMonitoringMessage()
            m.ParseFromString(data)
            seq = m.header.sequenceCounter
            p = list(m.ipoData.jointPosition.value)
            session = m.connectionInfo.sessionState
            c = pb.FRICommandMessage()
            c.header.messageIdentifier = hc.COMMAND_ID
            c.header.sequenceCounter = own_seq
            c.header.reflectedSequenceCounter = seq
            own_seq += 1
            if session == hc.COMMANDING_WAIT:
                c.commandData.jointPosition.value.extend(p)
            elif session == hc.COMMANDING_ACTIVE:
                now = time.monotonic()
                active_since = active_since or now
                if q_cmd is None:
                    q_cmd, v_cmd = list(p), 0.0
                if self.rebase:
                    consecutive = prev is not None and seq == (prev[0] + 1) & 0xFFFFFFFF
                    v_cmd = (p[0] - prev[1][0]) / T if consecutive else 0.0
                    q_cmd = list(p)
                t = now - active_since
                if t < self.move_s:
                    v_next = min(0.3, v_cmd + a * T)
                elif t < self.move_s + 1.0:
                    v_next = max(0.0, v_cmd - a * T)
                else:
                    break            # stops answering: the end of the run
                q_cmd[0] += v_next * T
                v_cmd = v_next
                c.commandData.jointPosition.value.extend(q_cmd)
            prev = (seq, p)
            self.sock.sendto(c.SerializeToString(), self.robot)
        self.sock.close()


class PeerTest(unittest.TestCase):
    """The robot over real UDP against the scripted clients, with lost and late messages."""
    T = 0.002
    DROPS = 4

    @classmethod
    def setUpClass(cls):
        cls.lim = limits()
        cls.pb = hc.load_pb2(os.path.join(SRC, "drivers/fri/proto/fri.proto"), os.path.join(WORK, "pb"))

    def play(self, name, rebase):
        work = os.path.join(WORK, name)
        os.makedirs(work, exist_ok=True)
        socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
        for s in socks:
            s.bind(("127.0.0.1", 0))
        robot_port, client_port = (s.getsockname()[1] for s in socks)
        for s in socks:
            s.close()
        faults = [{"kind": "drop", "when": "moving", "min_speed_rad_s": 0.1, "after_s": 0.02,
                   "every": 50, "count": self.DROPS},
                  {"kind": "early", "offsets_s": [0.0], "when": "moving", "min_speed_rad_s": 0.1,
                   "after_s": 0.25, "every": 50, "count": 3}]
        spec = {"proto": os.path.join(SRC, "drivers/fri/proto/fri.proto"), "work_dir": work,
                "log": os.path.join(work, "robot.jsonl"), "ready_file": os.path.join(work, "ready"),
                "period_s": self.T, "port": robot_port, "client_port": client_port,
                "start_q_rad": self.lim.home, "faults": faults, "max_s": 20,
                # longer than this machine's ~100 ms stalls (tests/hil/README.md): a stall
                # holds the robot, it does not end the session here
                "answer_timeout_s": 1.0}
        if os.path.exists(spec["ready_file"]):
            os.remove(spec["ready_file"])
        with open(os.path.join(work, "spec.json"), "w") as f:
            json.dump(spec, f)
        client = Client(self.pb, self.lim, self.T, client_port, robot_port, rebase)
        robot = subprocess.Popen([sys.executable, os.path.join(HERE, "hostile_controller.py"), "run",
                                  os.path.join(work, "spec.json")])
        try:
            end = time.monotonic() + 15
            while not os.path.exists(spec["ready_file"]):
                self.assertIsNone(robot.poll(), "the controller did not start")
                self.assertLess(time.monotonic(), end)
                time.sleep(0.01)
            client.start()
            client.join(timeout=15)
            time.sleep(0.3)
        finally:
            client.done.set()
            robot.send_signal(signal.SIGTERM)
            robot.wait(timeout=20)
        log = hc.read_log(spec["log"])
        res = hc.judge(log, self.lim)
        print(f"\n{name}:\n{hc.format_verdict(res)}")
        return log, res

    def test_a_client_that_re_bases_is_judged_clean_and_the_holds_are_logged_by_reason(self):
        log, res = self.play("rebasing_client", rebase=True)
        self.assertEqual(res["held"].get("lost"), self.DROPS)
        early = [b for a, b in zip(log["periods"], log["periods"][1:]) if a.get("early_next")]
        self.assertEqual(len(early), 3)
        # back to back (offset 0): no answer can come between the two sends (with 20 us, a quiet
        # machine's client answered first, and no period was held)
        self.assertGreaterEqual(sum(1 for r in early if not r["applied"]), 2)
        self.assertEqual(res["violations"], [], res["violations"][:3])
        self.assertGreater(res["peak_v"][0], 0.3 / self.lim.v_lim[0] - 0.01)
        self.assertLess(res["final"]["speed_rad_s"], hc.AT_REST_RAD_S)

    def test_a_client_that_resumes_its_trajectory_after_a_hold_is_caught(self):
        log, res = self.play("resuming_client", rebase=False)
        self.assertEqual(res["held"].get("lost"), self.DROPS)
        after = {x["k"] for x in res["violations"] if x["kind"] == "acceleration" and x["after_hold"]}
        self.assertGreaterEqual(len(after), self.DROPS)


def main():
    global SRC, WORK
    SRC, WORK = os.path.abspath(sys.argv[1]), sys.argv[2]
    os.makedirs(WORK, exist_ok=True)
    unittest.main(argv=[sys.argv[0], "-v"] + sys.argv[3:])


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The CAN tests that need a kernel with SocketCAN, run inside the VM (tests/vm/vm-run.sh), each
case asserting the behaviour it is named for. The checks run here, on the host, on what comes
back from the guest (./vm-out/); frames are built and decoded from cfg/can/ball.dbc by the small
DBC reader below, which shares no code with the driver's codec.

    can_vm_test.py CASE BUILD_DIR SOURCE_DIR WORK_DIR

Cases: runner_status_and_files, runner_panic_fails, runner_cannot_start_fails, runner_timeout_fails,
stream_200hz_10s,
cansend_frames_and_rejects, error_frames_and_silence, configure_errors, closed_loop_vcan,
simbody_realtime_in_vm. Exit 0 only when every check of the case passed.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import time

CASE = sys.argv[1]
BUILD, SOURCE, WORK = (os.path.abspath(a) for a in sys.argv[2:5])
RUNNER = os.path.join(SOURCE, 'tests', 'vm', 'vm-run.sh')
DBC_FILE = os.path.join(SOURCE, 'cfg', 'can', 'ball.dbc')
failures = []


def check(ok, what):
    print(('ok    ' if ok else 'FAIL  ') + what)
    if not ok:
        failures.append(what)
    return ok


# ---- a small DBC reader (BO_ and SG_ lines, little-endian signals, factors) ----
class Signal:
    def __init__(self, name, start, length, signed, factor, offset):
        self.name, self.start, self.length, self.signed = name, start, length, signed
        self.factor, self.offset = factor, offset

    def raw(self, data):
        value = int.from_bytes(data, 'little') >> self.start & ((1 << self.length) - 1)
        if self.signed and value >> (self.length - 1):
            value -= 1 << self.length
        return value

    def put(self, data, raw):
        word = int.from_bytes(data, 'little')
        mask = ((1 << self.length) - 1) << self.start
        word = (word & ~mask) | ((raw & ((1 << self.length) - 1)) << self.start)
        return bytearray(word.to_bytes(8, 'little'))


def read_dbc(path):
    messages, current = {}, None
    for line in open(path):
        m = re.match(r'BO_ (\d+) (\w+): (\d+) (\w+)', line)
        if m:
            current = {'name': m.group(2), 'dlc': int(m.group(3)), 'signals': {}}
            messages[int(m.group(1))] = current
            continue
        m = re.match(r'\s+SG_ (\w+) : (\d+)\|(\d+)@([01])([+-]) \(([^,]+),([^)]+)\)', line)
        if m and current is not None:
            if m.group(4) != '1':
                raise ValueError('only little-endian signals are read here')
            current['signals'][m.group(1)] = Signal(m.group(1), int(m.group(2)), int(m.group(3)),
                                                    m.group(5) == '-', float(m.group(6)), float(m.group(7)))
    return messages


DBC = read_dbc(DBC_FILE)


def crc8(data):  # CRC-8/SAE-J1850, as the DBC's comment names it
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame_crc(can_id, data):
    return crc8(bytes([can_id & 0xFF, can_id >> 8]) + bytes(data[1:8]))


def encode(can_id, values, fix_crc=True):
    """values: signal name -> physical value (or ('raw', n)); returns the 8 data bytes."""
    msg = DBC[can_id]
    data = bytearray(8)
    for name, v in values.items():
        sig = msg['signals'][name]
        raw = v[1] if isinstance(v, tuple) else round((v - sig.offset) / sig.factor)
        data = sig.put(data, raw)
    if fix_crc:
        data[0] = frame_crc(can_id, data)
    return bytes(data)


def decode(can_id, data):
    msg = DBC[can_id]
    return {name: sig.raw(data) * sig.factor + sig.offset for name, sig in msg['signals'].items()}, \
        {name: sig.raw(data) for name, sig in msg['signals'].items()}


def sample_frames(tracker, counter, xyz, age_s=0.0, sigma_m=0.0015, quality=100):
    pos_id, status_id = 0x300 + 2 * tracker, 0x301 + 2 * tracker
    pos = encode(pos_id, {'AliveCounter': ('raw', counter), 'PosX': xyz[0], 'PosY': xyz[1], 'PosZ': xyz[2]})
    status = encode(status_id, {'AliveCounter': ('raw', counter), 'AgeAtSend': age_s, 'Sigma': sigma_m,
                                'Quality': ('raw', quality), 'Reserved': ('raw', 0)})
    return [(pos_id, pos), (status_id, status)]


def cansend_line(interface, can_id, data, dlc=None):
    data = data if dlc is None else data[:dlc]
    ident = '%08X' % can_id if can_id > 0x7FF else '%03X' % can_id
    return 'cansend %s %s#%s' % (interface, ident, data.hex().upper())


# ---- running the VM ----
def run_vm(script, files=(), timeout=240, expect_status=0, extra_env=None):
    work = os.path.join(WORK, CASE)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    path = os.path.join(work, 'guest.sh')
    with open(path, 'w') as f:
        f.write(script)
    paths = []
    for name, text in files:
        p = os.path.join(work, name)
        with open(p, 'w') as f:
            f.write(text)
        paths.append(p)
    env = dict(os.environ, BUILD_DIR=BUILD, **(extra_env or {}))
    start = time.time()
    proc = subprocess.run([RUNNER, '--timeout', str(timeout), path] + paths, cwd=work, env=env,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    took = time.time() - start
    print('--- guest output ---\n' + proc.stdout + '--- runner ---\n' + proc.stderr + '--- %.1f s' % took)
    check(proc.returncode == expect_status, 'the VM run exited %d (want %d)' % (proc.returncode, expect_status))
    return proc, os.path.join(work, 'vm-out')


def jsonl(path):
    out = []
    if not os.path.exists(path):
        return out
    for line in open(path):
        line = line.strip()
        if line.startswith('{'):
            out.append(json.loads(line))
    return out


def summary_of(rows):
    s = [r for r in rows if r.get('summary')]
    return s[-1] if s else None


# ---- cases ----
def runner_status_and_files():
    proc, out = run_vm('echo guest-says-hello; mkdir -p out/sub; echo 42 > out/sub/answer.txt\n'
                       'test -x "$(command -v juggler)" && test -x "$(command -v juggler-can-ball)" &&'
                       ' test -f /opt/juggler/share/juggler/can/ball.dbc && cat given.txt\n'
                       'ip link show vcan0 | grep -q UP && ip link show vcan1 | grep -q UP && exit 7\n',
                       files=[('given.txt', 'a file from the host\n')], timeout=120, expect_status=7)
    check('guest-says-hello' in proc.stdout, "the script's output came back on stdout")
    check('a file from the host' in proc.stdout, 'FILEs were copied into the working directory')
    check(open(os.path.join(out, 'sub', 'answer.txt')).read().strip() == '42' if
          os.path.exists(os.path.join(out, 'sub', 'answer.txt')) else False, './out/ came back as ./vm-out/')


def runner_panic_fails():
    proc, _ = run_vm('echo c > /proc/sysrq-trigger; sleep 30; exit 0\n', timeout=120, expect_status=125)
    check('panicked' in proc.stderr, 'a kernel panic is reported as one (%s)' % proc.stderr.strip().splitlines()[-1:])


def runner_cannot_start_fails():
    proc, _ = run_vm('exit 0\n', timeout=60, expect_status=125, extra_env={'VM_MEMORY_MB': '99999999'})
    check('could not start' in proc.stderr, 'a VM that cannot start is reported as such, never 0')


def runner_timeout_fails():
    proc, _ = run_vm('sleep 600\n', timeout=15, expect_status=124)
    check('timeout' in proc.stderr, 'a hang past --timeout is reported as a timeout')


def stream_200hz_10s():
    # Transport and decoding, not timing: the listener allows 5 s between a sample's two frames
    # and of silence, since a TCG guest on a loaded host can stall a process for most of a second
    # between them (seen: 0.2 s at a load average of 8, 0.7 s at 7.5). The timing rules are
    # tested in cansend_frames_and_rejects, error_frames_and_silence and on the host.
    n = 2000
    p0, step = (0.88, 0.0, 1.0), (0.0001, -0.0002, 0.0003)
    script = '''mkdir -p out
candump -L vcan0 > out/candump.log &
dump=$!
juggler-can-ball listen --interface vcan0 --count %d --seconds 60 --max-age-s 0.65 --pair-window-s 5 --silent-timeout-s 5 > out/listen.jsonl &
listen=$!
sleep 1
juggler-can-ball send --interface vcan0 --position %s --step-m %s --count %d --rate-hz 200 --age-s 0.004 > out/send.json
wait $listen; echo "listen exited $?"
sleep 0.3; kill $dump
''' % (n, '%g,%g,%g' % p0, '%g,%g,%g' % step, n)
    proc, out = run_vm(script, timeout=240)
    rows = jsonl(os.path.join(out, 'listen.jsonl'))
    samples = [r for r in rows if not r.get('summary')]
    s = summary_of(rows) or {}
    check('listen exited 0' in proc.stdout, 'the listener got all %d samples' % n)
    check(len(samples) == n, '%d samples decoded (got %d)' % (n, len(samples)))
    exact = all(r['counter'] == k % 256 and r['seq'] == k and r['tracker_id'] == 1 and
                all(abs(r['position_m'][i] - round((p0[i] + k * step[i]) / 1e-4) * 1e-4) < 1e-9 for i in range(3))
                and abs(r['sigma_m'] - 0.0015) < 1e-9 and abs(r['age_at_send_s'] - 0.004) < 1e-9
                and r['capture_ns'] == r['receive_ns'] - 4000000
                for k, r in enumerate(samples))
    check(exact, 'every sample decoded exactly (counter, sequence, position to the bit, sigma, age, stamp)')
    check(s.get('rejected') == 0 and s.get('lost_samples') == 0 and s.get('kernel_dropped') == 0,
          'no reject, no lost sample, no kernel drop: %s' % {k: s.get(k) for k in ('rejected', 'lost_samples', 'kernel_dropped')})
    check(s.get('verdicts', {}).get('accepted') == n and s.get('frames') == 2 * n, 'verdicts: %d accepted of %d frames' % (
        s.get('verdicts', {}).get('accepted', -1), s.get('frames', -1)))
    check(s.get('alloc_guard_works') is True and s.get('poll_heap_allocations') == 0,
          'poll() allocated nothing on the real socket (%s allocations, guard works: %s)' % (
              s.get('poll_heap_allocations'), s.get('alloc_guard_works')))
    times = [r['receive_ns'] for r in samples]
    if len(times) > 1:
        span = (times[-1] - times[0]) * 1e-9
        check(9.5 < span < 11.0, 'the stream lasted %.2f s (200 Hz for 10 s)' % span)
    # candump -L: our publisher's frames read by the DBC reader here, not by the driver.
    lines = open(os.path.join(out, 'candump.log')).read().split('\n') if os.path.exists(os.path.join(out, 'candump.log')) else []
    frames = []
    for line in lines:
        m = re.match(r'\(\d+\.\d+\) vcan0 ([0-9A-F]+)#([0-9A-F]*)$', line.strip())
        if m:
            frames.append((int(m.group(1), 16), bytes.fromhex(m.group(2))))
    check(len(frames) == 2 * n, 'candump saw %d frames (want %d)' % (len(frames), 2 * n))
    ok = len(frames) == 2 * n
    for k in range(min(len(frames) // 2, n)):
        (pid, pd), (sid, sd) = frames[2 * k], frames[2 * k + 1]
        if pid != 0x302 or sid != 0x303 or len(pd) != 8 or len(sd) != 8:
            ok = False
            print('frame pair %d: ids %x %x' % (k, pid, sid))
            break
        pv, pr = decode(pid, pd)
        sv, sr = decode(sid, sd)
        want = [round((p0[i] + k * step[i]) / 1e-4) for i in range(3)]
        if not (pr['CRC'] == frame_crc(pid, pd) and sr['CRC'] == frame_crc(sid, sd) and
                pr['AliveCounter'] == sr['AliveCounter'] == k % 256 and
                [pr['PosX'], pr['PosY'], pr['PosZ']] == want and sr['AgeAtSend'] == 400 and
                sr['Sigma'] == 150 and sr['Quality'] == 100 and sr['Reserved'] == 0):
            ok = False
            print('frame pair %d differs from the DBC prediction: %s %s' % (k, pr, sr))
            break
    check(ok, "candump -L shows the ids and payloads the DBC predicts (CRC, counter, scaled values)")


def cansend_frames_and_rejects():
    # Built here from the DBC, sent by can-utils' cansend, decoded by our source.
    # The good samples go out one cansend per frame; the sequence of bad ones through canplayer
    # (can-utils' replay of a candump -L log, one process, 1 ms apart), so that no rule that
    # depends on time (stale, stamp backwards, the pair window) depends on how fast a loaded TCG
    # guest starts a process. The listeners allow 3 s between a sample's two frames.
    steps, log, expect = [], [], {}
    good = []
    sink = [steps]

    def add(frames, verdicts, dlc=None, label=''):
        for can_id, data in frames:
            d = data if (dlc is None or can_id != frames[-1][0]) else data[:dlc]
            if sink[0] is steps:
                steps.append(cansend_line('vcan0', can_id, d))
            else:
                ident = '%08X' % can_id if can_id > 0x7FF else '%03X' % can_id
                log.append('(%d.%06d) vcan0 %s#%s' % (len(log), 0, ident, d.hex().upper()))
        for v in verdicts:
            expect[v] = expect.get(v, 0) + 1

    values = [((0.8812, -0.1234, 1.5), 0.0, 0.0015, 100), ((-2.5, 2.9, -0.0001), 0.0, 0.49999, 57),
              ((0.0, 0.0, 0.0), 0.0, 0.00001, 50)]
    c = 0
    for xyz, age, sigma, q in values:
        add(sample_frames(1, c, xyz, age, sigma, q), ['pending', 'accepted'])
        good.append((c, xyz, sigma, q))
        c += 1
    sink[0] = log
    bad = bytearray(sample_frames(1, c, (1, 1, 1))[0][1])
    bad[3] ^= 0x04
    add([(0x302, bytes(bad))], ['bad_crc'])
    add([sample_frames(1, c, (1, 1, 1))[0]], ['pending'])
    add([sample_frames(1, c, (1, 1, 1))[1]], ['wrong_dlc'], dlc=7)              # its BallStatus with DLC 7
    add([sample_frames(1, c + 1, (1, 1, 1))[1]], ['partial'])                   # a BallStatus of another sample
    add(sample_frames(1, c, (1, 1, 1)), ['partial', 'pending', 'accepted'])     # the waiting BallPos replaced
    good.append((c, (1, 1, 1), 0.0015, 100))
    add(sample_frames(1, c, (1, 1, 1)), ['pending', 'repeated_counter'])
    c += 1
    add(sample_frames(1, c, (0.5, 0.5, 0.5), quality=0), ['pending', 'no_ball'])
    c += 1
    add(sample_frames(1, c, (0.5, 0.5, 0.5), quality=30), ['pending', 'low_quality'])   # listener: min 50
    c += 1
    add(sample_frames(1, c, (3.1, 0.5, 0.5)), ['pending', 'implausible'])               # box 3.0 m
    c += 1
    f = sample_frames(1, c, (0.5, 0.5, 0.5))
    add([f[0], (f[1][0], encode(0x303, {'AliveCounter': ('raw', c), 'AgeAtSend': ('raw', 0xFFFF), 'Sigma': 0.001,
                                         'Quality': ('raw', 100)}))], ['pending', 'bad_value'])
    c += 1
    f = sample_frames(1, c, (0.5, 0.5, 0.5))
    add([(0x302, encode(0x302, {'AliveCounter': ('raw', c), 'PosX': ('raw', -32768), 'PosY': 0.5, 'PosZ': 0.5})), f[1]],
        ['pending', 'bad_value'])
    c += 1
    add(sample_frames(1, c, (0.5, 0.5, 0.5), age_s=0.6), ['pending', 'stale'])          # listener: max age 0.3 s
    c += 1
    add(sample_frames(1, c, (0.6, 0.6, 0.6), age_s=0.0), ['pending', 'accepted'])
    good.append((c, (0.6, 0.6, 0.6), 0.0015, 100))
    c += 1
    add(sample_frames(1, c, (0.6, 0.6, 0.6), age_s=0.25), ['pending', 'stamp_backwards'])  # captured 0.25 s earlier
    c += 20
    add(sample_frames(1, c, (0.7, 0.7, 0.7)), ['pending', 'skipped_counter'])
    c += 1
    add(sample_frames(1, c, (0.7, 0.7, 0.7)), ['pending', 'accepted'])
    good.append((c, (0.7, 0.7, 0.7), 0.0015, 100))
    c += 1
    # Ids the kernel filters away: another tracker, a 29-bit frame, a remote frame.
    unknown = ['306#' + sample_frames(3, 0, (0, 0, 0))[0][1].hex().upper(),
               '00000302#' + sample_frames(1, c, (0, 0, 0))[0][1].hex().upper(), '302#R']
    log += ['(%d.000000) vcan0 %s' % (len(log) + i, u) for i, u in enumerate(unknown)]
    expect['unknown_id_unfiltered'] = len(unknown)
    add([sample_frames(1, c, (0.8, 0.8, 0.8))[0]], ['pending'])                         # never completed
    expect['partial'] = expect.get('partial', 0) + 1                                    # expires after max age
    script = '''mkdir -p out
opts="--interface vcan0 --seconds 1000 --max-age-s 0.3 --pair-window-s 3 --silent-timeout-s 60 --min-quality-pct 50"
juggler-can-ball listen $opts > out/filtered.jsonl &
a=$!
juggler-can-ball listen $opts --no-kernel-filter > out/unfiltered.jsonl &
b=$!
sleep 1.5
sh ./frames.sh
canplayer -t -I frames.log
sleep 4   # the last BallPos, never completed, expires after the 3 s pair window
kill -INT $a $b; wait $a; echo "filtered exited $?"; wait $b; echo "unfiltered exited $?"
'''
    proc, out = run_vm(script, files=[('frames.sh', '\n'.join(steps) + '\n'), ('frames.log', '\n'.join(log) + '\n')],
                       timeout=240)
    for name, filtered in (('filtered', True), ('unfiltered', False)):
        rows = jsonl(os.path.join(out, name + '.jsonl'))
        s = summary_of(rows) or {'verdicts': {}}
        samples = [r for r in rows if not r.get('summary')]
        v = s['verdicts']
        want = {k: n for k, n in expect.items() if k != 'unknown_id_unfiltered'}
        want['unknown_id'] = 0 if filtered else expect['unknown_id_unfiltered']
        for k in sorted(set(want) | set(v)):
            check(v.get(k, 0) == want.get(k, 0), '%s listener: %s %d (want %d)' % (name, k, v.get(k, 0), want.get(k, 0)))
        ok = len(samples) == len(good)
        for r, (cnt, xyz, sigma, q) in zip(samples, good):
            want_xyz = [round(x / 1e-4) * 1e-4 for x in xyz]
            ok = ok and r['counter'] == cnt and r['quality_pct'] == q and abs(r['sigma_m'] - round(sigma / 1e-5) * 1e-5) < 1e-9 \
                and all(abs(a - b) < 1e-9 for a, b in zip(r['position_m'], want_xyz))
        check(ok, '%s listener: the %d good cansend samples decode as the DBC says (%d decoded)' % (name, len(good), len(samples)))


def error_frames_and_silence():
    # vcan has no controller, so it produces no error frame of its own; cansend writes frames
    # with CAN_ERR_FLAG (linux/can/error.h layout), which vcan echoes to every socket whose
    # CAN_RAW_ERR_FILTER takes their class, exactly the path a controller's error frames take.
    script = '''mkdir -p out
juggler-can-ball listen --interface vcan1 --seconds 20 > out/errors.jsonl 2> out/errors.err &
a=$!
sleep 1
cansend vcan1 20000004#0010000000000000   # controller: rx error-passive
cansend vcan1 20000004#0008000000000000   # controller: tx warning
cansend vcan1 20000004#0001000000000000   # controller: rx overflow
cansend vcan1 20000088#0000000000000000   # protocol violation + bus error
cansend vcan1 20000100#0000000000000000   # restarted
cansend vcan1 20000004#0040000000000000   # back to error-active
sleep 0.5
cansend vcan1 20000040#0000000000000000   # bus-off
wait $a; echo "errors listener exited $?"
juggler-can-ball listen --interface vcan0 --seconds 7 --tracker-id 1 --tracker-id 2 --silent-timeout-s 1.5 --pair-window-s 1 > out/silence.jsonl &
b=$!
sleep 2.5
juggler-can-ball send --interface vcan0 --position 0.9,0,1 --count 40 --rate-hz 200 > /dev/null
wait $b; echo "silence listener exited $?"
'''
    proc, out = run_vm(script, timeout=240)
    s = summary_of(jsonl(os.path.join(out, 'errors.jsonl'))) or {'faults': {}}
    err = open(os.path.join(out, 'errors.err')).read() if os.path.exists(os.path.join(out, 'errors.err')) else ''
    f = s['faults']
    check(f.get('error_passive') == 1 and f.get('error_warning') == 1 and f.get('controller_overflow') == 1 and
          f.get('bus_error') == 1 and f.get('restarted') == 1 and f.get('error_active') == 1,
          'each error frame decoded into its fault: %s' % f)
    check(f.get('bus_off') == 1 and s.get('bus_off') is True and s.get('error_frames') == 7,
          'bus-off latched (error frames %s)' % s.get('error_frames'))
    check('errors listener exited 2' in proc.stdout and 'bus-off' in err,
          'bus-off stops the source: poll fails, the tool exits 2 naming it (%s)' % err.strip())
    t = summary_of(jsonl(os.path.join(out, 'silence.jsonl'))) or {}
    check(t.get('silent_timeouts') == 3,
          'silent trackers time out: 2 at the start (neither spoke), 1 after tracker 1 stopped (got %s)' % t.get('silent_timeouts'))
    check(t.get('silent') == [1, 2] and t.get('samples') == 40 and t.get('resyncs') == 1,
          'both silent at the end, tracker 1 resynced once, 40 samples (%s)' % {k: t.get(k) for k in ('silent', 'samples', 'resyncs')})


def configure_errors():
    script = '''cd /opt/juggler/share/juggler
ip link set down vcan1
for i in vcan9 vcan1 lo; do
  juggler --config hil-vcan.yaml --duration 1 --quiet --set hil.can.interface=$i 2> /tmp/err; echo "juggler $i exit $?: $(cat /tmp/err)"
done
juggler-emulator --config emulator-vcan.yaml --duration 1 --quiet --set can.interface=vcan9 > /dev/null 2> /tmp/err; echo "emulator vcan9 exit $?: $(cat /tmp/err)"
'''
    proc, _ = run_vm(script, timeout=240)
    for iface, msg in (('vcan9', 'vcan9: no such interface'), ('vcan1', 'vcan1: is down'), ('lo', 'lo: not a CAN interface')):
        line = 'juggler %s exit 2: juggler: hil: configure failed: %s' % (iface, msg)
        check(line in proc.stdout, 'configure fails with one line: %s' % line)
    check('emulator vcan9 exit 2: juggler-emulator: vcan9: no such interface' in proc.stdout,
          'the emulator fails the same way')


def simbody_realtime_in_vm():
    # How well the emulator's Simbody plant keeps real time inside the TCG VM, per FRI period:
    # the emulator alone (no client: it still steps the plant every period) for 10 s each.
    script = 'mkdir -p out; cd /opt/juggler/share/juggler\n'
    for ms in (2, 5, 10):
        script += ('juggler-emulator --config emulator-vcan.yaml --duration 10 --quiet --set sim.period_s=%g '
                   '--set run.keep_cpus_awake=false --summary /work/out/emu_%dms.json > /dev/null; echo "period %d ms exit $?"\n'
                   % (ms / 1000.0, ms, ms))
    proc, out = run_vm(script, timeout=300)
    for ms in (2, 5, 10):
        p = os.path.join(out, 'emu_%dms.json' % ms)
        if check(os.path.exists(p), 'summary for %d ms' % ms):
            s = json.load(open(p))
            print('RESULT period %d ms: %d periods, %d missed (%.1f %%), wake-up late mean %.0f us, max %.0f us' % (
                ms, s['periods'], s['missed_periods'], 100.0 * s['missed_periods'] / max(1, s['periods'] + s['missed_periods']),
                s['wake_late_mean_us'], s['wake_late_max_us']))


def closed_loop_vcan():
    # Acceptance 2: juggler and emulator inside the VM, the ball over vcan0, 30 s of juggling, the
    # emulator's plant on MuJoCo (cfg/emulator-vcan.yaml). VM_PERIOD_MS overrides the configs'
    # FRI period (10 ms) on both sides, for measurements.
    period = os.environ.get('VM_PERIOD_MS')
    emu_set = jug_set = ''
    if period:
        emu_set = ' --set sim.period_s=%g' % (float(period) / 1000.0)
        jug_set = ' --set hil.fri.send_period_s=%g' % (float(period) / 1000.0)
    script = '''mkdir -p out; cd /opt/juggler/share/juggler
juggler-emulator --config emulator-vcan.yaml%s --duration 60 --summary /work/out/emulator.json > /work/out/emulator.txt 2>&1 &
emu=$!
until netstat -uln | grep -q ':30201 '; do sleep 0.2; done   # its FRI socket is open: it serves
sleep 0.5
juggler --config hil-vcan.yaml%s --duration 35 --quiet --summary /work/out/juggler.json > /work/out/juggler.txt 2>&1
echo "juggler exit $?"
kill -INT $emu; wait $emu; echo "emulator exit $?"
tail -40 /work/out/juggler.txt
''' % (emu_set, jug_set)
    proc, out = run_vm(script, timeout=300)
    p = os.path.join(out, 'juggler.json')
    if not check(os.path.exists(p), 'the juggler wrote its summary'):
        return
    s = json.load(open(p))
    e = json.load(open(os.path.join(out, 'emulator.json'))) if os.path.exists(os.path.join(out, 'emulator.json')) else {}
    print('RESULT juggler: hits %s, end_reason %s, apex %s m, limit violations %s, rt allocations %s; emulator missed %s of %s periods' % (
        s.get('hits'), s.get('end_reason'), s.get('apex_height_mean_m'), s.get('limit_violations'),
        s.get('rt_heap_allocations'), e.get('missed_periods'), e.get('periods')))
    # Juggled throughout: never dropped, still JUGGLING at the end, hits at a bounce's rate (a
    # 0.5 m apex is a bounce every 0.56 s: 62 in 35 s). Under TCG the guest misses a period now
    # and then; one in a stroke stops the stroke (the client re-bases from zero velocity) and
    # makes one weak flight: 0.241 m once in four runs at 5 ms, the stall verdict's line being
    # 0.25 m. As in tests/hil/hil_test.py, that verdict (exit 1) is accepted down to a 0.15 m rise.
    rc_ok = 'juggler exit 0' in proc.stdout or (
        'juggler exit 1' in proc.stdout and s.get('end_reason') == 'stalled'
        and (s.get('min_flight_rise_m') or 0) >= 0.15)
    check(rc_ok, 'the juggler ended juggling (exit 0, or the stall verdict on one flight >= 0.15 m): '
                 'exit line %s, end reason %s, lowest rise %s' % (
                     [l for l in proc.stdout.splitlines() if l.startswith('juggler exit')],
                     s.get('end_reason'), s.get('min_flight_rise_m')))
    check(not s.get('dropped') and s.get('final_mode') == 'JUGGLING' and (s.get('sim_time_s') or 0) >= 30,
          'juggled 30 s or more, never dropped, JUGGLING at the end')
    check((s.get('hits') or 0) >= 50, 'hits at a bounce\'s rate: %s in 35 s (62 expected)' % s.get('hits'))
    check(s.get('limit_violations') == 0 and s.get('rt_heap_allocations') == 0, '0 limit violations, 0 loop allocations')
    apex = s.get('apex_height_mean_m') or 0
    check(abs(apex - 0.5) <= 0.05, 'apex %.3f m within 10 %% of the 0.5 m target' % apex)


CASES = {f.__name__: f for f in (runner_status_and_files, runner_panic_fails, runner_cannot_start_fails,
                                  runner_timeout_fails,
                                  stream_200hz_10s, cansend_frames_and_rejects, error_frames_and_silence,
                                  configure_errors, simbody_realtime_in_vm, closed_loop_vcan)}
if CASE not in CASES:
    print('unknown case %s; cases: %s' % (CASE, ' '.join(CASES)))
    sys.exit(2)
CASES[CASE]()
print('%s: %s' % (CASE, 'PASS' if not failures else 'FAIL (%d checks)' % len(failures)))
sys.exit(0 if not failures else 1)

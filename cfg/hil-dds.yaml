# The juggler against juggler-emulator on this machine: the FRI-like arm over UDP on loopback and
# the ball over Cyclone DDS on loopback. Start `juggler-emulator --config cfg/emulator.yaml` first
# (README.md, "Hardware in the loop"). The law, IK, estimator and supervisor are cfg/sim.yaml's.
base: sim.yaml
deployment: hil

control:
  duration_s: 60               # wall-clock seconds to run; --duration overrides

supervisor:
  # No state for 40 ms: STOP (default 50 ms; the arm is gone, nothing to brake). Longer than the
  # 30 ms outage the HIL tests ride through; short enough that killing the emulator ends this
  # process in about 60-90 ms, inside the 100 ms the HIL acceptance asks for.
  arm_timeout_s: 0.04
  # States further apart than this (a stall of this process, or of the link, while the robot held)
  # make the arm hold, braking (the state_gap fault). On a real-time PC a stall of 50 ms is a broken
  # set-up (the default, 0.05 s). This 2-vCPU VM freezes a vCPU for about 100 ms now and then when
  # the host throttles it (tests/hil/stall_sentinel.py measured 37 such freezes in 60 s with a build
  # running, docs/results.md); the robot holds through them and the stream restarts from rest, so
  # the emulated runs ride through stalls up to 0.25 s and hold beyond.
  max_state_gap_s: 0.25

realtime:
  mode: try                    # SCHED_FIFO + mlockall where the machine allows (CI may not)
  priority: 80

hil:
  fri:
    local_address: 127.0.0.1   # where this client listens (KUKA's default port 30200)
    local_port: 30200
    controller_address: 127.0.0.1   # the emulator (fri.address/port in cfg/emulator.yaml)
    controller_port: 30201
    send_period_s: 0.001       # must be the controller's send period (emulator: sim.period_s)
    framing: fri1
  dds:
    domain: 0
    config: dds/loopback.xml   # Cyclone XML, relative to this file
    interface: lo
    ball_topic: juggler/ball
    # The live state on state_topic (juggler/state) is published at state_rate_hz (default 0:
    # off); `--set hil.dds.state_rate_hz=50` and `juggler-dds-state watch` print it live.
    tracker_clock: same_as_hal # the emulator stamps captures with CLOCK_MONOTONIC, like our HAL clock

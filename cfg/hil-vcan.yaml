# The juggler against juggler-emulator with the ball over SocketCAN: the FRI-like arm over UDP on
# loopback as in cfg/hil-dds.yaml, the ball on vcan0 (docs/can.md: `modprobe vcan`, `ip link add
# dev vcan0 type vcan`, `ip link set up vcan0`). Start `juggler-emulator --config
# cfg/emulator-vcan.yaml` first. Inside the qemu VM (tests/vm/) the period is 5 ms: measured
# there, docs/results.md ("The ball over CAN"); on a machine with real CAN or KVM use 1 ms.
base: hil-dds.yaml

supervisor:
  arm_timeout_s: 0.1           # 20 periods of 5 ms without a state: STOP (hil-dds.yaml: 40 ms at 1 ms;
                               # the VM's TCG stalls both processes tens of ms at a time)

hil:
  fri:
    send_period_s: 0.005       # must be the emulator's sim.period_s (cfg/emulator-vcan.yaml)
  ball_transport: can
  can:
    interface: vcan0
    id_base: 0x300             # BallPos 0x300 + 2t, BallStatus 0x301 + 2t (cfg/can/ball.dbc)
    trackers: [1]
    max_age_s: 0.1
    pair_window_s: 0.1         # the longest a BallPos waits for its BallStatus
    silent_timeout_s: 0.1
    kernel_filter: true
    error_frames: true

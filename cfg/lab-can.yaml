# TEMPLATE for the real arm with the tracker on a CAN bus: cfg/lab.yaml with the ball on can0.
# Bring the bus up first (docs/can.md): `ip link set can0 up type can bitrate 500000` (or 1000000),
# then check the tracker with `juggler-can-ball listen --interface can0 --count 20` and `candump can0`.
base: lab.yaml

lab:
  ball_transport: can
  can:
    interface: can0
    id_base: 0x300             # the tracker's base id; BallPos 0x300 + 2t, BallStatus 0x301 + 2t
    trackers: [1]              # the tracker ids to listen to (kernel filters for their ids only)
    max_age_s: 0.1
    pair_window_s: 0.1         # the longest a BallPos waits for its BallStatus
    max_abs_position_m: 3.0
    max_sigma_m: 0.5
    min_quality_pct: 1
    max_counter_jump: 4
    silent_timeout_s: 0.1
    kernel_filter: true
    error_frames: true

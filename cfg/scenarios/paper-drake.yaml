# The paper's own conditions, as far as they are known (issue 7, "the paper reproduced"; the
# measurements: docs/results.md). The paper's set-up (facts.md section 1): Drake, the authors'
# Python code, a 10 cm 5 g ball, perfect ball state at 20 Hz. Each setting says what it mimics.
# NOT a deployment for a real arm: Drake's placeholder limits and no joint monitoring margin.
base: paper.yaml               # the paper's ball (10 cm, 5 g, no drag), 20 Hz perfect state, start

robot:
  model: iiwa7-drake           # Drake's iiwa 7 limits: 10 rad/s, 300 N m, no acceleration limit

law:
  mode: paper                  # the paper's equations alone
  r: 0.0                       # the code's alpha: stored in an integer array, truncated to 0
  input_hold: true             # the law sees the 20 Hz state as a zero-order hold (not predicted)

ik:
  mode: pseudo_inverse         # the code's plain pseudo-inverse: no damping, no nullspace term
  velocity_scale: 1.0          # the whole (placeholder) velocity limit
  position_margin_rad: 0.0     # Drake's joint limits, no margin

supervisor:
  max_tracking_error_rad: 1.0  # Drake has no tracking-error fault (1.0: this schema's maximum)

sim:
  period_s: 0.0005             # Drake's plant time step 0.5 ms (our loop then runs at 2 kHz too)
  ball:
    restitution: 0.85          # unknown in Drake (its contact model sets it): see the sweep
  plant:
    armature: false            # Drake's iiwa model has no reflected rotor inertia
    # Drake's inverse-dynamics PID, kp 300, kd 30 (ki 10 omitted): wn = sqrt(300) = 17.3 rad/s,
    # 2.76 Hz, damping ratio 30 / (2 sqrt(300)) = 0.87, on our computed-torque servo.
    servo_bandwidth_hz: 2.76
    servo_damping_ratio: 0.87

# The paper's own set-up (Beveridge & Shubert): a 10 cm, 5 g ball without air drag, and perfect ball
# state at 20 Hz in place of a camera. Everything else as in the default deployment.
base: ../sim.yaml

robot:
  model: iiwa7-paper           # the paper's start pose as home, the limits it was measured with

sim:
  ball:
    start_position: [1.05, 0.15, 1.0]   # in the robot base frame (m)
    start_velocity: [0.0, 0.0, 0.0]     # (m/s)
    radius_m: 0.05
    mass_kg: 0.005
    drag_coefficient: 0.0               # no air drag
  # Perfect ball state: no latency, noise or dropouts.
  camera:
    rate_hz: 20                  # (Hz)
    latency_s: 0.0               # (s)
    noise_m: 0.0                 # (m)
    dropout_probability: 0.0

# The IK as the paper's reproduction was measured with (docs/results.md, "The paper reproduced"):
# no saturation step (docs/tuning.md). With it, the paper's law on this plant drops at 2.5 s
# instead of 9.5 s from these starts: a joint at its speed limit no longer slows the others, and
# the paper's law, which oscillates here, swings harder.
ik:
  saturation: false

estimator:
  ball_radius_m: 0.05          # (m)
  drag_per_m: 0.0              # (1/m)

# The law stays `regulated` from ../sim.yaml: the paper's equations plus apex regulation, paddle
# height hold and lateral damping. The paper's equations alone (`--set law.mode=paper`) drop this
# ball after about 5 s on this plant, whose ball keeps 85 % of its speed at impact (docs/tuning.md).

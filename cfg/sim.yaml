# The default deployment: the Simbody plant and a simulated camera in-process, in lock-step with the
# controller (laptops, CI). Every key, its unit and its range: README.md. Other configs start from
# this one with `base: <path to this file>` and change what differs.
deployment: sim
seed: 1                        # seeds the camera's noise and dropouts: same seed, same run

robot:
  model: iiwa7                 # cfg/robots/iiwa7.yaml, or a path to a model file

control:
  duration_s: 60               # time to run (s; simulated in sim); --duration overrides

# The sim deployment's own section (sim_backend reads it): the simulated arm, ball and camera.
sim:
  period_s: 0.001              # the simulated arm's send period, which paces the loop (s)
  # A regulation table-tennis ball (40 mm, 2.7 g), released at rest above the paddle.
  ball:
    start_position: [1.05, 0.15, 1.0]   # in the robot base frame (m)
    start_velocity: [0.0, 0.0, 0.0]     # (m/s)
    radius_m: 0.02
    mass_kg: 0.0027
    restitution: 0.85                   # ball on paddle
    drag_coefficient: 0.47              # sphere Cd (air density 1.2 kg/m^3 by default)
  plant:
    integrator: runge_kutta2            # Simbody's error-controlled RK2 (runge_kutta3: slower)
    integrator_accuracy: 0.001
  # The simulated ball tracker.
  camera:
    rate_hz: 200                 # frames per second
    latency_s: 0.010             # capture to delivery (s)
    noise_m: 0.0015              # one-sigma position noise per axis (m)
    dropout_probability: 0.01    # chance a frame is lost

# The juggle law: the paper's constants, with the paper's names (Beveridge & Shubert).
law:
  Kp: 5.0                      # eq. (1) xy position gain (1/s)
  Kv: 1.0                      # eq. (1) xy velocity gain
  l: 1.8                       # eq. (1) z log-mirror gain (m/s)
  s: 2.0                       # cap on the paddle z speed (m/s)
  c: 0.5                       # eq. (2) bowl curvature
  K_theta: 5.0                 # tilt-rate gain (1/s)
  r: 0.5                       # Algorithm 1 alpha numerator
  m: 10.0                      # Algorithm 1 alpha slope (s/m)
  center: [0.88, 0.0]          # the juggling axis in the base frame (m)
  # What `regulated` adds to the paper's law (docs/tuning.md); `mode: paper` runs the paper's
  # equations alone.
  mode: regulated
  apex_height_m: 0.5           # target ball apex above the paddle's home height (m)
  Kz: 4.0                      # paddle-height hold while the ball rises (1/s)
  K_tilt_v: 0.05               # lateral damping: tilt against the ball's xy velocity (rad s/m)
  max_tilt_rad: 0.35           # clamp on the tilt target (rad)
  intercept: true              # meet a ball falling far from the paddle at its landing point
  intercept_radius_m: 0.05     # predicted miss where the intercept starts, full at twice it (m)
  intercept_min_time_s: 0.05   # floor on the intercept's time to go (s)
  intercept_descent: 1.0       # paddle descent per unit of intercept speed toward the base
  reach_aware: true            # keep the paddle centre inside its reach; meet a ball beyond it off-centre
  reach_margin_m: 0.02         # the centre is held this far inside its reach from the base axis (m)
  rim_offset_m: 0.1            # a ball landing beyond the centre's reach is aimed this far off-centre (m)

# The ball estimator's model of the ball above.
estimator:
  drag_per_m: 0.1312           # the prior; k = 0.5 rho Cd pi r^2 / m = 0.5*1.2*0.47*pi*0.02^2/0.0027 (1/m)
  drag_online: true            # estimate it from the flights (docs/tuning.md 1b); false: the prior throughout
  restitution: 0.85            # the prior; the ball's own is measured from its bounces
  restitution_online: true     # estimate it online (docs/tuning.md); false: 0.85 throughout
  ball_radius_m: 0.02          # the prior (m): the ball centre's height above the paddle face at contact
  radius_online: true          # estimate it from the bounces (docs/tuning.md 1c); false: the prior throughout

# All of it at once, wider: starts, ball, sensing and both arms.
name: hard
config: ../sim.yaml
episodes: 200
seed: 4
duration_s: 60
draw:
  start_radius_m: [0.0, 0.6]
  start_height_m: [0.8, 1.4]
  start_speed_xy_mps: [0.0, 0.5]
  start_velocity_z_mps: [-1.0, 0.5]
  balls:
    - {name: table-tennis, mass_kg: 0.0027, radius_m: 0.020}
    - {name: squash, mass_kg: 0.024, radius_m: 0.020}
    - {name: racquetball, mass_kg: 0.040, radius_m: 0.028}
    - {name: tennis, mass_kg: 0.058, radius_m: 0.033}
    - {name: lacrosse, mass_kg: 0.145, radius_m: 0.032}
  restitution: [0.55, 0.95]
  drag_coefficient: [0.3, 0.6]
  camera_rate_hz: [30, 200]
  camera_latency_s: [0.005, 0.060]
  camera_noise_m: [0.0, 0.006]
  camera_dropout_probability: [0.0, 0.10]
  robots: [iiwa7, iiwa14]

# A real tracker: 60-120 Hz, 15-40 ms latency, 1-5 mm noise, up to 5 % dropouts.
name: realistic-sensing
config: ../sim.yaml
episodes: 200
seed: 2
duration_s: 60
draw:
  start_radius_m: [0.0, 0.2]
  start_height_m: [0.9, 1.1]
  camera_rate_hz: [60, 120]
  camera_latency_s: [0.015, 0.040]
  camera_noise_m: [0.001, 0.005]
  camera_dropout_probability: [0.0, 0.05]

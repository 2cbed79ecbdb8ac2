# realistic-sensing on the arm with Drake's iiwa 7 armature (cfg/scenarios/robots/iiwa7-drake-armature.yaml):
# the juggle's sensitivity to the armature estimate (docs/armature.md). Same seed, same draws.
# A real tracker: 60-120 Hz, 15-40 ms latency, 1-5 mm noise, up to 5 % dropouts.
name: realistic-sensing-drake-armature
config: ../sim.yaml
episodes: 200
seed: 2
duration_s: 60
set:
  - "robot.model=scenarios/robots/iiwa7-drake-armature.yaml"
draw:
  start_radius_m: [0.0, 0.2]
  start_height_m: [0.9, 1.1]
  camera_rate_hz: [60, 120]
  camera_latency_s: [0.015, 0.040]
  camera_noise_m: [0.001, 0.005]
  camera_dropout_probability: [0.0, 0.05]

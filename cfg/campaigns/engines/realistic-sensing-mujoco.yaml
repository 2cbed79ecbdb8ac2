# The cross-engine comparison (docs/results.md, "The two engines"): the realistic-sensing corner
# (cfg/campaigns/realistic-sensing.yaml's draws and seed: 60-120 Hz, 15-40 ms latency, 1-5 mm
# noise, up to 5 % dropouts) on the mujoco plant. `--episodes 200` is that campaign's full run.
name: realistic-sensing-mujoco
config: ../../sim.yaml
episodes: 50
seed: 2
duration_s: 60
set:
  - "sim.engine=mujoco"
draw:
  start_radius_m: [0.0, 0.2]
  start_height_m: [0.9, 1.1]
  camera_rate_hz: [60, 120]
  camera_latency_s: [0.015, 0.040]
  camera_noise_m: [0.001, 0.005]
  camera_dropout_probability: [0.0, 0.05]

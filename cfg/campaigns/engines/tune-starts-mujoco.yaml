# cfg/campaigns/tune-starts.yaml (the tune files' draws: starts the arm reaches, up to 0.3 m from
# the axis) on the MuJoCo plant, for `juggler tune cfg/tune/detuned-mujoco.yaml`.
name: tune-starts-mujoco
config: ../../sim.yaml
episodes: 200
seed: 4
duration_s: 30
set:
  - "sim.engine=mujoco"
draw:
  start_radius_m: [0.0, 0.3]
  start_height_m: [0.9, 1.2]

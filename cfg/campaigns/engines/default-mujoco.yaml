# The cross-engine comparison (docs/results.md, "The two engines"): the default scenario
# (cfg/sim.yaml's camera and ball) from starts the arm reaches, on the mujoco plant. The same
# seed, episodes and draws as default-simbody.yaml, so episode i is the same start and camera
# seed on both engines.
name: default-mujoco
config: ../../sim.yaml
episodes: 50
seed: 2
duration_s: 60
set:
  - "sim.engine=mujoco"
draw:
  start_radius_m: [0.0, 0.2]
  start_height_m: [0.9, 1.1]

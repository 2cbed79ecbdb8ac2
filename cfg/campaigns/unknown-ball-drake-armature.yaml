# unknown-ball on the arm with Drake's iiwa 7 armature (cfg/scenarios/robots/iiwa7-drake-armature.yaml):
# the juggle's sensitivity to the armature estimate (docs/armature.md). Same seed, same draws.
# A ball the firmware was not told about: real balls from table-tennis to lacrosse size, their
# restitution on the paddle 0.6-0.92, drag on. The estimator keeps cfg/sim.yaml's ball model.
name: unknown-ball-drake-armature
config: ../sim.yaml
episodes: 200
seed: 3
duration_s: 60
set:
  - "robot.model=scenarios/robots/iiwa7-drake-armature.yaml"
draw:
  start_radius_m: [0.0, 0.2]
  start_height_m: [0.9, 1.1]
  balls:                       # one drawn per episode, uniformly
    - {name: table-tennis, mass_kg: 0.0027, radius_m: 0.020}
    - {name: squash, mass_kg: 0.024, radius_m: 0.020}
    - {name: racquetball, mass_kg: 0.040, radius_m: 0.028}
    - {name: tennis, mass_kg: 0.058, radius_m: 0.033}
    - {name: lacrosse, mass_kg: 0.145, radius_m: 0.032}
  restitution: [0.6, 0.92]
  drag_coefficient: [0.4, 0.55]

# A robot with no model file.
base: ../../../../cfg/sim.yaml
robot:
  model: iiwa99

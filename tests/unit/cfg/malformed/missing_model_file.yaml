# A model file path that does not exist.
base: ../../../../cfg/sim.yaml
robot:
  model: robots/nope.yaml

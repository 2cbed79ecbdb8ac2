# A model file with no joints (the error names the model file).
base: ../../../../cfg/sim.yaml
robot:
  model: parts/no_joints.yaml

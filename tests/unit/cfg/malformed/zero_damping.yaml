# No damping at all: the IK's J J^T + lambda^2 I would be singular at a singular pose.
base: ../../../../cfg/sim.yaml
ik:
  damping: 0
  damping_max: 0

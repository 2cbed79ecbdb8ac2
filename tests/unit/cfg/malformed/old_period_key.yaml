# The period where it was before the sim section owned it.
base: ../../../../cfg/sim.yaml
control:
  period_s: 0.001

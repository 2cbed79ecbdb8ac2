# The z speed cap s must be positive.
base: ../../../../cfg/sim.yaml
law:
  s: 0

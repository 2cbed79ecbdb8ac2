# A word where a number is expected.
base: ../../../../cfg/sim.yaml
sim:
  period_s: fast

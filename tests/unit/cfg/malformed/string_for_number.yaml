# A word where a number is expected.
base: ../../../../cfg/sim.yaml
control:
  period_s: fast

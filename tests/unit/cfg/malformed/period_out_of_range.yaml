# A control period of half a second.
base: ../../../../cfg/sim.yaml
control:
  period_s: 0.5

# A control period of half a second.
base: ../../../../cfg/sim.yaml
sim:
  period_s: 0.5

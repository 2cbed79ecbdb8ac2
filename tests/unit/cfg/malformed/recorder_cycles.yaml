# The flight recorder keeps 1 to 20000 cycles.
base: ../../../../cfg/sim.yaml
recorder:
  cycles: 0

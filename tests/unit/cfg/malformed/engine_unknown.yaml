# An engine no plant provides.
base: ../../../../cfg/sim.yaml
sim:
  engine: bullet

# A number where an [x, y] list is expected.
base: ../../../../cfg/sim.yaml
law:
  center: 0.88

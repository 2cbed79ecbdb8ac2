# An empty section replaces the base one with null.
base: ../../../../cfg/sim.yaml
law:

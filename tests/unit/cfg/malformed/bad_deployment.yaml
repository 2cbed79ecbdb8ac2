# A deployment no backend provides.
base: ../../../../cfg/sim.yaml
deployment: moon

# A deployment that does not exist yet.
base: ../../../../cfg/sim.yaml
deployment: lab

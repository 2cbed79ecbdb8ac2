# The same key twice.
base: ../../../../cfg/sim.yaml
seed: 2
seed: 3

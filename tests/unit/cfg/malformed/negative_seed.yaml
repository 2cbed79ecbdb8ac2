# Seeds are non-negative integers.
base: ../../../../cfg/sim.yaml
seed: -1

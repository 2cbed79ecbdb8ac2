# Seeds are integers.
base: ../../../../cfg/sim.yaml
seed: 1.5

# base takes one path.
base: [../../../../cfg/sim.yaml]

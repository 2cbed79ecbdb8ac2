# A position with two coordinates.
base: ../../../../cfg/sim.yaml
sim:
  ball:
    start_position: [1.05, 0.15]

# A non-finite list item.
base: ../../../../cfg/sim.yaml
sim:
  ball:
    start_velocity: [0.0, .nan, 0.0]

# A position with two coordinates.
base: ../../../../cfg/sim.yaml
scenario:
  ball:
    start_position: [1.05, 0.15]

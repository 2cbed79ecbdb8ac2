# A quoted number is a string.
base: ../../../../cfg/sim.yaml
sim:
  camera: {rate_hz: "200"}

# A quoted number is a string.
base: ../../../../cfg/sim.yaml
camera:
  rate_hz: "200"

# The camera where it was before the sim section owned it.
base: ../../../../cfg/sim.yaml
camera:
  rate_hz: 100

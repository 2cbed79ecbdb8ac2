# A list where a number is expected.
base: ../../../../cfg/sim.yaml
camera:
  rate_hz: [200]

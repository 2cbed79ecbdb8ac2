# A list where a number is expected.
base: ../../../../cfg/sim.yaml
sim:
  camera: {rate_hz: [200]}

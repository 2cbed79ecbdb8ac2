# An unclosed flow map.
base: ../../../../cfg/sim.yaml
law: {Kp: 5.0, Kv: 1.0
sim:
  camera:
    rate_hz: 200

# A non-finite gain.
base: ../../../../cfg/sim.yaml
law:
  Kp: .inf

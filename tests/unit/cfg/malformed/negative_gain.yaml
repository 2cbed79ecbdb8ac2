# A negative velocity gain.
base: ../../../../cfg/sim.yaml
law:
  Kv: -1

# A misspelt law constant (the paper writes Kp).
base: ../../../../cfg/sim.yaml
law:
  kp: 5.0

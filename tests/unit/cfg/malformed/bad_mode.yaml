# A misspelt law mode.
base: ../../../../cfg/sim.yaml
law:
  mode: papr

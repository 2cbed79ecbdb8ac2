# A misspelt top-level section.
base: ../../../../cfg/sim.yaml
cameras:
  rate_hz: 100

# A misspelt top-level section.
base: ../../../../cfg/sim.yaml
estimater:
  gate_chi2: 16

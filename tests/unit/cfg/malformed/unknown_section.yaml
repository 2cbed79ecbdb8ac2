# A misspelt section of the sim deployment.
base: ../../../../cfg/sim.yaml
sim:
  cameras:
    rate_hz: 100

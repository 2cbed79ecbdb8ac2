# A switch takes true or false.
base: ../../../../cfg/sim.yaml
realtime:
  lock_memory: "yes"

# SCHED_FIFO priorities run from 1 to 99.
base: ../../../../cfg/sim.yaml
realtime:
  priority: 100

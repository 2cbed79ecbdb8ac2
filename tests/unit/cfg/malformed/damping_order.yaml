# More damping at full manipulability than near a singularity.
base: ../../../../cfg/sim.yaml
ik:
  damping: 0.5

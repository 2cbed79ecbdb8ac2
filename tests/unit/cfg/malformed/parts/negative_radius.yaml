# Helper of inherited_defect.yaml: a negative ball radius.
base: ../../../../../cfg/sim.yaml
sim:
  ball:
    radius_m: -0.02

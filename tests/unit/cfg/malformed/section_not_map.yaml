# A number where the camera section is expected.
base: ../../../../cfg/sim.yaml
sim:
  camera: 200

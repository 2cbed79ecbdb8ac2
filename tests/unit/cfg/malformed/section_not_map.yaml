# A number where the camera section is expected.
base: ../../../../cfg/sim.yaml
camera: 200

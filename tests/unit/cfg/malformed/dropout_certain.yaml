# A camera that drops every frame.
base: ../../../../cfg/sim.yaml
sim:
  camera: {dropout_probability: 1}

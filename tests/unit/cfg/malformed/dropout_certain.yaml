# A camera that drops every frame.
base: ../../../../cfg/sim.yaml
camera:
  dropout_probability: 1

# No base: a config that forgets the robot model.
seed: 1
robot: {}

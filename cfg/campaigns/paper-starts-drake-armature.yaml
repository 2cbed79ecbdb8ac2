# paper-starts on the arm with Drake's iiwa 7 armature (cfg/scenarios/robots/iiwa7-drake-armature.yaml):
# the juggle's sensitivity to the armature estimate (docs/armature.md). Same seed, same draws.
# The paper's claim: starts anywhere up to 0.5 m from the axis (README "Campaigns").
# Default camera and ball (cfg/sim.yaml); only the start varies.
name: paper-starts-drake-armature
config: ../sim.yaml            # the base config, relative to this file
episodes: 200
seed: 1                        # the campaign's seed: episode i's draws depend on it and i only
duration_s: 60                 # simulated seconds per episode
set:
  - "robot.model=scenarios/robots/iiwa7-drake-armature.yaml"
draw:                          # each a number (fixed) or [lo, hi] (uniform)
  start_radius_m: [0.0, 0.5]   # horizontal distance from law.center, uniform over the disk's area
  start_height_m: [0.9, 1.2]   # start height in the base frame (m); the paddle is at 0.35 m

# The start on the juggling axis: the paper's 60-90 s are "with a starting ball position directly on
# the center point" (its section IV-A), not from the code's start (1.05, 0.15, 1.0).
# Issue 7, "the paper reproduced": one condition changed from paper-drake.yaml (docs/results.md). Perfect
# state makes the seed alone change nothing, so the start is drawn within 4 cm of the axis
# (0.88, 0, 1.0) m. Survival time counts here: episodes are capped at 120 s.
name: paper-repro-drake-center
config: ../../scenarios/paper-drake.yaml
episodes: 20
seed: 7
duration_s: 120
draw:
  start_center_m: [0.88, 0.0]    # the juggling axis (law.center)
  start_radius_m: [0.0, 0.04]    # within 4 cm of it, uniform over the disk
  start_height_m: 1.0

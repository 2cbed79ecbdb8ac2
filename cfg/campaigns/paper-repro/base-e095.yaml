# Restitution 0.95
# Issue 7, "the paper reproduced": one condition changed from the baseline (docs/results.md). Perfect
# state makes the seed alone change nothing, so the start is drawn within 4 cm of the paper's start
# (1.05, 0.15, 1.0) m. Survival time counts here: episodes are capped at 120 s.
name: paper-repro-base-e095
config: ../../scenarios/paper.yaml
episodes: 20
seed: 7
duration_s: 120
set:
  - "law.mode=paper"
  - "sim.ball.restitution=0.95"
draw:
  start_center_m: [1.05, 0.15]   # the paper's start (facts.md section 1)
  start_radius_m: [0.0, 0.04]    # within 4 cm of it, uniform over the disk
  start_height_m: 1.0

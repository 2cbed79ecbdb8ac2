# Starts the arm can reach, for tuning: up to 0.3 m from the axis (the paddle centre reaches
# 1.116 m from the base axis; docs/results.md "paper-starts and the arm's reach"), so that what
# the search sees depends on the gains, not on geometry no gain can change. Default camera and
# ball (cfg/sim.yaml).
name: tune-starts
config: ../sim.yaml
episodes: 200
seed: 4
duration_s: 30
draw:
  start_radius_m: [0.0, 0.3]
  start_height_m: [0.9, 1.2]

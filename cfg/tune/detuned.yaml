# Acceptance 4 of issue 7: `juggler tune` from a deliberately detuned law (docs/tuning.md
# "Automatic tuning"). The start below is far off the shipped gains (cfg/sim.yaml: Kp 5, Kv 1,
# l 1.8, K_theta 5, Kz 4, K_tilt_v 0.05); on paper-starts it juggles about 1 start in 5.
name: detuned
campaign: ../campaigns/tune-starts.yaml   # the draws: reachable starts, up to 0.3 m from the axis
seed: 1                                   # CMA-ES's seed: same file + seed = same result
train:                                    # the episodes the search scores (campaign indices)
  first: 0
  episodes: 16
  duration_s: 15                          # on the full plant (the armature costs ~10 %)
validate:                                 # held out: disjoint from train, on the full plant
  first: 1000
  episodes: 24
  duration_s: 30
cmaes:
  population: 8
  generations: 10
  sigma0: 0.3                             # initial step, as a fraction of each gain's range
objective:                                # per episode, averaged (docs/tuning.md)
  survival: 1.0                           # 1 - survived / duration
  axis: 0.25                              # min(1, lateral RMS / axis_scale_m)
  apex: 0.25                              # min(1, (|apex mean - target| + apex std) / target)
  axis_scale_m: 0.05
gains:                                    # law.KEY (or a full config key): bounds, start
  Kp:       {bounds: [0.5, 20.0], start: 1.5, scale: log}
  Kv:       {bounds: [0.1, 5.0],  start: 3.0, scale: log}
  l:        {bounds: [0.5, 4.0],  start: 0.9}
  K_theta:  {bounds: [0.5, 20.0], start: 1.5, scale: log}
  Kz:       {bounds: [0.5, 15.0], start: 4.0, scale: log}
  K_tilt_v: {bounds: [0.0, 0.2],  start: 0.0}

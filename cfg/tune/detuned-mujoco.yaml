# cfg/tune/detuned.yaml on the MuJoCo plant (issue 16, acceptance 4): the same deliberately
# detuned start, search and held-out episodes (docs/tuning.md "Automatic tuning"), every episode
# with sim.engine mujoco through the campaign's set:. docs/results.md, "The two engines", has the
# run and the tuned gains checked on Simbody.
name: detuned-mujoco
campaign: ../campaigns/engines/tune-starts-mujoco.yaml   # tune-starts, sim.engine mujoco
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

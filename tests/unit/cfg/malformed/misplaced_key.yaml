# A key of the estimator under supervisor.
base: ../../../../cfg/sim.yaml
supervisor:
  gate_chi2: 16

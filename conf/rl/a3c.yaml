# A3C (article Section 2.2.5, Table 2) and the environment it trains in.
a3c:
  processes: 10
  episodes_per_process: 22
  max_steps: 25
  lr: 1.0e-3
  gamma: 0.99
  n_steps: 10
  entropy_coef: 0.3
  value_coef: 0.5
  max_grad_norm: 5.0
  hidden: 32
  seed: 0
  start_method: spawn
env:
  actions: [-0.25, -0.1, 0.0, 0.1, 0.25]
  speed_min: 0.5
  speed_max: 2.0
  speed_grid: 0.05
  max_steps: 25
  materials: [wood, paper]      # observation order (wood = 0, paper = 1)
  start_speeds: null            # null: uniform over the speed grid
contexts:
  kind: discrete
  materials: [wood]
  psds: []                      # empty: the psd group's fractions
  infeed_rate: ${infeed.value}

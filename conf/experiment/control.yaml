# @package _global_
# The controller's evaluation: the agent trains on five PSDs of each material, none
# of them Table 4's, and is played greedily on both Table 4 cases and 20 seeded random
# scenarios whose PSDs are at least rl.contexts.min_distance from every training PSD; each
# scenario gets its brute-force sweep (0.25 m/s) and a golden-section search beside it.
#   python -m orchestrator +experiment=control
experiment_name: control
defaults:
  - override /psd: uniform
rl:
  contexts:
    materials: [wood, paper]
    # coarse, middle-heavy and fine, then two more by farthest-point sampling of the 5 % grid
    # among the PSDs >= 0.1 from every evaluation PSD (so the 20 random scenarios stay the
    # same draws); Table 4 (wood 21/17/62, paper 43/5/52) is >= 0.11 from all five
    psds: [[0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.1, 0.2, 0.7], [0.5, 0.5, 0.0], [0.0, 0.45, 0.55]]
    min_distance: 0.1
  # every training state is in the store after the fill, so episodes cost no simulation:
  # train as long as the seed study finds reliable (docs/control.md: 2 x 1000 episodes, 28/30)
  a3c: {episodes_per_process: 1000, max_grad_norm: 1.0}
evaluation:
  table4: true
  random_scenarios: 20
  random_sweep_step: 0.25

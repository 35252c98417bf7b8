# @package _global_
# Reward-hyperparameter sweep over the outcome store (the records are simulated once; every
# job retrains the agent with other Eq. (1) constants and evaluates it). Ends with
# sweep_table.csv/html (agent success against the settings) in the multirun directory.
#   python -m orchestrator -m +experiment=reward_sweep
#   python -m orchestrator -m +experiment=reward_sweep reward.red_threshold=0.2,0.3 reward.eps_px=15,30
defaults:
  - wood
  - override /hydra/launcher: local
  - _self_
experiment_name: reward_sweep
hydra:
  sweeper:
    params:
      reward.red_threshold: 0.2,0.3,0.4
      reward.speed_weight: 0.1,0.3
      reward.eps_px: 30.0
  callbacks:
    sweep_table:
      _target_: orchestrator.callbacks.SweepTable

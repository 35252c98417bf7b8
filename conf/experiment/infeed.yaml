# @package _global_
# Belt speed and infeed rate (the article's Section 5 outlook): the agent changes both, 5 speed
# steps x {-, 0, +} 0.25 m/s of infeed over 0.25-1.0 m/s, and is paid for the mass it delivers
# into the chute while m_o >= 0.95 m_i (reward.throughput_weight). It trains on three held-out
# PSDs of each material over the whole speed x infeed grid, and plays Table 4's cases and 20
# seeded random scenarios beside a 2-D brute-force sweep (0.3 m/s x 0.25 m/s) and a 2-D pattern
# search (docs/control.md, "Belt speed and infeed rate").
#   python -m orchestrator +experiment=infeed
experiment_name: infeed
defaults:
  - override /psd: uniform
reward:
  throughput_weight: 1.0
rl:
  env:
    # a 0.1 m/s speed grid keeps the fill to 16 speeds x 4 infeed rates per training context
    speed_grid: 0.1
    actions: [-0.3, -0.1, 0.0, 0.1, 0.3]
    infeed_actions: [-0.25, 0.0, 0.25]
    infeed_rate_min: 0.25
    infeed_rate_max: 1.0
    infeed_rate_grid: 0.25
    end_at_success: false
  contexts:
    materials: [wood, paper]
    # three of experiment control's training PSDs (coarse, fine, fine-heavy without coarse)
    psds: [[0.6, 0.2, 0.2], [0.1, 0.2, 0.7], [0.0, 0.45, 0.55]]
    min_distance: 0.1
  a3c: {episodes_per_process: 1000, max_grad_norm: 1.0}
evaluation:
  table4: true
  random_scenarios: 20
  sweep_step: 0.1
  random_sweep_step: 0.3
